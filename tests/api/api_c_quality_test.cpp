// The C ABI's quality record (mpuface_quality): inside every identify result, and for the
// calling thread's last enroll, identify or verify (mpuface_last_quality), versioned by
// struct_size like mpuface_settings.
#include <string>

#include <gtest/gtest.h>

#include "api_c_util.hpp"
#include "mpuface/mpuface.h"

namespace mpuface::testing {
namespace {

mpuface_quality last_quality_or_fail() {
  mpuface_quality q{};
  q.struct_size = sizeof q;
  EXPECT_EQ(mpuface_last_quality(&q), MPUFACE_OK) << mpuface_last_error();
  return q;
}

void expect_good(const mpuface_quality& q, std::size_t points) {
  EXPECT_EQ(q.struct_size, sizeof(mpuface_quality));
  ASSERT_NE(q.landmark_method, nullptr);
  EXPECT_STREQ(q.landmark_method, "hk");
  EXPECT_EQ(q.fallback_used, 0);
  EXPECT_EQ(q.weak, 0);
  EXPECT_GT(q.landmark_confidence, 0.0);
  EXPECT_LE(q.noise_mm, 1.0);
  EXPECT_GT(q.spacing_mm, 0.2);
  EXPECT_GT(q.noise_mm, 0.0);
  EXPECT_EQ(q.points, points);
}

TEST(ApiC, EveryScanCallReportsItsScansQuality) {
  mpuface_engine* e = open_engine("quality.db");
  ASSERT_NE(e, nullptr);
  mpuface_quality q{};
  q.struct_size = sizeof q;
  EXPECT_EQ(mpuface_last_quality(&q), MPUFACE_NOT_FOUND);  // no scan call yet on this thread
  EXPECT_EQ(mpuface_last_quality(nullptr), MPUFACE_INVALID_ARGUMENT);

  const std::string gallery = face_ply(1, "frontal1");
  int64_t id = 0;
  ASSERT_EQ(mpuface_enroll_bytes(e, "s1", gallery.data(), gallery.size(), "ply", &id), MPUFACE_OK)
      << mpuface_last_error();
  expect_good(last_quality_or_fail(), face_scan(1, "frontal1").points.size());

  const std::string probe = face_ply(1, "frontal2");
  const std::size_t probe_points = face_scan(1, "frontal2").points.size();
  mpuface_identify_result* r = nullptr;
  ASSERT_EQ(mpuface_identify_bytes(e, probe.data(), probe.size(), "ply", 1, &r), MPUFACE_OK)
      << mpuface_last_error();
  ASSERT_NE(r->quality, nullptr);
  expect_good(*r->quality, probe_points);
  const mpuface_quality after_identify = last_quality_or_fail();
  EXPECT_EQ(after_identify.noise_mm, r->quality->noise_mm);
  EXPECT_EQ(after_identify.landmark_confidence, r->quality->landmark_confidence);
  mpuface_identify_result_free(r);

  mpuface_verify_result v{};
  ASSERT_EQ(mpuface_verify_bytes(e, "s1", probe.data(), probe.size(), "ply", &v), MPUFACE_OK)
      << mpuface_last_error();
  const mpuface_quality after_verify = last_quality_or_fail();
  expect_good(after_verify, probe_points);
  EXPECT_EQ(after_verify.spacing_mm, after_identify.spacing_mm);

  // A failed call leaves no quality behind, and says so.
  EXPECT_EQ(mpuface_verify_bytes(e, "nobody", probe.data(), probe.size(), "ply", &v),
            MPUFACE_NOT_FOUND);
  q.struct_size = sizeof q;
  EXPECT_EQ(mpuface_last_quality(&q), MPUFACE_NOT_FOUND);
  EXPECT_NE(last_error().find("failed"), std::string::npos) << last_error();

  // struct_size: a struct not set up is refused; one from a later header (larger) is filled up
  // to this version's fields and told so.
  ASSERT_EQ(mpuface_verify_bytes(e, "s1", probe.data(), probe.size(), "ply", &v), MPUFACE_OK);
  mpuface_quality unset{};
  EXPECT_EQ(mpuface_last_quality(&unset), MPUFACE_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("struct_size is 0"), std::string::npos) << last_error();
  struct Later {
    mpuface_quality v1;
    double field_of_a_later_version;
  } later{};
  later.v1.struct_size = sizeof(Later);
  later.field_of_a_later_version = -1.0;
  ASSERT_EQ(mpuface_last_quality(&later.v1), MPUFACE_OK) << mpuface_last_error();
  EXPECT_EQ(later.v1.struct_size, sizeof(mpuface_quality));
  EXPECT_EQ(later.field_of_a_later_version, -1.0);  // not written
  expect_good(later.v1, probe_points);
  mpuface_close(e);
}

}  // namespace
}  // namespace mpuface::testing
