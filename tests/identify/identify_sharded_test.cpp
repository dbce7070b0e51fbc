// identify_batch_sharded against identify_batch_frames over the whole gallery: R = 1..4 ranks
// (threads meeting in an all_gather barrier, so that every rank waits for the others exactly as
// MPI ranks do), uneven and empty shards, a subject split across shards, ties between
// templates, the cascade on and off, several frames a probe; a scripted matcher for the exact
// bookkeeping and the OpenCL matcher on enrolled faces for the real thing.
#include <gtest/gtest.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "identify/identify_sharded.hpp"
#include "match/matcher.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {
namespace sharded_test {  // unity builds share the other identify tests' names

// R ranks in one process: all_gather returns when every rank has called it.
class ThreadExchange {
 public:
  explicit ThreadExchange(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}
  class Rank final : public ShardExchange {
   public:
    Rank(ThreadExchange& x, int rank) : x_(x), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return x_.size_; }
    std::vector<std::string> all_gather(const std::string& mine) override {
      std::unique_lock<std::mutex> lock(x_.mutex_);
      const std::uint64_t round = x_.round_;
      x_.slots_[static_cast<std::size_t>(rank_)] = mine;
      if (++x_.arrived_ == x_.size_) {
        x_.result_ = x_.slots_;
        x_.arrived_ = 0;
        ++x_.round_;
        x_.changed_.notify_all();
      } else {
        x_.changed_.wait(lock, [&] { return x_.round_ != round; });
      }
      return x_.result_;  // a rank reads it before the next round can complete
    }

   private:
    ThreadExchange& x_;
    int rank_;
  };

 private:
  int size_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> slots_, result_;
  int arrived_ = 0;
  std::uint64_t round_ = 0;
};

// Scores from each template's source_hash (a table), so that a template scores the same in any
// shard at any item index; the screening batch (sparse probes) scores a little lower.
class ScriptedMatcher final : public Matcher {
 public:
  explicit ScriptedMatcher(const std::map<std::uint64_t, double>& score) : score_(score) {}
  std::string name() const override { return "scripted"; }
  void prepare(const std::vector<GalleryItem>& items) override {
    keys_.clear();
    for (const GalleryItem& i : items) keys_.push_back(i.tmpl->meta.source_hash);
  }
  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings&) const override {
    MatchResult r;
    const bool screening = probe.points.size() < 50;
    // A probe's frames see different scores: frame k (marked by its first x) adds 0.01 k.
    const double frame = probe.points.empty() ? 0 : probe.points[0].x();
    r.score = score_.at(keys_.at(item)) - (screening ? 0.05 : 0.0) + 0.01 * frame;
    r.pose = initial;
    r.iterations = screening ? 3 : 7;
    r.inliers = probe.points.size();
    r.inlier_fraction = 0.5;
    r.histogram = {1, 2, static_cast<std::uint32_t>(item)};
    return r;
  }

 private:
  std::map<std::uint64_t, double> score_;
  std::vector<std::uint64_t> keys_;
};

struct Whole {
  LoadedGallery gallery;
  std::vector<std::size_t> shard_of;  // item -> shard
};

// `subjects` subjects with `per` templates each (ids 1..); template t of subject s goes to the
// shard `assign(s, t)`.
Whole make_gallery(std::size_t subjects, std::size_t per,
                   const std::function<std::size_t(std::size_t, std::size_t)>& assign) {
  Whole w;
  w.gallery.name = "whole.db";
  std::int64_t id = 1;
  for (std::size_t s = 0; s < subjects; ++s) {
    for (std::size_t t = 0; t < per; ++t) {
      Template tmpl;
      tmpl.meta.source_hash = static_cast<std::uint64_t>(id);
      w.gallery.templates.push_back(tmpl);
      w.gallery.subjects.push_back("s" + std::to_string(s));
      w.gallery.template_ids.push_back(id++);
      w.gallery.sources.push_back("x.ply");
      w.shard_of.push_back(assign(s, t));
    }
  }
  return w;
}

LoadedGallery part(const Whole& w, std::size_t shard) {
  LoadedGallery g;
  g.name = "shard" + std::to_string(shard);
  for (std::size_t i = 0; i < w.gallery.size(); ++i) {
    if (w.shard_of[i] != shard) continue;
    g.templates.push_back(w.gallery.templates[i]);
    g.subjects.push_back(w.gallery.subjects[i]);
    g.template_ids.push_back(w.gallery.template_ids[i]);
    g.sources.push_back(w.gallery.sources[i]);
    if (!w.gallery.norms.empty()) g.norms.push_back(w.gallery.norms[i]);
  }
  g.norm_scale = w.gallery.norm_scale;
  g.norm_matcher = w.gallery.norm_matcher;
  return g;
}

