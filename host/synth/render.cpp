// render_scan: orthographic shaded views of scans (Embree for meshes, splats for point sets).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "embree/embree_scene.hpp"
#include "mpuface/error.hpp"
#include "synth/render.hpp"

namespace mpuface::synth {

namespace {

constexpr std::array<std::uint8_t, 3> kBackground{236, 236, 240};
constexpr std::array<float, 3> kAlbedo{0.90f, 0.80f, 0.72f};  // unlit surfaces without colours
constexpr float kAmbient = 0.2f;
constexpr int kMaxSide = 16384;

// Maps scan x/y to pixel coordinates (pixel centres at +0.5).
struct View {
  double x0 = 0, y1 = 0, scale = 1;  // left edge, top edge, pixels per mm
  int width = 0, height = 0;
  Eigen::Vector2d project(const Eigen::Vector3f& p) const {
    return {(p.x() - x0) * scale, (y1 - p.y()) * scale};
  }
  Eigen::Vector2d unproject(double c, double r) const { return {x0 + c / scale, y1 - r / scale}; }
};

View make_view(const Scan& scan, const std::vector<RenderMarker>& markers, int width) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = -lo;
  for (const Eigen::Vector3f& p : scan.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const RenderMarker& m : markers) lo = lo.cwiseMin(m.position), hi = hi.cwiseMax(m.position);
  View view;
  view.width = width;
  if (!(lo.x() <= hi.x())) {  // nothing to show: a blank square
    view.height = width;
    return view;
  }
  const double extent = std::max({double(hi.x() - lo.x()), double(hi.y() - lo.y()), 1e-3});
  const double border = 0.04 * extent;
  const double w = hi.x() - lo.x() + 2 * border, h = hi.y() - lo.y() + 2 * border;
  view.scale = width / w;
  view.height = std::clamp(static_cast<int>(std::lround(h * view.scale)), 1, kMaxSide);
  view.x0 = lo.x() - border;
  view.y1 = hi.y() + border + 0.5 * (view.height / view.scale - h);
  return view;
}

void put(Image& image, int r, int c, const Eigen::Vector3f& rgb) {
  std::uint8_t* px = &image.rgb[(static_cast<std::size_t>(r) * image.width + c) * 3];
  for (int k = 0; k < 3; ++k) {
    px[k] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb[k], 0.0f, 1.0f) * 255.0f));
  }
}

Eigen::Vector3f albedo(const Scan& scan, std::uint32_t i, bool use_colors) {
  if (!use_colors) return {kAlbedo[0], kAlbedo[1], kAlbedo[2]};
  return Eigen::Vector3f(scan.colors[i][0], scan.colors[i][1], scan.colors[i][2]) / 255.0f;
}

float lambert(Eigen::Vector3f normal, const Eigen::Vector3f& light) {
  if (normal.z() < 0) normal = -normal;  // two-sided: face the viewer
  return kAmbient + (1.0f - kAmbient) * std::max(0.0f, normal.dot(light));
}

void render_mesh(const Scan& scan, const View& view, const Eigen::Vector3f& light, bool use_colors,
                 Image& image) {
  const EmbreeScene scene(scan.points, scan.triangles, "render_scan");
  float top = -std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& p : scan.points) top = std::max(top, p.z());
#pragma omp parallel
  {
    std::vector<Eigen::Vector3f> origins(view.width);
    const std::vector<Eigen::Vector3f> directions(view.width, Eigen::Vector3f(0, 0, -1));
    std::vector<RayHit> hits(view.width);
#pragma omp for schedule(dynamic, 4)
    for (int r = 0; r < view.height; ++r) {
      for (int c = 0; c < view.width; ++c) {
        const Eigen::Vector2d xy = view.unproject(c + 0.5, r + 0.5);
        origins[c] = Eigen::Vector3f(float(xy.x()), float(xy.y()), top + 10.0f);
      }
      scene.intersect(origins, directions, hits);
      for (int c = 0; c < view.width; ++c) {
        const RayHit& hit = hits[c];
        if (!hit.hit()) continue;
        const Triangle& t = scan.triangles[hit.triangle];
        const float w0 = 1.0f - hit.u - hit.v;
        Eigen::Vector3f normal;
        if (scan.has_normals()) {
          normal =
              w0 * scan.normals[t[0]] + hit.u * scan.normals[t[1]] + hit.v * scan.normals[t[2]];
        } else {
          normal =
              (scan.points[t[1]] - scan.points[t[0]]).cross(scan.points[t[2]] - scan.points[t[0]]);
        }
        if (normal.squaredNorm() > 0) normal.normalize();
        const Eigen::Vector3f colour = w0 * albedo(scan, t[0], use_colors) +
                                       hit.u * albedo(scan, t[1], use_colors) +
                                       hit.v * albedo(scan, t[2], use_colors);
        put(image, r, c, colour * lambert(normal, light));
      }
    }
  }
}

