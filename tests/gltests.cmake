# GL tests (*_gltest.cpp): need an EGL context, carry the "gl" label and skip
# with a reason when EGL cannot start. Included from tests/CMakeLists.txt.
add_executable(render_gltest render_gltest.cpp)
target_link_libraries(render_gltest PRIVATE facet_render GTest::gtest_main)
target_compile_definitions(render_gltest PRIVATE
  FACET_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  FACET_GLTEST_OUT="${CMAKE_BINARY_DIR}/gltest-output")
gtest_discover_tests(render_gltest PROPERTIES LABELS gl DISCOVERY_TIMEOUT 60)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/studio_gltests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/studio_gltests.cmake)
endif()
