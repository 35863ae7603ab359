// The report of `facet eval recognition`: the table in the layout of seed
// 000's comparison table (subset, total, correct number and %), FCHI,
// hypotheses per query and stage times; the trade-off as a table, a CSV and
// an SVG curve; every query's outcome as CSV.
#pragma once
#include <filesystem>
#include <string>
#include <vector>
#include "core/eval/recognition_eval.h"

namespace facet::maps {

// The markdown text for one data set at the operating threshold `min_score`.
std::string recognitionTable(const eval::RecognitionDataset& d, double min_score);

// Writes OUT/<slug>_queries.csv, OUT/<slug>_tradeoff.csv and
// OUT/<slug>_tradeoff.svg; returns the files written.
std::vector<std::filesystem::path> writeRecognitionFiles(const eval::RecognitionDataset& d, double min_score,
                                                         const std::filesystem::path& out_dir);

// A short name for file names ("7scenes", "synthetic").
std::string datasetSlug(const eval::RecognitionDataset& d);

}  // namespace facet::maps
