# facet_maps: storage and export (files other tools read). On core only.
add_library(facet_maps ply_export.cpp features_json.cpp svg_plot.cpp eval_report.cpp recognition_report.cpp map_file.cpp)
target_link_libraries(facet_maps PUBLIC facet_core facet_features facet_eval PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(facet_maps PRIVATE ${FACET_WARNINGS})
target_sources(facet_maps PRIVATE map_json.cpp map_json_read.cpp base64.cpp)
