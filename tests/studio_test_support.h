// Shared by Facet Studio's tests (studio_gltest): running the studio
// headless or skipping when EGL is missing, the golden-image check, saving
// a screenshot for a person to look at, and running the real binaries.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "render/gl_context.h"
#include "ui/script_parse.h"
#include "ui/studio_app.h"

namespace facet::test {

namespace sfs = std::filesystem;

// Runs the studio headless; skips the calling test when EGL cannot start.
#define RUN_HEADLESS_OR_SKIP(result, model, options)        \
  ::facet::ui::StudioRunResult result;                      \
  try {                                                     \
    result = ::facet::ui::runStudio(model, options);        \
  } catch (const ::facet::render::RenderUnavailable& e) {   \
    GTEST_SKIP() << "EGL unavailable: " << e.what();        \
  }

// A headless run of `frames` UI frames that keeps the last frame's image
// (r.last_frame_bgr). ImGui sizes tables and auto-fit content over the
// first frames, so 3-4 are needed for a settled picture.
inline ui::StudioOptions headlessOptions(int frames) {
  ui::StudioOptions o;
  o.backend = "egl";
  o.frames = frames;
  o.capture_last_frame = true;
  return o;
}

// A headless run driven by the script `text` (ui/script_parse.h); it ends
// with the script. `file` names the script in messages.
inline ui::StudioOptions headlessScriptOptions(const std::string& text, const sfs::path& file) {
  ui::StudioOptions o;
  o.backend = "egl";
  o.capture_last_frame = true;
  o.script = ui::parseScript(text, file);
  o.script_file = file;
  return o;
}

// The studio's golden images: llvmpipe is deterministic, so only a real
// change of a panel moves these. Tolerance: mean |difference| <= 0.5 grey
// levels and at most 0.5 % of the pixels off by more than 40 (grey). On
// failure the actual image and the difference (x4) are written to
// build/gltest-output/; FACET_UPDATE_GOLDEN=1 rewrites the golden instead.
inline void expectMatchesGolden(const cv::Mat& actual, const std::string& name) {
  const sfs::path golden_path = sfs::path(FACET_GOLDEN_DIR) / name;
  if (std::getenv("FACET_UPDATE_GOLDEN")) {
    ASSERT_TRUE(cv::imwrite(golden_path.string(), actual));
    GTEST_SKIP() << "golden written to " << golden_path << "; look at it before committing";
  }
  const cv::Mat golden = cv::imread(golden_path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(golden.empty()) << "missing golden " << golden_path;
  ASSERT_EQ(golden.size(), actual.size());
  cv::Mat diff, gray;
  cv::absdiff(actual, golden, diff);
  const cv::Scalar mean = cv::mean(diff);
  const double mean_abs = (mean[0] + mean[1] + mean[2]) / 3.0;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  const double big_fraction = double(cv::countNonZero(gray > 40)) / double(gray.total());
  if (mean_abs > 0.5 || big_fraction > 0.005) {
    sfs::create_directories(FACET_GLTEST_OUT);
    const std::string stem = std::string(FACET_GLTEST_OUT) + "/" + sfs::path(name).stem().string();
    cv::imwrite(stem + ".actual.png", actual);
    cv::imwrite(stem + ".diff.png", diff * 4);
  }
  EXPECT_LE(mean_abs, 0.5) << name << ": see " << FACET_GLTEST_OUT;
  EXPECT_LE(big_fraction, 0.005) << name << ": see " << FACET_GLTEST_OUT;
}

// Keeps a screenshot in build/gltest-output/ for a person to look at.
inline void saveForInspection(const cv::Mat& image, const std::string& name) {
  sfs::create_directories(FACET_GLTEST_OUT);
  cv::imwrite((sfs::path(FACET_GLTEST_OUT) / name).string(), image);
}

// Runs `command` through the shell; returns its exit code (-1 if it died).
inline int runShell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string quoted(const sfs::path& p) { return "'" + p.string() + "'"; }

inline std::string readAll(const sfs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace facet::test
