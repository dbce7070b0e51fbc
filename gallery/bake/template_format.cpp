// Binary template format (see template.hpp). Depends on nothing but Eigen and mpuface/error.hpp,
// so that the fuzz build can compile it alone. Every multi-byte value is little-endian whatever
// the host; floats are stored as their IEEE bit patterns, so a round trip is exact.
//
// Layout: "MPUT" | u32 version | u64 payload length | u32 CRC32(payload) | payload, where the
// payload is
//   grid:  f32 voxel_mm, band_mm, scale_mm, origin[3] | i32 bricks[3] | u32 brick_count
//          | u32 cell[count] (each brick's cell of the dense index, strictly increasing: brick
//          ids are in index order) | i8 codes[count * 64] (MPU_CODE_INVALID: invalid voxel)
//   meta:  u32 landmark count, each (u32 name length, name, f32 position[3], f32 confidence)
//          | f32 canonical[16] (row by row) | MpuSettings (f64 epsilon, i32 max_level, f64 alpha,
//          i32 n_min, f64 lambda, i32 max_growth_steps, f64 root_scale, u8 sharp, u64 min_points)
//          | u64 source_hash | u32 name length, source_name
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "bake/template.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

constexpr char kMagic[4] = {'M', 'P', 'U', 'T'};
constexpr std::size_t kHeaderBytes = 20;
constexpr std::uint64_t kMaxBricksPerAxis = 1u << 16;
constexpr std::uint32_t kMaxBricks = 0x7FFFFFFFu / MPU_BRICK_VOXELS;  // int voxel offsets

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

class Writer {
 public:
  std::string out;
  void u8(std::uint8_t v) { out.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void bytes(const void* data, std::size_t n) { out.append(static_cast<const char*>(data), n); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
};

// Bounds-checked little-endian reader; errors name the file and the byte offset.
class Reader {
 public:
  Reader(std::string_view data, std::size_t pos, const std::string& name)
      : data_(data), pos_(pos), name_(name) {}
  std::size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void fail(const std::string& what) const { throw_parse_at_byte(name_, pos_, what); }
  void need(std::uint64_t n, const char* what) const {
    if (n > remaining()) {
      fail(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left");
    }
  }
  std::uint64_t uint(int n, const char* what) {
    need(static_cast<std::uint64_t>(n), what);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    }
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::uint8_t u8(const char* what) { return static_cast<std::uint8_t>(uint(1, what)); }
  std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(uint(4, what)); }
  std::uint64_t u64(const char* what) { return uint(8, what); }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
  float f32(const char* what) { return std::bit_cast<float>(u32(what)); }
  double f64(const char* what) { return std::bit_cast<double>(u64(what)); }
  void bytes(void* dst, std::size_t n, const char* what) {
    need(n, what);
    if (n > 0) std::memcpy(dst, data_.data() + pos_, n);
    pos_ += n;
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    need(n, what);
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }

 private:
  std::string_view data_;
  std::size_t pos_;
  const std::string& name_;
};

void write_payload(Writer& w, const Template& t) {
  const TemplateGrid& g = t.grid;
  w.f32(g.voxel_mm);
  w.f32(g.band_mm);
  w.f32(g.scale_mm);
  for (int i = 0; i < 3; ++i) w.f32(g.origin[i]);
  for (int i = 0; i < 3; ++i) w.i32(g.bricks[i]);
  w.u32(static_cast<std::uint32_t>(g.brick_count()));
  for (std::size_t cell = 0; cell < g.brick_index.size(); ++cell) {
    if (g.brick_index[cell] != MPU_EMPTY_BRICK) w.u32(static_cast<std::uint32_t>(cell));
  }
  w.bytes(g.codes.data(), g.codes.size());

  const TemplateMeta& m = t.meta;
  w.u32(static_cast<std::uint32_t>(m.landmarks.size()));
  for (const auto& [lm_name, lm] : m.landmarks) {
    w.str(lm_name);
    for (int i = 0; i < 3; ++i) w.f32(lm.position[i]);
    w.f32(lm.confidence);
  }
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) w.f32(m.canonical(r, c));
  }
  const MpuSettings& s = m.mpu;
  w.f64(s.epsilon_mm);
  w.i32(s.max_level);
  w.f64(s.alpha);
  w.i32(s.n_min);
  w.f64(s.lambda);
  w.i32(s.max_growth_steps);
  w.f64(s.root_scale);
  w.u8(s.sharp ? 1 : 0);
  w.u64(s.min_points);
  w.u64(m.source_hash);
  w.str(m.source_name);
}

