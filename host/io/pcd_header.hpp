// The header of a PCD file (PCL's Point Cloud Data format, v0.7): lines of a keyword and its
// values, '#' comments, ending with the DATA line:
//   VERSION 0.7              FIELDS x y z rgb       SIZE 4 4 4 4       TYPE F F F U
//   COUNT 1 1 1 1            WIDTH 640              HEIGHT 480         VIEWPOINT 0 0 0 1 0 0 0
//   POINTS 307200            DATA ascii | binary | binary_compressed
// PCL writes them in this order; any order is read here, each keyword at most once. COUNT
// defaults to 1 a field, VIEWPOINT (translation, then the quaternion w x y z) to the origin.
// Fields named "_" are PCL's padding: bytes of the binary record, absent from ascii and
// binary_compressed data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "text_cursor.hpp"

namespace mpuface::io {

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

struct PcdField {
  std::string name;
  char type = 'F';          // 'F' float, 'I' signed, 'U' unsigned integer
  std::uint32_t size = 4;   // bytes of one value: 1, 2, 4 or 8
  std::uint32_t count = 1;  // values of the field in a point
  std::size_t offset = 0;   // byte offset in a binary record
  bool padding() const { return name == "_"; }
  std::size_t bytes() const { return std::size_t{size} * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 0, points = 0;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // the sensor's position
  PcdData data = PcdData::kAscii;
  std::size_t record_bytes = 0;  // one point of binary data, padding included
  std::size_t data_offset = 0;   // the first byte after the DATA line
  // Indices into `fields` of x, y, z and normal_x, normal_y, normal_z (-1: absent).
  int xyz[3] = {-1, -1, -1};
  int normal[3] = {-1, -1, -1};
};

// Reads the header lines from `cursor` (over the whole file), leaving it just past DATA. Throws
// Error(kParse) naming the line for an unknown keyword, a repeated one, a missing one, a field
// list whose SIZE, TYPE and COUNT disagree with FIELDS, x y z or a normal that is not F 4 / F 8
// with COUNT 1, a repeated field, or POINTS other than WIDTH * HEIGHT.
PcdHeader read_pcd_header(TextCursor& cursor);

}  // namespace mpuface::io
