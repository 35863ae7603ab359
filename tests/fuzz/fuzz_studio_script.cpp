// libFuzzer target: parseScript (facet-studio --script FILE). Every input is
// either a list of commands whose arguments the runner can use without
// further checks, or one InputError naming the file and line.
#include <string>

#include "fuzz_common.h"
#include "ui/script_parse.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const auto commands = facet::ui::parseScript(text, "fuzz-input");
    for (const auto& c : commands) {
      if (c.line < 1 || c.verb.empty()) __builtin_trap();
      // The runner converts these without checking again: they must be numbers.
      if ((c.verb == "frame" || c.verb == "wait" || c.verb == "click-at" || c.verb == "wheel") &&
          c.args.empty())
        __builtin_trap();
      for (size_t k = 0; c.verb == "click-at" && k < c.args.size(); ++k) (void)std::stod(c.args[k]);
      if (c.verb == "key" && facet::ui::scriptKeyCode(c.args.at(0)) < 0) __builtin_trap();
    }
  });
  return 0;
}
