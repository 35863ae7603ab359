# facet_maps: storage and export (files other tools read). On core only.
# SQLite (the map database) is private: nothing above facet_maps sees it.
find_package(SQLite3 REQUIRED)
add_library(facet_maps ply_export.cpp features_json.cpp svg_plot.cpp eval_report.cpp recognition_report.cpp
            map_file.cpp map_codec.cpp map_database.cpp map_database_rows.cpp sqlite_db.cpp)
target_link_libraries(facet_maps PUBLIC facet_core facet_features facet_eval
                      PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_options(facet_maps PRIVATE ${FACET_WARNINGS})
set_source_files_properties(map_database_rows.cpp PROPERTIES
                            COMPILE_DEFINITIONS FACET_VERSION_STRING="${PROJECT_VERSION}")
target_sources(facet_maps PRIVATE map_edit.cpp)
# glTF 2.0 export (Debian's tinygltf: a shared library, so no TINYGLTF_IMPLEMENTATION here).
find_package(TinyGLTF REQUIRED)
target_sources(facet_maps PRIVATE gltf_export.cpp gltf_builder.cpp)
target_link_libraries(facet_maps PRIVATE TinyGLTF::TinyGLTF)
target_sources(facet_maps PRIVATE map_json.cpp map_json_read.cpp base64.cpp)
