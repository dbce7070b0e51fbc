// The Engine under concurrency: identifies batched together, enroll / remove visible to
// identifies that start after they return, and the batcher's group commit on its own.
#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "api/batcher.hpp"
#include "api/engine_testing.hpp"
#include "api_engine_test_util.hpp"
#include "mpuface/engine.hpp"

namespace mpuface {
namespace {

using testing::copy_base_gallery;
using testing::engine_scan;

TEST(ApiEngineConcurrency, ConcurrentIdentifiesAreBatchedAndSeeEnrollsThatReturned) {
  EngineSettings s;
  std::unique_ptr<Engine> e;
  ASSERT_TRUE(Engine::open(copy_base_gallery("concurrency").string(), s, e).ok());
  const Scan probe = engine_scan(2, "frontal2");
  IdentifyResult serial;
  ASSERT_TRUE(e->identify(probe, 0, serial).ok());
  // The 4 clients' first probes are matched in one batch, whatever the scheduler does: the batcher
  // holds the next batch until they are all queued.
  EngineTesting::batcher(*e).hold_next_batch_until(4);

  const Scan s4 = engine_scan(4, "frontal1");
  std::atomic<bool> enrolled{false};
  std::atomic<int> saw_s4_after{0}, errors{0}, mismatches{0};
  const auto client = [&] {
    for (int round = 0; round < 3; ++round) {
      const bool after = enrolled.load();
      IdentifyResult r;
      if (!e->identify(probe, 0, r).ok()) {
        ++errors;
        continue;
      }
      bool has_s4 = false;
      for (const RankedCandidate& c : r.candidates) {
        has_s4 |= c.subject == "s4";
        if (c.subject == "s2" && c.score != serial.candidates[0].score) ++mismatches;
      }
      if (after && !has_s4) ++errors;  // an enroll that returned must be visible
      if (after) ++saw_s4_after;
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) threads.emplace_back(client);
  Enrollment en;
  const Status st = e->enroll(s4, "s4", en);
  enrolled = true;
  for (std::thread& t : threads) t.join();
  ASSERT_TRUE(st.ok()) << st.message;
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(mismatches, 0) << "the mate's score does not depend on the batch";
  const EngineStats stats = e->stats();
  EXPECT_EQ(stats.identifies, 13u);
  EXPECT_EQ(stats.batched_probes, 13u);
  EXPECT_LE(stats.batches, stats.identifies - 3) << "the 4 held probes shared one batch";

  IdentifyResult last;
  ASSERT_TRUE(e->identify(engine_scan(4, "frontal2"), 1, last).ok());
  EXPECT_EQ(last.candidates.at(0).subject, "s4");
  ASSERT_TRUE(e->remove("s4").ok());
  ASSERT_TRUE(e->identify(engine_scan(4, "frontal2"), 0, last).ok());
  for (const RankedCandidate& c : last.candidates) EXPECT_NE(c.subject, "s4");
}

using api::IdentifyBatcher;

IdentifyBatcher::BatchRun fake_run(const std::vector<ProbeFrames>& probes) {
  IdentifyBatcher::BatchRun r;
  r.templates = 7;
  for (const ProbeFrames& p : probes) {
    Candidate c;
    c.subject = "n" + std::to_string(p.front()->points.size()) +
                (p.size() > 1 ? "+" + std::to_string(p.size() - 1) : "");
    r.candidates.push_back({c});
  }
  return r;
}

TEST(ApiBatcher, ALoneProbeRunsAtOnceAndGetsItsOwnResult) {
  IdentifyBatcher b(8, 0, fake_run);
  Scan p;
  p.points.resize(3);
  const api::BatchOutcome o = b.submit(p);
  EXPECT_EQ(o.batch_probes, 1u);
  EXPECT_EQ(o.templates, 7u);
  EXPECT_EQ(o.candidates.at(0).subject, "n3");
  EXPECT_EQ(b.batches(), 1u);
}

TEST(ApiBatcher, ProbesQueuedDuringABatchGoTogetherUpToMaxBatch) {
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<int> runs{0};
  IdentifyBatcher b(4, 0, [&](const std::vector<ProbeFrames>& probes) {
    if (runs++ == 0) gate.wait();  // the first batch blocks until every probe is queued
    return fake_run(probes);
  });
  std::vector<Scan> scans(10);
  for (std::size_t i = 0; i < scans.size(); ++i) scans[i].points.resize(i);
  std::vector<std::future<api::BatchOutcome>> out;
  out.push_back(std::async(std::launch::async, [&] { return b.submit(scans[0]); }));
  while (b.batches() == 0) std::this_thread::yield();
  for (std::size_t i = 1; i < scans.size(); ++i) {
    out.push_back(std::async(std::launch::async, [&, i] { return b.submit(scans[i]); }));
  }
  while (b.queued() < 9) std::this_thread::yield();  // the 9 are queued (no timing assumption)
  release.set_value();
  std::size_t total = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const api::BatchOutcome o = out[i].get();
    EXPECT_EQ(o.candidates.at(0).subject, "n" + std::to_string(i));  // its own result
    EXPECT_LE(o.batch_probes, 4u);
    ++total;
  }
  EXPECT_EQ(total, 10u);
  EXPECT_EQ(b.probes(), 10u);
  EXPECT_EQ(b.batches(), 4u);  // 1, then the 9 queued ones as 4 + 4 + 1
}

TEST(ApiBatcher, ABatchsExceptionReachesEveryProbeInIt) {
  IdentifyBatcher b(8, 0, [](const std::vector<ProbeFrames>&) -> IdentifyBatcher::BatchRun {
    throw std::runtime_error("device lost");
  });
  b.hold_next_batch_until(2);  // both probes in the one failing batch
  Scan p;
  auto f1 = std::async(std::launch::async, [&] { return b.submit(p); });
  auto f2 = std::async(std::launch::async, [&] { return b.submit(p); });
  EXPECT_THROW(f1.get(), std::runtime_error);
  EXPECT_THROW(f2.get(), std::runtime_error);
  EXPECT_EQ(b.batches(), 1u);
}

TEST(ApiBatcher, AHeldBatchWaitsForItsProbesThenTakesThemTogether) {
  IdentifyBatcher b(8, 0, fake_run);
  b.hold_next_batch_until(3);
  std::vector<Scan> scans(3);
  std::vector<std::future<api::BatchOutcome>> out;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    scans[i].points.resize(i);
    out.push_back(std::async(std::launch::async, [&, i] { return b.submit(scans[i]); }));
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const api::BatchOutcome o = out[i].get();
    EXPECT_EQ(o.batch_probes, 3u);
    EXPECT_EQ(o.candidates.at(0).subject, "n" + std::to_string(i));
  }
  EXPECT_EQ(b.batches(), 1u);
  // The hold was for one batch: a lone probe afterwards runs at once.
  Scan lone;
  EXPECT_EQ(b.submit(lone).batch_probes, 1u);
}

}  // namespace
}  // namespace mpuface
