// Pieces every `facet` subcommand shares: the recording flags, the progress
// bar, and the mapping from exceptions to one message and an exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <vector>
#include <functional>
#include <memory>
#include <string>

#include "core/params.h"
#include "core/recording.h"

namespace facet {
struct ColouredPoints;  // maps/gltf_export.h
struct OrganizedCloud;  // core/point_cloud.h
}
namespace facet::recognition {
struct Map;
}

namespace facet::cli {

// --format, --calibration, --depth-units-per-m on `cmd`, filling `opts`.
// Also the "recording" group of the parameter registry, into `params`.
void addRecordingFlags(CLI::App& cmd, RecordingOptions& opts, std::string& calibration_path,
                       ParamSet& params);
std::unique_ptr<Recording> openFromFlags(const std::string& path, RecordingOptions opts,
                                         const std::string& calibration_path, const ParamSet& params);

// One flag per registry parameter of `group` (flag name, description,
// default and range from core/params), plus a repeatable --set name=value.
void addParamFlags(CLI::App& cmd, ParamSet& params, const std::string& group);

// A progress bar on stderr, drawn only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  void update(size_t done, size_t total);

 private:
  std::string label_;
  bool enabled_;
  int last_permille_ = -1;
};

// Runs `body`, printing "facet: <message>" and returning the exit code of
// core/error.h for any exception.
int runGuarded(const std::function<void()>& body);
// The exit code the subcommand that ran set (subcommands run inside parse()).
void setExitCode(int code);
int exitCode();

// --frames "A:B" (B exclusive), "A:" (to the end) or "A" (one frame) of a
// recording of `size` frames; throws std::invalid_argument naming the flag.
void parseRange(const std::string& text, size_t size, size_t* a, size_t* b);

// A direction given as three numbers (--gravity X Y Z), normalised; zero
// when `v` is empty. Throws std::invalid_argument naming `flag` otherwise.
Eigen::Vector3d parseDirection(const std::vector<double>& v, const std::string& flag);

// Throws InputError(map_path) unless `rec`'s depth camera is the map's
// (size equal, focal lengths and principal point within 1 %).
void checkSameCamera(const PinholeIntrinsics& map_camera, const Recording& rec, const std::string& map_path);
// The registry values stored in a map (its build parameters); InputError
// naming the map for a stored value this Facet does not accept.
ParamSet paramsOfMap(const recognition::Map& map, const std::string& map_path);

// Every stride-th pixel of every stride-th row of a back-projected frame, in
// its camera frame, with its colour (none when the frame has no colour).
ColouredPoints framePoints(const Frame& frame, const OrganizedCloud& cloud, int stride_px);

// Subcommand registration (one file each).
void addInfoCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addExportCommand(CLI::App& app);
void addParamsCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addFeaturesCommand(CLI::App& app);
void addEvalCommand(CLI::App& app);
void addMapCommand(CLI::App& app);
void addMapEditCommands(CLI::App& map);    // show, edit, undo, redo, history, check (map_edit_command.cpp)
void addMapExportCommands(CLI::App& map);  // export (glTF, JSON), import (map_export_command.cpp)
void addLocalizeCommand(CLI::App& app);

}  // namespace facet::cli
