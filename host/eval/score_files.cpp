// Score files for bob and OpenBR (docs/design/evaluation-anchors.md Sect. 3).
// bob 4-column after bob.bio.base score/load.py; BEE matrices after OpenBR openbr/core/bee.cpp
// (writeMatrix / readMatrix), whose header we reproduce byte for byte.
#include "eval/score_files.hpp"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>

#include "mpuface/error.hpp"

namespace mpuface::eval {

namespace {

constexpr std::int32_t kBeeMagic = 0x12345678;
constexpr std::uint8_t kBeeMatch = 0xFF, kBeeNonMatch = 0x7F;

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": cannot open for writing");
  return out;
}

void finish_writing(std::ofstream& out, const std::filesystem::path& path) {
  out.flush();
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": write failed");
}

// bob splits lines on whitespace, so a label with a blank (or none at all) would shift the
// columns of every line it is on.
void check_token(const std::string& s, const std::filesystem::path& path, const char* what) {
  if (s.empty() || s.find_first_of(" \t\r\n\v\f") != std::string::npos) {
    throw Error(ErrorKind::kUsage, path.string() + ": " + what + " '" + s +
                                       "' is empty or holds whitespace; bob files cannot carry it");
  }
}

// "S2\n<target>\n<query>\nM<format> <rows> <cols> " + int32 magic (native order) + "\n".
std::string bee_header(const ScoreMatrix& m, char format, const std::filesystem::path& path,
                       const std::string& target, const std::string& query) {
  for (const std::string* name : {&target, &query}) {
    if (name->find_first_of("\r\n") != std::string::npos) {
      throw Error(ErrorKind::kUsage,
                  path.string() + ": a BEE sigset name cannot hold a line break: '" + *name + "'");
    }
  }
  std::string h = "S2\n" + target + "\n" + query + "\nM" + format + " " + std::to_string(m.rows()) +
                  " " + std::to_string(m.cols()) + " ";
  char magic[4];
  std::memcpy(magic, &kBeeMagic, 4);
  h.append(magic, 4);
  h += '\n';
  return h;
}

template <typename T>
void write_bee(const std::filesystem::path& path, const std::string& header,
               const std::vector<T>& body) {
  std::ofstream out = open_for_writing(path);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(body.data()),
            static_cast<std::streamsize>(body.size() * sizeof(T)));
  finish_writing(out, path);
}

}  // namespace

