// The help overlay (F1, or "? Help" in the status bar): the keyboard
// shortcuts and, for each job an operator comes to the studio for, which
// tabs and buttons do it. Shown on the first start; Esc or Close hides it.
#pragma once

#include "ui/studio_model.h"

namespace facet::ui {

// Draws the overlay centred on the display when model.view().help_open.
void drawHelpOverlay(StudioModel& model);

}  // namespace facet::ui
