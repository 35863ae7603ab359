// Facet Studio's scripted input, background jobs and saved layout: parsing
// and its errors, the job runner's cancel/refuse/error paths and the layout
// file without a window (StudioScript.*, StudioJobs.*, StudioLayout.*), and
// scripts driving the real UI headless through EGL (StudioScriptGl.*).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sys/wait.h>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/error.h"
#include "render/gl_context.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/studio_app.h"
#include "ui/studio_jobs.h"
#include "ui/studio_layout_file.h"
#include "ui/studio_script.h"
#include "maps/map_database.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using facet::test::TempDir;
using facet::test::quoted;
using facet::test::readAll;
using facet::test::runShell;

// [SECTION] parsing

TEST(StudioScript, ParsesQuotedArgumentsAndSkipsComments) {
  const auto c = parseScript(
      "# a comment\n\n  click \"Map/Save as\"\nkey Right ctrl\ntype \"say \\\"hi\\\"\"\ndrag 1 2 3 4 20 right\r\n",
      "s.txt");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].line, 3);
  EXPECT_EQ(c[0].verb, "click");
  EXPECT_EQ(c[0].args, std::vector<std::string>{"Map/Save as"});
  EXPECT_EQ(c[1].args, (std::vector<std::string>{"Right", "ctrl"}));
  EXPECT_EQ(c[2].args[0], "say \"hi\"");
  EXPECT_EQ(c[3].args.size(), 6u);
  // Lines of only whitespace are blank (found by fuzz_studio_script: "\r\r").
  EXPECT_TRUE(parseScript("\r\r", "s.txt").empty());
  EXPECT_EQ(parseScript("\f\v\nwait 1\n", "s.txt").size(), 1u);
  // A denormal position is a number (found by fuzz_studio_script: std::stod
  // threw out_of_range on "55e-325").
  const auto d = parseScript("click \"\" 0.25  55e-325\n", "s.txt");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].args.size(), 3u);
}

TEST(StudioScript, ErrorsNameTheFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      parseScript(text, "demo.script");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message("wait 1\nclik Undo\n").find("demo.script"), std::string::npos);
  EXPECT_NE(message("wait 1\nclik Undo\n").find("line 2: unknown command 'clik'"), std::string::npos);
  EXPECT_NE(message("wait x\n").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("click\n").find("takes 1 to 3 argument(s), got 0"), std::string::npos);
  EXPECT_NE(message("click Undo 1.5\n").find("not within 0..1"), std::string::npos);
  EXPECT_NE(message("click \"Map/Undo\n").find("unterminated quote"), std::string::npos);
  EXPECT_NE(message("key Hyper\n").find("unknown key 'Hyper'"), std::string::npos);
  EXPECT_NE(message("tab Nowhere\n").find("unknown tab 'Nowhere'"), std::string::npos);
  EXPECT_NE(message("drag 1 2 3 4 left\n").find("neither a frame count nor 'right'"), std::string::npos);
  EXPECT_NE(message("measure start\n").find("'begin' or 'end'"), std::string::npos);
  EXPECT_THROW(loadScript("/no/such/script.txt"), InputError);
}

// [SECTION] background jobs

TEST(StudioJobs, RunsInTheBackgroundAndAppliesTheResultOnPoll) {
  JobRunner jobs;
  int applied = 0;
  std::atomic<bool> release{false};
  ASSERT_TRUE(jobs.start("count", [&](JobProgress& p) -> JobRunner::Finish {
    for (size_t i = 1; i <= 5; ++i) p.set(i, 5);
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return [&] {
      applied = 42;
      return std::string("counted 5");
    };
  }));
  EXPECT_TRUE(jobs.busy());
  EXPECT_FALSE(jobs.start("second", [](JobProgress&) { return JobRunner::Finish(); }))
      << "one job at a time";
  EXPECT_NE(jobs.lastMessage().find("still running"), std::string::npos) << jobs.lastMessage();
  EXPECT_EQ(applied, 0) << "the result is applied on the UI thread, at poll()";
  release = true;
  jobs.wait();
  EXPECT_FALSE(jobs.busy());
  EXPECT_EQ(applied, 42);
  EXPECT_FALSE(jobs.lastFailed());
  EXPECT_NE(jobs.lastMessage().find("count: counted 5"), std::string::npos) << jobs.lastMessage();
  EXPECT_EQ(jobs.finishedCount(), 1u);
}

