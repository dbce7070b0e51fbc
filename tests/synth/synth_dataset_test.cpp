// Synthetic datasets: pose convention, landmarks on the scanned surface, determinism, layout.
#include <omp.h>

#include <fstream>
#include <map>
#include <sstream>

#include "mpuface/scan_io.hpp"
#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

const FaceModel& builtin() {
  static const FaceModel model = subdivide(builtin_face_model());
  return model;
}

Preset still_clean() {
  Preset p = make_preset("clean");
  p.frontal_jitter_deg = 0;
  p.pose_spread_deg = 0;
  return p;
}

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
float point_triangle_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                              const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const float denom = 1.0f / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

float distance_to_mesh(const Scan& scan, const Eigen::Vector3f& p) {
  float best = 1e30f;
  for (const Triangle& t : scan.triangles) {
    best = std::min(
        best, point_triangle_distance(p, scan.points[t[0]], scan.points[t[1]], scan.points[t[2]]));
  }
  return best;
}

TEST(SynthPose, ConventionMovesTheNoseAsDocumented) {
  const Eigen::Vector3f nose(0, 0, 1);
  EXPECT_GT((head_rotation(0, 35, 0) * nose).y(), 0.5f);           // looking up lifts the nose
  EXPECT_LT((head_rotation(0, -35, 0) * nose).y(), -0.5f);         // looking down
  EXPECT_NEAR((head_rotation(90, 0, 0) * nose).x(), 1.0f, 1e-6f);  // yaw > 0: towards +x
  EXPECT_NEAR((head_rotation(-90, 0, 0) * Eigen::Vector3f(1, 0, 0)).z(), 1.0f, 1e-6f);
}

TEST(SynthPose, KnownRotationPutsTheLandmarksWhereItSays) {
  const Preset preset = still_clean();
  const Capture frontal = capture_scan(builtin(), preset, 5, 3, "frontal1");
  const Capture up = capture_scan(builtin(), preset, 5, 3, "arriba");
  EXPECT_FLOAT_EQ(up.entry.pitch_deg, 35.0f);
  const Eigen::Matrix3f r = head_rotation(0, 35, 0);
  const Eigen::Vector3f pivot(0, frontal.entry.landmarks.at("chin")->y() - 20.0f,
                              frontal.entry.landmarks.at("nose_tip")->z() - 100.0f);
  const Eigen::Vector3f expect = r * (*frontal.entry.landmarks.at("nose_tip") - pivot) + pivot;
  ASSERT_TRUE(up.entry.landmarks.at("nose_tip").has_value());
  EXPECT_LT((*up.entry.landmarks.at("nose_tip") - expect).norm(), 1e-3f);
}

TEST(SynthCapture, LandmarksLieOnTheScannedSurface) {
  const Preset preset = still_clean();
  for (const char* category : {"frontal1", "sonrisa", "abajo"}) {
    const Capture c = capture_scan(builtin(), preset, 11, 2, category);
    int seen = 0;
    for (const auto& [name, p] : c.entry.landmarks) {
      if (!p) continue;
      ++seen;
      EXPECT_LT(distance_to_mesh(c.scan, *p), 0.5f) << category << " " << name;
    }
    EXPECT_GE(seen, 9) << category;
    EXPECT_TRUE(c.entry.landmarks.at("nose_tip").has_value()) << category;
  }
}

TEST(SynthCapture, ProfilesHideTheFarEye) {
  const Capture left = capture_scan(builtin(), still_clean(), 1, 1, "izquierda");
  EXPECT_FALSE(left.entry.landmarks.at("right_eye_outer").has_value());
  const Capture right = capture_scan(builtin(), still_clean(), 1, 1, "derecha");
  EXPECT_FALSE(right.entry.landmarks.at("left_eye_outer").has_value());
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SynthDataset, LayoutManifestAndDeterminism) {
  const auto dir = mpuface::testing::temp_dir("");
  SynthSettings s;
  s.subjects = 2;
  s.seed = 42;
  s.format = "wrl";
  s.out = dir / "a";
  const SynthReport a = generate_dataset(s);
  EXPECT_EQ(a.scans, 18u);
  ASSERT_EQ(a.manifest.entries.size(), 18u);
  EXPECT_EQ(a.manifest.entries[0].path, "cara1_frontal1.wrl");
  EXPECT_EQ(a.manifest.entries[0].role, "gallery");
  EXPECT_EQ(a.manifest.entries[1].role, "probe");
  EXPECT_EQ(a.manifest.entries[17].path, "cara2_derecha.wrl");
  const Manifest back = read_manifest(dir / "a" / "manifest.csv");
  EXPECT_EQ(back.entries.size(), 18u);
  EXPECT_GT(read_scan(dir / "a" / "cara2_sonrisa.wrl").points.size(), 5000u);

  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  s.out = dir / "b";
  generate_dataset(s);
  omp_set_num_threads(threads);
  for (const auto& entry : std::filesystem::directory_iterator(dir / "a")) {
    const auto name = entry.path().filename();
    EXPECT_EQ(slurp(entry.path()), slurp(dir / "b" / name)) << name;
  }
  s.seed = 43;
  s.out = dir / "c";
  generate_dataset(s);
  EXPECT_NE(slurp(dir / "a" / "cara1_frontal1.wrl"), slurp(dir / "c" / "cara1_frontal1.wrl"));
}

