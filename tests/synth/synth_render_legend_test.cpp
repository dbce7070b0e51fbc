// The colour legend under rendered pictures (render --curvature, match --png): the image grows by
// one row an entry, each swatch shows its colour, and labels are drawn in black.
#include <gtest/gtest.h>

#include "synth/render.hpp"

namespace mpuface::synth {
namespace {

Rgb legend_pixel(const Image& im, int x, int y) {
  const std::size_t i = static_cast<std::size_t>(y * im.width + x) * 3;
  return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

TEST(SynthRenderLegend, SwatchesAndLabelsBelowThePicture) {
  Image im{200, 50, std::vector<std::uint8_t>(200 * 50 * 3, 100)};
  add_legend(im, {{{10, 200, 30}, "convex elliptical"}, {{250, 0, 0}, "+2.0 mm (in front)"}});
  ASSERT_EQ(im.height, 50 + 2 * 16 + 6);
  ASSERT_EQ(im.rgb.size(), static_cast<std::size_t>(200 * im.height * 3));
  EXPECT_EQ(legend_pixel(im, 10, 10), (Rgb{100, 100, 100}));  // the picture is untouched
  // Swatch centres: x = 6 + 6, rows from y = 50 + 3, 16 px each.
  EXPECT_EQ(legend_pixel(im, 12, 50 + 3 + 8), (Rgb{10, 200, 30}));
  EXPECT_EQ(legend_pixel(im, 12, 50 + 3 + 16 + 8), (Rgb{250, 0, 0}));
  // Each label puts black pixels right of its swatch; the background stays white.
  for (int row = 0; row < 2; ++row) {
    int black = 0, white = 0;
    for (int y = 50 + 3 + 16 * row; y < 50 + 3 + 16 * (row + 1); ++y) {
      for (int x = 24; x < 200; ++x) {
        const Rgb p = legend_pixel(im, x, y);
        black += p == Rgb{0, 0, 0};
        white += p == Rgb{255, 255, 255};
      }
    }
    EXPECT_GT(black, 40) << row;
    EXPECT_GT(white, black) << row;
  }
}

TEST(SynthRenderLegend, NoEntriesOrUnknownSignsChangeNothingOrDrawBlanks) {
  Image im{40, 10, std::vector<std::uint8_t>(40 * 10 * 3, 7)};
  add_legend(im, {});
  EXPECT_EQ(im.height, 10);
  add_legend(im, {{{1, 2, 3}, "#@~"}});  // no glyph: blanks, no crash
  EXPECT_EQ(im.height, 10 + 16 + 6);
  int black = 0;
  for (int y = 10; y < im.height; ++y) {
    for (int x = 20; x < 40; ++x) black += legend_pixel(im, x, y) == Rgb{0, 0, 0};
  }
  EXPECT_EQ(black, 0);
}

}  // namespace
}  // namespace mpuface::synth
