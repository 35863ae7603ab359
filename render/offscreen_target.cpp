#include "render/offscreen_target.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "render/gl.h"

namespace facet::render {

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) { create(); }
OffscreenTarget::~OffscreenTarget() { destroy(); }

void OffscreenTarget::create() {
  if (width_ <= 0 || height_ <= 0 || width_ > 16384 || height_ > 16384)
    throw std::invalid_argument("offscreen size " + std::to_string(width_) + "x" +
                                std::to_string(height_) + " is out of range (1..16384)");
  glGenTextures(1, &color_);
  glBindTexture(GL_TEXTURE_2D, color_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width_, height_);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    destroy();
    throw std::runtime_error("framebuffer incomplete (status 0x" + std::to_string(status) + ")");
  }
}

void OffscreenTarget::destroy() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (color_) glDeleteTextures(1, &color_);
  if (depth_) glDeleteRenderbuffers(1, &depth_);
  fbo_ = color_ = depth_ = 0;
}

void OffscreenTarget::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  destroy();
  width_ = width;
  height_ = height;
  create();
}

void OffscreenTarget::bind() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

void OffscreenTarget::unbind() { glBindFramebuffer(GL_FRAMEBUFFER, 0); }

cv::Mat OffscreenTarget::readBgr() {
  bind();
  cv::Mat out = readFramebufferBgr(0, 0, width_, height_);
  unbind();
  return out;
}

cv::Mat readFramebufferBgr(int x, int y, int width, int height) {
  cv::Mat rgba(height, width, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(x, y, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // GL's first row is the bottom one
  return bgr;
}

}  // namespace facet::render
