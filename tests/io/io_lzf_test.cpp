// The LZF decoder against hand-made streams (liblzf's format: lzf.hpp) and the test encoder.
#include <string>

#include "io/lzf.hpp"
#include "pcd_test_util.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

std::string bytes(std::initializer_list<int> values) {
  std::string out;
  for (const int v : values) out.push_back(static_cast<char>(v));
  return out;
}

TEST(Lzf, LiteralRunsAndBackReferences) {
  // "abc" literal, then 3 + 2 = 5 bytes from 3 back: "abcab", then "X".
  EXPECT_EQ(lzf_decompress(bytes({2, 'a', 'b', 'c', 3 << 5, 2, 0, 'X'}), 9, "l", 0), "abcabcabX");
  // An overlapping copy: "ab", then 6 bytes from 2 back repeat the pair.
  EXPECT_EQ(lzf_decompress(bytes({1, 'a', 'b', 4 << 5, 1}), 8, "l", 0), "abababab");
  // One byte repeated: 1 back, the longest short length (6 + 2 = 8 bytes).
  EXPECT_EQ(lzf_decompress(bytes({0, 'z', 6 << 5, 0}), 9, "l", 0), std::string(9, 'z'));
  // A long reference: length byte 7 + 255, 264 bytes, 1 back.
  EXPECT_EQ(lzf_decompress(bytes({0, 'q', 7 << 5, 255, 0}), 265, "l", 0), std::string(265, 'q'));
  // The high offset bits: 256 + 4 + 1 = 261 bytes back.
  std::string head(261, '.');
  head[0] = 'A';
  std::string stream;
  for (std::size_t i = 0; i < head.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, head.size() - i);
    stream += static_cast<char>(n - 1) + head.substr(i, n);
  }
  stream += bytes({(1 << 5) | 1, 4});
  EXPECT_EQ(lzf_decompress(stream, 264, "l", 0), head + "A..");
  EXPECT_EQ(lzf_decompress("", 0, "l", 0), "");
}

TEST(Lzf, TheTestEncoderRoundTrips) {
  std::string data;
  for (int i = 0; i < 3000; ++i)
    data.push_back(static_cast<char>("pcd-lzf-test"[i % 12] + (i % 300 == 0)));
  data += std::string(700, '\0');
  const std::string packed = testing::lzf_compress(data);
  EXPECT_LT(packed.size(), data.size() / 4);
  EXPECT_EQ(lzf_decompress(packed, data.size(), "e", 0), data);
  EXPECT_EQ(lzf_decompress(testing::lzf_literals(data), data.size(), "e", 0), data);
}

TEST(Lzf, DamagedStreamsNameTheByte) {
  const auto refused = [](const std::string& in, std::size_t expected, const std::string& what) {
    SCOPED_TRACE(what);
    expect_error([&] { lzf_decompress(in, expected, "d.pcd", 100); }, ErrorKind::kParse, what);
  };
  refused(bytes({4, 'a', 'b'}), 5,
          "d.pcd: byte 100: LZF data: a literal run of 5 bytes reaches "
          "past the end");
  refused(bytes({2, 'a', 'b', 'c'}), 2, "byte 100: LZF data: a literal run of 3 bytes overflows");
  refused(bytes({0, 'a', 1 << 5, 1}), 5,
          "byte 102: LZF data: a back reference 2 bytes back "
          "reaches before the start (1 bytes written)");
  refused(bytes({0, 'a', 2 << 5, 0}), 4,
          "byte 102: LZF data: a back reference of 4 bytes overflows");
  refused(bytes({0, 'a', 7 << 5}), 20,
          "byte 102: LZF data: a back reference lacks its length byte");
  refused(bytes({0, 'a', 1 << 5}), 20, "a back reference lacks its offset byte");
  refused(bytes({1, 'a', 'b'}), 3, "byte 103: LZF data: 2 bytes decompressed, the header says 3");
}

}  // namespace
}  // namespace mpuface::io
