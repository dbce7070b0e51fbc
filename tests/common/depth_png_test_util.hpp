// Depth images for the tests: a PNG written by libpng into memory, and a scan seen by a pinhole
// depth camera (docs/formats.md: the camera frame and its back-projection).
#pragma once

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <png.h>

#include "mpuface/scan.hpp"
#include "mpuface/scan_options.hpp"

namespace mpuface::testing {

inline void append_to(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

// A PNG of `width` x rows pixels (`values` row-major) of `bit_depth` bits and `color_type`
// (grey: one sample a pixel; RGB: three), written by libpng into memory.
inline std::string write_png(int width, const std::vector<std::uint16_t>& values,
                             int bit_depth = 16, int color_type = PNG_COLOR_TYPE_GRAY,
                             bool interlaced = false) {
  const int channels = color_type == PNG_COLOR_TYPE_RGB ? 3 : 1;
  const int height = static_cast<int>(values.size()) / (width * channels);
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the test image";
    return {};
  }
  png_set_write_fn(png, &out, append_to, nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, color_type, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const int bytes = bit_depth / 8;
  std::vector<png_byte> row(static_cast<std::size_t>(width * channels * bytes));
  const int passes = png_set_interlace_handling(png);
  for (int pass = 0; pass < passes; ++pass) {
    for (int v = 0; v < height; ++v) {
      for (int i = 0; i < width * channels; ++i) {
        const std::uint16_t value = values[static_cast<std::size_t>(v * width * channels + i)];
        if (bytes == 2) {
          row[static_cast<std::size_t>(2 * i)] = static_cast<png_byte>(value >> 8);  // big-endian
          row[static_cast<std::size_t>(2 * i + 1)] = static_cast<png_byte>(value & 255);
        } else {
          row[static_cast<std::size_t>(i)] = static_cast<png_byte>(value);
        }
      }
      png_write_row(png, row.data());
    }
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// The 16-bit depth image (millimetres, 0 = no depth) of `scan` seen by `camera` from the
// point `eye` on the +z side, looking along -z (the nearest point of a pixel wins). A point p is
// at depth d = eye.z - p.z, in column u = cx + fx (p.x - eye.x) / d and row
// v = cy - fy (p.y - eye.y) / d, rounded to the nearest pixel.
inline std::vector<std::uint16_t> depth_image(const Scan& scan, const CameraIntrinsics& camera,
                                              const Eigen::Vector3f& eye, int width, int height) {
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(width * height), 0);
  for (const Eigen::Vector3f& p : scan.points) {
    const double d = eye.z() - p.z();
    if (d <= 1.0) continue;
    const long u = std::lround(camera.cx + camera.fx * (p.x() - eye.x()) / d);
    const long v = std::lround(camera.cy - camera.fy * (p.y() - eye.y()) / d);
    if (u < 0 || v < 0 || u >= width || v >= height) continue;
    const auto value = static_cast<std::uint16_t>(std::min(65535.0, std::round(d / camera.scale)));
    std::uint16_t& pixel = depth[static_cast<std::size_t>(v * width + u)];
    if (pixel == 0 || value < pixel) pixel = value;
  }
  return depth;
}

}  // namespace mpuface::testing
