// Error types of the Facet core.
//
// The core throws; the CLI turns an exception into one line and an exit code,
// the GUI shows it in the panel that caused it. InputError means "the data
// you gave me is wrong" (names the file and the problem); anything else that
// escapes is an internal error.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace facet {

class InputError : public std::runtime_error {
 public:
  // `where` is usually a file path, optionally with ":line"; `problem` says
  // what is wrong with it in words a user can act on.
  InputError(const std::string& where, const std::string& problem)
      : std::runtime_error(where.empty() ? problem : where + ": " + problem),
        where_(where),
        problem_(problem) {}
  InputError(const char* where, const std::string& problem)
      : InputError(std::string(where), problem) {}
  InputError(const std::filesystem::path& file, const std::string& problem)
      : InputError(file.string(), problem) {}

  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string where_;
  std::string problem_;
};

// Process exit codes shared by every Facet executable.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,    // a bug or an unexpected failure inside Facet
  kExitUsage = 2,       // bad command line
  kExitBadInput = 3,    // unreadable / malformed input data
  kExitUnavailable = 4  // a required facility (e.g. EGL) is missing here
};

}  // namespace facet
