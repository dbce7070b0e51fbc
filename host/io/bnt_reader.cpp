// Bosphorus range files (.bnt, binary, little-endian), as the dataset's own read_bntfile.m reads
// them: uint16 nrows, uint16 ncols, float64 zmin, uint16 len, len bytes of the texture image's
// file name, uint32 n (= nrows x ncols x 5), then n float64 in five planes of nrows x ncols
// values each: x, y, z (mm) and the texture coordinates u, v. A pixel whose z equals zmin is
// background and is dropped; the coordinates of the others must be finite.
//
// Points only, like read_bntfile.m: the pixel order inside a plane is not part of the format's
// description, so no grid is assumed and no triangles are made (the pipeline estimates normals,
// as for depth-camera point clouds).
#include <cmath>
#include <cstdint>
#include <string>

#include "byte_cursor.hpp"
#include "mpuface/error.hpp"
#include "readers.hpp"

namespace mpuface::io {

Scan read_bnt(std::string_view bytes, const std::string& name) {
  ByteCursor in(bytes, 0, name);
  const std::uint16_t rows = in.read<std::uint16_t>(false, "nrows");
  const std::uint16_t cols = in.read<std::uint16_t>(false, "ncols");
  const double zmin = in.read<double>(false, "zmin");
  const std::uint16_t len = in.read<std::uint16_t>(false, "the image name's length");
  in.need(len, "the image name");
  in = ByteCursor(bytes, in.offset() + len, name);
  const std::uint32_t n = in.read<std::uint32_t>(false, "the value count");
  const std::uint64_t pixels = std::uint64_t{rows} * cols;
  if (rows == 0 || cols == 0)
    in.fail("the grid is empty (" + std::to_string(rows) + " x " + std::to_string(cols) + ")");
  if (std::uint64_t{n} != pixels * 5) {
    in.fail("the value count " + std::to_string(n) +
            " is not nrows x ncols x 5 = " + std::to_string(pixels * 5));
  }
  in.need(static_cast<std::size_t>(n) * sizeof(double), "the five planes");
  if (!std::isfinite(zmin)) in.fail("zmin is not finite");
  const std::size_t planes = in.offset();
  const auto at = [&](int plane, std::uint64_t i) {
    ByteCursor c(bytes, planes + (plane * pixels + i) * sizeof(double), name);
    return c.read<double>(false, "a value");
  };
  Scan scan;
  for (std::uint64_t i = 0; i < pixels; ++i) {
    const double z = at(2, i);
    if (z == zmin) continue;  // background
    const double x = at(0, i), y = at(1, i);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      throw_parse_at_byte(name, planes + i * sizeof(double),
                          "pixel " + std::to_string(i) + " has a coordinate that is not finite");
    }
    scan.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  }
  if (scan.points.empty()) throw_parse(name, "every pixel is background (z = zmin)");
  validate_scan(scan, name);
  return scan;
}

}  // namespace mpuface::io