void write_bob4(const ScoreMatrix& m, const std::filesystem::path& path) {
  m.validate();
  for (std::size_t p = 0; p < m.rows(); ++p) {
    check_token(m.probe_subjects[p], path, "probe subject");
    check_token(m.probe_labels[p], path, "probe label");
  }
  for (const std::string& s : m.gallery_subjects) check_token(s, path, "gallery subject");
  std::ofstream out = open_for_writing(path);
  std::string buf;
  char score[32];
  for (std::size_t p = 0; p < m.rows(); ++p) {
    for (std::size_t g = 0; g < m.cols(); ++g) {
      const double s = m.at(p, g);
      if (std::isnan(s)) {
        std::snprintf(score, sizeof score, "nan");
      } else {
        std::snprintf(score, sizeof score, "%.9g", s);
      }
      buf += m.gallery_subjects[g];
      buf += ' ';
      buf += m.probe_subjects[p];
      buf += ' ';
      buf += m.probe_labels[p];
      buf += ' ';
      buf += score;
      buf += '\n';
    }
    if (buf.size() > (1u << 20)) {  // write in ~1 MiB pieces: 3.7M lines are ~150 MB
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  finish_writing(out, path);
}

std::vector<Bob4Row> read_bob4(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open for reading");
  std::vector<Bob4Row> rows;
  std::string line;
  std::uint64_t number = 0;
  std::string_view fields[5];
  while (std::getline(in, line)) {
    ++number;
    // Split on blanks and tabs (a trailing '\r' from CRLF files counts as a blank).
    std::size_t count = 0, pos = 0;
    while (true) {
      pos = line.find_first_not_of(" \t\r", pos);
      if (pos == std::string::npos) break;
      const std::size_t end = std::min(line.find_first_of(" \t\r", pos), line.size());
      if (count < 5) fields[count] = std::string_view(line).substr(pos, end - pos);
      ++count;
      pos = end;
    }
    if (count == 0) continue;  // blank line
    if (count != 4) {
      throw_parse_at_line(path.string(), number,
                          "expected 4 fields (claimed_id real_id test_label score), found " +
                              std::to_string(count));
    }
    std::string_view text = fields[3];
    if (text.size() > 1 && text[0] == '+') text.remove_prefix(1);  // from_chars refuses '+'
    Bob4Row row{std::string(fields[0]), std::string(fields[1]), std::string(fields[2]), 0.0};
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), row.score);
    if (ec != std::errc() || ptr != text.data() + text.size()) {
      throw_parse_at_line(path.string(), number,
                          "bad score '" + std::string(fields[3]) + "' (expected a number or nan)");
    }
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw Error(ErrorKind::kIo, path.string() + ": read failed");
  return rows;
}

void write_bee_mtx(const ScoreMatrix& m, const std::filesystem::path& path,
                   const std::string& target, const std::string& query) {
  m.validate();
  const std::string header = bee_header(m, 'F', path, target, query);
  std::vector<float> body(m.scores.size());
  for (std::size_t i = 0; i < body.size(); ++i) {
    // OpenBR has no NaN convention; the lowest similarity makes a missing pair rank last.
    body[i] = std::isnan(m.scores[i]) ? -FLT_MAX : static_cast<float>(m.scores[i]);
  }
  write_bee(path, header, body);
}

void write_bee_mask(const ScoreMatrix& m, const std::filesystem::path& path,
                    const std::string& target, const std::string& query) {
  m.validate();
  const std::string header = bee_header(m, 'B', path, target, query);
  std::vector<std::uint8_t> body(m.scores.size());
  for (std::size_t p = 0; p < m.rows(); ++p) {
    for (std::size_t g = 0; g < m.cols(); ++g) {
      body[p * m.cols() + g] =
          m.probe_subjects[p] == m.gallery_subjects[g] ? kBeeMatch : kBeeNonMatch;
    }
  }
  write_bee(path, header, body);
}

BeeMatrix read_bee(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(ErrorKind::kIo, path.string() + ": read failed");
  const std::string file = path.string();
  std::size_t pos = 0;
  auto line = [&](const char* what) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) throw_parse_at_byte(file, pos, std::string("no ") + what);
    std::string s = bytes.substr(pos, end - pos);
    pos = end + 1;
    return s;
  };
  BeeMatrix bee;
  const std::string version = line("header line");
  if (version.size() != 2 || (version[0] != 'S' && version[0] != 'D') || version[1] != '2') {
    throw_parse_at_byte(file, 0, "not a BEE matrix: the first line must be 'S2' or 'D2'");
  }
  bee.kind = version[0];
  bee.target = line("target sigset line");
  bee.query = line("query sigset line");
  // "M<F|B> <rows> <cols> ", then 4 magic bytes and '\n' (which may not be searched for first:
  // the magic is binary).
  const std::size_t size_at = pos;
  if (bytes.compare(pos, 1, "M") != 0 || pos + 2 >= bytes.size() ||
      (bytes[pos + 1] != 'F' && bytes[pos + 1] != 'B') || bytes[pos + 2] != ' ') {
    throw_parse_at_byte(file, size_at, "expected 'MF ' or 'MB ' before the matrix size");
  }
  bee.format = bytes[pos + 1];
  pos += 3;
  for (std::size_t* n : {&bee.rows, &bee.cols}) {
    const char* first = bytes.data() + pos;
    const auto [ptr, ec] = std::from_chars(first, bytes.data() + bytes.size(), *n);
    if (ec != std::errc() || ptr == first || ptr == bytes.data() + bytes.size() || *ptr != ' ') {
      throw_parse_at_byte(file, pos, "bad matrix size (expected 'rows cols ')");
    }
    pos = static_cast<std::size_t>(ptr - bytes.data()) + 1;
  }
  if (pos + 5 > bytes.size() || bytes[pos + 4] != '\n') {
    throw_parse_at_byte(file, pos, "header ends before the 4 magic bytes and the line break");
  }
  std::int32_t magic = 0;
  std::memcpy(&magic, bytes.data() + pos, 4);
  if (magic != kBeeMagic) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "%08x", static_cast<std::uint32_t>(magic));
    const bool swapped = static_cast<std::uint32_t>(magic) == 0x78563412u;
    throw_parse_at_byte(file, pos,
                        std::string("wrong magic 0x") + hex + ", expected 0x12345678" +
                            (swapped ? " (written with the other byte order)" : ""));
  }
  pos += 5;
  const std::size_t elem = bee.format == 'F' ? sizeof(float) : 1;
  const std::size_t have = bytes.size() - pos;
  if (bee.rows != 0 && bee.cols > have / elem / bee.rows) {  // also guards the product
    throw_parse(file, "short body: " + std::to_string(have) + " bytes for " +
                          std::to_string(bee.rows) + " x " + std::to_string(bee.cols) +
                          " values of " + std::to_string(elem) + " bytes");
  }
  const std::size_t want = bee.rows * bee.cols * elem;
  if (have != want) {
    throw_parse_at_byte(file, pos + want,
                        std::to_string(have - want) + " bytes after the " +
                            std::to_string(bee.rows) + " x " + std::to_string(bee.cols) + " body");
  }
  if (bee.format == 'F') {
    bee.values.resize(bee.rows * bee.cols);
    std::memcpy(bee.values.data(), bytes.data() + pos, want);
  } else {
    bee.bytes.assign(bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.end());
  }
  return bee;
}

}  // namespace mpuface::eval
