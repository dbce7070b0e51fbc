// The library API: the Engine's calls, its status codes, persistence, and concurrent
// identifies during enroll / remove, against the matcher used directly as the reference.
#include <atomic>
#include <cmath>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "api_engine_test_util.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "mpuface/engine.hpp"
#include "store/gallery_load.hpp"

namespace mpuface {
namespace {

using testing::base_gallery;
using testing::copy_base_gallery;
using testing::engine_scan;

std::unique_ptr<Engine> open_engine(const std::filesystem::path& db, EngineSettings s = {}) {
  std::unique_ptr<Engine> e;
  const Status st = Engine::open(db.string(), s, e);
  EXPECT_TRUE(st.ok()) << st.message;
  return e;
}

const Scan& probe2() {
  static const Scan s = engine_scan(2, "frontal2");
  return s;
}

TEST(ApiEngine, IdentifyRanksTheMateFirstWithDescendingScores) {
  const std::unique_ptr<Engine> e = open_engine(base_gallery(), {});
  IdentifyResult r;
  const Status st = e->identify(probe2(), 0, r);
  ASSERT_TRUE(st.ok()) << st.message;
  ASSERT_EQ(r.candidates.size(), 3u);
  EXPECT_EQ(r.templates, 3u);
  EXPECT_EQ(r.candidates[0].subject, "s2");
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    EXPECT_EQ(r.candidates[i].rank, i + 1);
    if (i > 0) {
      EXPECT_GE(r.candidates[i - 1].score, r.candidates[i].score);
    }
  }
  EXPECT_GT(r.candidates[0].score, r.candidates[1].score + 0.05);
  EXPECT_GE(r.batch_probes, 1u);
  EXPECT_GT(r.prepare_ms, 0);
  EXPECT_GE(r.total_ms, r.prepare_ms);