// The fields both versions share: voxel size, band, code scale, origin and brick counts; returns
// the dense index's cell count.
std::uint64_t read_grid_header(Reader& r, TemplateGrid& g) {
  g.voxel_mm = r.f32("voxel size");
  g.band_mm = r.f32("band");
  g.scale_mm = r.f32("code scale");
  for (int i = 0; i < 3; ++i) g.origin[i] = r.f32("origin");
  if (!(std::isfinite(g.voxel_mm) && g.voxel_mm > 0)) r.fail("voxel size is not positive");
  if (!(std::isfinite(g.band_mm) && g.band_mm > 0)) r.fail("band is not positive");
  if (!(std::isfinite(g.scale_mm) && g.scale_mm >= 0)) r.fail("code scale is negative");
  if (!g.origin.allFinite()) r.fail("origin is not finite");
  std::uint64_t cells = 1;
  for (int i = 0; i < 3; ++i) {
    g.bricks[i] = r.i32("brick counts");
    if (g.bricks[i] < 0 || static_cast<std::uint64_t>(g.bricks[i]) > kMaxBricksPerAxis) {
      r.fail("brick count " + std::to_string(g.bricks[i]) + " out of range");
    }
    cells *= static_cast<std::uint64_t>(g.bricks[i]);
  }
  // An empty grid is {0, 0, 0}: a zero count beside others would leave loops over nothing
  // running over the other two axes.
  if (cells == 0 && (g.bricks[0] != 0 || g.bricks[1] != 0 || g.bricks[2] != 0)) {
    r.fail("brick counts " + std::to_string(g.bricks[0]) + " x " + std::to_string(g.bricks[1]) +
           " x " + std::to_string(g.bricks[2]) + ": all zero or none");
  }
  return cells;
}

void read_grid(Reader& r, TemplateGrid& g) {
  const std::uint64_t cells = read_grid_header(r, g);
  if (cells > kMaxTemplateIndexCells)
    r.fail("brick index of " + std::to_string(cells) + " cells too large");
  const std::uint32_t count = r.u32("brick count");
  if (count > kMaxBricks || count > cells) {
    r.fail("brick count " + std::to_string(count) + " out of range (" + std::to_string(cells) +
           " cells)");
  }
  const std::uint64_t voxel_bytes = static_cast<std::uint64_t>(count) * MPU_BRICK_VOXELS;
  r.need(static_cast<std::uint64_t>(count) * 4 + voxel_bytes, "bricks");  // before allocating
  g.brick_index.assign(static_cast<std::size_t>(cells), MPU_EMPTY_BRICK);
  std::uint64_t next = 0;  // the lowest cell the next brick may take
  for (std::uint32_t id = 0; id < count; ++id) {
    const std::uint32_t cell = r.u32("brick cells");
    if (cell < next || cell >= cells) {
      r.fail("brick " + std::to_string(id) + " at cell " + std::to_string(cell) +
             (cell >= cells ? " beyond the index (" + std::to_string(cells) + " cells)"
                            : " out of order (cells must increase)"));
    }
    g.brick_index[cell] = static_cast<std::int32_t>(id);
    next = std::uint64_t{cell} + 1;
  }
  g.codes.resize(static_cast<std::size_t>(voxel_bytes));
  r.bytes(g.codes.data(), g.codes.size(), "codes");
}

