// Shared helpers of the CPU unit tests: temporary folders, file writers and
// an assertion that a call throws facet::InputError with given message parts.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/recording.h"

namespace facet::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "facet-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

inline void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

inline std::vector<uint8_t> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Passes when `fn` throws facet::InputError whose what() contains every part.
// Any other exception, or none, fails with a description.
inline ::testing::AssertionResult throwsInputError(const std::function<void()>& fn,
                                                   std::initializer_list<std::string> parts) {
  try {
    fn();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts)
      if (msg.find(p) == std::string::npos)
        return ::testing::AssertionFailure() << "InputError \"" << msg << "\" lacks \"" << p << "\"";
    return ::testing::AssertionSuccess() << msg;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-InputError: " << e.what();
  } catch (...) {
    return ::testing::AssertionFailure() << "threw a non-std exception";
  }
  return ::testing::AssertionFailure() << "did not throw";
}

#define EXPECT_INPUT_ERROR(statement, ...) \
  EXPECT_TRUE(::facet::test::throwsInputError([&] { (void)(statement); }, {__VA_ARGS__}))

// The real-data folder: $FACET_DATA_DIR, else the path CMake compiled in.
inline fs::path dataDir() {
  if (const char* env = std::getenv("FACET_DATA_DIR"); env && *env) return fs::path(env);
#ifdef FACET_DATA_DIR
  return fs::path(FACET_DATA_DIR);
#else
  return {};
#endif
}

inline fs::path sourceDir() {
#ifdef FACET_SOURCE_DIR
  return fs::path(FACET_SOURCE_DIR);
#else
  return {};
#endif
}

// The 7-Scenes redkitchen sequence of the shared data, and the options that
// open it with the project's Kinect calibration (colour registered onto depth).
inline fs::path kitchenDir() { return dataDir() / "7scenes-redkitchen-seq01"; }

inline RecordingOptions kitchenOptions() {
  RecordingOptions o;
  o.format = "7scenes";
  o.calibration_file = sourceDir() / "assets/calibration/7scenes-kinect.json";
  return o;
}

// Skips the test (from its body) when a real-data folder is absent; CI always has it.
#define FACET_SKIP_WITHOUT_DATA(dir)                                   \
  if (std::error_code ec_; !::std::filesystem::is_directory(dir, ec_)) \
  GTEST_SKIP() << "real data not found: " << ::std::filesystem::path(dir).string() \
               << " (set FACET_DATA_DIR to the shared data folder, see ../shared/data/README.md)"

}  // namespace facet::test
