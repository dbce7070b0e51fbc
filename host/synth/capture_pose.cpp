// What a capture's category asks for: the expression weights and the head pose.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "mpuface/error.hpp"
#include "synth/capture_detail.hpp"

namespace mpuface::synth::detail {

namespace {

// Expression roles by name, for fmm-1 models (sfm3448: happiness, surprise, ...) and the
// built-in one (smile, open_mouth, laugh, gestures).
struct ExpressionRoles {
  int smile = -1, open = -1, laugh = -1;
  std::vector<int> gestures;
};

ExpressionRoles expression_roles(const FaceModel& model) {
  ExpressionRoles r;
  r.smile = model.expression_index("smile");
  if (r.smile < 0) r.smile = model.expression_index("happiness");
  r.open = model.expression_index("open_mouth");
  if (r.open < 0) r.open = model.expression_index("surprise");
  r.laugh = model.expression_index("laugh");
  for (int e = 0; e < static_cast<int>(model.expression_count()); ++e) {
    if (e != r.smile && e != r.open && e != r.laugh) r.gestures.push_back(e);
  }
  if (r.gestures.empty() && r.open >= 0) r.gestures.push_back(r.open);
  return r;
}

}  // namespace

std::uint64_t category_key(const std::string& category) {
  const auto* it = std::find(std::begin(kCategories), std::end(kCategories), category);
  if (it == std::end(kCategories)) throw Error(ErrorKind::kUsage, "unknown category " + category);
  return static_cast<std::uint64_t>(it - std::begin(kCategories));
}

std::vector<float> expression_weights(const FaceModel& model, const std::string& category,
                                      float strength, Rng& rng) {
  std::vector<float> w(model.expression_count(), 0.0f);
  const ExpressionRoles roles = expression_roles(model);
  const auto set = [&](int e, double lo, double hi) {
    if (e >= 0) w[static_cast<std::size_t>(e)] = static_cast<float>(rng.uniform(lo, hi));
  };
  if (category == "sonrisa") {
    set(roles.smile, 0.7, 1.0);
  } else if (category == "risa") {
    if (roles.laugh >= 0) {
      set(roles.laugh, 0.8, 1.0);
    } else {
      set(roles.smile, 0.8, 1.0);
      set(roles.open, 0.5, 0.8);
    }
  } else if (category == "gesto" && !roles.gestures.empty()) {
    const std::size_t n = roles.gestures.size();
    const std::size_t first = static_cast<std::size_t>(rng.next() % n);
    set(roles.gestures[first], 0.8, 1.0);
    if (n > 1) set(roles.gestures[(first + 1 + rng.next() % (n - 1)) % n], 0.0, 0.4);
  }
  for (float& v : w) v *= strength;
  return w;
}

float category_strength(const Preset& p, const std::string& category) {
  if (category == "sonrisa") return p.smile_strength;
  if (category == "risa") return p.laugh_strength;
  if (category == "gesto") return p.gesture_strength;
  return 1.0f;
}

Pose category_pose(const Preset& p, const std::string& category, Rng& rng) {
  const auto jitter = [&](float range) { return static_cast<float>(rng.uniform(-range, range)); };
  Pose pose;
  if (category == "arriba" || category == "abajo") {
    const float up = p.up_deg > 0 ? p.up_deg : p.updown_deg;
    pose.pitch = (category == "arriba" ? up : -p.updown_deg) + jitter(p.pose_spread_deg);
    pose.yaw = jitter(p.pose_spread_deg);
    pose.roll = jitter(p.pose_spread_deg);
  } else if (category == "izquierda" || category == "derecha") {
    pose.yaw = (category == "izquierda" ? -90.0f : 90.0f) + jitter(p.pose_spread_deg);
    pose.pitch = jitter(p.pose_spread_deg);
    pose.roll = jitter(p.pose_spread_deg);
  } else {
    // frontal1 (the gallery) near-frontal; frontal2 and the expressions in the presets' wider
    // probe ranges where they give one.
    float range = p.frontal_jitter_deg;
    if (category == "frontal2" && p.frontal2_deg > 0) range = p.frontal2_deg;
    if ((category == "sonrisa" || category == "risa" || category == "gesto") &&
        p.expression_pose_deg > 0)
      range = p.expression_pose_deg;
    pose.yaw = jitter(range);
    pose.pitch = jitter(range);
    pose.roll = jitter(p.frontal_jitter_deg);
  }
  return pose;
}

bool landmark_visible(const RangeImage& image, const std::vector<float>& depth_along_ray,
                      const Eigen::Vector3f& p, float lateral, float depth) {
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!image.valid[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3f& o = image.origin[static_cast<std::size_t>(i)];
    const Eigen::Vector3f& d = image.direction[static_cast<std::size_t>(i)];
    const float t = (p - o).dot(d);
    if ((p - o - t * d).squaredNorm() > lateral * lateral) continue;
    if (std::fabs(depth_along_ray[static_cast<std::size_t>(i)] - t) <= depth) return true;
  }
  return false;
}

}  // namespace mpuface::synth::detail
