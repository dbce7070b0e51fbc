// The landmark-free face search (host/face/nose_candidates.cpp, locate_face.cpp) on built-in
// captures of a face-only depth camera (face_acquisition_fixture.hpp) and of the kinect2 preset
// (the whole head), against the captures' true landmarks: nose candidates, the mean face's
// registration and its frame, the room behind the subject (depth filter, region cut), captures
// turned about the nose, non-faces, and determinism across runs and thread counts.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "face/locate_face.hpp"
#include "face/scan_quality.hpp"
#include "face_acquisition_fixture.hpp"

namespace mpuface {
namespace {

namespace acq = acquisition_test;

bool locate_mentions(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

double nearest_candidate_mm(const std::vector<NoseCandidatePoint>& c, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const NoseCandidatePoint& n : c)
    best = std::min(best, (n.position.cast<double>() - p).norm());
  return best;
}

// The frontal captures the tests below use: seed 3, face_camera_preset(), frontal1 (yaw, pitch and
// roll within +-5 deg). Measured: the nearest candidate 5.0 / 3.7 / 1.9 mm from the true tip
// (subject 2's first candidate is its chin), the located frame 4.7 / 0.5 / 3.1 deg from the
// true landmarks' frame and the tip 2.1 / 4.4 / 2.1 mm from its origin.
constexpr int kFrontalSubjects[] = {2, 4, 6};

TEST(FaceLocate, FrontalCaptureCandidatesAndFrame) {
  for (const int subject : kFrontalSubjects) {
    SCOPED_TRACE(subject);
    const synth::Capture& c = acq::depth_capture(subject, "frontal1");
    ASSERT_TRUE(c.entry.landmarks.at("nose_tip").has_value());
    const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
    const ScanQuality q = measure_scan(c.scan);
    const std::vector<NoseCandidatePoint> candidates = nose_tip_candidates(c.scan, q);
    ASSERT_FALSE(candidates.empty());
    const NoseSearchSettings ns;
    EXPECT_LE(candidates.size(), static_cast<std::size_t>(ns.max_candidates + 1) +
                                     ns.view_pitch_deg.size() * ns.max_pitched_candidates);
    for (std::size_t i = 1; i < candidates.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {  // non-maximum suppression
        EXPECT_GE((candidates[i].position - candidates[j].position).norm(), ns.suppression_mm);
      }
    }
    const double nearest = nearest_candidate_mm(candidates, tip);
    EXPECT_LT(nearest, 10.0);

    const FaceLocation loc = locate_face(c.scan, q);
    ASSERT_TRUE(loc.found) << loc.reason;
    const double tip_mm = (loc.to_canonical * tip).norm();
    const double deg = acq::angle_between(loc.to_canonical, acq::truth_frame(c));
    std::printf(
        "[ locate   ] subject %d: %zu candidates, nearest %.1f mm; inliers %.3f, tip %.2f "
        "mm from the origin, frame %.2f deg from the truth\n",
        subject, candidates.size(), nearest, loc.inlier_fraction, tip_mm, deg);
    EXPECT_LT(tip_mm, 6.0);
    EXPECT_LT(deg, 8.0);
    const double need = LocateFaceSettings{}.min_inlier_fraction;
    EXPECT_GE(loc.inlier_fraction, need);
    EXPECT_LE(loc.inlier_fraction, 1.0);
    EXPECT_GE(loc.confidence, 0.0);
    EXPECT_LE(loc.confidence, 1.0);
    EXPECT_NEAR(loc.confidence, std::clamp((loc.inlier_fraction - need) / (1.0 - need), 0.0, 1.0),
                1e-12);
    EXPECT_EQ(loc.candidates, static_cast<int>(candidates.size()));
    EXPECT_TRUE(locate_mentions(loc.reason, "face located: ")) << loc.reason;
    // The frame is rigid, upright and faces the sensor.
    const Eigen::Matrix3d r = loc.to_canonical.linear();
    EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    const Eigen::Matrix3d back = r.transpose();  // canonical axes in scan space
    EXPECT_GT(back.col(1).y(), 0.9);
    EXPECT_GT(back.col(2).z(), 0.9);
    // A face-only capture loses nothing to the region cut.
    EXPECT_EQ(cut_face_region(c.scan, loc, {}).points.size(), c.scan.points.size());
  }
}

// Subject 2 in front of a wall 400 mm behind its nose (with a knob on it that passes every
// nose test but the depth filter) and above a box for its shoulders.
TEST(FaceLocate, RoomAndShouldersAreDroppedAndTheFaceKept) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1");
  const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
  const acq::Room room = acq::in_a_room(c.scan, tip);
  ASSERT_GT(room.wall_points, 20000u);
  ASSERT_GT(room.box_points, 20000u);
  ASSERT_GT(room.knob_points, 100u);
  const ScanQuality q = measure_scan(room.scan);

