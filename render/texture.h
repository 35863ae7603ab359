// A 2-D GL texture holding a cv::Mat, for showing images in the GUI (the
// studio's colour and depth views). Needs a current GL context for its whole
// life: destroy it before the context goes.
#pragma once

#include <opencv2/core.hpp>

namespace facet::render {

class Texture2D {
 public:
  Texture2D();
  ~Texture2D();
  Texture2D(const Texture2D&) = delete;
  Texture2D& operator=(const Texture2D&) = delete;

  // Replaces the contents with `image`: CV_8UC3 BGR, CV_8UC4 BGRA or CV_8UC1
  // grey (shown as grey). Re-allocates only when the size or type changes.
  // Throws std::invalid_argument for other types.
  void upload(const cv::Mat& image);
  unsigned id() const { return id_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0; }

 private:
  unsigned id_ = 0;
  int width_ = 0, height_ = 0, type_ = -1;
};

}  // namespace facet::render
