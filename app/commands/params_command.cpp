// facet params: the parameter registry (name, default, range, description).
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands/cli_common.h"

namespace facet::cli {

void addParamsCommand(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("params", "List every tunable parameter with its default, range and meaning");
  cmd->add_flag("--json", *json, "Print JSON instead of text");
  cmd->callback([json] {
    if (*json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& p : paramSpecs())
        j.push_back({{"name", p.name}, {"default", p.default_value}, {"min", p.min_value},
                     {"max", p.max_value}, {"integer", p.integer}, {"description", p.description},
                     {"flag", p.flag()}});
      std::cout << j.dump(2) << "\n";
      return;
    }
    for (const auto& p : paramSpecs())
      std::cout << std::left << std::setw(28) << p.name << std::setw(10) << p.default_value << "["
                << p.min_value << ", " << p.max_value << "]  " << p.description << "\n";
  });
}

}  // namespace facet::cli
