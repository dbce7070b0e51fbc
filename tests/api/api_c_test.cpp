// The C ABI (mpuface.h) over the Engine: status names, null arguments, opening, and identify /
// verify on built-in faces (api_c_input_test.cpp: the other scan sources, remove, refusals, result
// ownership, the per-thread last error). The gallery of three subjects is enrolled once per test
// process; each ctest case is a process of its own, so only the two tests that need it pay.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "api_c_util.hpp"
#include "mpuface/mpuface.h"
#include "mpuface/scan_io.hpp"

namespace mpuface::testing {
namespace {

TEST(ApiC, StatusNamesAndVersion) {
  EXPECT_STREQ(mpuface_status_name(MPUFACE_OK), "ok");
  EXPECT_STREQ(mpuface_status_name(MPUFACE_REFUSED_INPUT), "refused input");
  EXPECT_STREQ(mpuface_status_name(MPUFACE_NO_LANDMARKS), "no landmarks");
  EXPECT_STREQ(mpuface_status_name(MPUFACE_NOT_FOUND), "not found");
  EXPECT_STREQ(mpuface_status_name(MPUFACE_CORRUPT_GALLERY), "corrupt gallery");
  EXPECT_STREQ(mpuface_status_name(MPUFACE_INTERNAL), "internal error");
  EXPECT_STREQ(mpuface_status_name(static_cast<mpuface_status>(42)), "unknown status");
  EXPECT_EQ(std::string(mpuface_version()).rfind("0.", 0), 0u) << mpuface_version();
  mpuface_settings s;
  mpuface_settings_init(&s);
  EXPECT_STREQ(s.matcher, "adaptive");
  EXPECT_EQ(s.device, nullptr);
  EXPECT_EQ(s.create, 1);
  EXPECT_DOUBLE_EQ(s.verify_threshold, 0.80);
  EXPECT_EQ(s.max_points, 2'000'000u);
  EXPECT_EQ(s.struct_size, sizeof(mpuface_settings));
}

TEST(ApiC, SettingsNotFromSettingsInitAreRefused) {
  // A struct filled by hand (struct_size 0), or from a header older than the first version's
  // fields, is refused with a message that says what to do; nothing is created.
  mpuface_settings s{};
  s.matcher = "adaptive-cpu";
  const std::string path = temp_path("by_hand.db");
  mpuface_engine* e = nullptr;
  EXPECT_EQ(mpuface_open(path.c_str(), &s, &e), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(e, nullptr);
  EXPECT_NE(last_error().find("struct_size is 0"), std::string::npos) << last_error();
  EXPECT_NE(last_error().find("mpuface_settings_init"), std::string::npos) << last_error();
  EXPECT_FALSE(std::filesystem::exists(path));
  // A caller compiled against a later header (a larger struct) is fine: the extra bytes are not
  // read.
  struct Later {
    mpuface_settings v1;
    double field_of_a_later_version;
  } later{};
  mpuface_settings_init(&later.v1);
  later.v1.struct_size = sizeof(Later);
  later.v1.matcher = "adaptive-cpu";
  ASSERT_EQ(mpuface_open(path.c_str(), &later.v1, &e), MPUFACE_OK) << last_error();
  EXPECT_EQ(mpuface_check(e), MPUFACE_OK) << last_error();
  EXPECT_EQ(mpuface_check(nullptr), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_check: engine is NULL");
  mpuface_close(e);
}

TEST(ApiC, NullArgumentsAreNamed) {
  mpuface_engine* e = reinterpret_cast<mpuface_engine*>(&e);  // must come back NULL
  EXPECT_EQ(mpuface_open(nullptr, nullptr, &e), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(e, nullptr);
  EXPECT_EQ(last_error(), "mpuface_open: gallery_path is NULL");
  EXPECT_EQ(mpuface_open("g.db", nullptr, nullptr), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_open: out is NULL");
  int64_t id = 0;
  EXPECT_EQ(mpuface_enroll_file(nullptr, "a", "a.ply", &id), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_enroll_file: engine is NULL");

  mpuface_engine* engine = open_engine("null_args.db");
  ASSERT_NE(engine, nullptr);
  EXPECT_EQ(mpuface_enroll_bytes(engine, nullptr, "x", 1, nullptr, &id), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_enroll_bytes: subject is NULL");
  EXPECT_EQ(mpuface_enroll_points(engine, "a", nullptr, nullptr, 3, &id), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_enroll_points: xyz is NULL");
  mpuface_identify_result* r = reinterpret_cast<mpuface_identify_result*>(&r);
  EXPECT_EQ(mpuface_identify_bytes(engine, nullptr, 0, "ply", 3, &r), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(r, nullptr);
  EXPECT_EQ(last_error(), "mpuface_identify_bytes: bytes is NULL");
  EXPECT_EQ(mpuface_verify_file(engine, "a", "a.ply", nullptr), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_verify_file: out is NULL");
  EXPECT_EQ(mpuface_stats_get(engine, nullptr), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(mpuface_remove(engine, nullptr, nullptr), MPUFACE_INVALID_ARGUMENT);
  EXPECT_EQ(last_error(), "mpuface_remove: subject is NULL");
  // A bad setting is the Engine's to name; the NULL-safe calls do nothing.
  mpuface_settings s;
  mpuface_settings_init(&s);
  s.matcher = "nope";
  mpuface_engine* bad = nullptr;
  EXPECT_EQ(mpuface_open(temp_path("nope.db").c_str(), &s, &bad), MPUFACE_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("unknown matcher 'nope'"), std::string::npos) << last_error();
  mpuface_settings_init(nullptr);
  mpuface_identify_result_free(nullptr);
  mpuface_close(nullptr);
  mpuface_close(engine);
}

TEST(ApiC, OpenRefusesAFileThatIsNotAGallery) {
  const std::string path = temp_path("not_a_gallery.db");
  write_file_bytes(path, std::string(4096, 'x'));
  mpuface_engine* e = nullptr;
  EXPECT_EQ(mpuface_open(path.c_str(), nullptr, &e), MPUFACE_CORRUPT_GALLERY);
  EXPECT_EQ(e, nullptr);
  EXPECT_FALSE(last_error().empty());
  mpuface_settings s;
  mpuface_settings_init(&s);
  s.create = 0;
  const std::string missing = temp_path("missing.db");
  EXPECT_EQ(mpuface_open(missing.c_str(), &s, &e), MPUFACE_IO_ERROR);
  EXPECT_NE(last_error().find("missing.db"), std::string::npos) << last_error();
  EXPECT_FALSE(std::filesystem::exists(missing));
}

// Three subjects enrolled from PLY bytes (1, 2) and from a file (3), once per process.
class ApiCGallery : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    engine_ = open_engine("three.db", "adaptive");
    ASSERT_NE(engine_, nullptr);
    for (int subject = 1; subject <= 2; ++subject) {
      const std::string ply = face_ply(subject, "frontal1");
      int64_t id = 0;
      const std::string name = "s" + std::to_string(subject);
      ASSERT_EQ(mpuface_enroll_bytes(engine_, name.c_str(), ply.data(), ply.size(), "ply", &id),
                MPUFACE_OK)
          << mpuface_last_error();
      EXPECT_GT(id, 0);
    }
    const std::string file = temp_path("s3.ply");
    write_file_bytes(file, face_ply(3, "frontal1"));
    int64_t id = 0;
    ASSERT_EQ(mpuface_enroll_file(engine_, "s3", file.c_str(), &id), MPUFACE_OK)
        << mpuface_last_error();
  }
  static void TearDownTestSuite() { mpuface_close(engine_); }
  static mpuface_engine* engine_;
};
mpuface_engine* ApiCGallery::engine_ = nullptr;

TEST_F(ApiCGallery, IdentifyRanksTheMateFirst) {
  ASSERT_NE(engine_, nullptr);
  const std::string probe = face_ply(2, "frontal2");
  mpuface_identify_result* r = nullptr;
  ASSERT_EQ(mpuface_identify_bytes(engine_, probe.data(), probe.size(), nullptr, 0, &r), MPUFACE_OK)
      << mpuface_last_error();
  ASSERT_NE(r, nullptr);
  ASSERT_EQ(r->count, 3u);
  EXPECT_EQ(r->templates, 3u);
  EXPECT_STREQ(r->candidates[0].subject, "s2");
  for (std::size_t i = 0; i < r->count; ++i) {
    EXPECT_EQ(r->candidates[i].rank, i + 1);
    if (i > 0) {
      EXPECT_LE(r->candidates[i].score, r->candidates[i - 1].score);
    }
  }
  // The mate aligns well, an impostor clearly worse (the face differs by millimetres).
  EXPECT_GT(r->candidates[0].score, 0.75);
  EXPECT_GT(r->candidates[0].inlier_fraction, 0.8);
  EXPECT_GT(r->candidates[0].score - r->candidates[1].score, 0.05);
  EXPECT_GT(r->total_ms, 0.0);
  EXPECT_GT(r->prepare_ms, 0.0);
  EXPECT_GT(r->match_ms, 0.0);
  EXPECT_GE(r->queue_ms, 0.0);
  EXPECT_LE(r->prepare_ms + r->queue_ms + r->match_ms, r->total_ms * 1.001 + 0.01);
  mpuface_identify_result_free(r);

  // k limits the list.
  ASSERT_EQ(mpuface_identify_bytes(engine_, probe.data(), probe.size(), "ply", 1, &r), MPUFACE_OK);
  ASSERT_EQ(r->count, 1u);
  EXPECT_STREQ(r->candidates[0].subject, "s2");
  mpuface_identify_result_free(r);
  mpuface_stats st;
  ASSERT_EQ(mpuface_stats_get(engine_, &st), MPUFACE_OK);
  EXPECT_EQ(st.subjects, 3u);
  EXPECT_EQ(st.templates, 3u);
  EXPECT_EQ(st.enrolls, 3u);
  EXPECT_EQ(st.identifies, 2u);
  EXPECT_EQ(mpuface_check(engine_), MPUFACE_OK) << mpuface_last_error();
}

TEST_F(ApiCGallery, VerifyAcceptsTheMateAndRejectsAnImpostor) {
  ASSERT_NE(engine_, nullptr);
  const std::string probe = face_ply(1, "frontal2");
  mpuface_verify_result mate{}, impostor{};
  ASSERT_EQ(mpuface_verify_bytes(engine_, "s1", probe.data(), probe.size(), "ply", &mate),
            MPUFACE_OK)
      << mpuface_last_error();
  ASSERT_EQ(mpuface_verify_bytes(engine_, "s3", probe.data(), probe.size(), "ply", &impostor),
            MPUFACE_OK)
      << mpuface_last_error();
  EXPECT_DOUBLE_EQ(mate.threshold, 0.80);
  EXPECT_EQ(mate.accepted, 1) << mate.score;
  EXPECT_GE(mate.score, mate.threshold);
  EXPECT_EQ(impostor.accepted, 0) << impostor.score;
  EXPECT_LT(impostor.score, impostor.threshold);
  EXPECT_GT(mate.score - impostor.score, 0.05);
  EXPECT_GT(mate.template_id, 0);
  EXPECT_EQ(mpuface_verify_bytes(engine_, "nobody", probe.data(), probe.size(), "ply", &mate),
            MPUFACE_NOT_FOUND);
  EXPECT_NE(last_error().find("nobody"), std::string::npos) << last_error();
}

}  // namespace
}  // namespace mpuface::testing
