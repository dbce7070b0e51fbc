// Depth images: greyscale PNGs (W3C PNG Specification, 2nd ed.) of 16 bits (Kinect, RealSense,
// TUM RGB-D and most depth cameras: one unit a millimetre, or a stated fraction of a metre) or 8
// bits, with 0 for a pixel without depth. Decoded with libpng, whose errors come back through
// setjmp/longjmp; each frame that calls setjmp holds only trivially destructible objects.
//
// With the intrinsics (CameraIntrinsics, mpuface/scan_options.hpp), the pixel in column u and
// row v with value D and depth d = D * scale becomes the point
//   x = (u - cx) d / fx,   y = -(v - cy) d / fy,   z = -d        (in double, then float)
// of the camera frame (+x right, +y up, +z towards the camera); the pixel grid is triangulated
// (grid_mesh.hpp) with the sensor at the origin.
#include <bit>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <png.h>

#include "grid_mesh.hpp"
#include "mpuface/error.hpp"
#include "readers.hpp"

namespace mpuface::io {

namespace {

constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 23;  // 4096 x 2048; cameras are below
// Deflate emits at most 258 bytes for 2 bits of input (RFC 1951): about 1032 times its size.
constexpr std::uint64_t kMaxInflateRatio = 1032;

struct PngRead {
  png_structp png = nullptr;
  png_infop info = nullptr;
  const unsigned char* data = nullptr;
  std::size_t size = 0, pos = 0;
  char message[256] = "";
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;

  ~PngRead() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
  }
};

void on_error(png_structp png, png_const_charp message) {
  auto* r = static_cast<PngRead*>(png_get_error_ptr(png));
  std::snprintf(r->message, sizeof r->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void on_read(png_structp png, png_bytep out, png_size_t n) {
  auto* r = static_cast<PngRead*>(png_get_io_ptr(png));
  if (n > r->size - r->pos) png_error(png, "truncated: the PNG data ends early");
  std::memcpy(out, r->data + r->pos, n);
  r->pos += n;
}

// The signature, IHDR and the chunks before the image data. False with r.message on an error.
bool begin(PngRead& r) {
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, on_error, on_warning);
  if (r.png == nullptr) return false;
  r.info = png_create_info_struct(r.png);
  if (r.info == nullptr) return false;
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_set_read_fn(r.png, &r, on_read);
  png_set_user_limits(r.png, 1u << 16, 1u << 16);
  png_read_info(r.png, r.info);
  png_get_IHDR(r.png, r.info, &r.width, &r.height, &r.bit_depth, &r.color_type, nullptr, nullptr,
               nullptr);
  if (r.bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(r.png);
  png_set_interlace_handling(r.png);
  png_read_update_info(r.png, r.info);
  return true;
}

// The image data; the chunks after it (text, time, IEND) are not read.
bool read_rows(PngRead& r, png_bytep* rows) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_image(r.png, rows);
  return true;
}

[[noreturn]] void fail_png(const std::string& name, const PngRead& r, const char* stage) {
  throw_parse(name, std::string("not a readable PNG (") + stage +
                        "): " + (r.message[0] != '\0' ? r.message : "libpng could not start"));
}

// The depth values, row-major, widened to 16 bits.
std::vector<std::uint16_t> decode(std::string_view bytes, const std::string& name,
                                  std::size_t& width, std::size_t& height) {
  PngRead r;
  r.data = reinterpret_cast<const unsigned char*>(bytes.data());
  r.size = bytes.size();
  if (!begin(r)) fail_png(name, r, "header");
  if (r.color_type != PNG_COLOR_TYPE_GRAY) {
    throw_parse(name,
                "a depth image must be greyscale without alpha (PNG colour type 0), this "
                "one has colour type " +
                    std::to_string(r.color_type));
  }
  if (r.bit_depth != 8 && r.bit_depth != 16) {
    throw_parse(name,
                "a depth image has 8 or 16 bits a pixel, this one " + std::to_string(r.bit_depth));
  }
  width = r.width;
  height = r.height;
  const std::uint64_t pixels = std::uint64_t{r.width} * r.height;
  const std::uint64_t raw = pixels * static_cast<std::uint64_t>(r.bit_depth / 8);
  if (pixels > kMaxPixels || raw > kMaxInflateRatio * bytes.size()) {
    throw_parse(name, std::to_string(r.width) + " x " + std::to_string(r.height) + " pixels " +
                          (pixels > kMaxPixels
                               ? "are more than the limit of " + std::to_string(kMaxPixels)
                               : "cannot come from " + std::to_string(bytes.size()) + " bytes"));
  }
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  if (row_bytes != r.width * static_cast<std::size_t>(r.bit_depth / 8)) {
    throw_parse(name, "unexpected PNG row size " + std::to_string(row_bytes));
  }
  std::vector<unsigned char> buffer(row_bytes * height);
  std::vector<png_bytep> rows(height);
  for (std::size_t v = 0; v < height; ++v) rows[v] = buffer.data() + v * row_bytes;
  if (!read_rows(r, rows.data())) fail_png(name, r, "image data");
  std::vector<std::uint16_t> depth(width * height);
  if (r.bit_depth == 16) {
    std::memcpy(depth.data(), buffer.data(), buffer.size());
  } else {
    for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = buffer[i];
  }
  return depth;
}

}  // namespace

Scan read_depth_png(std::string_view bytes, const std::string& name,
                    const std::optional<CameraIntrinsics>& intrinsics) {
  if (!intrinsics) {
    throw Error(ErrorKind::kUsage,
                name +
                    ": a depth image needs the camera intrinsics: pass --intrinsics "
                    "fx,fy,cx,cy[,scale] (focal lengths and principal point in pixels, "
                    "length per depth unit; intrinsics= in a service request)");
  }
  const CameraIntrinsics& k = *intrinsics;
  std::size_t width = 0, height = 0;
  const std::vector<std::uint16_t> depth = decode(bytes, name, width, height);
  std::size_t valid = 0;
  for (const std::uint16_t d : depth) valid += d != 0;
  if (valid == 0) throw_parse(name, "no valid pixels: every depth is 0");
  Scan scan;
  scan.points.reserve(valid);
  std::vector<std::uint32_t> index(depth.size(), kNoPoint);
  for (std::size_t v = 0; v < height; ++v) {
    for (std::size_t u = 0; u < width; ++u) {
      const std::uint16_t value = depth[v * width + u];
      if (value == 0) continue;
      const double d = static_cast<double>(value) * k.scale;
      const double x = (static_cast<double>(u) - k.cx) * d / k.fx;
      const double y = -(static_cast<double>(v) - k.cy) * d / k.fy;
      index[v * width + u] = static_cast<std::uint32_t>(scan.points.size());
      scan.points.emplace_back(static_cast<float>(x), static_cast<float>(y),
                               static_cast<float>(-d));
    }
  }
  scan.triangles = triangulate_grid(index, height, width, scan.points, Eigen::Vector3f::Zero());
  validate_scan(scan, name);
  return scan;
}

}  // namespace mpuface::io
