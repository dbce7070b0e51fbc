// The read options' texts (command line, service) and their mapping of a parsed scan into
// mpuface's frame: millimetres, +y up, the face looking along +z.
#include <cmath>
#include <string>
#include <vector>

#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "reader_util.hpp"
#include "text_cursor.hpp"

namespace mpuface {

namespace {

[[noreturn]] void usage(const std::string& what) {
  throw Error(ErrorKind::kUsage, what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// (x, y, z) of the file -> mpuface's frame, as a proper rotation (determinant +1).
Eigen::Vector3f turn_up(const Eigen::Vector3f& v, UpAxis axis) {
  switch (axis) {
    case UpAxis::kZ:
      return {v.x(), v.z(), -v.y()};
    case UpAxis::kNegY:
      return {v.x(), -v.y(), -v.z()};
    case UpAxis::kNegZ:
      return {v.x(), -v.z(), v.y()};
    case UpAxis::kY:
      break;
  }
  return v;
}

}  // namespace

CameraIntrinsics parse_intrinsics(std::string_view text) {
  static constexpr const char* kNames[5] = {"fx", "fy", "cx", "cy", "scale"};
  const std::string head = "intrinsics " + io::quoted(text) + ": ";
  const std::string expected = " (expected fx,fy,cx,cy[,scale]: pixels, and length per depth unit)";
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    fields.push_back(
        trim(text.substr(begin, comma == std::string_view::npos ? comma : comma - begin)));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  if (fields.size() != 4 && fields.size() != 5) {
    usage(head + std::to_string(fields.size()) + " values" + expected);
  }
  double values[5] = {0, 0, 0, 0, 1.0};
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (!io::parse_double(fields[i], values[i])) {
      usage(head + kNames[i] + " " + io::quoted(fields[i]) + " is not a number" + expected);
    }
    if (!std::isfinite(values[i])) usage(head + kNames[i] + " must be finite" + expected);
    const bool centre = i == 2 || i == 3;
    if (centre ? values[i] < 0 : !(values[i] > 0)) {
      usage(head + kNames[i] + " must be " + (centre ? "non-negative" : "positive") + expected);
    }
  }
  return {values[0], values[1], values[2], values[3], values[4]};
}

LengthUnit parse_length_unit(std::string_view text) {
  if (text == "mm") return LengthUnit::kMillimetre;
  if (text == "cm") return LengthUnit::kCentimetre;
  if (text == "m") return LengthUnit::kMetre;
  usage("units " + io::quoted(text) + " is not a length unit: mm, cm or m");
}

UpAxis parse_up_axis(std::string_view text) {
  if (text == "y" || text == "+y") return UpAxis::kY;
  if (text == "z" || text == "+z") return UpAxis::kZ;
  if (text == "-y") return UpAxis::kNegY;
  if (text == "-z") return UpAxis::kNegZ;
  usage("up axis " + io::quoted(text) + " is not supported: y, z, -y or -z");
}

const char* length_unit_name(LengthUnit unit) noexcept {
  switch (unit) {
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kMillimetre:
      break;
  }
  return "mm";
}

const char* up_axis_name(UpAxis axis) noexcept {
  switch (axis) {
    case UpAxis::kZ:
      return "z";
    case UpAxis::kNegY:
      return "-y";
    case UpAxis::kNegZ:
      return "-z";
    case UpAxis::kY:
      break;
  }
  return "y";
}

void apply_read_options(Scan& scan, const ScanReadOptions& options) {
  const float factor = options.units == LengthUnit::kMetre        ? 1000.0f
                       : options.units == LengthUnit::kCentimetre ? 10.0f
                                                                  : 1.0f;
  if (factor != 1.0f) {
    for (Eigen::Vector3f& p : scan.points) p *= factor;
  }
  if (options.up_axis == UpAxis::kY) return;
  for (Eigen::Vector3f& p : scan.points) p = turn_up(p, options.up_axis);
  for (Eigen::Vector3f& n : scan.normals) n = turn_up(n, options.up_axis);
}

}  // namespace mpuface
