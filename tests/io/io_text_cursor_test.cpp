#include "io/text_cursor.hpp"

#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

TEST(TextCursor, TokensSkipCommentsAndCountLines) {
  TextCursor c("a # comment\n  b,c {d}\n", "t.txt", '#', ",");
  c.set_punctuation("{}");
  EXPECT_EQ(c.next(), "a");
  EXPECT_EQ(c.next(), "b");
  EXPECT_EQ(c.line(), 2u);
  EXPECT_EQ(c.next(), "c");
  EXPECT_EQ(c.next(), "{");
  EXPECT_EQ(c.next(), "d");
  EXPECT_EQ(c.next(), "}");
  EXPECT_TRUE(c.at_end());
  EXPECT_EQ(c.next(), "");
}

TEST(TextCursor, LinesReportTheirOwnNumber) {
  TextCursor c("one\r\ntwo # c\nthree", "t.txt");
  std::string_view line;
  ASSERT_TRUE(c.next_line(line));
  EXPECT_EQ(line, "one");
  EXPECT_EQ(c.line(), 1u);
  ASSERT_TRUE(c.next_line(line));
  EXPECT_EQ(line, "two ");
  EXPECT_EQ(c.line(), 2u);
  ASSERT_TRUE(c.next_line(line));
  EXPECT_EQ(line, "three");
  EXPECT_EQ(c.line(), 3u);
  EXPECT_FALSE(c.next_line(line));
}

TEST(TextCursor, NumbersAreCheckedAndNamed) {
  TextCursor c("1.5 +2 nan x 1e39\n7", "n.txt");
  EXPECT_DOUBLE_EQ(c.read_double("x"), 1.5);
  EXPECT_EQ(c.read_int("count"), 2);
  expect_error([&] { c.read_double("coordinate"); }, ErrorKind::kParse,
               "n.txt: line 1: non-finite coordinate");
  expect_error([&] { c.read_double("coordinate"); }, ErrorKind::kParse, "expected coordinate");
  expect_error([&] { c.read_float("coordinate"); }, ErrorKind::kParse, "out of float range");
  EXPECT_EQ(c.read_int("n"), 7);
  expect_error([&] { c.read_int("n"); }, ErrorKind::kParse, "unexpected end of file");
}

TEST(TextCursor, NonTextBytesAreRefusedWithOffset) {
  const std::string text = std::string("ok\nbad") + '\0' + "x";
  TextCursor c(text, "b.obj");
  expect_error([&] { c.require_text(); }, ErrorKind::kParse, "byte 6 (line 2): non-text byte 0x00");
  TextCursor utf8("caf\xc3\xa9\n", "u.obj");
  EXPECT_NO_THROW(utf8.require_text());
}

TEST(TextCursor, ClaimsBeyondTheFileAreRefused) {
  TextCursor c("x", "c.off");
  expect_error([&] { require_claim(1000000000, 6, 100, "vertices", c); }, ErrorKind::kParse,
               "claims 1000000000 vertices but only 100 bytes follow");
  EXPECT_NO_THROW(require_claim(10, 6, 100, "vertices", c));
}

}  // namespace
}  // namespace mpuface::io
