cmake_minimum_required(VERSION 3.22)
project(facet VERSION 0.1.0 LANGUAGES CXX)

# Layers (each a target; the links enforce who may use whom):
#   facet_core    Eigen, OpenCV, nlohmann_json              core/
#   facet_maps    storage and export, on core                maps/
#   facet_render  OpenGL through EGL or GLFW, on core        render/
#   facet_ui      Dear ImGui panels, on render + maps + core ui/
#   facet, facet-studio: thin mains                          app/

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FACET_BUILD_GUI "Build render/, ui/ and facet-studio (needs GL, GLFW, ImGui)" ON)
option(FACET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FACET_FUZZ "Build libFuzzer targets for the text parsers (clang only)" OFF)
option(FACET_BENCH "Build the Google Benchmark binaries" ON)
set(FACET_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real RGB-D data for tests (skipped when absent)")

set(FACET_WARNINGS -Wall -Wextra -Wno-unused-parameter)

if(FACET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET CONFIG)
if(NOT CLI11_FOUND)
  # Debian's libcli11-dev ships the header; older ones lack the CMake config.
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${CLI11_INCLUDE_DIR})
endif()

add_subdirectory(core)
add_subdirectory(maps)

if(FACET_BUILD_GUI)
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  add_subdirectory(render)
  add_subdirectory(ui)
endif()

add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(FACET_BENCH)
  add_subdirectory(bench)
endif()
