// Other frames where the face search may have chosen wrong (FaceLocation::alternatives,
// PreparedFace::alternatives, PreparedProbe::frames) on acquisition_test::two_faces(): two
// faces side by side, the second noisier (it fits the mean face less well, so the search takes
// it second) and with a nose pushed 8 mm further out (it stands out more). Checked: the other place
// is offered, in a frame whose origin is its nose, and the probe carries it as a second frame; one
// face alone offers none.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "face/locate_face.hpp"
#include "face/probe.hpp"
#include "face/scan_quality.hpp"
#include "face_acquisition_fixture.hpp"

namespace mpuface {
namespace {

namespace acq = acquisition_test;
using acq::two_faces;
using acq::TwoFaces;

TEST(FaceAlternatives, TheOtherFaceWhoseNoseStandsOutMoreIsOffered) {
  const TwoFaces t = two_faces();
  const ScanQuality q = measure_scan(t.scan);
  const FaceLocation loc = locate_face(t.scan, q);
  ASSERT_TRUE(loc.found) << loc.reason;
  // The search's order puts the face that fits the mean face better first.
  EXPECT_LT((loc.to_canonical * t.tip).norm(), 8.0) << loc.reason;
  ASSERT_EQ(loc.alternatives.size(), 1u);
  EXPECT_LT((loc.alternatives[0] * t.other_tip).norm(), 12.0);

  LocateFaceSettings none;
  none.max_alternatives = 0;
  const FaceLocation without = locate_face(t.scan, q, none);
  ASSERT_TRUE(without.found);
  EXPECT_TRUE(without.alternatives.empty());
  EXPECT_TRUE(without.to_canonical.matrix() == loc.to_canonical.matrix());
}

TEST(FaceAlternatives, OneFaceAloneOffersNone) {
  const synth::Capture& c = acq::depth_capture(4, "frontal1");
  const Scan points = acq::points_only(c.scan, 4.0f);
  const FaceLocation loc = locate_face(points, measure_scan(points));
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_TRUE(loc.alternatives.empty());
  const PreparedProbe p = prepare_probe(points, "one face");
  // No other place: at most the runner-up of the frame choice, on the same face.
  for (const FrameAlternative& a : p.alternatives) {
    EXPECT_EQ(a.origin, "runner-up");
    EXPECT_LT((a.to_canonical * p.to_canonical.inverse()).translation().norm(), 60.0);
  }
}

TEST(FaceAlternatives, TheProbeCarriesTheOtherPlaceAsASecondFrame) {
  const TwoFaces t = two_faces();
  const PreparedProbe p = prepare_probe(t.scan, "two faces");
  const auto place =
      std::find_if(p.alternatives.begin(), p.alternatives.end(),
                   [](const FrameAlternative& a) { return a.origin == "another place"; });
  ASSERT_NE(place, p.alternatives.end()) << p.alternatives.size() << " alternatives";
  // Refined against the mean face: its origin is the pushed nose (within the anchor radius).
  EXPECT_LT((place->to_canonical * t.other_tip).norm(), 12.0);
  EXPECT_GT((place->to_canonical * t.tip).norm(), 150.0);
  EXPECT_GE(place->crop.points.size(), 500u);
  // Its crop is the upper face around that nose: every point near the canonical origin's face.
  for (const Eigen::Vector3f& v : place->crop.points) EXPECT_LT(v.norm(), 150.0f);
  const std::vector<const Scan*> frames = p.frames();
  ASSERT_EQ(frames.size(), 1u + p.alternatives.size());
  EXPECT_EQ(frames[0], &p.scan);

  ProbeSettings off;
  off.max_alternatives = 0;
  const PreparedProbe q = prepare_probe(t.scan, "two faces", off);
  EXPECT_TRUE(q.alternatives.empty());
  EXPECT_TRUE(q.to_canonical.matrix() == p.to_canonical.matrix()) << "the chosen frame stays";
  EXPECT_EQ(q.scan.points.size(), p.scan.points.size());
}

}  // namespace
}  // namespace mpuface
