// Probes matched in several frames (identify.hpp's ProbeFrames): every item keeps the result of
// the frame that scores best on it. Checked against an oracle that takes the maximum over the
// frames' tables by hand, with and without the cascade, for identify, identify_batch_frames and
// verify, across gallery sizes and frame counts (fixed seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "identify/identify.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

// Frame f of a probe is a scan whose first point's y is f and whose x is the probe's id; the
// matcher returns full[probe][f][item] for a full probe and screen[probe][f][item] for a sparse
// one (the cascade's screening: fewer than 100 points).
class TableMatcher final : public Matcher {
 public:
  using Table = std::vector<std::vector<std::vector<double>>>;  // probe, frame, item
  TableMatcher(Table full, Table screen) : full_(std::move(full)), screen_(std::move(screen)) {}
  std::string name() const override { return "table"; }
  void prepare(const std::vector<GalleryItem>&) override {}
  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d&,
                    const IcpSettings&) const override {
    const auto p = static_cast<std::size_t>(probe.points.front().x());
    const auto f = static_cast<std::size_t>(probe.points.front().y());
    MatchResult r;
    r.score = (probe.points.size() < 100 ? screen_ : full_).at(p).at(f).at(item);
    r.inliers = 10 * f + 1;  // tells the frames apart
    return r;
  }
  std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                       const std::vector<MatchPair>& pairs,
                                       const IcpSettings& s) const override {
    ++batches;
    return Matcher::match_batch(probes, pairs, s);
  }
  mutable int batches = 0;

 private:
  Table full_, screen_;
};

LoadedGallery gallery(std::size_t n, std::size_t per_subject) {
  LoadedGallery g;
  g.name = "frames.db";
  for (std::size_t i = 0; i < n; ++i) {
    g.templates.emplace_back();
    g.subjects.push_back("s" + std::to_string(i / per_subject));
    g.template_ids.push_back(static_cast<std::int64_t>(i + 1));
  }
  return g;
}

Scan frame_scan(std::size_t probe, std::size_t frame) {
  Scan s;
  for (int i = 0; i < 500; ++i) {
    s.points.emplace_back(static_cast<float>(probe), static_cast<float>(frame), 0.001f * i);
    s.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  return s;
}

TableMatcher::Table random_table(std::mt19937& rng, std::size_t probes,
                                 const std::vector<std::size_t>& frames, std::size_t n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TableMatcher::Table t(probes);
  for (std::size_t p = 0; p < probes; ++p) {
    t[p].assign(frames[p], std::vector<double>(n));
    // Coarse values, so that ties between frames happen and must go to the earlier frame.
    for (auto& row : t[p]) {
      for (double& v : row) v = std::round(20.0 * u(rng)) / 20.0;
    }
  }
  return t;
}

struct Expected {
  double score = -std::numeric_limits<double>::infinity();
  std::size_t frame = 0;
};

Expected best_over_frames(const TableMatcher::Table& t, std::size_t p, std::size_t item) {
  Expected e;
  for (std::size_t f = 0; f < t[p].size(); ++f) {
    if (t[p][f][item] > e.score) e = {t[p][f][item], f};
  }
  return e;
}

TEST(IdentifyFrames, EveryItemKeepsItsBestFrameAsTheOracleDoes) {
  std::mt19937 rng(17);
  for (const std::size_t n : {1u, 2u, 7u, 40u}) {
    const std::vector<std::size_t> frames{1, 3, 2, 1};
    const TableMatcher::Table full = random_table(rng, frames.size(), frames, n);
    TableMatcher m(full, full);
    const LoadedGallery g = gallery(n, 1);
    std::vector<std::vector<Scan>> scans(frames.size());
    std::vector<ProbeFrames> probes(frames.size());
    for (std::size_t p = 0; p < frames.size(); ++p) {
      for (std::size_t f = 0; f < frames[p]; ++f) scans[p].push_back(frame_scan(p, f));
      for (const Scan& s : scans[p]) probes[p].push_back(&s);
    }
    IdentifySettings settings;
    settings.top_k = 0;
    settings.rerank = 0;
    const auto out = identify_batch_frames(m, g, probes, settings);
    EXPECT_EQ(m.batches, 1) << "every frame of every probe in one batch";
    ASSERT_EQ(out.size(), probes.size());
    for (std::size_t p = 0; p < probes.size(); ++p) {
      ASSERT_EQ(out[p].size(), n);
      for (const Candidate& c : out[p]) {
        const Expected e = best_over_frames(full, p, c.item);
        EXPECT_EQ(c.result.score, e.score) << "n " << n << " probe " << p << " item " << c.item;
        EXPECT_EQ(c.frame, e.frame) << "n " << n << " probe " << p << " item " << c.item;
        EXPECT_EQ(c.result.inliers, 10 * e.frame + 1);
      }
      // The same as identify() on that probe alone, rank by rank.
      const std::vector<Candidate> one = identify(m, g, probes[p], settings);
      ASSERT_EQ(one.size(), out[p].size());
      for (std::size_t k = 0; k < one.size(); ++k) {
        EXPECT_EQ(one[k].item, out[p][k].item);
        EXPECT_EQ(one[k].frame, out[p][k].frame);
      }
    }
  }
}

TEST(IdentifyFrames, OneFrameIsTheSingleScanIdentify) {
  std::mt19937 rng(5);
  const TableMatcher::Table full = random_table(rng, 1, {1}, 12);
  TableMatcher m(full, full);
  const LoadedGallery g = gallery(12, 3);
  const Scan s = frame_scan(0, 0);
  const std::vector<Candidate> a = identify(m, g, s);
  const std::vector<Candidate> b = identify(m, g, ProbeFrames{&s});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].item, b[k].item);
    EXPECT_EQ(a[k].result.score, b[k].result.score);
    EXPECT_EQ(b[k].frame, 0u);
  }
}

