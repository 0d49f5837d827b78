#include "jawsim/render/image.hpp"

#include <algorithm>
#include <cstring>

namespace jawsim::render {

Image::Image(int width_px, int height_px, std::uint8_t r, std::uint8_t g, std::uint8_t b)
    : width(std::max(width_px, 0)), height(std::max(height_px, 0)) {
  rgb.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

namespace {

// Copies `src` into `dst` with its top-left pixel at (x0, y0); dst is big enough.
void blit(const Image& src, int x0, int y0, Image& dst) {
  const std::size_t row_bytes = static_cast<std::size_t>(src.width) * 3;
  for (int y = 0; y < src.height; ++y) {
    std::memcpy(dst.pixel(x0, y0 + y), src.pixel(0, y), row_bytes);
  }
}

}  // namespace

Image side_by_side(const Image& left, const Image& right) {
  const int height = std::max(left.height, right.height);
  Image out(left.width + right.width, height);
  if (out.empty()) return out;
  blit(left, 0, (height - left.height) / 2, out);
  blit(right, left.width, (height - right.height) / 2, out);
  return out;
}

}  // namespace jawsim::render
