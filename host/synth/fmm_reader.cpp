// Reader for the fmm-1 morphable model layout (docs/design/fmm-1.md). Every count comes from
// model.json; each binary's size is checked against it before anything is allocated.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "mpuface/error.hpp"
#include "synth/face_model.hpp"

namespace mpuface::synth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t kMaxCount = 10'000'000;  // vertices, triangles
constexpr std::uint64_t kMaxModes = 100'000;     // identity modes, expressions

const json& member(const json& doc, const std::string& file, const char* key) {
  auto it = doc.find(key);
  if (it == doc.end()) throw_parse(file, std::string("missing key '") + key + "'");
  return *it;
}

std::string string_member(const json& doc, const std::string& file, const char* key) {
  const json& value = member(doc, file, key);
  if (!value.is_string()) throw_parse(file, std::string("key '") + key + "' must be a string");
  return value.get<std::string>();
}

std::uint64_t count_member(const json& doc, const std::string& file, const char* key,
                           std::uint64_t min, std::uint64_t max) {
  const json& value = member(doc, file, key);
  if (!value.is_number_integer() || (!value.is_number_unsigned() && value.get<std::int64_t>() < 0))
    throw_parse(file, std::string("key '") + key + "' must be a non-negative integer");
  const auto n = value.get<std::uint64_t>();
  if (n < min || n > max)
    throw_parse(file, std::string("key '") + key + "' is " + std::to_string(n) + ", expected " +
                          std::to_string(min) + " to " + std::to_string(max));
  return n;
}

std::vector<std::string> names_member(const json& doc, const std::string& file, const char* key,
                                      std::uint64_t expected) {
  const json& value = member(doc, file, key);
  if (!value.is_array()) throw_parse(file, std::string("key '") + key + "' must be an array");
  if (value.size() != expected)
    throw_parse(file, std::string("key '") + key + "' has " + std::to_string(value.size()) +
                          " names, expected " + std::to_string(expected));
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const json& item : value) {
    if (!item.is_string() || item.get<std::string>().empty())
      throw_parse(file, std::string("key '") + key + "' must hold non-empty strings");
    names.push_back(item.get<std::string>());
    if (!seen.insert(names.back()).second)
      throw_parse(file, std::string("key '") + key + "' repeats '" + names.back() + "'");
  }
  return names;
}

// Reads `count` little-endian 32-bit words; the file must hold exactly that many.
template <typename T>
std::vector<T> read_words(const fs::path& path, std::uint64_t count, const std::string& shape,
                          const char* type) {
  static_assert(sizeof(T) == 4);
  const std::string name = path.string();
  std::error_code ec;
  const std::uint64_t size = fs::file_size(path, ec);
  if (ec) throw Error(ErrorKind::kIo, name + ": cannot open (" + ec.message() + ")");
  const std::uint64_t expected = count * 4;
  if (size != expected)
    throw_parse(name, std::to_string(size) + " bytes, expected " + std::to_string(expected) +
                          " for " + shape + " " + type);
  std::vector<T> words(count);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, name + ": cannot open");
  in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(expected));
  if (!in) throw Error(ErrorKind::kIo, name + ": read failed");
  if constexpr (std::endian::native == std::endian::big) {
    for (T& w : words) {
      std::uint32_t u;
      std::memcpy(&u, &w, 4);
      u = __builtin_bswap32(u);
      std::memcpy(&w, &u, 4);
    }
  }
  return words;
}

std::vector<float> read_floats(const fs::path& path, std::uint64_t rows, std::uint64_t vertices,
                               const std::string& shape) {
  std::vector<float> values = read_words<float>(path, rows * vertices * 3, shape, "float32");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      const std::uint64_t v = (i / 3) % vertices;
      std::string where = "vertex " + std::to_string(v) + " " + "xyz"[i % 3];
      if (rows > 1) where = "mode " + std::to_string(i / 3 / vertices) + ", " + where;
      throw_parse(path.string(), "value is not finite (" + where + ")");
    }
  }
  return values;
}

}  // namespace

