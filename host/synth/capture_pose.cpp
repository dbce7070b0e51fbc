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
  // The extra categories after the nine, so that adding them changed no other capture.
  const auto* it = std::find(std::begin(kCategories), std::end(kCategories), category);
  if (it != std::end(kCategories)) return static_cast<std::uint64_t>(it - std::begin(kCategories));
  const auto* extra = std::find(std::begin(kExtraCategories), std::end(kExtraCategories), category);
  if (extra != std::end(kExtraCategories)) {
    return std::size(kCategories) +
           static_cast<std::uint64_t>(extra - std::begin(kExtraCategories));
  }
  if (const std::optional<int> yaw = sweep_yaw_deg(category)) {
    return 1000 + static_cast<std::uint64_t>(*yaw + 90);  // past every named category
  }
  throw Error(ErrorKind::kUsage, "unknown category " + category);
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
  } else if (category == "izquierda" || category == "derecha" || category == "izquierda45" ||
             category == "derecha45" || sweep_yaw_deg(category)) {
    // Turned heads: the profiles, 45 degrees and the sweep (its yaw exact, the others jittered).
    const std::optional<int> sweep = sweep_yaw_deg(category);
    const float side = category.rfind("izquierda", 0) == 0 ? -1.0f : 1.0f;
    const float nominal = category == "izquierda45" || category == "derecha45" ? 45.0f : 90.0f;
    pose.yaw = sweep ? static_cast<float>(*sweep) : side * nominal + jitter(p.pose_spread_deg);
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
