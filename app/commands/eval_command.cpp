// facet eval ...: the project's benchmarks, each a subcommand in a file of
// its own (eval_descriptors_command.cpp, eval_recognition_command.cpp).
#include "app/commands/cli_common.h"

namespace facet::cli {

void addEvalDescriptorsCommand(CLI::App& eval);
void addEvalRecognitionCommand(CLI::App& eval);

void addEvalCommand(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "Benchmarks on real and synthetic data with ground truth");
  eval->require_subcommand(1);
  addEvalDescriptorsCommand(*eval);
  addEvalRecognitionCommand(*eval);
}

}  // namespace facet::cli
