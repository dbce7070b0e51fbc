// Score files: bob 4-column text and OpenBR/BEE .mtx/.mask written byte for byte as
// bob.bio.base and openbr/core/bee.cpp expect, read back, and malformed files refused with the
// file's name in the message.
#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "eval/score_files.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

namespace fs = std::filesystem;
using testing::expect_error;
using testing::temp_dir;
using testing::write_file;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The magic int32 0x12345678 as the 4 bytes this machine stores it in.
std::string native_magic() {
  const std::int32_t magic = 0x12345678;
  char bytes[4];
  std::memcpy(bytes, &magic, 4);
  return std::string(bytes, 4);
}

//            s1_g            s2_g
//   s1_smile 0.123456789012  -2.5
//   s2_up    nan             1e-12
ScoreMatrix two_by_two() {
  ScoreMatrix m;
  m.probe_labels = {"s1_smile", "s2_up"};
  m.probe_subjects = {"s1", "s2"};
  m.gallery_labels = {"s1_g", "s2_g"};
  m.gallery_subjects = {"s1", "s2"};
  m.scores = {0.123456789012, -2.5, std::numeric_limits<double>::quiet_NaN(), 1e-12};
  return m;
}

TEST(EvalScoreFiles, Bob4WritesExactTextAndReadsItBack) {
  const fs::path file = temp_dir("") / "scores.txt";
  write_bob4(two_by_two(), file);
  // claimed_id (template subject) real_id (probe subject) test_label score, 9 digits.
  EXPECT_EQ(slurp(file),
            "s1 s1 s1_smile 0.123456789\n"
            "s2 s1 s1_smile -2.5\n"
            "s1 s2 s2_up nan\n"
            "s2 s2 s2_up 1e-12\n");
  const std::vector<Bob4Row> rows = read_bob4(file);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].claimed_id, "s2");
  EXPECT_EQ(rows[1].real_id, "s1");
  EXPECT_EQ(rows[1].test_label, "s1_smile");
  EXPECT_EQ(rows[0].score, 0.123456789);
  EXPECT_EQ(rows[1].score, -2.5);
  EXPECT_TRUE(std::isnan(rows[2].score));
  EXPECT_EQ(rows[3].score, 1e-12);
}

TEST(EvalScoreFiles, Bob4ReaderToleratesTabsCrlfAndBlankLines) {
  const fs::path file = temp_dir("") / "loose.txt";
  write_file(file, "a\tb  probe_1 +0.5\r\n\n   \nb b probe_1 -inf\r\n");
  const std::vector<Bob4Row> rows = read_bob4(file);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].claimed_id, "a");
  EXPECT_EQ(rows[0].real_id, "b");
  EXPECT_EQ(rows[0].score, 0.5);
  EXPECT_EQ(rows[1].score, -std::numeric_limits<double>::infinity());
  write_file(file, "");
  EXPECT_TRUE(read_bob4(file).empty());
}

TEST(EvalScoreFiles, Bob4ErrorsNameFileAndLine) {
  const fs::path dir = temp_dir("");
  const fs::path fields = dir / "fields.txt";
  write_file(fields, "a a p 0.5\na a p\n");
  expect_error([&] { read_bob4(fields); }, ErrorKind::kParse, fields.string() + ": line 2");
  expect_error([&] { read_bob4(fields); }, ErrorKind::kParse, "found 3");
  write_file(fields, "a a p 0.5 extra\n");
  expect_error([&] { read_bob4(fields); }, ErrorKind::kParse, "found 5");
  const fs::path score = dir / "score.txt";
  write_file(score, "\na a p 0.5x\n");
  expect_error([&] { read_bob4(score); }, ErrorKind::kParse, score.string() + ": line 2");
  expect_error([&] { read_bob4(score); }, ErrorKind::kParse, "bad score '0.5x'");
  write_file(score, "a a p 1e999\n");
  expect_error([&] { read_bob4(score); }, ErrorKind::kParse, "bad score");
  expect_error([&] { read_bob4(dir / "missing.txt"); }, ErrorKind::kIo, "missing.txt");

  ScoreMatrix spaced = two_by_two();
  spaced.probe_labels[0] = "s1 smile";
  expect_error([&] { write_bob4(spaced, dir / "out.txt"); }, ErrorKind::kUsage, "'s1 smile'");
  expect_error([&] { write_bob4(two_by_two(), dir / "no" / "such" / "dir.txt"); }, ErrorKind::kIo,
               "dir.txt");
}

TEST(EvalScoreFiles, BeeMatrixHeaderBytesAndRoundTrip) {
  const fs::path file = temp_dir("") / "scores.mtx";
  write_bee_mtx(two_by_two(), file, "gallery.xml", "probes.xml");
  const std::string bytes = slurp(file);
  const std::string header = "S2\ngallery.xml\nprobes.xml\nMF 2 2 " + native_magic() + "\n";
  ASSERT_EQ(bytes.size(), header.size() + 4 * sizeof(float));
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  float body[4];
  std::memcpy(body, bytes.data() + header.size(), sizeof body);
  EXPECT_EQ(body[0], 0.123456789012f);
  EXPECT_EQ(body[1], -2.5f);
  EXPECT_EQ(body[2], -FLT_MAX);  // not compared: ranks last
  EXPECT_EQ(body[3], 1e-12f);

  const BeeMatrix bee = read_bee(file);
  EXPECT_EQ(bee.kind, 'S');
  EXPECT_EQ(bee.format, 'F');
  EXPECT_EQ(bee.target, "gallery.xml");
  EXPECT_EQ(bee.query, "probes.xml");
  EXPECT_EQ(bee.rows, 2u);
  EXPECT_EQ(bee.cols, 2u);
  EXPECT_EQ(bee.values, (std::vector<float>{0.123456789012f, -2.5f, -FLT_MAX, 1e-12f}));
  EXPECT_TRUE(bee.bytes.empty());
}