// With the cascade, the shortlist is the items whose best frame screened best; each is refined
// in every frame and keeps its best refined frame; the rest keep their best screening result.
TEST(IdentifyFrames, CascadeShortlistsByTheBestFrameAndRefinesInEvery) {
  std::mt19937 rng(23);
  const std::size_t n = 30, rerank = 6;
  const std::vector<std::size_t> frames{3};
  const TableMatcher::Table full = random_table(rng, 1, frames, n);
  const TableMatcher::Table screen = random_table(rng, 1, frames, n);
  TableMatcher m(full, screen);
  const LoadedGallery g = gallery(n, 1);
  std::vector<Scan> scans;
  for (std::size_t f = 0; f < frames[0]; ++f) scans.push_back(frame_scan(0, f));
  const ProbeFrames probe{&scans[0], &scans[1], &scans[2]};
  IdentifySettings settings;
  settings.top_k = 0;
  settings.rerank = rerank;
  settings.screen_points = 50;
  const std::vector<Candidate> out = identify(m, g, probe, settings);
  EXPECT_EQ(m.batches, 2);  // the screening, then the refinement
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return best_over_frames(screen, 0, a).score > best_over_frames(screen, 0, b).score;
  });
  const std::vector<std::size_t> shortlist(order.begin(), order.begin() + rerank);
  ASSERT_EQ(out.size(), n);
  for (const Candidate& c : out) {
    const bool listed = std::find(shortlist.begin(), shortlist.end(), c.item) != shortlist.end();
    EXPECT_EQ(c.refined, listed) << "item " << c.item;
    const Expected e = best_over_frames(listed ? full : screen, 0, c.item);
    EXPECT_EQ(c.result.score, e.score) << "item " << c.item;
    EXPECT_EQ(c.frame, e.frame) << "item " << c.item;
  }
  for (std::size_t k = 0; k < rerank; ++k) EXPECT_TRUE(out[k].refined);
}

TEST(IdentifyFrames, VerifyTakesTheBestFrameOfTheSubjectsTemplates) {
  std::mt19937 rng(41);
  const std::size_t n = 9;
  const TableMatcher::Table full = random_table(rng, 1, {2}, n);
  TableMatcher m(full, full);
  const LoadedGallery g = gallery(n, 3);  // s0: items 0-2, s1: 3-5, s2: 6-8
  const Scan a = frame_scan(0, 0), b = frame_scan(0, 1);
  const Verification v = verify(m, g, ProbeFrames{&a, &b}, "s1", 0.5);
  EXPECT_EQ(m.batches, 1);
  Expected want;
  std::size_t want_item = 0;
  for (std::size_t i = 3; i < 6; ++i) {
    const Expected e = best_over_frames(full, 0, i);
    if (e.score > want.score) {
      want = e;
      want_item = i;
    }
  }
  EXPECT_EQ(v.best.item, want_item);
  EXPECT_EQ(v.best.result.score, want.score);
  EXPECT_EQ(v.best.frame, want.frame);
  EXPECT_EQ(v.accepted, want.score >= 0.5);
}

TEST(IdentifyFrames, AProbeWithoutFramesIsAnInternalError) {
  TableMatcher m({}, {});
  const LoadedGallery g = gallery(3, 1);
  EXPECT_THROW(identify_batch_frames(m, g, std::vector<ProbeFrames>{{}}), Error);
}

}  // namespace
}  // namespace mpuface
