// A template: the implicit of one gallery face baked into a sparse brick grid over a narrow band
// (signed distance as int8 codes, MPU_CODE_INVALID where no input sample supports the voxel),
// plus what matching needs to know about the face (landmarks, canonical transform, provenance).
// Layout constants: template_layout.h.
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
  std::vector<std::int8_t> codes;  // brick_count() * MPU_BRICK_VOXELS; MPU_CODE_INVALID: invalid

  std::size_t brick_count() const { return codes.size() / MPU_BRICK_VOXELS; }
  // Bytes that matching reads (index + codes).
  std::size_t payload_bytes() const {
    return brick_index.size() * sizeof(std::int32_t) + codes.size();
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

// The most cells a template's dense brick index may have (64 MiB of index): bake refuses a box
// that needs more, the reader a template that claims more (its index is not in the bytes, so a
// short input must not make it allocate without bound).
inline constexpr std::uint64_t kMaxTemplateIndexCells = std::uint64_t{1} << 24;

// Clears the valid voxels that are a corner of no cell with 8 valid corners (no sample can read
// them: a sample needs all 8) and drops the bricks left without a valid voxel, renumbering the
// others in index order. Every sample of the grid stays the same.
void prune_grid(TemplateGrid& grid);

// Binary format: little-endian, magic "MPUT", a format version, the payload length and a CRC32
// over the payload. A corrupt, truncated or unknown-version template gives Error(kParse) naming
// `name` and what is wrong. serialize_template writes the current version; deserialize_template
// reads it and every older one, converted to the current layout.
// Version 1: 8^3 bricks, a dense brick index, a validity bit mask; read exactly (the same
// samples). Version 2: 4^3 bricks, validity folded into the codes, only the bricks that a valid
// sample can read, and the index stored as the list of the bricks' cells.
inline constexpr std::uint32_t kTemplateFormatVersion = 2;
inline constexpr std::uint32_t kOldestTemplateFormatVersion = 1;

// The version of a template's bytes (after its magic), or 0 when they are too short or not a
// template: what a gallery reads to find the templates that `gallery upgrade` rewrites.
std::uint32_t template_format_version(std::string_view bytes);
std::string serialize_template(const Template& t);
Template deserialize_template(std::string_view bytes, const std::string& name);

std::uint32_t crc32(std::string_view bytes);  // IEEE 802.3 (zlib's crc32)
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace mpuface
