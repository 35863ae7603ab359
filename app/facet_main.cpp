// `facet`: the command-line, headless face of Facet. Subcommands live in
// app/commands/; this file only wires them up.
#include <malloc.h>

#include <CLI/CLI.hpp>

#include "app/commands/cli_common.h"
#include "core/error.h"

int main(int argc, char** argv) {
  // glibc's heap trimming is costly under llvmpipe (see docs/platform facts).
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);

  CLI::App app{"Facet: indoor place recognition from one RGB-D image by planar surfaces and "
               "3-D line segments.\nExit codes: 0 ok, 1 internal error, 2 bad command line, "
               "3 bad input data, 4 rendering unavailable."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "facet 0.1.0");
  facet::cli::addInfoCommand(app);
  facet::cli::addRenderCommand(app);
  facet::cli::addExportCommand(app);
  facet::cli::addParamsCommand(app);
  facet::cli::addSynthCommand(app);
  facet::cli::addFeaturesCommand(app);
  facet::cli::addEvalCommand(app);
  facet::cli::addMapCommand(app);
  facet::cli::addLocalizeCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return facet::kExitUsage;
  }
  return facet::cli::exitCode();
}
