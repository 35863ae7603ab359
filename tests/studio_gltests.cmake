# Facet Studio's tests, in studio_gltest.cpp and (the map editor)
# studio_map_gltest.cpp, one executable: the models and the frame
# images without GL (label cpu), headless screenshots through EGL (label gl)
# and one windowed run of the real facet-studio under xvfb-run (labels gl,
# window). Each group is one ctest entry filtered by suite, so a CPU-only
# lane can run `ctest -L cpu`; a group whose tests skip shows as skipped.
# Included from tests/gltests.cmake (needs FACET_BUILD_GUI).
add_executable(studio_gltest ${CMAKE_CURRENT_LIST_DIR}/studio_gltest.cpp
                             ${CMAKE_CURRENT_LIST_DIR}/studio_map_gltest.cpp
                             ${CMAKE_CURRENT_LIST_DIR}/studio_script_gltest.cpp
                             ${CMAKE_CURRENT_LIST_DIR}/studio_builder_gltest.cpp
                             ${CMAKE_CURRENT_LIST_DIR}/studio_localize_gltest.cpp
                             ${CMAKE_CURRENT_LIST_DIR}/map_scene_gltest.cpp)
target_link_libraries(studio_gltest PRIVATE facet_ui GTest::gtest_main)
target_include_directories(studio_gltest PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_compile_definitions(studio_gltest PRIVATE
  FACET_DATA_DIR="${FACET_DATA_DIR}"
  FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FACET_GOLDEN_DIR="${CMAKE_CURRENT_LIST_DIR}/golden"
  FACET_STUDIO_EXE="$<TARGET_FILE:facet-studio>"
  FACET_GLTEST_OUT="${CMAKE_BINARY_DIR}/gltest-output")
target_compile_options(studio_gltest PRIVATE ${FACET_WARNINGS})
add_dependencies(studio_gltest facet-studio)  # StudioBinary.* runs it

foreach(group IN ITEMS "studio_model|StudioModel*:FrameImages.*:StudioMap.*:StudioMapTest.*:StudioScript.*:StudioJobs.*:StudioLayout.*:StudioBuilder.*:StudioBuilderKitchen.*:StudioLocalize.*:MapScene.*|cpu"
                       "studio_egl|StudioGl.*:StudioMapGl.*:StudioBinary.ExitCodes*:StudioMapBinary.*:StudioScriptGl.*:StudioLayoutBinary.*:StudioBuilderGl.*:StudioLocalizeGl.*:MapSceneGl.*|gl"
                       "studio_window|StudioBinary.WindowUnderXvfb*|gl;window")
  string(REPLACE "|" ";" parts "${group}")
  list(GET parts 0 name)
  list(GET parts 1 filter)
  list(SUBLIST parts 2 -1 labels)
  add_test(NAME ${name} COMMAND studio_gltest --gtest_filter=${filter})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 180
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\] [1-9]")
endforeach()