FaceModel load_fmm(const fs::path& dir) {
  const fs::path json_path = dir / "model.json";
  const std::string jname = json_path.string();
  std::ifstream in(json_path);
  if (!in) {
    throw Error(ErrorKind::kIo,
                jname + ": cannot open" +
                    (fs::is_directory(dir) ? std::string(" (the folder holds no face model)")
                                           : std::string(" (no folder ") + dir.string() + ")") +
                    "; --model builtin uses the built-in procedural face");
  }
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw_parse(jname, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object()) throw_parse(jname, "must hold a JSON object");
  const std::string format = string_member(doc, jname, "format");
  if (format != "fmm-1") throw_parse(jname, "format is '" + format + "', expected 'fmm-1'");
  const std::string units = string_member(doc, jname, "units");
  if (units != "mm") throw_parse(jname, "units are '" + units + "', expected 'mm'");

  FaceModel model;
  model.name = string_member(doc, jname, "name");
  const std::uint64_t v = count_member(doc, jname, "vertices", 1, kMaxCount);
  const std::uint64_t t = count_member(doc, jname, "triangles", 1, kMaxCount);
  const std::uint64_t k = count_member(doc, jname, "identity_modes", 0, kMaxModes);
  model.vertex_count = v;
  model.identity_names = names_member(doc, jname, "identity_names", k);
  const json& expressions = member(doc, jname, "expressions");
  if (!expressions.is_array()) throw_parse(jname, "key 'expressions' must be an array");
  if (expressions.size() > kMaxModes) throw_parse(jname, "key 'expressions' is too long");
  model.expression_names = names_member(doc, jname, "expressions", expressions.size());
  const std::uint64_t e = model.expression_names.size();

  const json& landmarks = member(doc, jname, "landmarks");
  if (!landmarks.is_object()) throw_parse(jname, "key 'landmarks' must be an object");
  for (const auto& [name, index] : landmarks.items()) {
    if (!index.is_number_integer() ||
        (!index.is_number_unsigned() && index.get<std::int64_t>() < 0))
      throw_parse(jname, "landmark '" + name + "' must be a non-negative integer");
    if (index.get<std::uint64_t>() >= v)
      throw_parse(jname, "landmark '" + name + "' is vertex " +
                             std::to_string(index.get<std::uint64_t>()) + ", out of range for " +
                             std::to_string(v) + " vertices");
    model.landmarks[name] = index.get<std::uint32_t>();
  }
  for (const char* name : kLandmarkNames)
    if (!model.landmarks.contains(name))
      throw_parse(jname, std::string("missing landmark '") + name + "'");

  const std::string vs = std::to_string(v);
  model.mean = read_floats(dir / "mean.f32", 1, v, vs + " x 3");
  model.identity = read_floats(dir / "identity.f32", k, v, std::to_string(k) + " x " + vs + " x 3");
  model.expressions =
      read_floats(dir / "expression.f32", e, v, std::to_string(e) + " x " + vs + " x 3");

  const fs::path tri_path = dir / "triangles.u32";
  const auto indices =
      read_words<std::uint32_t>(tri_path, t * 3, std::to_string(t) + " x 3", "uint32");
  model.triangles.resize(t);
  for (std::size_t i = 0; i < t; ++i) {
    Triangle& tri = model.triangles[i];
    for (int c = 0; c < 3; ++c) {
      tri[c] = indices[3 * i + c];
      if (tri[c] >= v)
        throw_parse(tri_path.string(), "triangle " + std::to_string(i) + " has vertex index " +
                                           std::to_string(tri[c]) + ", out of range for " + vs +
                                           " vertices");
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
      throw_parse(tri_path.string(), "triangle " + std::to_string(i) + " repeats a vertex");
  }
  return model;
}

}  // namespace mpuface::synth