TEST(EvalScoreFiles, BeeMaskHeaderBytesAndRoundTrip) {
  // Two templates of s1 and one of s2 against probes of s2 and s1 (rows = probes).
  ScoreMatrix m;
  m.probe_labels = {"s2_up", "s1_smile"};
  m.probe_subjects = {"s2", "s1"};
  m.gallery_labels = {"s1_a", "s1_b", "s2_a"};
  m.gallery_subjects = {"s1", "s1", "s2"};
  m.scores.assign(6, 0.0);
  const fs::path file = temp_dir("") / "scores.mask";
  write_bee_mask(m, file, "t", "q");
  const std::string expected = "S2\nt\nq\nMB 2 3 " + native_magic() + "\n" +
                               "\x7F\x7F\xFF"   // s2_up: only s2_a matches
                               "\xFF\xFF\x7F";  // s1_smile: both s1 templates match
  EXPECT_EQ(slurp(file), expected);
  const BeeMatrix bee = read_bee(file);
  EXPECT_EQ(bee.format, 'B');
  EXPECT_EQ(bee.rows, 2u);
  EXPECT_EQ(bee.cols, 3u);
  EXPECT_EQ(bee.bytes, (std::vector<std::uint8_t>{0x7F, 0x7F, 0xFF, 0xFF, 0xFF, 0x7F}));
  EXPECT_TRUE(bee.values.empty());
}

TEST(EvalScoreFiles, EmptyMatrixFiles) {
  const fs::path dir = temp_dir("");
  const ScoreMatrix empty;
  write_bee_mtx(empty, dir / "e.mtx", "t", "q");
  EXPECT_EQ(slurp(dir / "e.mtx"), "S2\nt\nq\nMF 0 0 " + native_magic() + "\n");
  const BeeMatrix bee = read_bee(dir / "e.mtx");
  EXPECT_EQ(bee.rows, 0u);
  EXPECT_TRUE(bee.values.empty());
  write_bob4(empty, dir / "e.txt");
  EXPECT_EQ(slurp(dir / "e.txt"), "");
}

TEST(EvalScoreFiles, BeeReaderAcceptsDistanceMatrices) {
  const fs::path file = temp_dir("") / "d.mtx";
  const float values[2] = {1.5f, -3.0f};
  write_file(file, "D2\nA\nB\nMF 1 2 " + native_magic() + "\n" +
                       std::string(reinterpret_cast<const char*>(values), sizeof values));
  const BeeMatrix bee = read_bee(file);
  EXPECT_EQ(bee.kind, 'D');
  EXPECT_EQ(bee.values, (std::vector<float>{1.5f, -3.0f}));
}

TEST(EvalScoreFiles, BeeErrorsNameTheFile) {
  const fs::path dir = temp_dir("");
  const fs::path f = dir / "bad.mtx";
  const std::string magic = native_magic();
  const std::string swapped(magic.rbegin(), magic.rend());
  const std::string four(4, '\0');
  auto expect_bad = [&](const std::string& bytes, const std::string& fragment) {
    write_file(f, bytes);
    expect_error([&] { read_bee(f); }, ErrorKind::kParse, f.string() + ": byte");
    expect_error([&] { read_bee(f); }, ErrorKind::kParse, fragment);
  };
  expect_bad("X2\nt\nq\nMF 1 1 " + magic + "\n" + four, "'S2' or 'D2'");
  expect_bad("S2\nt\nq", "no query sigset line");
  expect_bad("S2\nt\nq\nMX 1 1 " + magic + "\n" + four, "'MF ' or 'MB '");
  expect_bad("S2\nt\nq\nMF x 1 " + magic + "\n" + four, "bad matrix size");
  expect_bad("S2\nt\nq\nMF 1 1 " + swapped + "\n" + four, "other byte order");
  expect_bad("S2\nt\nq\nMF 1 1 ABCD\n" + four, "wrong magic");
  expect_bad("S2\nt\nq\nMF 1 1 " + magic, "before the 4 magic bytes");
  expect_bad("S2\nt\nq\nMF 1 1 " + magic + "\n" + four + "x", "1 bytes after the 1 x 1 body");
  // A short body names the file (no byte offset: the whole body is at fault).
  write_file(f, "S2\nt\nq\nMF 2 2 " + magic + "\n" + four);
  expect_error([&] { read_bee(f); }, ErrorKind::kParse, f.string() + ": short body: 4 bytes");
  write_file(f, "S2\nt\nq\nMB 99999999999 99999999999 " + magic + "\n");
  expect_error([&] { read_bee(f); }, ErrorKind::kParse, "short body");
  expect_error([&] { read_bee(dir / "none.mtx"); }, ErrorKind::kIo, "none.mtx");
  expect_error([&] { write_bee_mtx(two_by_two(), dir / "x.mtx", "a\nb", "q"); }, ErrorKind::kUsage,
               "line break");
}

}  // namespace
}  // namespace mpuface::eval
