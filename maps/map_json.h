// A whole map as JSON: the documented, versioned interchange form of a
// recognition::Map (schema and version policy: maps/map_json_schema.md), for
// converters and other tools. Lossless: every field of the map, its local
// models, surfaces and lines (all but LocalModel::depth, which queries
// alone carry) is written, doubles with the shortest text that reads back
// to the same bits and floats with the shortest text that, read as a double
// and rounded to the nearest float, gives the same float; so
// import(export(map)) equals map bit for bit.
//
// Import accepts exactly what the binary map file (maps/map_file.h) accepts:
// after parsing it runs checkMap(). Export refuses what import would reject.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include "core/recognition/local_model.h"

namespace facet::maps {

inline constexpr int kMapJsonVersion = 1;
inline constexpr const char* kMapJsonFormat = "facet-map";

// The JSON text of `map` (UTF-8, indented, ending in a newline). Throws
// InputError(name, ...) when the map holds a value import would reject
// (checkMap(), a string that is not UTF-8, ...).
std::string mapToJson(const recognition::Map& map, const std::string& name = "map");
// Writes mapToJson() to `out`; also throws InputError(name, ...) when the stream fails.
void writeMapJson(const recognition::Map& map, std::ostream& out, const std::string& name = "map");
// Reads a map written by writeMapJson() (or by a converter following the
// schema). Throws InputError(name, problem) and nothing else, whatever the
// bytes; the problem names the JSON location
// ("models[3].surfaces[7].n: expected 3 numbers, got 2"), a parse error its
// byte offset.
recognition::Map readMapJson(std::istream& in, const std::string& name = "map");

// Writes PATH.tmp, syncs it and renames it over PATH (core/atomic_file.h).
void exportMapJson(const recognition::Map& map, const std::filesystem::path& path);
// Errors name the path.
recognition::Map importMapJson(const std::filesystem::path& path);

}  // namespace facet::maps