  IdentifyResult top1;
  ASSERT_TRUE(e->identify(probe2(), 1, top1).ok());
  ASSERT_EQ(top1.candidates.size(), 1u);
  EXPECT_EQ(top1.candidates[0].subject, "s2");
  EXPECT_EQ(top1.candidates[0].score, r.candidates[0].score);  // deterministic
}

TEST(ApiEngine, ScoresEqualTheMatcherUsedDirectly) {
  // The reference: the CLI's path (load_gallery, make_matcher, prepare_probe, identify).
  const LoadedGallery g = load_gallery(GalleryStore::open(base_gallery(), false), false);
  const std::unique_ptr<Matcher> m = make_matcher("adaptive-cpu");
  m->prepare(g.items());
  ProbeSettings ps;
  const PreparedProbe p = prepare_probe(probe2(), "probe", ps);
  IdentifySettings is;
  is.top_k = 0;
  const std::vector<Candidate> ref = identify(*m, g, p.scan, is);

  for (const char* matcher : {"adaptive-cpu", "adaptive"}) {
    EngineSettings s;
    s.matcher = matcher;
    const std::unique_ptr<Engine> e = open_engine(base_gallery(), s);
    IdentifyResult r;
    ASSERT_TRUE(e->identify(probe2(), 0, r).ok());
    ASSERT_EQ(r.candidates.size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ(r.candidates[i].subject, ref[i].subject) << matcher;
      EXPECT_EQ(r.candidates[i].template_id, ref[i].template_id) << matcher;
      // adaptive-cpu is the reference itself; the OpenCL matcher computes in float.
      EXPECT_NEAR(r.candidates[i].score, ref[i].result.score,
                  std::string(matcher) == "adaptive" ? 1e-3 : 1e-12)
          << matcher;
    }
  }
}

TEST(ApiEngine, VerifyAcceptsTheMateAndRejectsAnImpostor) {
  const std::unique_ptr<Engine> e = open_engine(base_gallery());
  VerifyResult mate, impostor;
  ASSERT_TRUE(e->verify(probe2(), "s2", mate).ok());
  ASSERT_TRUE(e->verify(probe2(), "s1", impostor).ok());
  EXPECT_TRUE(mate.accepted) << mate.score;
  EXPECT_FALSE(impostor.accepted) << impostor.score;
  EXPECT_GT(mate.score, impostor.score);
  EXPECT_EQ(mate.threshold, 0.80);
  EXPECT_EQ(mate.subject, "s2");

  VerifyResult unknown;
  const Status st = e->verify(probe2(), "nobody", unknown);
  EXPECT_EQ(st.code, StatusCode::kNotFound);
  EXPECT_NE(st.message.find("nobody"), std::string::npos) << st.message;
}

TEST(ApiEngine, EnrollAndRemoveAreVisibleAndPersist) {
  const std::filesystem::path db = copy_base_gallery("enroll_remove");
  std::int64_t id4 = 0;
  {
    const std::unique_ptr<Engine> e = open_engine(db);
    Enrollment en;
    ASSERT_TRUE(e->enroll(engine_scan(4, "frontal1"), "s4", en).ok());
    id4 = en.template_id;
    EXPECT_GT(id4, 0);
    EXPECT_FALSE(en.landmarks.empty());
    IdentifyResult r;
    ASSERT_TRUE(e->identify(engine_scan(4, "frontal2"), 1, r).ok());
    EXPECT_EQ(r.candidates.at(0).subject, "s4");
    EXPECT_EQ(r.candidates.at(0).template_id, id4);

    std::size_t removed = 0;
    ASSERT_TRUE(e->remove("s1", &removed).ok());
    EXPECT_EQ(removed, 1u);
    EXPECT_EQ(e->remove("s1").code, StatusCode::kNotFound);
    const EngineStats s = e->stats();
    EXPECT_EQ(s.subjects, 3u);
    EXPECT_EQ(s.templates, 3u);
    EXPECT_EQ(s.enrolls, 1u);
    EXPECT_EQ(s.removes, 1u);
    EXPECT_EQ(s.failures, 1u);
    EXPECT_TRUE(e->check().ok());
  }
  const std::unique_ptr<Engine> e = open_engine(db);  // reopened: the changes are on disk
  IdentifyResult r;
  ASSERT_TRUE(e->identify(probe2(), 0, r).ok());
  ASSERT_EQ(r.candidates.size(), 3u);
  for (const RankedCandidate& c : r.candidates) EXPECT_NE(c.subject, "s1");
  EXPECT_EQ(r.candidates[0].subject, "s2");
}

TEST(ApiEngine, StatusCodesOfBadInput) {
  const std::filesystem::path dir = base_gallery().parent_path();
  std::unique_ptr<Engine> e;
  {
    std::ofstream(dir / "not_a_gallery.db") << "hello, I am a text file, not SQLite\n";
    const Status st = Engine::open((dir / "not_a_gallery.db").string(), {}, e);
    EXPECT_EQ(st.code, StatusCode::kCorruptGallery) << st.message;
    EXPECT_FALSE(e);
  }
  EngineSettings no_create;
  no_create.create = false;
  EXPECT_EQ(Engine::open((dir / "missing.db").string(), no_create, e).code, StatusCode::kIoError);
  EngineSettings bad;
  bad.matcher = "magic";
  EXPECT_EQ(Engine::open(base_gallery().string(), bad, e).code, StatusCode::kInvalidArgument);

  e = open_engine(copy_base_gallery("bad_input"));
  Enrollment en;
  EXPECT_EQ(e->enroll(engine_scan(5, "frontal1"), "", en).code, StatusCode::kInvalidArgument);
  Scan tiny;
  tiny.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  Status st = e->enroll(tiny, "t", en, "tiny.ply");
  EXPECT_EQ(st.code, StatusCode::kRefusedInput);
  EXPECT_NE(st.message.find("tiny.ply"), std::string::npos) << st.message;
  IdentifyResult r;
  EXPECT_EQ(e->identify(tiny, 5, r).code, StatusCode::kRefusedInput);

  // A face-sized half sphere: a usable scan, but not a face.
  Scan dome;
  for (int i = 0; i < 80; ++i) {
    for (int j = 0; j < 80; ++j) {
      const double th = 1.5 * i / 79.0, ph = 6.2831853 * j / 80.0;
      const Eigen::Vector3f n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      dome.points.push_back(75.0f * n);
      dome.normals.push_back(n);
    }
  }
  st = e->identify(dome, 5, r, "dome.ply");
  EXPECT_EQ(st.code, StatusCode::kNoLandmarks) << status_code_name(st.code) << ": " << st.message;

  EngineSettings small;
  small.max_points = 1000;
  const std::unique_ptr<Engine> limited = open_engine(base_gallery(), small);
  st = limited->identify(probe2(), 5, r, "big.ply");
  EXPECT_EQ(st.code, StatusCode::kRefusedInput);
  EXPECT_NE(st.message.find("more than the 1000 allowed"), std::string::npos) << st.message;

  Scan parsed;
  st = parse_scan_bytes("ply\nformat ascii 1.0\nelement vertex 3\n", "", "cut.ply", parsed);
  EXPECT_EQ(st.code, StatusCode::kRefusedInput);
  EXPECT_NE(st.message.find("cut.ply"), std::string::npos) << st.message;
  EXPECT_EQ(parse_scan_bytes("", "", "empty.ply", parsed).code, StatusCode::kRefusedInput);
  EXPECT_EQ(parse_scan_bytes("\x01\x02 garbage", "", "junk", parsed).code,
            StatusCode::kRefusedInput);
  EXPECT_EQ(parse_scan_bytes("v 0 0 0\n", "png", "x", parsed).code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(status_code_name(StatusCode::kNoLandmarks), "no landmarks");
}

TEST(ApiEngine, EmptyGalleryGivesNoCandidates) {
  const std::filesystem::path db = base_gallery().parent_path() / "empty.db";
  std::filesystem::remove(db);
  const std::unique_ptr<Engine> e = open_engine(db);
  IdentifyResult r;
  ASSERT_TRUE(e->identify(probe2(), 10, r).ok());
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.templates, 0u);
  EXPECT_EQ(e->stats().templates, 0u);
}

}  // namespace
}  // namespace mpuface
