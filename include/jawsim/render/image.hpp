#pragma once
/// \file image.hpp
/// An 8-bit RGB picture in memory, the renderer's output, and the small operations the
/// frame writer needs on it.

#include <cstdint>
#include <vector>

namespace jawsim::render {

/// 8-bit sRGB RGB image. Rows run top to bottom (row 0 is the top of the picture, as
/// in a PNG), pixels left to right, 3 bytes per pixel, no padding. The GL read-back
/// (bottom-up) is flipped once, where the pixels leave GL, so nothing else has to care.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  Image() = default;
  /// A width x height image filled with one colour.
  Image(int width_px, int height_px, std::uint8_t r = 0, std::uint8_t g = 0, std::uint8_t b = 0);

  bool empty() const { return width <= 0 || height <= 0; }
  /// First of the 3 bytes of pixel (x, y), x to the right, y down from the top row.
  std::uint8_t* pixel(int x, int y) { return rgb.data() + 3 * (static_cast<long>(y) * width + x); }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<long>(y) * width + x);
  }
};

/// `left` and `right` next to each other (initial_final.png). The result is as tall as
/// the taller one; the shorter is centred vertically on black.
Image side_by_side(const Image& left, const Image& right);

}  // namespace jawsim::render
