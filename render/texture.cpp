#include "render/texture.h"

#include <stdexcept>
#include <string>

#include "render/gl.h"

namespace facet::render {

Texture2D::Texture2D() {
  glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  // Linear filtering: the GUI shows 640x480 frames scaled down to a panel.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
}

Texture2D::~Texture2D() {
  if (id_) glDeleteTextures(1, &id_);
}

void Texture2D::upload(const cv::Mat& image) {
  GLenum format = 0;
  GLint internal = GL_RGBA8;
  switch (image.type()) {
    case CV_8UC3:
      format = GL_BGR, internal = GL_RGB8;
      break;
    case CV_8UC4:
      format = GL_BGRA;
      break;
    case CV_8UC1:
      format = GL_RED, internal = GL_R8;
      break;
    default:
      throw std::invalid_argument("Texture2D::upload: unsupported image type " +
                                  std::to_string(image.type()) + " (need CV_8UC1/3/4)");
  }
  if (image.empty()) throw std::invalid_argument("Texture2D::upload: empty image");
  // Rows of a cv::Mat view may be padded; GL reads them with ROW_LENGTH.
  const size_t elem = image.elemSize();
  const bool packed_rows = image.step[0] % elem == 0;
  const cv::Mat src = packed_rows ? image : image.clone();
  GLint old_align = 4, old_row_length = 0;
  glGetIntegerv(GL_UNPACK_ALIGNMENT, &old_align);
  glGetIntegerv(GL_UNPACK_ROW_LENGTH, &old_row_length);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, GLint(src.step[0] / elem));
  glBindTexture(GL_TEXTURE_2D, id_);
  if (src.cols != width_ || src.rows != height_ || src.type() != type_) {
    glTexImage2D(GL_TEXTURE_2D, 0, internal, src.cols, src.rows, 0, format, GL_UNSIGNED_BYTE, src.data);
    if (format == GL_RED) {
      // Grey: replicate the single channel so it is not drawn red.
      const GLint swizzle[4] = {GL_RED, GL_RED, GL_RED, GL_ONE};
      glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    }
    width_ = src.cols, height_ = src.rows, type_ = src.type();
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, src.cols, src.rows, format, GL_UNSIGNED_BYTE, src.data);
  }
  glBindTexture(GL_TEXTURE_2D, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, old_align);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, old_row_length);
}

}  // namespace facet::render
