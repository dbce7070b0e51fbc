// A template: the implicit of one gallery face baked into a sparse brick grid over a narrow band
// (signed distance, int8 codes, a validity bit a voxel), plus what matching needs to know about
// the face (landmarks, canonical transform, provenance). Layout constants: template_layout.h.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mpu/mpu_implicit.hpp"
#include "template_layout.h"

namespace mpuface {

// Grid sample g (integer coordinates, brick b = g >> 3) lies at origin + g * voxel_mm.
struct TemplateGrid {
  float voxel_mm = 1.0f;
  float band_mm = 4.0f;   // distances are truncated to +-band_mm
  float scale_mm = 0.0f;  // value of one code step: band_mm / MPU_CODE_MAX
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  std::array<std::int32_t, 3> bricks{0, 0, 0};  // brick counts along x, y, z
  std::vector<std::int32_t> brick_index;        // bricks[0]*bricks[1]*bricks[2]; x fastest
  std::vector<std::int8_t> codes;               // brick_count() * MPU_BRICK_VOXELS
  std::vector<std::uint8_t> valid;              // brick_count() * MPU_BRICK_MASK_BYTES

  std::size_t brick_count() const { return codes.size() / MPU_BRICK_VOXELS; }
  // Bytes that matching reads (index + codes + validity).
  std::size_t payload_bytes() const {
    return brick_index.size() * sizeof(std::int32_t) + codes.size() + valid.size();
  }
};

struct TemplateLandmark {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // template (canonical) frame, mm
  float confidence = 0;                                // 0 = not found
};

struct TemplateMeta {
  std::map<std::string, TemplateLandmark> landmarks;        // filled by enrollment (landmarks)
  Eigen::Matrix4f canonical = Eigen::Matrix4f::Identity();  // scan frame -> canonical frame
  MpuSettings mpu;                                          // settings of the fit that was baked
  std::uint64_t source_hash = 0;                            // FNV-1a 64 of the source scan's bytes
  std::string source_name;                                  // file name of the source scan
};

struct Template {
  TemplateGrid grid;
  TemplateMeta meta;
};

// Binary format: little-endian, magic "MPUT", a format version, the payload length and a CRC32
// over the payload. A corrupt, truncated or wrong-version template gives Error(kParse) naming
// `name` and what is wrong.
inline constexpr std::uint32_t kTemplateFormatVersion = 1;
std::string serialize_template(const Template& t);
Template deserialize_template(std::string_view bytes, const std::string& name);

std::uint32_t crc32(std::string_view bytes);  // IEEE 802.3 (zlib's crc32)
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace mpuface