// Version 1: 8^3 bricks, a dense int32 index, a validity bit mask a brick. Read and converted to
// the current layout exactly (the same voxels on the same lattice, validity folded into the
// codes, then pruned), so every sample of the template stays what it was.
void read_grid_v1(Reader& r, TemplateGrid& g) {
  constexpr int kOld = 8, kOldVoxels = 512, kOldMask = 64, kSplit = kOld / MPU_BRICK_DIM;
  const std::uint64_t cells = read_grid_header(r, g);
  // Converted, it must still be a template this build reads (and `gallery upgrade` writes).
  // Builds before version 2 allowed 8x larger boxes; such a template is refused here by name.
  for (int a = 0; a < 3; ++a) {
    if (static_cast<std::uint64_t>(g.bricks[a]) * kSplit > kMaxBricksPerAxis) {
      r.fail("version 1 brick count " + std::to_string(g.bricks[a]) +
             " too large to convert; enroll the scan again");
    }
  }
  if (cells > kMaxTemplateIndexCells / (kSplit * kSplit * kSplit)) {
    r.fail("version 1 brick index of " + std::to_string(cells) +
           " cells too large to convert (at most " +
           std::to_string(kMaxTemplateIndexCells / (kSplit * kSplit * kSplit)) +
           "); enroll the scan again");
  }
  r.need(cells * 4, "brick index");  // checked before allocating
  std::vector<std::int32_t> index(static_cast<std::size_t>(cells));
  for (std::int32_t& id : index) id = r.i32("brick index");
  const std::uint32_t count = r.u32("brick count");
  if (count > 0x7FFFFFFFu / kOldVoxels)
    r.fail("brick count " + std::to_string(count) + " too large");
  r.need(std::uint64_t{count} * (kOldVoxels + kOldMask), "bricks");
  std::vector<bool> used(count, false);
  std::uint64_t referenced = 0;
  for (std::int32_t id : index) {
    if (id == MPU_EMPTY_BRICK) continue;
    if (id < 0 || static_cast<std::uint32_t>(id) >= count) {
      r.fail("brick index entry " + std::to_string(id) + " out of range (brick count " +
             std::to_string(count) + ")");
    }
    if (used[static_cast<std::size_t>(id)])
      r.fail("brick " + std::to_string(id) + " indexed twice");
    used[static_cast<std::size_t>(id)] = true;
    ++referenced;
  }
  if (referenced != count) {
    r.fail("brick index references " + std::to_string(referenced) + " of " + std::to_string(count) +
           " bricks");
  }
  std::vector<std::int8_t> codes(std::size_t{count} * kOldVoxels);
  r.bytes(codes.data(), codes.size(), "codes");
  std::vector<std::uint8_t> valid(std::size_t{count} * kOldMask);
  r.bytes(valid.data(), valid.size(), "validity masks");

  const std::int64_t old[3] = {g.bricks[0], g.bricks[1], g.bricks[2]};
  for (int a = 0; a < 3; ++a) g.bricks[a] *= kSplit;
  const std::int64_t n[3] = {g.bricks[0], g.bricks[1], g.bricks[2]};
  g.brick_index.assign(static_cast<std::size_t>(n[0] * n[1] * n[2]), MPU_EMPTY_BRICK);
  g.codes.clear();
  std::int8_t brick[MPU_BRICK_VOXELS];
  for (std::int64_t z = 0; z < n[2]; ++z) {
    for (std::int64_t y = 0; y < n[1]; ++y) {
      for (std::int64_t x = 0; x < n[0]; ++x) {
        const std::int32_t from = index[static_cast<std::size_t>(
            x / kSplit + old[0] * (y / kSplit + old[1] * (z / kSplit)))];
        if (from < 0) continue;
        bool any = false;
        for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
          const int vx = static_cast<int>(x % kSplit) * MPU_BRICK_DIM + (v & (MPU_BRICK_DIM - 1));
          const int vy = static_cast<int>(y % kSplit) * MPU_BRICK_DIM +
                         ((v >> MPU_BRICK_LOG2) & (MPU_BRICK_DIM - 1));
          const int vz = static_cast<int>(z % kSplit) * MPU_BRICK_DIM + (v >> (2 * MPU_BRICK_LOG2));
          const int o = vx + kOld * (vy + kOld * vz);
          const std::size_t b = static_cast<std::size_t>(from);
          const bool ok = (valid[b * kOldMask + static_cast<std::size_t>(o >> 3)] >> (o & 7)) & 1;
          const std::int8_t c = codes[b * kOldVoxels + static_cast<std::size_t>(o)];
          if (ok && c == MPU_CODE_INVALID) r.fail("a valid voxel holds the code -128");
          brick[v] = ok ? c : static_cast<std::int8_t>(MPU_CODE_INVALID);
          any = any || ok;
        }
        if (!any) continue;
        g.brick_index[static_cast<std::size_t>(x + n[0] * (y + n[1] * z))] =
            static_cast<std::int32_t>(g.brick_count());
        g.codes.insert(g.codes.end(), brick, brick + MPU_BRICK_VOXELS);
      }
    }
  }
  prune_grid(g);
}