TEST(SynthDataset, BadSettingsAreRefused) {
  SynthSettings s;
  s.out = mpuface::testing::temp_dir("");
  s.subjects = 0;
  mpuface::testing::expect_error([&] { generate_dataset(s); }, ErrorKind::kUsage, "--subjects");
  s.subjects = 1;
  s.categories = {"sideways"};
  mpuface::testing::expect_error([&] { generate_dataset(s); }, ErrorKind::kUsage,
                                 "unknown category 'sideways'");
  s.categories = {};
  s.preset = "laser";
  mpuface::testing::expect_error([&] { generate_dataset(s); }, ErrorKind::kUsage,
                                 "unknown preset 'laser'");
}

// The captures asked for by name beyond GavabDB's nine: 45 degrees to either side and a yaw
// sweep; their poses are the named yaws, the nine captures are what they were without them.
TEST(SynthDataset, TurnedCapturesAndYawSweeps) {
  EXPECT_EQ(sweep_yaw_deg("yaw-60"), -60);
  EXPECT_EQ(sweep_yaw_deg("yaw0"), 0);
  EXPECT_EQ(sweep_yaw_deg("yaw90"), 90);
  for (const char* bad : {"yaw", "yaw-", "yaw91", "yaw-91", "yaw045", "yaw-0", "yaw1.5", "yawx",
                          "yaw 5", "frontal1"}) {
    EXPECT_FALSE(sweep_yaw_deg(bad).has_value()) << bad;
  }
  EXPECT_TRUE(known_category("izquierda45"));
  EXPECT_TRUE(known_category("yaw-15"));
  EXPECT_FALSE(known_category("yaw100"));
  const auto dir = mpuface::testing::temp_dir("");
  SynthSettings s;
  s.subjects = 1;
  s.seed = 5;
  s.categories = {"frontal1", "izquierda45", "derecha45", "yaw-30", "yaw60"};
  s.out = dir / "turned";
  generate_dataset(s);
  const Manifest m = read_manifest(dir / "turned" / "manifest.csv");
  ASSERT_EQ(m.entries.size(), 5u);
  const std::map<std::string, float> want = {
      {"izquierda45", -45.0f}, {"derecha45", 45.0f}, {"yaw-30", -30.0f}, {"yaw60", 60.0f}};
  const float spread = make_preset(s.preset).pose_spread_deg;
  for (const ManifestEntry& e : m.entries) {
    if (e.category == "frontal1") continue;
    EXPECT_NEAR(e.yaw_deg, want.at(e.category), spread + 0.01f) << e.category;
  }
  s.categories = {"frontal1"};
  s.out = dir / "alone";
  generate_dataset(s);
  EXPECT_EQ(slurp(dir / "turned" / "cara1_frontal1.wrl"),
            slurp(dir / "alone" / "cara1_frontal1.wrl"));
}

TEST(SynthDataset, Sfm3448WhenPresent) {
  const std::filesystem::path model = mpuface::testing::sfm3448_dir();
  if (!std::filesystem::exists(model / "model.json")) {
    GTEST_SKIP() << "sfm3448 not found at " << model << "; skipping";
  }
  SynthSettings s;
  s.model = model.string();
  s.subjects = 1;
  s.format = "ply";
  s.categories = {"frontal1", "risa"};
  s.out = mpuface::testing::temp_dir("");
  const SynthReport r = generate_dataset(s);
  ASSERT_EQ(r.scans, 2u);
  EXPECT_GT(r.min_points, 10000u);
  EXPECT_GT(r.manifest.entries[1].expression.at("happiness"), 0.5f);
  EXPECT_TRUE(r.manifest.entries[0].landmarks.at("nose_tip").has_value());
}

}  // namespace
}  // namespace mpuface::synth
