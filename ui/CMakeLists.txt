# facet_ui: Facet Studio's Dear ImGui panels and main loop, on render + maps +
# core. The only layer that includes ImGui. studio_model.cpp, studio_map.cpp
# and frame_images.cpp use neither ImGui nor GL, so their logic is tested without
# a window.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB IMPORTED_TARGET stb)

add_library(facet_ui
  studio_model.cpp
  studio_map.cpp
  studio_builder.cpp
  studio_localize.cpp
  studio_jobs.cpp
  script_targets.cpp
  script_parse.cpp
  studio_script.cpp
  studio_layout_file.cpp
  frame_images.cpp
  map_scene.cpp
  studio_app.cpp
  panels/recording_panel.cpp
  panels/frame_panel.cpp
  panels/viewport_panel.cpp
  panels/feature_inspector.cpp
  panels/status_bar.cpp
  panels/map_panel.cpp
  panels/help_overlay.cpp
  panels/builder_panel.cpp
  panels/settings_panel.cpp
  panels/localise_panel.cpp
)
# Debian's libimgui.a holds the GLFW and OpenGL3 backends and needs libstb
# (stb_truetype, stb_rect_pack) to link.
target_link_libraries(facet_ui
  PUBLIC facet_render facet_maps facet_core PkgConfig::IMGUI
  PRIVATE glfw)
if(STB_FOUND)
  target_link_libraries(facet_ui PRIVATE PkgConfig::STB)
else()
  target_link_libraries(facet_ui PRIVATE stb)
endif()
# facet-studio's main parses its flags with CLI11 and app/ links only facet_ui.
target_link_libraries(facet_ui INTERFACE CLI11::CLI11)
target_compile_options(facet_ui PRIVATE ${FACET_WARNINGS})
