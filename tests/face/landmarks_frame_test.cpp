// The canonical face frame and the Kabsch fit (host/face/frame.hpp).
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "face/frame.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using Eigen::Vector3d;

Eigen::Isometry3d random_rigid(std::mt19937& rng, double max_shift = 200.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-max_shift, max_shift);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  t.translation() = Vector3d(u(rng), u(rng), u(rng));
  return t;
}

std::vector<Vector3d> random_points(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(-80.0, 80.0);
  std::vector<Vector3d> p(n);
  for (Vector3d& v : p) v = Vector3d(u(rng), u(rng), u(rng));
  return p;
}

double residual(const Eigen::Isometry3d& t, const std::vector<Vector3d>& src,
                const std::vector<Vector3d>& dst, const std::vector<double>& w) {
  double sum = 0;
  for (std::size_t i = 0; i < src.size(); ++i) sum += w[i] * (t * src[i] - dst[i]).squaredNorm();
  return sum;
}

void expect_same_transform(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_LT((a.linear() - b.linear()).norm(), tol);
  EXPECT_LT((a.translation() - b.translation()).norm(), tol * 100);
}

TEST(Kabsch, RecoversRandomRigidTransforms) {
  for (const std::size_t n : {3u, 4u, 10u, 100u, 1000u}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      std::mt19937 rng(seed * 7919u + static_cast<unsigned>(n));
      const Eigen::Isometry3d truth = random_rigid(rng);
      const std::vector<Vector3d> src = random_points(rng, n);
      std::vector<Vector3d> dst;
      for (const Vector3d& p : src) dst.push_back(truth * p);
      std::uniform_real_distribution<double> wd(0.1, 3.0);
      std::vector<double> w(n);
      for (double& x : w) x = wd(rng);
      expect_same_transform(kabsch(src, dst), truth, 1e-9);
      expect_same_transform(kabsch(src, dst, w), truth, 1e-9);
      EXPECT_NEAR(kabsch(src, dst).linear().determinant(), 1.0, 1e-12);
    }
  }
}

TEST(Kabsch, NoisyFitIsALeastSquaresMinimum) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> wd(0.0, 2.0);
  std::normal_distribution<double> small(0.0, 1.0);
  for (int round = 0; round < 5; ++round) {
    const Eigen::Isometry3d truth = random_rigid(rng);
    const std::vector<Vector3d> src = random_points(rng, 50);
    std::vector<Vector3d> dst;
    std::vector<double> w;
    for (const Vector3d& p : src) {
      dst.push_back(truth * p + Vector3d(noise(rng), noise(rng), noise(rng)));
      w.push_back(wd(rng));
    }
    const Eigen::Isometry3d fit = kabsch(src, dst, w);
    const double best = residual(fit, src, dst, w);
    EXPECT_LT(rotation_angle_deg(fit.linear() * truth.linear().transpose()), 1.0);
    // Every nearby rigid transform (small rotation about a random axis, small shift) does worse.
    for (int k = 0; k < 200; ++k) {
      const double angle = 1e-3 * (1 + k % 10);
      const Vector3d axis = Vector3d(small(rng), small(rng), small(rng)).normalized();
      Eigen::Isometry3d near = Eigen::Isometry3d::Identity();
      near.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      near.translation() = 0.01 * Vector3d(small(rng), small(rng), small(rng));
      EXPECT_GE(residual(near * fit, src, dst, w), best * (1 - 1e-12));
      EXPECT_GE(residual(fit * near, src, dst, w), best * (1 - 1e-12));
    }
  }
}

