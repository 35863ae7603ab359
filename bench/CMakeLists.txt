# Google Benchmark binaries: the project's speed figures come from here, never
# from timed unit tests. Run: build/bench/facet_bench [--benchmark_filter=...]
find_package(benchmark REQUIRED)
add_executable(facet_bench core_bench.cpp)
target_link_libraries(facet_bench PRIVATE facet_core benchmark::benchmark)
target_compile_definitions(facet_bench PRIVATE FACET_DATA_DIR="${FACET_DATA_DIR}")
target_compile_options(facet_bench PRIVATE ${FACET_WARNINGS})

add_executable(facet_synth_bench synth_bench.cpp)
target_link_libraries(facet_synth_bench PRIVATE facet_synth benchmark::benchmark_main)
target_compile_options(facet_synth_bench PRIVATE ${FACET_WARNINGS})

# Planar segmentation per frame, with OpenCV contrib's RgbdPlane as a peer.
find_package(OpenCV REQUIRED COMPONENTS rgbd ximgproc)
add_executable(facet_features_bench features_bench.cpp)
target_link_libraries(facet_features_bench PRIVATE facet_features facet_synth opencv_rgbd opencv_ximgproc benchmark::benchmark_main)
target_compile_definitions(facet_features_bench PRIVATE FACET_DATA_DIR="${FACET_DATA_DIR}")
target_compile_options(facet_features_bench PRIVATE ${FACET_WARNINGS})

# Colour and texture descriptors per frame (7-Scenes, planes segmented beforehand).
add_executable(facet_descriptors_bench descriptors_bench.cpp)
target_link_libraries(facet_descriptors_bench PRIVATE facet_descriptors facet_features benchmark::benchmark_main)
target_compile_definitions(facet_descriptors_bench PRIVATE FACET_DATA_DIR="${FACET_DATA_DIR}"
                           FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(facet_descriptors_bench PRIVATE ${FACET_WARNINGS})

# Place recognition per query on the 7-Scenes protocol (localisation alone,
# image processing + localisation, 15 vs 500 local models, the map build).
add_executable(facet_recognition_bench recognition_bench.cpp)
target_link_libraries(facet_recognition_bench PRIVATE facet_recognition facet_eval facet_core benchmark::benchmark_main)
target_compile_definitions(facet_recognition_bench PRIVATE FACET_DATA_DIR="${FACET_DATA_DIR}"
                           FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(facet_recognition_bench PRIVATE ${FACET_WARNINGS})

# The map database (maps/map_database.h) at 1000 local models: open + load,
# one edit committed, undo.
add_executable(facet_map_database_bench map_database_bench.cpp)
target_link_libraries(facet_map_database_bench PRIVATE facet_maps benchmark::benchmark_main)
target_compile_options(facet_map_database_bench PRIVATE ${FACET_WARNINGS})

# Facet Studio's 3-D map view (ui/map_scene.h, render/scene_renderer.h): one
# redraw of the 7-Scenes map at the panel's size through EGL, with and
# without the frame cloud; building the scene; one pick.
if(TARGET facet_ui)
  add_executable(facet_studio_view_bench studio_view_bench.cpp)
  target_link_libraries(facet_studio_view_bench PRIVATE facet_ui facet_recognition benchmark::benchmark_main)
  target_compile_definitions(facet_studio_view_bench PRIVATE FACET_DATA_DIR="${FACET_DATA_DIR}"
                             FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(facet_studio_view_bench PRIVATE ${FACET_WARNINGS})
endif()
