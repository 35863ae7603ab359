// The "Settings" panel: the parameter registry (core/params.h) as an
// editable form. One collapsing header per group, one row per parameter
// (its name, an input with the spec's range, the unit from the name's
// suffix, the description as tooltip); values that differ from the
// defaults are highlighted with a reset button. "Reset all" and "Use the
// map's values" replace the whole set. Every change goes through
// StudioModel::setParam (range-checked; a refusal is shown and the value
// stays), so what derives from the parameters (the frame's feature overlay,
// new local models, queries) is recomputed.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "ui/studio_model.h"

namespace facet::ui {

class SettingsPanel {
 public:
  void draw(StudioModel& model);

 private:
  void drawGroup(StudioModel& model, const std::string& group);

  std::string filter_;
  // Values being typed (applied when the field is left), by parameter name.
  std::map<std::string, double> pending_;
  std::string message_;
  bool failed_ = false;
};

// "px" for "planes.cell_size_px", "m" for "..._m", "" when the name has no
// unit suffix; and the name without group and unit, spaced ("cell size").
std::string paramUnit(const std::string& name);
std::string paramLabel(const std::string& name);

}  // namespace facet::ui