void read_meta(Reader& r, TemplateMeta& m) {
  const std::uint32_t landmarks = r.u32("landmark count");
  r.need(static_cast<std::uint64_t>(landmarks) * 20, "landmarks");
  for (std::uint32_t i = 0; i < landmarks; ++i) {
    std::string lm_name = r.str("landmark name");
    TemplateLandmark lm;
    for (int k = 0; k < 3; ++k) lm.position[k] = r.f32("landmark position");
    lm.confidence = r.f32("landmark confidence");
    // Names strictly increasing, as the map writes them: the encoding stays canonical.
    if (!m.landmarks.empty() && !(m.landmarks.rbegin()->first < lm_name)) {
      r.fail("landmark '" + lm_name + "' duplicated or out of order");
    }
    m.landmarks.emplace_hint(m.landmarks.end(), std::move(lm_name), lm);
  }
  for (int row = 0; row < 4; ++row) {
    for (int c = 0; c < 4; ++c) m.canonical(row, c) = r.f32("canonical transform");
  }
  MpuSettings& s = m.mpu;
  s.epsilon_mm = r.f64("MPU settings");
  s.max_level = r.i32("MPU settings");
  s.alpha = r.f64("MPU settings");
  s.n_min = r.i32("MPU settings");
  s.lambda = r.f64("MPU settings");
  s.max_growth_steps = r.i32("MPU settings");
  s.root_scale = r.f64("MPU settings");
  const std::uint8_t sharp = r.u8("MPU settings");
  if (sharp > 1) r.fail("MPU setting 'sharp' is not 0 or 1");
  s.sharp = sharp == 1;
  const std::uint64_t min_points = r.u64("MPU settings");
  if (min_points > std::numeric_limits<std::size_t>::max()) r.fail("min_points out of range");
  s.min_points = static_cast<std::size_t>(min_points);
  m.source_hash = r.u64("source hash");
  m.source_name = r.str("source name");
}

}  // namespace

std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (char ch : bytes) c = kCrcTable[(c ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (char ch : bytes) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h;
}

std::string serialize_template(const Template& t) {
  const TemplateGrid& g = t.grid;
  const std::size_t cells = static_cast<std::size_t>(g.bricks[0]) *
                            static_cast<std::size_t>(g.bricks[1]) *
                            static_cast<std::size_t>(g.bricks[2]);
  std::size_t allocated = 0;
  for (std::int32_t id : g.brick_index) {
    if (id == MPU_EMPTY_BRICK) continue;
    if (id != static_cast<std::int32_t>(allocated)) {
      throw Error(ErrorKind::kInternal, "serialize_template: brick ids are not in index order");
    }
    ++allocated;
  }
  if (g.brick_index.size() != cells || g.codes.size() != allocated * MPU_BRICK_VOXELS) {
    throw Error(ErrorKind::kInternal, "serialize_template: inconsistent template grid sizes");
  }
  Writer payload;
  payload.out.reserve(64 + g.payload_bytes() + t.meta.source_name.size());
  write_payload(payload, t);
  Writer w;
  w.bytes(kMagic, 4);
  w.u32(kTemplateFormatVersion);
  w.u64(payload.out.size());
  w.u32(crc32(payload.out));
  return w.out + payload.out;
}

std::uint32_t template_format_version(std::string_view bytes) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 4) != 0) return 0;
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= std::uint32_t{static_cast<unsigned char>(bytes[4 + i])} << (8 * i);
  return v;
}

Template deserialize_template(std::string_view bytes, const std::string& name) {
  Reader header(bytes, 0, name);
  header.need(kHeaderBytes, "header");
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) throw_parse(name, "not a template (bad magic)");
  header.u32("magic");
  const std::uint32_t version = header.u32("version");
  if (version < kOldestTemplateFormatVersion || version > kTemplateFormatVersion) {
    throw_parse(name, "template format version " + std::to_string(version) +
                          " unsupported (this build reads versions " +
                          std::to_string(kOldestTemplateFormatVersion) + " to " +
                          std::to_string(kTemplateFormatVersion) + ")");
  }
  const std::uint64_t length = header.u64("payload length");
  const std::uint32_t crc = header.u32("CRC");
  const std::uint64_t available = bytes.size() - kHeaderBytes;
  if (length > available) {
    throw_parse(name, "truncated: payload of " + std::to_string(length) + " bytes, " +
                          std::to_string(available) + " present");
  }
  if (length < available) {
    throw_parse(name, std::to_string(available - length) + " trailing bytes after the payload");
  }
  const std::string_view payload = bytes.substr(kHeaderBytes);
  if (crc32(payload) != crc) throw_parse(name, "CRC mismatch (corrupt payload)");

  Template t;
  Reader r(bytes, kHeaderBytes, name);
  if (version == 1) {
    read_grid_v1(r, t.grid);
  } else {
    read_grid(r, t.grid);
  }
  read_meta(r, t.meta);
  if (r.remaining() != 0) {
    r.fail(std::to_string(r.remaining()) + " unread bytes at the end of the payload");
  }
  return t;
}

}  // namespace mpuface