TEST(Kabsch, MirrorImageGivesAProperRotation) {
  std::mt19937 rng(5);
  const std::vector<Vector3d> src = random_points(rng, 20);
  std::vector<Vector3d> dst;
  for (const Vector3d& p : src) dst.push_back(Vector3d(-p.x(), p.y(), p.z()));  // a reflection
  const Eigen::Isometry3d t = kabsch(src, dst);
  EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT((t.linear() * t.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Kabsch, CoplanarPointsStillFit) {
  // Rank-2 covariance: the SVD alone may return the mirror about the plane.
  std::mt19937 rng(9);
  std::vector<Vector3d> src = random_points(rng, 6);
  for (Vector3d& p : src) p.z() = 0;
  const Eigen::Isometry3d truth = random_rigid(rng);
  std::vector<Vector3d> dst;
  for (const Vector3d& p : src) dst.push_back(truth * p);
  expect_same_transform(kabsch(src, dst), truth, 1e-9);
}

TEST(Kabsch, RejectsTooFewCollinearOrMismatched) {
  using testing::expect_error;
  const std::vector<Vector3d> two = {Vector3d(0, 0, 0), Vector3d(1, 0, 0)};
  expect_error([&] { kabsch(two, two); }, ErrorKind::kUsage, "at least 3");
  const std::vector<Vector3d> line = {Vector3d(0, 0, 0), Vector3d(1, 1, 1), Vector3d(2, 2, 2),
                                      Vector3d(5, 5, 5)};
  expect_error([&] { kabsch(line, line); }, ErrorKind::kUsage, "collinear");
  const std::vector<Vector3d> tri = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  expect_error([&] { kabsch(tri, tri, {1, 1, 0}); }, ErrorKind::kUsage, "at least 3");
  expect_error([&] { kabsch(tri, two); }, ErrorKind::kUsage, "3 source but 2 target");
  expect_error([&] { kabsch(tri, tri, {1, 1}); }, ErrorKind::kUsage, "2 weights");
  expect_error([&] { kabsch(tri, tri, {1, -1, 1}); }, ErrorKind::kUsage, "negative");
  expect_error([&] { kabsch({}, {}); }, ErrorKind::kUsage, "at least 3");
}

TEST(Kabsch, RotationAngle) {
  EXPECT_NEAR(rotation_angle_deg(Eigen::Matrix3d::Identity()), 0.0, 1e-12);
  const Vector3d axis = Vector3d(1, 2, 3).normalized();
  for (const double deg : {1.0, 30.0, 90.0, 179.0}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(deg * std::numbers::pi / 180, axis).matrix();
    EXPECT_NEAR(rotation_angle_deg(r), deg, 1e-9);
    EXPECT_NEAR(rotation_angle_deg(r.transpose()), deg, 1e-9);
  }
}

// A face looking to +z with up +y: nose tip at the origin, inner eye corners 30 mm up, 30 mm back.
FaceTriangle upright_face() {
  return {Vector3d(0, 0, 0), Vector3d(-17, 30, -30), Vector3d(17, 30, -30)};
}

FaceTriangle moved(const FaceTriangle& t, const Eigen::Isometry3d& m) {
  return {m * t.nose_tip, m * t.right_eye_inner, m * t.left_eye_inner};
}

Eigen::Isometry3d head_pose(double pitch_deg, double yaw_deg, double roll_deg) {
  const double k = std::numbers::pi / 180;
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = (Eigen::AngleAxisd(yaw_deg * k, Vector3d::UnitY()) *
                Eigen::AngleAxisd(-pitch_deg * k, Vector3d::UnitX()) *
                Eigen::AngleAxisd(roll_deg * k, Vector3d::UnitZ()))
                   .toRotationMatrix();
  m.translation() = Vector3d(12, -40, 650);
  return m;
}

TEST(CanonicalFrame, UprightFaceIsTheScanFrame) {
  const Eigen::Isometry3d t = canonical_transform(upright_face());
  EXPECT_LT((t.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((t * Vector3d::Zero()).norm(), 1e-12);
  // tilt 0: y is the raw direction to the eye midpoint, leaning back by 45 degrees.
  FrameSettings flat;
  flat.tilt_deg = 0;
  const Eigen::Isometry3d t0 = canonical_transform(upright_face(), flat);
  EXPECT_NEAR(rotation_angle_deg(t0.linear()), 45.0, 1e-9);
  EXPECT_LT((t0.linear().row(1).transpose() - Vector3d(0, 1, -1).normalized()).norm(), 1e-12);
}

TEST(CanonicalFrame, InvariantUnderHeadPose) {
  std::vector<Eigen::Isometry3d> poses;
  for (const double pitch : {-40.0, -20.0, 0.0, 20.0, 40.0}) {
    for (const double yaw : {-30.0, 0.0, 30.0}) {
      for (const double roll : {-25.0, 0.0, 15.0}) poses.push_back(head_pose(pitch, yaw, roll));
    }
  }
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) poses.push_back(random_rigid(rng, 1000.0));
  // Asymmetric triangles too: the frame must not assume a symmetric face.
  const std::vector<FaceTriangle> faces = {
      upright_face(),
      {Vector3d(1, -2, 3), Vector3d(-15, 33, -26), Vector3d(19, 28, -31)},
      {Vector3d(0, 0, 0), Vector3d(-14, 25, -38), Vector3d(16, 24, -35)}};
  for (const FaceTriangle& face : faces) {
    const Eigen::Isometry3d ref = canonical_transform(face);
    for (const Eigen::Isometry3d& m : poses) {
      const FaceTriangle f = moved(face, m);
      const Eigen::Isometry3d t = canonical_transform(f);
      const Eigen::Matrix3d r = t.linear();
      EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
      EXPECT_LT((t * f.nose_tip).norm(), 1e-9);
      EXPECT_LT((t * f.right_eye_inner - ref * face.right_eye_inner).norm(), 1e-9);
      EXPECT_LT((t * f.left_eye_inner - ref * face.left_eye_inner).norm(), 1e-9);
      const Vector3d right = t * f.right_eye_inner, left = t * f.left_eye_inner;
      EXPECT_LT(right.x(), 0);
      EXPECT_GT(left.x(), 0);
      EXPECT_GT((0.5 * (right + left)).y(), 0);
      EXPECT_NEAR(right.y(), left.y(), 1e-9);  // x runs along the eye line
      EXPECT_NEAR(right.z(), left.z(), 1e-9);
    }
  }
}

TEST(CanonicalFrame, DegenerateTrianglesThrow) {
  using testing::expect_error;
  const Vector3d nose(0, 0, 0);
  expect_error(
      [&] {
        canonical_transform({nose, Vector3d(1, 30, -30), Vector3d(1, 30, -30)});
      },
      ErrorKind::kUsage, "apart");
  expect_error(
      [&] {
        canonical_transform({nose, Vector3d(-2, 30, -30), Vector3d(2, 30, -30)});
      },
      ErrorKind::kUsage, "apart");
  expect_error(
      [&] {
        canonical_transform({Vector3d(0, 30, -30), Vector3d(-17, 30, -30), Vector3d(17, 30, -30)});
      },
      ErrorKind::kUsage, "eye line");
  expect_error(
      [&] {
        canonical_transform({Vector3d(40, 30, -30), Vector3d(-17, 30, -30), Vector3d(17, 30, -30)});
      },
      ErrorKind::kUsage, "eye line");
  const double nan = std::nan("");
  expect_error(
      [&] {
        canonical_transform({Vector3d(nan, 0, 0), Vector3d(-17, 30, -30), Vector3d(17, 30, -30)});
      },
      ErrorKind::kUsage, "non-finite");
}

}  // namespace
}  // namespace mpuface
