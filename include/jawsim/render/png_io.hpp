#pragma once
/// \file png_io.hpp
/// PNG files through libpng's simplified API (png_image_*): 8-bit RGB, rows top-down.

#include "jawsim/render/image.hpp"

#include <filesystem>
#include <stdexcept>

namespace jawsim::render {

/// A PNG file could not be written or read. what() names the file and the reason, in
/// one line: "cannot write PNG file 'out/frames/frame_00000.png': No such file or
/// directory (png_image_write_to_file: open failed)".
class PngError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `image` (top row first) as an 8-bit RGB PNG. Throws PngError naming `path`
/// when the image is empty, the file cannot be created or libpng fails.
void write_png(const Image& image, const std::filesystem::path& path);

/// Reads any PNG libpng reads, converted to 8-bit RGB (alpha composited on black by
/// libpng), top row first. Throws PngError naming `path`.
Image read_png(const std::filesystem::path& path);

}  // namespace jawsim::render
