#include "jawsim/render/png_io.hpp"

#include <png.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace jawsim::render {

namespace {

std::string quoted(const std::filesystem::path& path) {
  return "'" + path.string() + "'";
}

// libpng's own message, and the errno reason when the C library set one (open failed).
std::string reason(const png_image& image, int saved_errno) {
  std::string why = image.message[0] != '\0' ? image.message : "libpng failed";
  if (saved_errno != 0) why = std::string(std::strerror(saved_errno)) + " (" + why + ")";
  return why;
}

}  // namespace

void write_png(const Image& image, const std::filesystem::path& path) {
  if (image.empty() || image.rgb.size() != static_cast<std::size_t>(image.width) *
                                               static_cast<std::size_t>(image.height) * 3) {
    throw PngError("cannot write PNG file " + quoted(path) + ": empty or malformed image");
  }
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  // Rows are stored top-down, as PNG wants: a positive stride. (A bottom-up GL buffer
  // would be written with -stride; Image was flipped once at read-back instead.)
  const png_int_32 stride = static_cast<png_int_32>(PNG_IMAGE_ROW_STRIDE(png));
  errno = 0;
  const int ok = png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), stride, nullptr);
  const int saved_errno = errno;
  if (!ok) {
    const std::string why = reason(png, saved_errno);
    png_image_free(&png);
    throw PngError("cannot write PNG file " + quoted(path) + ": " + why);
  }
  png_image_free(&png);
}

Image read_png(const std::filesystem::path& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  errno = 0;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    const std::string why = reason(png, errno);
    png_image_free(&png);
    throw PngError("cannot read PNG file " + quoted(path) + ": " + why);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, image.rgb.data(), 0, nullptr)) {
    const std::string why = reason(png, 0);
    png_image_free(&png);
    throw PngError("cannot read PNG file " + quoted(path) + ": " + why);
  }
  return image;
}

}  // namespace jawsim::render