  // Without the depth filter the knob is a candidate ...
  NoseSearchSettings unfiltered;
  unfiltered.max_behind_front_mm = std::numeric_limits<float>::infinity();
  unfiltered.max_candidates = 10;
  const std::vector<NoseCandidatePoint> all = nose_tip_candidates(room.scan, q, unfiltered);
  EXPECT_LT(nearest_candidate_mm(all, room.knob_top), 10.0);
  // ... with it, nothing further than 150 mm behind the front (the face) is.
  const std::vector<NoseCandidatePoint> kept = nose_tip_candidates(room.scan, q);
  ASSERT_FALSE(kept.empty());
  EXPECT_GT(nearest_candidate_mm(kept, room.knob_top), 300.0);
  for (const NoseCandidatePoint& k : kept) EXPECT_GT(k.position.z(), tip.z() - 150.0);
  EXPECT_LT(nearest_candidate_mm(kept, tip), 10.0);

  const FaceLocation alone = locate_face(c.scan, measure_scan(c.scan));
  const FaceLocation loc = locate_face(room.scan, q);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_LT((loc.to_canonical * tip).norm(), 6.0);
  EXPECT_LT(acq::angle_between(loc.to_canonical, alone.to_canonical), 2.0);

  // The region: every face point, none of the wall, the knob or the box; the face's triangles
  // (which come first) survive as they were.
  const Scan cut = cut_face_region(room.scan, loc, {});
  std::printf(
      "[ locate   ] room: %zu points (face %zu, wall %zu, box %zu, knob %zu), region %zu, "
      "%zu candidates unfiltered, %zu kept\n",
      room.scan.points.size(), room.face_points, room.wall_points, room.box_points,
      room.knob_points, cut.points.size(), all.size(), kept.size());
  EXPECT_EQ(cut.points.size(), room.face_points);
  EXPECT_TRUE(cut.points == c.scan.points);
  EXPECT_TRUE(cut.triangles == c.scan.triangles);
  EXPECT_EQ(cut.normals.size(), cut.points.size());
}

// A capture turned about its true nose tip by one of `turns`, located; the expected frame is
// the un-turned capture's located frame composed with the inverse turn, and the true
// landmarks' frame turned.
struct TurnedLocation {
  double deg_vs_frontal = 0, deg_vs_truth = 0, tip_mm = 0;
  FaceLocation loc;
};

TurnedLocation locate_turned(int subject, float yaw, float pitch) {
  const synth::Capture& c = acq::depth_capture(subject, "frontal1");
  const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
  const FaceLocation frontal = locate_face(c.scan, measure_scan(c.scan));
  EXPECT_TRUE(frontal.found) << frontal.reason;
  const Eigen::Isometry3d turn =
      acq::turn_about(synth::head_rotation(yaw, pitch, 0.0f).cast<double>(), tip);
  const Scan turned = acq::moved(c.scan, turn);
  TurnedLocation t;
  t.loc = locate_face(turned, measure_scan(turned));
  t.deg_vs_frontal = acq::angle_between(t.loc.to_canonical, frontal.to_canonical * turn.inverse());
  t.deg_vs_truth = acq::angle_between(t.loc.to_canonical, acq::truth_frame(c) * turn.inverse());
  t.tip_mm = (t.loc.to_canonical * (turn * tip)).norm();
  std::printf(
      "[ locate   ] subject %d yaw %+.0f pitch %+.0f: found %d, inliers %.3f, %.2f deg from "
      "the turned frontal frame, %.2f from the turned truth, tip %.2f mm\n",
      subject, yaw, pitch, t.loc.found, t.loc.inlier_fraction, t.deg_vs_frontal, t.deg_vs_truth,
      t.tip_mm);
  return t;
}

constexpr std::pair<float, float> kTurns[] = {{25, -35}, {-25, 35}, {25, 35}, {-25, -35}};

// Subject 4: measured within 0.35 deg of the turned frontal frame, 0.5 deg of the turned
// truth, the tip 4.3-4.5 mm from the origin, for all four turns.
TEST(FaceLocate, TurnedCapturesAreFoundInTheTurnedFrame) {
  for (const auto& [yaw, pitch] : kTurns) {
    SCOPED_TRACE(::testing::Message() << "yaw " << yaw << " pitch " << pitch);
    const TurnedLocation t = locate_turned(4, yaw, pitch);
    ASSERT_TRUE(t.loc.found) << t.loc.reason;
    EXPECT_LT(t.deg_vs_frontal, 10.0);
    EXPECT_LT(t.deg_vs_truth, 10.0);
    EXPECT_LT(t.tip_mm, 6.0);
  }
}

// Yaw +25, pitch -35 (looking down and to its left) for subjects 2 and 6: looking down brings
// the brow forward of the nose tip, and along the view direction no nose candidate lies near
// the tip (nearest 38.0 and 80.5 mm). At dd9d741 the multi-start ICP settled on the face shifted
// along itself (0.87 / 0.84 of the mean face within 4 mm) and reported it found, the true tip
// 44.1 / 57.4 mm from the origin; later the nose test refused it. The candidates sought along
// pitched directions hold the tip: measured found, 0.30 / 0.26 deg from the turned frontal
// frame, the tip 2.2 / 2.1 mm from the origin.
TEST(FaceLocate, TurnedDownAndLeftIsFoundInTheRightPlace) {
  for (const int subject : {2, 6}) {
    SCOPED_TRACE(subject);
    const TurnedLocation t = locate_turned(subject, 25.0f, -35.0f);
    ASSERT_TRUE(t.loc.found) << t.loc.reason;
    EXPECT_LT(t.tip_mm, 6.0);
    EXPECT_LT(t.deg_vs_frontal, 10.0);
  }
}

// The kinect2 preset: the whole head scene (hair, ears, neck, shoulders, a chair or a wall) in
// the capture tool's window, points only, depth in 4 mm steps. Measured for subjects 2 / 4 / 6:
// the tip 2.6 / 4.4 / 2.5 mm from the origin, the frame 4.3 / 0.1 / 3.0 deg from the truth, the
// region 55 / 58 / 66 % of the capture.
TEST(FaceLocate, Kinect2HeadCapturesAreLocatedAndCut) {
  for (const int subject : kFrontalSubjects) {
    SCOPED_TRACE(subject);
    const synth::Capture& c = acq::depth_capture(subject, "frontal1", "kinect2");
    ASSERT_FALSE(c.scan.has_normals());
    const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
    const ScanQuality q = measure_scan(c.scan);
    EXPECT_NEAR(q.depth_step_mm, 4.0, 1e-6);
    // The nose is near the top of the head, the shoulders are far below it: candidates there
    // come last.
    int body = 0;
    for (const NoseCandidatePoint& k : nose_tip_candidates(c.scan, q)) {
      if ((k.position.cast<double>() - tip).norm() < 10.0) {
        EXPECT_FALSE(k.far_below_top);
      }
      if (k.position.y() < tip.y() - 200.0) {
        EXPECT_TRUE(k.far_below_top) << k.position.transpose();
        ++body;
      }
    }
    const FaceLocation loc = locate_face(c.scan, q);
    ASSERT_TRUE(loc.found) << loc.reason;
    EXPECT_LT((loc.to_canonical * tip).norm(), 6.0);
    EXPECT_LT(acq::angle_between(loc.to_canonical, acq::truth_frame(c)), 8.0);
    const Scan cut = cut_face_region(c.scan, loc, {});
    std::printf("[ locate   ] kinect2 subject %d: %d candidates on the body\n", subject, body);
    std::printf("[ locate   ] kinect2 subject %d: tip %.2f mm, %.2f deg, region %zu of %zu\n",
                subject, (loc.to_canonical * tip).norm(),
                acq::angle_between(loc.to_canonical, acq::truth_frame(c)), cut.points.size(),
                c.scan.points.size());
    // The head's back, the neck, the shoulders and the background go ...
    EXPECT_LT(cut.points.size(), 0.8 * c.scan.points.size());
    // ... the face stays: every point within 60 mm of the tip, every landmark seen.
    std::size_t near_raw = 0, near_cut = 0;
    for (const Eigen::Vector3f& p : c.scan.points) near_raw += (p.cast<double>() - tip).norm() < 60;
    for (const Eigen::Vector3f& p : cut.points) near_cut += (p.cast<double>() - tip).norm() < 60;
    EXPECT_EQ(near_cut, near_raw);
    for (const char* name : synth::kLandmarkNames) {
      if (!c.entry.landmarks.at(name)) continue;
      Scan one;
      one.points.push_back(acq::truth(c, name).cast<float>());
      EXPECT_EQ(cut_face_region(one, loc, {}).points.size(), 1u) << name;
    }
  }
}

// Whole heads (ears, neck, shoulders) looking down and up by 35-40 deg (gavabdb-head abajo,
// arriba): looking down, the nose ridge is nearer the sensor than the tip, and only the
// candidates sought along pitched directions come near it. Measured: the nearest candidate
// 1.8-5.2 mm from the tip (21.0 mm for subject 4 looking down, within the registration's
// reach), the tip 1.9-4.5 mm from the origin, the frame 0.2-4.9 deg from the truth.
TEST(FaceLocate, WholeHeadsPitchedDownAndUpAreLocated) {
  for (const char* category : {"abajo", "arriba"}) {
    for (const int subject : kFrontalSubjects) {
      SCOPED_TRACE(::testing::Message() << category << " subject " << subject);
      const synth::Capture& c = acq::depth_capture(subject, category, "gavabdb-head");
      const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
      const ScanQuality q = measure_scan(c.scan);
      const std::vector<NoseCandidatePoint> candidates = nose_tip_candidates(c.scan, q);
      const double nearest = nearest_candidate_mm(candidates, tip);
      const FaceLocation loc = locate_face(c.scan, q);
      const double tip_mm = (loc.to_canonical * tip).norm();
      const double deg = acq::angle_between(loc.to_canonical, acq::truth_frame(c));
      std::printf(
          "[ locate   ] gavabdb-head %s subject %d: %zu candidates, nearest %.1f mm; found %d, "
          "inliers %.3f, tip %.2f mm, frame %.2f deg from the truth\n",
          category, subject, candidates.size(), nearest, loc.found, loc.inlier_fraction, tip_mm,
          deg);
      EXPECT_LT(nearest, 25.0);
      ASSERT_TRUE(loc.found) << loc.reason;
      EXPECT_LT(tip_mm, 6.0);
      EXPECT_LT(deg, 8.0);
    }
  }
}

// Two copies of one face capture, one 300 mm below the other (a stand-in for a shoulder that
// passes the nose tests, as sfm3448 heads' shoulders did on depth-camera captures: 295-345 mm
// below the top of the head). The lower copy's candidates lie far below the top of the surface
// and come last; the upper face is the one located, though both fit the mean face alike.
TEST(FaceLocate, OfTwoFacesOneAboveTheOtherTheUpperIsLocated) {
  const synth::Capture& c = acq::depth_capture(4, "frontal1");
  const Eigen::Vector3d tip = acq::truth(c, "nose_tip");
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.translation() = Eigen::Vector3d(0.0, -300.0, 0.0);
  const Scan lower = acq::moved(c.scan, down);
  Scan two;
  two.points = c.scan.points;
  two.points.insert(two.points.end(), lower.points.begin(), lower.points.end());
  if (c.scan.has_normals()) {
    two.normals = c.scan.normals;
    two.normals.insert(two.normals.end(), lower.normals.begin(), lower.normals.end());
  }
  const ScanQuality q = measure_scan(two);
  const std::vector<NoseCandidatePoint> candidates = nose_tip_candidates(two, q);
  const Eigen::Vector3d lower_tip = down * tip;
  EXPECT_LT(nearest_candidate_mm(candidates, tip), 10.0);
  EXPECT_LT(nearest_candidate_mm(candidates, lower_tip), 10.0);
  for (const NoseCandidatePoint& k : candidates) {
    EXPECT_EQ(k.far_below_top, k.position.y() < tip.y() - 150.0) << k.position.transpose();
  }
  const FaceLocation loc = locate_face(two, q);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_LT((loc.to_canonical * tip).norm(), 6.0);
}

// Nothing to register: no candidate at all, or a sphere too flat for the mean face (r 150 mm:
// measured 0.42 of the mean face within 4 mm, below min_inlier_fraction).
TEST(FaceLocate, EmptyScanAndLargeSphereAreNotFound) {
  const FaceLocation empty = locate_face(Scan{}, ScanQuality{});
  EXPECT_FALSE(empty.found);
  EXPECT_EQ(empty.candidates, 0);
  EXPECT_EQ(empty.reason, "nothing stands out like a nose tip");
  EXPECT_TRUE(nose_tip_candidates(Scan{}, ScanQuality{}).empty());

  const Scan ball = acq::front_half_sphere(150.0f);
  const FaceLocation loc = locate_face(ball, measure_scan(ball));
  const double need = LocateFaceSettings{}.min_inlier_fraction;
  char need_text[32];
  std::snprintf(need_text, sizeof need_text, "(need %.2f)", need);
  EXPECT_FALSE(loc.found);
  EXPECT_TRUE(locate_mentions(loc.reason, "no face-like surface: ")) << loc.reason;
  EXPECT_TRUE(locate_mentions(loc.reason, need_text)) << loc.reason;
  EXPECT_LT(loc.inlier_fraction, need);
  EXPECT_EQ(loc.confidence, 0.0);
  EXPECT_TRUE(loc.to_canonical.matrix() == Eigen::Matrix4d::Identity());
}

// No nose, no face. At dd9d741 the share of the mean face within 4 mm was the only test, at
// 0.45: the flat plate was found (0.546, its single candidate the corner (-100, -100, 0), which
// the "nearest point" rule adds where every point is equally near), so were spheres r 40 / 60 /
// 80 (0.496 / 0.457 / 0.514). Fixed on main by 4402b2f (0.7, and the located tip must stand out
// of its ring).
TEST(FaceLocate, FlatPlateAndSpheresAreNoFace) {
  const Scan plate = acq::flat_plate();
  const FaceLocation p = locate_face(plate, measure_scan(plate));
  EXPECT_FALSE(p.found) << "inliers " << p.inlier_fraction << ": " << p.reason;
  EXPECT_TRUE(locate_mentions(p.reason, "no face-like surface: ")) << p.reason;
  for (const float r : {40.0f, 60.0f, 80.0f}) {
    SCOPED_TRACE(r);
    const Scan ball = acq::front_half_sphere(r);
    const FaceLocation s = locate_face(ball, measure_scan(ball));
    EXPECT_FALSE(s.found) << "inliers " << s.inlier_fraction << ": " << s.reason;
    EXPECT_TRUE(locate_mentions(s.reason, "no face-like surface: ")) << s.reason;
    EXPECT_EQ(s.confidence, 0.0);
  }
}

// The same input gives bit-identical results, whatever the OpenMP thread count (the trials
// run in parallel, each on one thread, in a fixed order).
TEST(FaceLocate, BitIdenticalAcrossRunsAndThreadCounts) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1");
  const Scan points = acq::points_only(c.scan, 4.0f);  // the depth-camera case
  const ScanQuality q = measure_scan(points);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  const FaceLocation a = locate_face(points, q);
  const FaceLocation b = locate_face(points, q);
  omp_set_num_threads(1);
  const FaceLocation one = locate_face(points, q);
  const std::vector<NoseCandidatePoint> c1 = nose_tip_candidates(points, q);
  omp_set_num_threads(2);
  const std::vector<NoseCandidatePoint> c2 = nose_tip_candidates(points, q);
  omp_set_num_threads(threads);
  ASSERT_TRUE(a.found) << a.reason;
  EXPECT_TRUE(a.to_canonical.matrix() == b.to_canonical.matrix());
  EXPECT_TRUE(a.to_canonical.matrix() == one.to_canonical.matrix());
  EXPECT_EQ(a.inlier_fraction, one.inlier_fraction);
  EXPECT_EQ(a.rms_mm, one.rms_mm);
  EXPECT_EQ(a.reason, one.reason);
  ASSERT_EQ(c1.size(), c2.size());
  for (std::size_t i = 0; i < c1.size(); ++i) {
    EXPECT_TRUE(c1[i].position == c2[i].position);
    EXPECT_EQ(c1[i].protrusion_mm, c2[i].protrusion_mm);
  }
}

}  // namespace
}  // namespace mpuface
