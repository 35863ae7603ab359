# facet_render: OpenGL through EGL (headless) or GLFW (window). On core only;
# no ImGui here (ui/ owns it).
add_library(facet_render
  egl_context.cpp
  gl_context.cpp
  offscreen_target.cpp
  scene_geometry.cpp
  scene_renderer.cpp
  view_camera.cpp
  snapshot.cpp
  texture.cpp
  window_context.cpp
)
target_link_libraries(facet_render PUBLIC facet_core PkgConfig::EPOXY PRIVATE glfw)
target_compile_options(facet_render PRIVATE ${FACET_WARNINGS})