// Runs the R ranks (one thread each, each with its own matcher) and returns every rank's result.
std::vector<std::vector<std::vector<Candidate>>> run_ranks(
    const Whole& w, std::size_t ranks, const std::vector<ProbeFrames>& probes,
    const IdentifySettings& settings, const std::function<std::unique_ptr<Matcher>()>& make) {
  ThreadExchange x(static_cast<int>(ranks));
  std::vector<std::vector<std::vector<Candidate>>> out(ranks);
  std::vector<std::string> errors(ranks);
  std::vector<LoadedGallery> shards;
  std::vector<std::unique_ptr<Matcher>> matchers;
  for (std::size_t r = 0; r < ranks; ++r) {
    shards.push_back(part(w, r));
    matchers.push_back(make());
    matchers.back()->prepare(shards.back().items());
  }
  std::vector<std::thread> threads;
  for (std::size_t r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadExchange::Rank me(x, static_cast<int>(r));
      try {
        out[r] = identify_batch_sharded(*matchers[r], shards[r], probes, settings, me);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  return out;
}

void expect_same(const std::vector<std::vector<Candidate>>& a,
                 const std::vector<std::vector<Candidate>>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t p = 0; p < a.size(); ++p) {
    ASSERT_EQ(a[p].size(), b[p].size()) << what << ", probe " << p;
    for (std::size_t k = 0; k < a[p].size(); ++k) {
      const Candidate &x = a[p][k], &y = b[p][k];
      SCOPED_TRACE(what + ", probe " + std::to_string(p) + ", rank " + std::to_string(k + 1));
      EXPECT_EQ(x.rank, y.rank);
      EXPECT_EQ(x.subject, y.subject);
      EXPECT_EQ(x.template_id, y.template_id);
      EXPECT_EQ(x.refined, y.refined);
      EXPECT_EQ(x.frame, y.frame);
      EXPECT_EQ(x.result.score, y.result.score);
      EXPECT_EQ(x.normalised_score, y.normalised_score);
      EXPECT_EQ(x.result.iterations, y.result.iterations);
      EXPECT_EQ(x.result.inliers, y.result.inliers);
      EXPECT_EQ(x.result.mse_mm2, y.result.mse_mm2);
      EXPECT_TRUE(x.result.pose.isApprox(y.result.pose, 0.0) ||
                  x.result.pose.matrix() == y.result.pose.matrix());
    }
  }
}

// Probes for the scripted matcher: `frames` frames each, frame k's points start at x = k.
std::vector<Scan> scripted_probes(std::size_t n, std::size_t frames) {
  std::vector<Scan> out;
  for (std::size_t p = 0; p < n; ++p) {
    for (std::size_t k = 0; k < frames; ++k) {
      Scan s;
      for (int i = 0; i < 200; ++i) {
        s.points.emplace_back(static_cast<float>(k), static_cast<float>(i), static_cast<float>(p));
        s.normals.emplace_back(0.0f, 0.0f, 1.0f);
      }
      out.push_back(std::move(s));
    }
  }
  return out;
}

TEST(IdentifySharded, ScriptedScoresEqualTheWholeGalleryAcrossRanksAndShardings) {
  // 9 subjects x 2 templates; scores with ties (equal scores on different templates).
  std::map<std::uint64_t, double> score;
  for (std::uint64_t id = 1; id <= 18; ++id) score[id] = 0.1 * static_cast<double>((id * 7) % 5);
  const std::vector<Scan> scans = scripted_probes(3, 2);
  std::vector<ProbeFrames> probes;
  for (std::size_t p = 0; p < 3; ++p) probes.push_back({&scans[2 * p], &scans[2 * p + 1]});
  const auto make = [&] { return std::make_unique<ScriptedMatcher>(score); };
  for (const std::size_t rerank : {std::size_t{0}, std::size_t{4}, std::size_t{17}}) {
    for (const std::size_t top_k : {std::size_t{0}, std::size_t{1}, std::size_t{3}}) {
      for (const bool per_subject : {true, false}) {
        IdentifySettings settings;
        settings.top_k = top_k;
        settings.rerank = rerank;
        settings.screen_points = 20;
        settings.per_subject = per_subject;
        const std::string what = "rerank " + std::to_string(rerank) + ", top " +
                                 std::to_string(top_k) + (per_subject ? "" : ", all templates");
        const Whole whole = make_gallery(9, 2, [](std::size_t, std::size_t) { return 0; });
        ScriptedMatcher m(score);
        m.prepare(whole.gallery.items());
        const auto expect = identify_batch_frames(m, whole.gallery, probes, settings);
        for (const std::size_t ranks : {1u, 2u, 3u, 4u}) {
          // By subject, unevenly (rank 3 of 4 gets nothing), and one subject split across shards.
          const Whole w = make_gallery(9, 2, [ranks](std::size_t s, std::size_t t) {
            if (s == 4) return t % ranks;
            return ranks == 4 ? (s * 5) % 3 : (s * 5) % ranks;
          });
          const auto got = run_ranks(w, ranks, probes, settings, make);
          for (std::size_t r = 0; r < ranks; ++r) {
            expect_same(got[r], expect,
                        what + ", rank " + std::to_string(r) + " of " + std::to_string(ranks));
          }
        }
      }
    }
  }
}

TEST(IdentifySharded, ATemplateIdInTwoShardsIsRefused) {
  std::map<std::uint64_t, double> score{{1, 0.5}, {2, 0.6}};
  Whole w = make_gallery(2, 1, [](std::size_t s, std::size_t) { return s; });
  w.gallery.template_ids[1] = 1;  // the same id in both shards
  const std::vector<Scan> scans = scripted_probes(1, 1);
  ThreadExchange x(2);
  std::vector<std::string> errors(2);
  std::vector<std::thread> threads;
  for (std::size_t r = 0; r < 2; ++r) {
    threads.emplace_back([&, r] {
      ThreadExchange::Rank me(x, static_cast<int>(r));
      const LoadedGallery g = part(w, r);
      ScriptedMatcher m(score);
      m.prepare(g.items());
      try {
        identify_batch_sharded(m, g, {{&scans[0]}}, IdentifySettings{}, me);
      } catch (const Error& e) {
        errors[r] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (const std::string& e : errors)
    EXPECT_NE(e.find("template id 1 is in two shards"), std::string::npos) << e;
}

// The OpenCL matcher on enrolled built-in faces: real scores, the cascade forced.
TEST(IdentifySharded, OpenClMatchesOnEnrolledFacesEqualTheWholeGallery) {
  const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  const auto capture = [&](int s, const char* category) {
    return synth::capture_scan(model, synth::make_preset("gavabdb"), 9, s, category).scan;
  };
  Whole w;
  w.gallery.name = "faces";
  for (int s = 1; s <= 6; ++s) {
    EnrollResult e = build_template(capture(s, "frontal1"), "frontal1.ply", 0);
    w.gallery.templates.push_back(std::move(e.tmpl));
    w.gallery.subjects.push_back("cara" + std::to_string(s));
    w.gallery.template_ids.push_back(s);
    w.gallery.sources.push_back("frontal1.ply");
  }
  std::vector<PreparedProbe> prepared;
  for (int s : {2, 5}) prepared.push_back(prepare_probe(capture(s, "sonrisa"), "sonrisa.ply"));
  std::vector<ProbeFrames> probes;
  for (const PreparedProbe& p : prepared) probes.push_back(p.frames());
  IdentifySettings settings;
  settings.top_k = 0;
  settings.rerank = 3;  // 6 templates: the cascade runs
  const auto make = [] { return make_matcher("adaptive"); };
  const std::unique_ptr<Matcher> one = make();
  one->prepare(w.gallery.items());
  const auto expect = identify_batch_frames(*one, w.gallery, probes, settings);
  ASSERT_EQ(expect[0].front().subject, "cara2");
  for (const std::size_t ranks : {2u, 3u}) {
    w.shard_of.clear();
    for (std::size_t i = 0; i < 6; ++i) w.shard_of.push_back((i * 2 + 1) % ranks);
    const auto got = run_ranks(w, ranks, probes, settings, make);
    for (std::size_t r = 0; r < ranks; ++r) {
      expect_same(got[r], expect, std::to_string(ranks) + " ranks, rank " + std::to_string(r));
    }
  }
}

}  // namespace sharded_test
}  // namespace
}  // namespace mpuface
