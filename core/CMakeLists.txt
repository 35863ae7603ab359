# facet_core: the recognition core. Links Eigen, OpenCV and nlohmann_json
# only; no GL, ImGui, GLFW, SQLite or glTF may appear here (CI greps for it).
add_library(facet_core
  atomic_file.cpp
  camera.cpp
  image_io.cpp
  keyframes.cpp
  parallel.cpp
  params.cpp
  point_cloud.cpp
  recording.cpp
  recording_7scenes.cpp
  recording_icl.cpp
  recording_pair.cpp
  recording_stats.cpp
  recording_tum.cpp
  text_formats.cpp
  text_parse.cpp
)
target_include_directories(facet_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(facet_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(facet_core PRIVATE ${FACET_WARNINGS})

# facet_synth: the deterministic synthetic RGB-D generator (a CPU ray caster,
# no GL, so it is exact and the same on every machine). Part of the core layer.
add_library(facet_synth
  synth/bvh.cpp
  synth/building.cpp
  synth/dataset.cpp
  synth/scene.cpp
  synth/scene_builder.cpp
  synth/sensor.cpp
  synth/texture.cpp
)
target_link_libraries(facet_synth PUBLIC facet_core PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(facet_synth PRIVATE ${FACET_WARNINGS})

# facet_features: per-frame features (depth noise model, planar segments).
# Core layer: Eigen and OpenCV only.
add_library(facet_features
  features/depth_noise.cpp
  features/planes.cpp
  features/plane_fit.cpp
  features/plane_refine.cpp
  features/plane_fine.cpp
  features/plane_residual.cpp
  features/plane_dissolve.cpp
  features/plane_split.cpp
  features/plane_step.cpp
  features/plane_step_isolated.cpp
  features/lines.cpp
  features/lines_planes.cpp
  features/outline.cpp
  features/outline_trace.cpp
  features/outline_triangulate.cpp
  features/extractor.cpp
  features/overlay.cpp
)
target_link_libraries(facet_features PUBLIC facet_core PRIVATE Threads::Threads)
target_compile_options(facet_features PRIVATE ${FACET_WARNINGS})

# facet_descriptors: colour and texture histograms of planar segments
# (method.md step 5). Core layer: Eigen and OpenCV only.
add_library(facet_descriptors
  descriptors/colour.cpp
  descriptors/describer.cpp
  descriptors/descriptor_spec.cpp
  descriptors/histogram.cpp
  descriptors/lbp.cpp
)
target_link_libraries(facet_descriptors PUBLIC facet_core PRIVATE Threads::Threads)
target_compile_options(facet_descriptors PRIVATE ${FACET_WARNINGS})

# facet_recognition: local models, hypothesis generation and evaluation
# (method.md steps 6-9). Core layer: Eigen and OpenCV only.
add_library(facet_recognition
  recognition/explain.cpp
  recognition/generation.cpp
  recognition/map_builder.cpp
  recognition/model_builder.cpp
  recognition/recognizer.cpp
  recognition/scoring.cpp
)
target_link_libraries(facet_recognition PUBLIC facet_features facet_descriptors facet_core PRIVATE Threads::Threads)
target_compile_options(facet_recognition PRIVATE ${FACET_WARNINGS})

# facet_eval: the benchmarks' ground truth and statistics (surface pairs,
# pruning curves). Core layer.
add_library(facet_eval
  eval/descriptor_eval.cpp
  eval/pair_sheet.cpp
  eval/recognition_eval.cpp
  eval/roc.cpp
  eval/surface_pairs.cpp
)
target_link_libraries(facet_eval PUBLIC facet_recognition facet_features facet_descriptors facet_synth facet_core PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(facet_eval PRIVATE ${FACET_WARNINGS})
