// The two PLY body sources, used by the templated element readers in ply_reader.cpp. Both offer
// claim / begin_row / value / need_items / skip_value / end_row / finish / fail.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "byte_cursor.hpp"
#include "mpuface/error.hpp"
#include "ply_header.hpp"
#include "text_cursor.hpp"

namespace mpuface::io {

// Ascii body: one element row per line, values separated by white space. Errors name the line.
class PlyAsciiSource {
 public:
  explicit PlyAsciiSource(TextCursor& cursor) : cursor_(cursor) {}

  std::uint64_t remaining() const { return cursor_.remaining(); }
  void claim(const PlyElement& element) {
    // Each value takes at least one character and one separator; the last row may lack its LF.
    require_claim(element.count, 2 * element.properties.size(), cursor_.remaining() + 1,
                  (element.name + " rows").c_str(), cursor_);
  }
  void begin_row(const PlyElement& element, std::uint64_t row) {
    element_ = &element;
    while (cursor_.next_line(line_)) {  // blank lines between rows are allowed
      pos_ = 0;
      if (!peek().empty()) return;
    }
    fail("unexpected end of file in " + element.name + " row " + std::to_string(row) + " of " +
         std::to_string(element.count));
  }
  double value(PlyType type, const PlyProperty& property) {
    const std::string_view token = take(property);
    std::string_view digits = token;
    if (digits.size() > 1 && digits.front() == '+') digits.remove_prefix(1);
    const char* end = digits.data() + digits.size();
    if (ply_is_integer(type)) {
      std::int64_t v = 0;
      const auto r = std::from_chars(digits.data(), end, v);
      if (r.ec != std::errc() || r.ptr != end) {
        fail("expected an integer for " + ply_quoted(property.name) + ", found " +
             ply_quoted(token));
      }
      return static_cast<double>(v);
    }
    // float32 parses straight to float so that shortest-form output round-trips exactly.
    double v = 0;
    std::from_chars_result r{};
    if (type == PlyType::kFloat32) {
      float f = 0;
      r = std::from_chars(digits.data(), end, f);
      v = f;
    } else {
      r = std::from_chars(digits.data(), end, v);
    }
    if (r.ec == std::errc::result_out_of_range) {
      fail(ply_quoted(property.name) + " value " + ply_quoted(token) + " is out of range");
    }
    if (r.ec != std::errc() || r.ptr != end) {
      fail("expected a number for " + ply_quoted(property.name) + ", found " + ply_quoted(token));
    }
    return v;
  }
  void need_items(std::uint64_t, PlyType) {}  // the tokens themselves are checked
  void skip_value(PlyType, const PlyProperty& property) { take(property); }
  void end_row() {
    const std::string_view junk = peek();
    if (!junk.empty()) {
      fail("trailing junk " + ply_quoted(junk) + " at the end of a " + element_->name + " row");
    }
  }
  void finish() {
    while (cursor_.next_line(line_)) {
      pos_ = 0;
      if (!peek().empty()) fail("unexpected data after the last element: " + ply_quoted(peek()));
    }
  }
  [[noreturn]] void fail(const std::string& what) const { cursor_.fail(what); }

 private:
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  std::string_view peek() {
    while (pos_ < line_.size() && space(line_[pos_])) ++pos_;
    std::size_t end = pos_;
    while (end < line_.size() && !space(line_[end])) ++end;
    return line_.substr(pos_, end - pos_);
  }
  std::string_view take(const PlyProperty& property) {
    const std::string_view token = peek();
    if (token.empty()) {
      fail("too few values in " + element_->name + " row: missing " + ply_quoted(property.name));
    }
    pos_ += token.size();
    return token;
  }

  TextCursor& cursor_;
  std::string_view line_;
  std::size_t pos_ = 0;
  const PlyElement* element_ = nullptr;
};

// Binary body in either byte order. Errors name the byte offset of the value concerned.
class PlyBinarySource {
 public:
  PlyBinarySource(std::string_view bytes, std::size_t offset, const std::string& name, bool big)
      : cursor_(bytes, offset, name), big_(big) {}

  std::uint64_t remaining() const { return cursor_.remaining(); }
  void claim(const PlyElement& element) {
    const std::uint64_t row = element.min_binary_row();
    if (element.count > cursor_.remaining() / row) {
      cursor_.fail("truncated: header claims " + std::to_string(element.count) + " " +
                   element.name + " rows of at least " + std::to_string(row) + " bytes but only " +
                   std::to_string(cursor_.remaining()) + " bytes follow");
    }
  }
  void begin_row(const PlyElement&, std::uint64_t) {}
  double value(PlyType type, const PlyProperty& property) {
    start_ = cursor_.offset();
    const char* what = property.name.c_str();
    switch (type) {
      case PlyType::kInt8:
        return cursor_.read<std::int8_t>(big_, what);
      case PlyType::kUint8:
        return cursor_.read<std::uint8_t>(big_, what);
      case PlyType::kInt16:
        return cursor_.read<std::int16_t>(big_, what);
      case PlyType::kUint16:
        return cursor_.read<std::uint16_t>(big_, what);
      case PlyType::kInt32:
        return cursor_.read<std::int32_t>(big_, what);
      case PlyType::kUint32:
        return cursor_.read<std::uint32_t>(big_, what);
      case PlyType::kFloat32:
        return cursor_.read<float>(big_, what);
      case PlyType::kFloat64:
        return cursor_.read<double>(big_, what);
    }
    return 0;
  }
  // A list count is checked against the bytes left before its items are read.
  void need_items(std::uint64_t count, PlyType type) {
    if (count > cursor_.remaining() / ply_type_size(type)) {
      cursor_.fail("truncated: list of " + std::to_string(count) + " items needs " +
                   std::to_string(count * ply_type_size(type)) + " bytes, only " +
                   std::to_string(cursor_.remaining()) + " left");
    }
  }
  void skip_value(PlyType type, const PlyProperty& property) { value(type, property); }
  void end_row() {}
  void finish() {}  // bytes after the last element are ignored
  [[noreturn]] void fail(const std::string& what) const {
    throw_parse_at_byte(cursor_.name(), start_, what);
  }

 private:
  ByteCursor cursor_;
  bool big_;
  std::size_t start_ = 0;
};

}  // namespace mpuface::io