TEST(StudioJobs, CancelStopsTheWorkAndAppliesNothing) {
  JobRunner jobs;
  bool applied = false;
  ASSERT_TRUE(jobs.start("long", [&](JobProgress& p) -> JobRunner::Finish {
    for (size_t i = 0; i < 100000; ++i) {
      if (p.cancelled()) throw JobCancelled{};
      p.set(i, 100000);
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    return [&] {
      applied = true;
      return std::string();
    };
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  jobs.cancel();
  jobs.wait();
  EXPECT_FALSE(applied);
  EXPECT_TRUE(jobs.lastFailed());
  EXPECT_TRUE(jobs.lastCancelled());
  EXPECT_NE(jobs.lastMessage().find("cancelled"), std::string::npos) << jobs.lastMessage();
}

TEST(StudioJobs, AnExceptionBecomesTheMessage) {
  JobRunner jobs;
  ASSERT_TRUE(jobs.start("broken", [](JobProgress&) -> JobRunner::Finish {
    throw InputError("/data/rec", "no depth images");
  }));
  jobs.wait();
  EXPECT_TRUE(jobs.lastFailed());
  EXPECT_FALSE(jobs.lastCancelled());
  EXPECT_NE(jobs.lastMessage().find("no depth images"), std::string::npos) << jobs.lastMessage();
  // The runner is usable again.
  EXPECT_TRUE(jobs.start("again", [](JobProgress&) { return JobRunner::Finish(); }));
  jobs.wait();
  EXPECT_FALSE(jobs.lastFailed());
}

TEST(StudioJobs, DestroyingTheRunnerCancelsAndJoins) {
  std::atomic<bool> saw_cancel{false};
  {
    JobRunner jobs;
    jobs.start("endless", [&](JobProgress& p) -> JobRunner::Finish {
      while (!p.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      saw_cancel = true;
      return {};
    });
  }
  EXPECT_TRUE(saw_cancel);
}

// [SECTION] the saved layout

TEST(StudioLayout, RoundTripsAndAMissingFileIsTheDefault) {
  TempDir tmp;
  const fs::path file = tmp / "cfg" / "studio-layout.ini";
  StudioLayout l;
  std::string warning;
  EXPECT_TRUE(loadLayout(file, &l, &warning));
  EXPECT_EQ(l.width_px, 1280);
  EXPECT_FALSE(l.help_seen);
  l.width_px = 1600;
  l.height_px = 900;
  l.left = LeftPanel::Settings;
  l.right = RightPanel::Localise;
  l.help_seen = true;
  std::string error;
  ASSERT_TRUE(saveLayout(file, l, &error)) << error;
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  StudioLayout back;
  EXPECT_TRUE(loadLayout(file, &back, &warning)) << warning;
  EXPECT_EQ(back.width_px, 1600);
  EXPECT_EQ(back.height_px, 900);
  EXPECT_EQ(back.left, LeftPanel::Settings);
  EXPECT_EQ(back.right, RightPanel::Localise);
  EXPECT_TRUE(back.help_seen);
}

TEST(StudioLayout, BadLinesAreReportedAndTheGoodOnesKept) {
  TempDir tmp;
  const fs::path file = tmp / "layout.ini";
  facet::test::writeText(file, "window_size_px = 10x10\nleft_panel = map\nright_panel = sideways\nnonsense\n"
                               "colour = blue\n");
  StudioLayout l;
  std::string warning;
  EXPECT_FALSE(loadLayout(file, &l, &warning));
  EXPECT_EQ(l.left, LeftPanel::Map) << "a valid line is used";
  EXPECT_EQ(l.width_px, 1280) << "an invalid size keeps the default";
  EXPECT_EQ(l.right, RightPanel::Frame);
  EXPECT_NE(warning.find("layout.ini"), std::string::npos) << warning;
  EXPECT_NE(warning.find("line 1"), std::string::npos) << warning;
  EXPECT_NE(warning.find("sideways"), std::string::npos) << warning;
  EXPECT_NE(warning.find("unknown key 'colour'"), std::string::npos) << warning;
  // A folder where the file should be: a warning, not a crash.
  fs::create_directories(tmp / "dir.ini");
  EXPECT_FALSE(loadLayout(tmp / "dir.ini", &l, &warning));
  std::string error;
  EXPECT_FALSE(saveLayout(tmp / "dir.ini", l, &error));
  EXPECT_FALSE(error.empty());
}

// [SECTION] scripts driving the whole UI through EGL

// A 7-Scenes-shaped recording of `frames` small frames (a tilted plane).
void writeTinyRecording(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  facet::test::writeText(dir / "camera-intrinsics.txt", "150 0 79.5\n0 150 59.5\n0 0 1\n");
  for (int i = 0; i < frames; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", i);
    cv::Mat depth_mm(120, 160, CV_16UC1);
    for (int v = 0; v < 120; ++v)
      for (int u = 0; u < 160; ++u) depth_mm.at<uint16_t>(v, u) = uint16_t(1200 + 4 * u + 100 * i);
    cv::Mat color(120, 160, CV_8UC3, cv::Scalar(40, 120, 200));
    ASSERT_TRUE(cv::imwrite((dir / (std::string(stem) + ".depth.png")).string(), depth_mm));
    ASSERT_TRUE(cv::imwrite((dir / (std::string(stem) + ".color.png")).string(), color));
    facet::test::writeText(dir / (std::string(stem) + ".pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  }
}

StudioRunResult runScript(StudioModel& model, const std::string& text, const fs::path& dir, bool* skipped) {
  const StudioOptions o = facet::test::headlessScriptOptions(text, dir / "test.script");
  *skipped = false;
  try {
    return runStudio(model, o);
  } catch (const render::RenderUnavailable& e) {
    *skipped = true;
    return {};
  }
}

TEST(StudioScriptGl, KeysClicksAndTabsDriveTheRealUi) {
  TempDir tmp;
  writeTinyRecording(tmp / "rec", 5);
  StudioModel model;
  bool skipped = false;
  const std::string script = "open-recording " + (tmp / "rec").string() +
                             "\n"
                             "key Right\nkey Right\n"       // two frames on by the arrow key
                             "click \"Frame/ < \"\n"        // one back by the transport button
                             "click \"left tabs/Settings\"\n"  // a tab by a click
                             "key F1\n"
                             "screenshot " +
                             (tmp / "help.png").string() +
                             "\n"
                             "key Escape\n"  // closes the help, does not quit
                             "wait 2\n";
  const StudioRunResult r = runScript(model, script, tmp.path(), &skipped);
  if (skipped) GTEST_SKIP() << "EGL unavailable";
  EXPECT_EQ(r.script_error, "");
  EXPECT_EQ(model.frameIndex(), 1u) << "Right, Right, then the '<' button";
  EXPECT_EQ(model.view().left, LeftPanel::Settings) << "the tab clicked";
  EXPECT_FALSE(model.view().help_open) << "Esc closed the help";
  EXPECT_GE(r.script_log.size(), 8u);
  const cv::Mat help = cv::imread((tmp / "help.png").string());
  ASSERT_FALSE(help.empty()) << "the script's screenshot";
  EXPECT_EQ(help.size(), cv::Size(1280, 800));
  // The help overlay covers the middle: it differs from the last frame there.
  const cv::Rect centre(440, 300, 400, 200);
  EXPECT_GT(cv::norm(help(centre), r.last_frame_bgr(centre), cv::NORM_L1) / centre.area(), 5.0);
}

TEST(StudioScriptGl, AWidgetNotOnScreenStopsTheScriptWithItsLine) {
  TempDir tmp;
  StudioModel model;
  bool skipped = false;
  const StudioRunResult r = runScript(model, "wait 1\nclick \"Map/No such button\"\nwait 100\n", tmp.path(), &skipped);
  if (skipped) GTEST_SKIP() << "EGL unavailable";
  EXPECT_NE(r.script_error.find("line 2"), std::string::npos) << r.script_error;
  EXPECT_NE(r.script_error.find("No such button"), std::string::npos) << r.script_error;
  EXPECT_NE(r.script_error.find("on screen:"), std::string::npos) << "lists what there is: " << r.script_error;
  EXPECT_LT(r.frames_rendered, 40) << "stops at the failure, not after the remaining waits";
}

TEST(StudioScriptGl, MeasureReportsTheFrameTimesOfItsSection) {
  TempDir tmp;
  writeTinyRecording(tmp / "rec", 2);
  StudioModel model;
  bool skipped = false;
  const StudioRunResult r = runScript(
      model, "open-recording " + (tmp / "rec").string() + "\nmeasure begin\ndrag 800 500 900 520 30\nmeasure end\n",
      tmp.path(), &skipped);
  if (skipped) GTEST_SKIP() << "EGL unavailable";
  EXPECT_EQ(r.script_error, "");
  ASSERT_EQ(r.measurements.size(), 1u);
  EXPECT_GE(r.measurements[0].frames, 30);
  EXPECT_GT(r.measurements[0].mean_ms, 0.0);
  EXPECT_LE(r.measurements[0].median_ms, r.measurements[0].max_ms);
  EXPECT_GE(r.scenes_drawn, 20u) << "orbiting redraws the 3-D view while the mouse moves";
}

// Goldens of the panels the other studio tests leave out: the Recording tab
// and the Frame tab on a small synthetic recording (both deterministic; the
// status bar and the 3-D view's "drawn in" figure are not, so they are
// cropped away), and the help overlay.
TEST(StudioScriptGl, RecordingFrameAndHelpMatchTheirGoldens) {
  TempDir tmp;
  writeTinyRecording(tmp / "rec", 3);
  // The folder's name is shown in the panel: the same in every run.
  const fs::path rec = tmp / "rec";
  StudioModel model;
  bool skipped = false;
  const std::string script = "open-recording " + rec.string() + "\nframe 1\nclick-at 1270 560\nwait 3\n"
                             "screenshot " + (tmp / "panels.png").string() + "\nkey F1\nwait 3\n";
  const StudioRunResult r = runScript(model, script, tmp.path(), &skipped);
  if (skipped) GTEST_SKIP() << "EGL unavailable";
  ASSERT_EQ(r.script_error, "");
  const cv::Mat panels = cv::imread((tmp / "panels.png").string());
  ASSERT_EQ(panels.size(), cv::Size(1280, 800));
  // The path field shows the temporary folder: leave out the field's row.
  cv::Mat left = panels(cv::Rect(0, 0, 330, 770)).clone();
  left(cv::Rect(0, 40, 330, 50)).setTo(cv::Scalar(0, 0, 0));
  facet::test::expectMatchesGolden(left, "studio_recording_panel.png");
  facet::test::expectMatchesGolden(panels(cv::Rect(333, 0, 947, 296)).clone(), "studio_frame_panel.png");
  facet::test::expectMatchesGolden(r.last_frame_bgr(cv::Rect(230, 80, 820, 640)).clone(), "studio_help_overlay.png");
}


// The saved layout through the real binary: one run switches tabs and the
// layout file records them; the next run starts with them (it saves what it
// showed, so a file still saying "settings" means it was read) and at the
// saved size.
TEST(StudioLayoutBinary, TabsAndSizeSurviveARestart) {
  TempDir tmp;
  const fs::path layout = tmp / "cfg" / "layout.ini";
  facet::test::writeText(layout, "window_size_px = 1024x700\n");
  facet::test::writeText(tmp / "a.script", "tab Settings\ntab Localise\nwait 2\n");
  facet::test::writeText(tmp / "b.script", "wait 2\n");
  const std::string exe = quoted(FACET_STUDIO_EXE) + " --headless --layout " + quoted(layout);
  const int a = runShell(exe + " --script " + quoted(tmp / "a.script") + " 2>" + quoted(tmp / "a.txt"));
  if (a == 4) GTEST_SKIP() << "EGL unavailable: " << readAll(tmp / "a.txt");
  ASSERT_EQ(a, 0) << readAll(tmp / "a.txt");
  EXPECT_NE(readAll(layout).find("left_panel = settings"), std::string::npos) << readAll(layout);
  EXPECT_NE(readAll(layout).find("right_panel = localise"), std::string::npos) << readAll(layout);
  ASSERT_EQ(runShell(exe + " --script " + quoted(tmp / "b.script") + " --screenshot " + quoted(tmp / "b.png") + " 2>" +
                     quoted(tmp / "b.txt")),
            0)
      << readAll(tmp / "b.txt");
  EXPECT_NE(readAll(layout).find("left_panel = settings"), std::string::npos) << "the second run started with it";
  EXPECT_EQ(cv::imread((tmp / "b.png").string()).size(), cv::Size(1024, 700)) << "at the saved size";
  // --no-layout neither reads nor writes it.
  const std::string before = readAll(layout);
  ASSERT_EQ(runShell(quoted(FACET_STUDIO_EXE) + " --headless --no-layout --layout " + quoted(layout) + " --script " +
                     quoted(tmp / "a.script") + " 2>/dev/null"),
            0);
  EXPECT_EQ(readAll(layout), before);
}

// [SECTION] the real window under Xvfb, clicked through like an operator

// Starts the real facet-studio window on a virtual X display with the
// embedded synthetic building (generated here, ~8 s), and clicks through
// the builder (a map of the whole recording, in the background), the map
// editor (a rename and a tag), the localisation debugger (a query of the
// "dynamic" subset, stepping to the second hypothesis) and the glTF export;
// then checks what landed on disk and the screenshots.
TEST(StudioBinary, WindowUnderXvfbClickThroughBuilderAndDebugger) {
  if (runShell("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir tmp;
  const fs::path facet = fs::path(FACET_STUDIO_EXE).parent_path() / "facet";
  ASSERT_EQ(runShell(quoted(facet) + " synth bench --out " + quoted(tmp / "synth") +
                  " --size small --seed 1 >/dev/null 2>" + quoted(tmp / "synth.txt")),
            0)
      << readAll(tmp / "synth.txt");
  const fs::path out = tmp / "out";
  fs::create_directories(out);
  const std::string map = (out / "built.facetmap").string();
  const std::string script =
      "open-recording " + (tmp / "synth" / "map").string() +
      "\n"
      // The builder: the whole recording with the automatic keyframes, in the background.
      "tab Builder\n"
      "click \"Builder/Build a map from this recording\"\n"
      "click \"Builder/out\"\n"
      "key A ctrl\n"
      "type \"" + map + "\"\n"
      "key Enter\n"
      "click \"Builder/Build map\"\n"
      "wait-jobs 300\n"
      "screenshot " + (out / "1-built.png").string() + "\n"
      // The map editor: name and tag the first local model.
      "tab Map\n"
      "click \"Map/0\"\n"
      "click \"Map/name\"\n"
      "key A ctrl\n"
      "type \"Entrance\"\n"
      "key Enter\n"
      "click \"Map/newtag\"\n"
      "type \"door\"\n"
      "key Enter\n"
      "wait 2\n"
      // The debugger: a query with a person and moved furniture.
      "open-recording " + (tmp / "synth" / "queries" / "dynamic").string() + "\n"
      "tab Localise\n"
      "click \"Localise/Localise this frame\"\n"
      "wait-jobs 120\n"
      "click \"Localise/Next >\"\n"
      "click \"Localise/Images\"\n"
      "wait 3\n"
      "screenshot " + (out / "2-debugger.png").string() + "\n"
      // Export the glTF next to the map (the panel's default path).
      "tab Map\n"
      "click \"Map/Export glTF\"\n"
      "wait 2\n";
  facet::test::writeText(tmp / "click.script", script);
  const int code = runShell("xvfb-run -a -s '-screen 0 1280x800x24' " + quoted(FACET_STUDIO_EXE) +
                         " --backend window --no-layout --size 1280x800 --script " +
                         quoted(tmp / "click.script") + " --screenshot " + quoted(out / "3-end.png") +
                         " >/dev/null 2>" + quoted(tmp / "err.txt"));
  ASSERT_EQ(code, 0) << readAll(tmp / "err.txt");

  // The map was built, and the operator's edits are in the file.
  ASSERT_TRUE(fs::exists(map)) << readAll(tmp / "err.txt");
  const recognition::Map built = maps::loadMapDatabase(map);
  ASSERT_GE(built.models.size(), 3u);
  EXPECT_EQ(built.models[0].name, "Entrance");
  ASSERT_EQ(built.models[0].tags.size(), 1u);
  EXPECT_EQ(built.models[0].tags[0], "door");
  EXPECT_GT(fs::file_size(out / "built.gltf"), 1000u) << "the glTF export next to the map";
  for (const char* name : {"1-built.png", "2-debugger.png", "3-end.png"}) {
    const cv::Mat shot = cv::imread((out / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(shot.empty()) << name;
    EXPECT_EQ(shot.size(), cv::Size(1280, 800)) << name;
    cv::Scalar mean, stddev;
    cv::meanStdDev(shot, mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << name << " looks blank";
#ifdef FACET_GLTEST_OUT
    fs::create_directories(FACET_GLTEST_OUT);
    fs::copy_file(out / name, fs::path(FACET_GLTEST_OUT) / (std::string("click-through-") + name),
                  fs::copy_options::overwrite_existing);
#endif
  }
}

}  // namespace
}  // namespace facet::ui
