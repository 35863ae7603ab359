// A framebuffer object with an RGBA8 colour and a 24-bit depth attachment:
// the render target of headless rendering and of screenshots.
#pragma once

#include <opencv2/core.hpp>

namespace facet::render {

class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;

  void resize(int width, int height);
  void bind();  // also sets the viewport to the full target
  static void unbind();
  unsigned colorTexture() const { return color_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // The target's pixels, top row first, CV_8UC3 BGR (ready for imwrite).
  cv::Mat readBgr();

 private:
  void create();
  void destroy();
  int width_, height_;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
};

// Pixels of the currently bound framebuffer's region, top row first, BGR.
cv::Mat readFramebufferBgr(int x, int y, int width, int height);

}  // namespace facet::render