void render_points(const Scan& scan, const View& view, const Eigen::Vector3f& light,
                   bool use_colors, Image& image) {
  Eigen::Vector3f lo = scan.points.front(), hi = lo;
  for (const Eigen::Vector3f& p : scan.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double area = std::max(1e-6, double(hi.x() - lo.x()) * double(hi.y() - lo.y()));
  const double spacing = std::sqrt(area / static_cast<double>(scan.points.size()));
  const double radius = std::clamp(0.75 * spacing * view.scale, 1.0, 8.0);
  const float depth_range = std::max(1e-6f, hi.z() - lo.z());
  std::vector<float> zbuffer(static_cast<std::size_t>(view.width) * view.height,
                             -std::numeric_limits<float>::infinity());
  for (std::uint32_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const float shade = scan.has_normals() ? lambert(scan.normals[i], light)
                                           : 0.45f + 0.55f * (p.z() - lo.z()) / depth_range;
    const Eigen::Vector3f colour = albedo(scan, i, use_colors) * shade;
    const Eigen::Vector2d centre = view.project(p);
    const int r0 = std::max(0, static_cast<int>(std::floor(centre.y() - radius)));
    const int r1 = std::min(view.height - 1, static_cast<int>(std::ceil(centre.y() + radius)));
    const int c0 = std::max(0, static_cast<int>(std::floor(centre.x() - radius)));
    const int c1 = std::min(view.width - 1, static_cast<int>(std::ceil(centre.x() + radius)));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const double dx = c + 0.5 - centre.x(), dy = r + 0.5 - centre.y();
        float& z = zbuffer[static_cast<std::size_t>(r) * view.width + c];
        if (dx * dx + dy * dy > radius * radius || p.z() <= z) continue;
        z = p.z();
        put(image, r, c, colour);
      }
    }
  }
}

void draw_marker(const RenderMarker& marker, const View& view, float radius, Image& image) {
  const Eigen::Vector2d centre = view.project(marker.position);
  const double outer = radius + 1.5;
  const Eigen::Vector3f fill =
      Eigen::Vector3f(marker.color[0], marker.color[1], marker.color[2]) / 255.0f;
  const Eigen::Vector3f outline(0.1f, 0.1f, 0.1f);
  const int r0 = std::max(0, static_cast<int>(std::floor(centre.y() - outer)));
  const int r1 = std::min(view.height - 1, static_cast<int>(std::ceil(centre.y() + outer)));
  const int c0 = std::max(0, static_cast<int>(std::floor(centre.x() - outer)));
  const int c1 = std::min(view.width - 1, static_cast<int>(std::ceil(centre.x() + outer)));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const double d = std::hypot(c + 0.5 - centre.x(), r + 0.5 - centre.y());
      if (d <= radius) {
        put(image, r, c, fill);
      } else if (d <= outer) {
        put(image, r, c, outline);
      }
    }
  }
}

}  // namespace

Image render_scan(const Scan& scan, const std::vector<RenderMarker>& markers,
                  const RenderSettings& settings) {
  if (settings.width < 1 || settings.width > kMaxSide) {
    throw Error(ErrorKind::kUsage, "render_scan: width " + std::to_string(settings.width) +
                                       " is out of range 1.." + std::to_string(kMaxSide));
  }
  if ((scan.has_normals() && scan.normals.size() != scan.points.size()) ||
      (scan.has_colors() && scan.colors.size() != scan.points.size())) {
    throw Error(ErrorKind::kUsage, "render_scan: normals or colours disagree with the points");
  }
  const View view = make_view(scan, markers, settings.width);
  Image image;
  image.width = view.width;
  image.height = view.height;
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  for (std::size_t i = 0; i < image.rgb.size(); i += 3) {
    std::copy(kBackground.begin(), kBackground.end(), image.rgb.begin() + i);
  }
  const Eigen::Vector3f light = settings.light.squaredNorm() > 0
                                    ? Eigen::Vector3f(settings.light.normalized())
                                    : Eigen::Vector3f(0, 0, 1);
  const bool use_colors = settings.colour_by_vertex && scan.has_colors();
  if (!scan.triangles.empty()) {
    render_mesh(scan, view, light, use_colors, image);
  } else if (!scan.points.empty()) {
    render_points(scan, view, light, use_colors, image);
  }
  for (const RenderMarker& marker : markers) {
    draw_marker(marker, view, marker.radius_px > 0 ? marker.radius_px : settings.marker_radius_px,
                image);
  }
  return image;
}

std::vector<RenderMarker> landmark_markers(const ManifestEntry& entry) {
  std::vector<RenderMarker> out;
  for (const auto& [name, p] : entry.landmarks) {
    if (!p) continue;
    RenderMarker m{*p, {40, 90, 255}, name};
    if (name == "nose_tip") m.color = {255, 40, 40};
    if (name == "right_eye_inner" || name == "left_eye_inner") m.color = {40, 200, 60};
    out.push_back(m);
  }
  return out;
}

}  // namespace mpuface::synth
