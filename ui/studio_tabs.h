// Which panel fills the studio's left column and which its upper right tile
// (the two tab strips). Part of the studio model (StudioView) so scripts,
// tests and the saved layout can set it; a header of its own so the layout
// file and the script parser need nothing else of the studio.
#pragma once

namespace facet::ui {

enum class LeftPanel { Recording, Map, Builder, Settings };
enum class RightPanel { Frame, Localise };

}  // namespace facet::ui
