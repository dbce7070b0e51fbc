// Shaded images of scans and meshes (Embree ray casting), written as PNG: for docs and debugging.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mpuface/manifest.hpp"
#include "mpuface/scan.hpp"

namespace mpuface::synth {

struct RenderMarker {
  Eigen::Vector3f position;  // scan space, mm
  std::array<std::uint8_t, 3> color{255, 0, 0};
  std::string label;    // not drawn as text; for callers' legends
  float radius_px = 0;  // > 0: this marker's radius instead of RenderSettings::marker_radius_px
};

struct RenderSettings {
  int width = 640;                          // pixels; height follows the scan's aspect ratio
  Eigen::Vector3f light{0.3f, 0.5f, 1.0f};  // towards the light (normalised internally)
  float marker_radius_px = 5.0f;
  bool colour_by_vertex = true;  // use the scan's colours where present
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel, row 0 at the top
};

// Orthographic view along -z. Meshes are ray cast with Lambert shading; bare point sets are
// splatted as shaded discs (using normals where present). Markers are drawn as filled circles.
Image render_scan(const Scan& scan, const std::vector<RenderMarker>& markers,
                  const RenderSettings& settings = {});

void write_png(const Image& image, const std::filesystem::path& path);  // libpng

// A colour legend appended under the picture (the image grows by one 16-pixel row an entry):
// a swatch and its label each, in a small bitmap font (lower case, digits, + - . ( ) / : _).
struct LegendEntry {
  Rgb colour;
  std::string label;
};
void add_legend(Image& image, const std::vector<LegendEntry>& entries);

// Markers for the landmarks a manifest row has seen: red nose tip, green inner eye corners,
// blue for the others.
std::vector<RenderMarker> landmark_markers(const ManifestEntry& entry);

}  // namespace mpuface::synth
