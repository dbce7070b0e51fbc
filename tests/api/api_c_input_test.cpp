// The C ABI's other paths: enrolling from bare arrays, remove, results that outlive their engine,
// the refusals of malformed bytes and of face-sized scans without a face, and the per-thread
// last error.
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "api_c_util.hpp"
#include "mpuface/error.hpp"
#include "mpuface/mpuface.h"
#include "mpuface/scan_io.hpp"

namespace mpuface::testing {
namespace {

TEST(ApiC, PointsEnrollThenRemoveThenVerifyIsNotFound) {
  mpuface_engine* engine = open_engine("remove.db");
  ASSERT_NE(engine, nullptr);
  const Scan face = face_scan(4, "frontal1");
  const std::vector<float> xyz = flat(face.points), normals = flat(face.normals);
  int64_t id = 0;
  ASSERT_EQ(
      mpuface_enroll_points(engine, "s4", xyz.data(), normals.data(), face.points.size(), &id),
      MPUFACE_OK)
      << mpuface_last_error();
  const Scan probe = face_scan(4, "frontal2");
  const std::vector<float> probe_xyz = flat(probe.points);
  mpuface_identify_result* r = nullptr;
  ASSERT_EQ(mpuface_identify_points(engine, probe_xyz.data(), nullptr, probe.points.size(), 5, &r),
            MPUFACE_OK)
      << mpuface_last_error();
  // The decision beside the candidates (an uncalibrated gallery: the top score against the
  // settings' verify threshold).
  ASSERT_GT(r->count, 0u);
  EXPECT_EQ(r->calibrated, 0);
  EXPECT_EQ(r->decision_threshold, 0.80);
  EXPECT_EQ(r->decision_score, r->candidates[0].score);  // no cohort: normalised = raw
  EXPECT_EQ(r->mate_found, r->decision_score >= r->decision_threshold ? 1 : 0);
  EXPECT_GE(r->frames, 1u);
  size_t removed = 0;
  ASSERT_EQ(mpuface_remove(engine, "s4", &removed), MPUFACE_OK) << mpuface_last_error();
  EXPECT_EQ(removed, 1u);
  const std::string ply = format_scan(probe, ScanFormat::kPly);
  mpuface_verify_result v{};
  EXPECT_EQ(mpuface_verify_bytes(engine, "s4", ply.data(), ply.size(), "ply", &v),
            MPUFACE_NOT_FOUND);
  EXPECT_NE(last_error().find("s4"), std::string::npos) << last_error();
  EXPECT_EQ(mpuface_remove(engine, "s4", nullptr), MPUFACE_NOT_FOUND);
  mpuface_close(engine);
  // The result owns its strings: still readable after the engine is gone.
  ASSERT_EQ(r->count, 1u);
  EXPECT_STREQ(r->candidates[0].subject, "s4");
  EXPECT_EQ(r->candidates[0].template_id, id);
  EXPECT_GT(r->candidates[0].score, 0.75);
  mpuface_identify_result_free(r);
}

TEST(ApiC, MalformedBytesAreRefusedWithTheParsersMessage) {
  mpuface_engine* engine = open_engine("malformed.db");
  ASSERT_NE(engine, nullptr);
  const std::string ply = face_ply(1, "frontal1");
  const std::string truncated = ply.substr(0, ply.size() / 2);
  std::string parser_message;
  try {
    parse_scan(truncated, ScanFormat::kPly, "<bytes>");
  } catch (const Error& e) {
    parser_message = e.what();
  }
  ASSERT_FALSE(parser_message.empty());
  int64_t id = 0;
  EXPECT_EQ(mpuface_enroll_bytes(engine, "a", truncated.data(), truncated.size(), "ply", &id),
            MPUFACE_REFUSED_INPUT);
  EXPECT_NE(last_error().find(parser_message), std::string::npos)
      << last_error() << " lacks " << parser_message;
  const std::string garbage = "\x01\x02 not a scan at all \xff";
  mpuface_identify_result* r = nullptr;
  EXPECT_EQ(mpuface_identify_bytes(engine, garbage.data(), garbage.size(), nullptr, 3, &r),
            MPUFACE_REFUSED_INPUT);
  EXPECT_EQ(r, nullptr);
  EXPECT_NE(last_error().find("unknown scan format"), std::string::npos) << last_error();
  EXPECT_EQ(mpuface_enroll_bytes(engine, "a", "", 0, nullptr, &id), MPUFACE_REFUSED_INPUT);
  EXPECT_NE(last_error().find("empty"), std::string::npos) << last_error();
  EXPECT_EQ(mpuface_enroll_bytes(engine, "a", "ply", 3, "jpeg", &id), MPUFACE_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("jpeg"), std::string::npos) << last_error();
  // Bare arrays: a NaN and an empty array are refused like a bad file.
  std::vector<float> xyz = flat(face_scan(1, "frontal1").points);
  xyz[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(mpuface_enroll_points(engine, "a", xyz.data(), nullptr, xyz.size() / 3, &id),
            MPUFACE_REFUSED_INPUT);
  EXPECT_NE(last_error().find("non-finite"), std::string::npos) << last_error();
  EXPECT_EQ(mpuface_enroll_points(engine, "a", xyz.data(), nullptr, 0, &id), MPUFACE_REFUSED_INPUT);
  mpuface_stats st;
  ASSERT_EQ(mpuface_stats_get(engine, &st), MPUFACE_OK);
  EXPECT_EQ(st.templates, 0u);
  // The Engine counts its own refusals (the NaN, the empty array); bytes that do not parse are
  // refused before they reach it.
  EXPECT_EQ(st.failures, 2u);
  mpuface_close(engine);
}

// Face-sized objects without a face: a flat plate and a hemisphere, 150 mm across, ~5,000 points.
TEST(ApiC, AScanWithoutAFaceHasNoLandmarks) {
  std::vector<float> plate, dome;
  for (int i = 0; i < 71; ++i) {
    for (int j = 0; j < 71; ++j) {
      const float x = -75.0f + 150.0f * static_cast<float>(i) / 70.0f;
      const float y = -75.0f + 150.0f * static_cast<float>(j) / 70.0f;
      plate.insert(plate.end(), {x, y, 0.0f});
      if (x * x + y * y < 75.0f * 75.0f) {
        dome.insert(dome.end(), {x, y, std::sqrt(75.0f * 75.0f - x * x - y * y)});
      }
    }
  }
  mpuface_engine* engine = open_engine("no_face.db");
  ASSERT_NE(engine, nullptr);
  int64_t id = 0;
  EXPECT_EQ(mpuface_enroll_points(engine, "plate", plate.data(), nullptr, plate.size() / 3, &id),
            MPUFACE_NO_LANDMARKS);
  EXPECT_NE(last_error().find("<points>: no landmarks"), std::string::npos) << last_error();
  mpuface_identify_result* r = nullptr;
  EXPECT_EQ(mpuface_identify_points(engine, dome.data(), nullptr, dome.size() / 3, 3, &r),
            MPUFACE_NO_LANDMARKS);
  EXPECT_EQ(r, nullptr);
  mpuface_close(engine);
}

TEST(ApiC, LastErrorIsPerThread) {
  EXPECT_EQ(mpuface_remove(nullptr, "a", nullptr), MPUFACE_INVALID_ARGUMENT);
  std::string other, fresh;
  std::thread failing([&] {
    mpuface_stats st;
    EXPECT_EQ(mpuface_stats_get(nullptr, &st), MPUFACE_INVALID_ARGUMENT);
    other = mpuface_last_error();
  });
  std::thread idle([&] { fresh = mpuface_last_error(); });
  failing.join();
  idle.join();
  EXPECT_EQ(other, "mpuface_stats_get: engine is NULL");
  EXPECT_EQ(fresh, "");
  EXPECT_EQ(last_error(), "mpuface_remove: engine is NULL");
  // A call that succeeds leaves the last failure's message in place (errno's convention).
  mpuface_engine* engine = open_engine("per_thread.db");
  ASSERT_NE(engine, nullptr);
  mpuface_stats st;
  EXPECT_EQ(mpuface_stats_get(engine, &st), MPUFACE_OK);
  EXPECT_EQ(last_error(), "mpuface_remove: engine is NULL");
  mpuface_close(engine);
}

}  // namespace
}  // namespace mpuface::testing
