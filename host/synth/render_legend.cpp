// A colour legend under a rendered picture: one row a colour, a swatch and its label in a 3 x 5
// pixel font drawn at twice its size (lower case, digits and a few signs; upper case is drawn as
// lower case, anything else as a space).
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>

#include "synth/render.hpp"

namespace mpuface::synth {
namespace {

constexpr int kScale = 2;             // font pixels a glyph pixel
constexpr int kAdvance = 4 * kScale;  // 3 columns and a gap
constexpr int kRow = 16;              // legend row height (px)
constexpr int kSwatch = 12;           // swatch side (px)
constexpr int kMargin = 6;            // left margin and gap after the swatch (px)

// Rows top to bottom, 3 bits each (4 = left column, 1 = right).
using Glyph = std::array<std::uint8_t, 5>;

Glyph glyph(char c) {
  static const Glyph letters[26] = {
      {2, 5, 7, 5, 5}, {6, 5, 6, 5, 6}, {3, 4, 4, 4, 3}, {6, 5, 5, 5, 6}, {7, 4, 6, 4, 7},
      {7, 4, 6, 4, 4}, {3, 4, 5, 5, 3}, {5, 5, 7, 5, 5}, {7, 2, 2, 2, 7}, {1, 1, 1, 5, 2},
      {5, 5, 6, 5, 5}, {4, 4, 4, 4, 7}, {5, 7, 7, 5, 5}, {6, 5, 5, 5, 5}, {2, 5, 5, 5, 2},
      {6, 5, 6, 4, 4}, {2, 5, 5, 6, 3}, {6, 5, 6, 5, 5}, {3, 4, 2, 1, 6}, {7, 2, 2, 2, 2},
      {5, 5, 5, 5, 7}, {5, 5, 5, 5, 2}, {5, 5, 7, 7, 5}, {5, 5, 2, 5, 5}, {5, 5, 2, 2, 2},
      {7, 1, 2, 4, 7}};
  static const Glyph digits[10] = {
      {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {6, 1, 2, 4, 7}, {6, 1, 2, 1, 6}, {5, 5, 7, 1, 1},
      {7, 4, 6, 1, 6}, {3, 4, 6, 5, 2}, {7, 1, 2, 2, 2}, {2, 5, 2, 5, 2}, {2, 5, 3, 1, 6}};
  const unsigned char u = static_cast<unsigned char>(c);
  if (std::isalpha(u)) return letters[std::tolower(u) - 'a'];
  if (std::isdigit(u)) return digits[c - '0'];
  switch (c) {
    case '+':
      return {0, 2, 7, 2, 0};
    case '-':
      return {0, 0, 7, 0, 0};
    case '.':
      return {0, 0, 0, 0, 2};
    case '(':
      return {1, 2, 2, 2, 1};
    case ')':
      return {4, 2, 2, 2, 4};
    case '/':
      return {1, 1, 2, 4, 4};
    case ':':
      return {0, 2, 0, 2, 0};
    case '_':
      return {0, 0, 0, 0, 7};
    default:
      return {0, 0, 0, 0, 0};
  }
}

void fill(Image& image, int x0, int y0, int w, int h, const Rgb& c) {
  for (int y = std::max(0, y0); y < std::min(image.height, y0 + h); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width, x0 + w); ++x) {
      std::uint8_t* p = &image.rgb[static_cast<std::size_t>(y * image.width + x) * 3];
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
  }
}

void text(Image& image, int x, int y, const std::string& s) {
  for (const char ch : s) {
    const Glyph g = glyph(ch);
    for (int r = 0; r < 5; ++r) {
      for (int col = 0; col < 3; ++col) {
        if (g[static_cast<std::size_t>(r)] & (4 >> col)) {
          fill(image, x + col * kScale, y + r * kScale, kScale, kScale, {0, 0, 0});
        }
      }
    }
    x += kAdvance;
  }
}

}  // namespace

void add_legend(Image& image, const std::vector<LegendEntry>& entries) {
  if (entries.empty() || image.width <= 0) return;
  const int top = image.height;
  image.height += static_cast<int>(entries.size()) * kRow + kMargin;
  image.rgb.resize(static_cast<std::size_t>(image.width * image.height) * 3, 255);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = top + kMargin / 2 + static_cast<int>(i) * kRow;
    fill(image, kMargin, y + (kRow - kSwatch) / 2, kSwatch, kSwatch, {0, 0, 0});  // outline
    fill(image, kMargin + 1, y + (kRow - kSwatch) / 2 + 1, kSwatch - 2, kSwatch - 2,
         entries[i].colour);
    text(image, 2 * kMargin + kSwatch, y + (kRow - 5 * kScale) / 2, entries[i].label);
  }
}

}  // namespace mpuface::synth
