# CPU unit tests: one GoogleTest executable per tests/*_test.cpp (the GL tests,
# *_gltest.cpp, are built by gltests.cmake). Real-data tests read
# FACET_DATA_DIR (compiled in; the environment variable of the same name
# overrides it at run time) and skip when the folder is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB FACET_CPU_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER FACET_CPU_TEST_SOURCES EXCLUDE REGEX "_gltest\\.cpp$")
list(SORT FACET_CPU_TEST_SOURCES)

foreach(src IN LISTS FACET_CPU_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE facet_core facet_features facet_descriptors facet_eval facet_synth facet_maps nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FACET_DATA_DIR="${FACET_DATA_DIR}"
    FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE ${FACET_WARNINGS})
  gtest_discover_tests(${name} PROPERTIES LABELS cpu DISCOVERY_TIMEOUT 60)
endforeach()

# The map database tests damage and inspect files with SQL behind the
# library's back (facet_maps links SQLite privately).
find_package(SQLite3 REQUIRED)
foreach(name map_database_test map_database_crash_test)
  if(TARGET ${name})
    target_link_libraries(${name} PRIVATE SQLite::SQLite3)
  endif()
endforeach()
# gltf_export_test loads the exports back with tinygltf and runs the Khronos
# validator from the npm folder scripts/setup.sh fills (skips without it).
if(TARGET gltf_export_test)
  find_package(TinyGLTF REQUIRED)
  target_link_libraries(gltf_export_test PRIVATE TinyGLTF::TinyGLTF)
  target_compile_definitions(gltf_export_test PRIVATE FACET_NPM_DIR="${CMAKE_BINARY_DIR}/npm")
endif()

# libFuzzer targets, one per text parser plus the image decoders. The core
# sources are compiled a second time with coverage instrumentation and the
# sanitizers (facet_core itself stays uninstrumented). Run them with
# scripts/fuzz.sh.
if(FACET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FACET_FUZZ needs clang (configure with CC=clang CXX=clang++), "
                        "not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(FACET_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer -g)
  get_target_property(_core_sources facet_core SOURCES)
  get_target_property(_core_dir facet_core SOURCE_DIR)
  set(_core_fuzz_sources)
  foreach(s IN LISTS _core_sources)
    list(APPEND _core_fuzz_sources ${_core_dir}/${s})
  endforeach()
  add_library(facet_core_fuzz STATIC ${_core_fuzz_sources})
  target_include_directories(facet_core_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(facet_core_fuzz
    PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
    PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_options(facet_core_fuzz PRIVATE -fsanitize=fuzzer-no-link ${FACET_FUZZ_FLAGS})

  set(FACET_FUZZ_TARGETS tum_list tum_trajectory pose_matrix intrinsics_matrix redwood_log
                         open3d_json calibration_json image descriptor_name map_file map_json
                         studio_script studio_layout)
  set(_fuzz_executables)
  foreach(t IN LISTS FACET_FUZZ_TARGETS)
    add_executable(fuzz_${t} fuzz/fuzz_${t}.cpp)
    if(t STREQUAL "descriptor_name")
      # Not in facet_core: compile the one source it needs, instrumented.
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/core/descriptors/descriptor_spec.cpp)
    elseif(t STREQUAL "map_file")
      # facet_maps is not instrumented: compile the reader and the descriptor
      # names it checks into the target.
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/maps/map_file.cpp ${PROJECT_SOURCE_DIR}/maps/map_codec.cpp
                                       ${PROJECT_SOURCE_DIR}/core/descriptors/descriptor_spec.cpp)
    elseif(t STREQUAL "map_json")
      # As map_file: the JSON reader and writer, base64, checkMap() and the
      # descriptor names, instrumented.
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/maps/map_json.cpp
                                       ${PROJECT_SOURCE_DIR}/maps/map_json_read.cpp
                                       ${PROJECT_SOURCE_DIR}/maps/base64.cpp
                                       ${PROJECT_SOURCE_DIR}/maps/map_file.cpp
                                       ${PROJECT_SOURCE_DIR}/maps/map_codec.cpp
                                       ${PROJECT_SOURCE_DIR}/core/descriptors/descriptor_spec.cpp)
      target_link_libraries(fuzz_${t} PRIVATE nlohmann_json::nlohmann_json)
    elseif(t STREQUAL "studio_script")
      # The studio's script parser needs nothing of ImGui or GL (GLFW's key
      # codes are a header).
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/ui/script_parse.cpp)
    elseif(t STREQUAL "studio_layout")
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/ui/studio_layout_file.cpp)
    endif()
    target_link_libraries(fuzz_${t} PRIVATE facet_core_fuzz)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${FACET_FUZZ_FLAGS})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    list(APPEND _fuzz_executables fuzz_${t})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${_fuzz_executables})
endif()

if(FACET_BUILD_GUI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gltests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/gltests.cmake)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
endif()
