// Score files other tools read (docs/design/evaluation-anchors.md Sect. 3):
// bob's 4-column text format and OpenBR/BEE binary similarity matrices with their masks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "eval/metrics.hpp"

namespace mpuface::eval {

// bob 4-column: "claimed_id real_id test_label score", one line a (probe, gallery template)
// pair, probe-major: claimed_id = the template's subject, real_id = the probe's subject,
// test_label = the probe label. A probe that was not compared writes "nan" (bob counts NaN
// scores as failures to acquire). Scores with 9 significant digits.
void write_bob4(const ScoreMatrix& m, const std::filesystem::path& path);

struct Bob4Row {
  std::string claimed_id, real_id, test_label;
  double score = 0;  // NaN for "nan"
};
// Error(kParse) naming the file and line for a line without exactly 4 fields or a bad score.
std::vector<Bob4Row> read_bob4(const std::filesystem::path& path);

// OpenBR/BEE similarity matrix: "S2\n<target>\n<query>\nMF <rows> <cols> ", the int32
// 0x12345678 (native order), "\n", then float32 rows (one per query = probe, one column per
// target = gallery template). A pair not compared is written as -FLT_MAX (it ranks last).
// target / query name the gallery and probe sets (e.g. sigset file names).
void write_bee_mtx(const ScoreMatrix& m, const std::filesystem::path& path,
                   const std::string& target, const std::string& query);
// The mask: same header with "MB", uint8 0xFF = genuine (match), 0x7F = impostor (non-match).
void write_bee_mask(const ScoreMatrix& m, const std::filesystem::path& path,
                    const std::string& target, const std::string& query);

struct BeeMatrix {
  char kind = 'S';    // first header letter: 'S' similarity, 'D' distance
  char format = 'F';  // 'F' float32 matrix, 'B' byte mask
  std::string target, query;
  std::size_t rows = 0, cols = 0;
  std::vector<float> values;        // format 'F'
  std::vector<std::uint8_t> bytes;  // format 'B'
};
// Error(kParse) naming the file for a bad header, a wrong magic or a short body.
BeeMatrix read_bee(const std::filesystem::path& path);

}  // namespace mpuface::eval
