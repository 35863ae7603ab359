# Thin mains. The subcommands live in app/commands/ (one file each) and only
# glue the layers together: parse flags, call core/maps/render, print.
add_library(facet_commands STATIC
  commands/cli_common.cpp
  commands/eval_command.cpp
  commands/eval_descriptors_command.cpp
  commands/eval_recognition_command.cpp
  commands/export_command.cpp
  commands/features_command.cpp
  commands/info_command.cpp
  commands/localize_command.cpp
  commands/map_command.cpp
  commands/map_edit_command.cpp
  commands/map_export_command.cpp
  commands/params_command.cpp
  commands/synth_command.cpp
  $<$<BOOL:${FACET_BUILD_GUI}>:commands/render_command.cpp>
)
target_link_libraries(facet_commands PUBLIC facet_core facet_features facet_descriptors facet_recognition facet_eval facet_synth facet_maps CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json)
if(FACET_BUILD_GUI)
  target_link_libraries(facet_commands PUBLIC facet_render)
  target_compile_definitions(facet_commands PUBLIC FACET_HAVE_RENDER=1)
endif()
target_compile_options(facet_commands PRIVATE ${FACET_WARNINGS})
# Default paths: bundled assets (the 7-Scenes calibration estimate) and the
# shared data folder ($FACET_DATA_DIR overrides it at run time).
target_compile_definitions(facet_commands PRIVATE FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           FACET_DATA_DIR="${FACET_DATA_DIR}")

add_executable(facet facet_main.cpp)
target_link_libraries(facet PRIVATE facet_commands)

if(FACET_BUILD_GUI)
  add_executable(facet-studio facet_studio_main.cpp)
  target_link_libraries(facet-studio PRIVATE facet_ui)
endif()
