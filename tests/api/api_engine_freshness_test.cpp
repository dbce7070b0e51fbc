// The gallery file is the truth (engine_impl.hpp, refresh_if_changed): what another connection
// commits (the CLI's `gallery remove`, a second server) is seen by a running Engine before its
// next matching. A subject removed elsewhere is never matched again, and one enrolled elsewhere
// is matched.
#include <gtest/gtest.h>

#include "api_engine_test_util.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {
namespace {

using testing::copy_base_gallery;
using testing::engine_scan;
using testing::subject_name;

std::vector<std::string> subjects_of(const IdentifyResult& r) {
  std::vector<std::string> out;
  for (const RankedCandidate& c : r.candidates) out.push_back(c.subject);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(EngineFreshness, ChangesOfOtherConnectionsAreSeenBeforeTheNextMatching) {
  const std::filesystem::path db = copy_base_gallery("freshness");
  std::unique_ptr<Engine> a;
  ASSERT_TRUE(Engine::open(db.string(), {}, a).ok());
  const Scan probe = engine_scan(2, "frontal2");
  IdentifyResult r;
  ASSERT_TRUE(a->identify(probe, 0, r).ok());
  EXPECT_EQ(subjects_of(r), (std::vector<std::string>{"s1", "s2", "s3"}));
  EXPECT_EQ(r.candidates.front().subject, "s2");

  // Removed by another connection (as `mpuface gallery remove` does): gone from the next match.
  EXPECT_EQ(GalleryStore::open(db, false).remove_subject("s2"), 1u);
  ASSERT_TRUE(a->identify(probe, 0, r).ok());
  EXPECT_EQ(subjects_of(r), (std::vector<std::string>{"s1", "s3"}));
  VerifyResult v;
  EXPECT_EQ(a->verify(probe, "s2", v).code, StatusCode::kNotFound);

  // Enrolled by a second Engine on the same file: matched by the first.
  {
    std::unique_ptr<Engine> b;
    ASSERT_TRUE(Engine::open(db.string(), {}, b).ok());
    Enrollment e;
    ASSERT_TRUE(b->enroll(engine_scan(2, "frontal1"), "s2again", e).ok());
  }
  ASSERT_TRUE(a->identify(probe, 0, r).ok());
  EXPECT_EQ(subjects_of(r), (std::vector<std::string>{"s1", "s2again", "s3"}));
  EXPECT_EQ(r.candidates.front().subject, "s2again");
  ASSERT_TRUE(a->verify(probe, "s2again", v).ok());
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(a->stats().templates, 3u);
}

}  // namespace
}  // namespace mpuface
