// The parameter registry: every tunable number of Facet is declared once
// here, with its name, default, range, unit and description. The CLI makes
// its flags from it, the studio its settings widgets, and (later) a map file
// records the values it was built with.
//
// Names are "<group>.<name_with_unit>", e.g. "render.point_size_px"; the CLI
// flag is the part after the dot with '_' -> '-' ("--point-size-px").
#pragma once

#include <map>
#include <string>
#include <vector>

namespace facet {

struct ParamSpec {
  std::string name;
  double default_value;
  double min_value;
  double max_value;
  bool integer;  // only whole numbers are valid
  std::string description;

  std::string group() const { return name.substr(0, name.find('.')); }
  std::string flag() const;  // "--point-size-px"
};

// All parameters, in a stable order (by group, then as declared).
const std::vector<ParamSpec>& paramSpecs();
// Throws std::invalid_argument naming the unknown parameter and its group's members.
const ParamSpec& paramSpec(const std::string& name);

// A set of values, defaults unless set. Every set() is range-checked.
class ParamSet {
 public:
  double get(const std::string& name) const;
  int getInt(const std::string& name) const { return int(get(name)); }
  // Throws std::invalid_argument ("render.point_size_px = 99 is outside [1, 32]").
  void set(const std::string& name, double value);
  // "name=value"; the same checks.
  void setFromString(const std::string& assignment);
  // Only the values that differ from the defaults.
  const std::map<std::string, double>& overrides() const { return values_; }

 private:
  std::map<std::string, double> values_;
};

}  // namespace facet
