// The side-by-side harness (host/match/side_by_side.hpp) on a tiny synthetic dataset (2 subjects,
// one gallery and two probe categories): the JSON keys and sane numbers, the kd-tree's
// ratio of 1, the gallery cache, the repeated-gallery mode, the normal variants, error rows and
// the usage errors.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eval/side_by_side.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using nlohmann::json;

const std::filesystem::path& dataset() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = testing::process_temp_dir("mpuface_side_by_side_");
    synth::SynthSettings s;
    s.subjects = 2;
    s.seed = 3;
    s.categories = {"frontal1", "frontal2", "sonrisa"};
    s.out = d;
    synth::generate_dataset(s);
    return d;
  }();
  return dir;
}

const BenchGallery& gallery() {
  static const BenchGallery g = load_bench_gallery(dataset(), "frontal1");
  return g;
}

const std::vector<BenchProbe>& probes() {
  static const std::vector<BenchProbe> p =
      load_bench_probes(dataset(), {"frontal2", "sonrisa"}, gallery().subjects);
  return p;
}

SideBySideSettings settings(std::vector<std::string> matchers) {
  SideBySideSettings s;
  s.matchers = std::move(matchers);
  return s;
}

TEST(MatchSideBySide, GalleryAndProbesFromTheDataset) {
  EXPECT_FALSE(gallery().from_cache);
  EXPECT_GT(gallery().enroll_seconds, 0);
  ASSERT_EQ(gallery().subjects, (std::vector<std::string>{"cara1", "cara2"}));
  ASSERT_EQ(gallery().templates.size(), 2u);
  ASSERT_EQ(gallery().scans.size(), 2u);
  EXPECT_TRUE(gallery().rejected.empty());
  ASSERT_EQ(probes().size(), 4u);
  for (const BenchProbe& p : probes()) {
    EXPECT_TRUE(p.error.empty()) << p.path << ": " << p.error;
    EXPECT_GT(p.scan.points.size(), 500u);
    EXPECT_TRUE(p.category == "frontal2" || p.category == "sonrisa");
  }
  // Prepared probes are cached too: the second load reads them back unchanged.
  const std::vector<BenchProbe> again_probes =
      load_bench_probes(dataset(), {"frontal2", "sonrisa"}, gallery().subjects);
  ASSERT_EQ(again_probes.size(), probes().size());
  for (std::size_t i = 0; i < again_probes.size(); ++i) {
    EXPECT_FALSE(probes()[i].cached);
    EXPECT_TRUE(again_probes[i].cached);
    EXPECT_EQ(again_probes[i].scan.points, probes()[i].scan.points);
    EXPECT_EQ(again_probes[i].scan.normals, probes()[i].scan.normals);
  }
  // The second load comes from the cache, with the same templates and scans.
  const BenchGallery again = load_bench_gallery(dataset(), "frontal1");
  EXPECT_TRUE(again.from_cache);
  ASSERT_EQ(again.subjects, gallery().subjects);
  for (std::size_t i = 0; i < again.templates.size(); ++i) {
    EXPECT_EQ(again.templates[i].grid.payload_bytes(), gallery().templates[i].grid.payload_bytes());
    EXPECT_EQ(again.scans[i].points, gallery().scans[i].points);
  }
  // Other enrollment settings are another key: enrolled again.
  EnrollSettings coarse;
  coarse.bake.voxel_mm = 2.0f;
  EXPECT_FALSE(load_bench_gallery(dataset(), "frontal1", coarse).from_cache);
}

TEST(MatchSideBySide, JsonKeysAndSaneNumbers) {
  const SideBySideReport r =
      run_side_by_side(gallery(), probes(), settings({"adaptive-cpu", "kdtree"}));
  const json j = json::parse(bench_json(r));
  for (const char* key : {"threads", "device", "probe_points", "iterations", "matchers"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["iterations"], IcpSettings{}.max_iterations);
  EXPECT_GT(j["probe_points"].get<double>(), 500);
  ASSERT_EQ(j["matchers"].size(), 2u);
  for (const auto& [name, m] : j["matchers"].items()) {
    for (const char* key : {"ms_per_match", "matches_per_s", "ratio_vs_kdtree", "rank1"}) {
      ASSERT_TRUE(m.contains(key)) << name << " " << key;
      ASSERT_TRUE(m[key].is_number()) << name << " " << key;
    }
    const double ms = m["ms_per_match"];
    EXPECT_GT(ms, 0) << name;
    EXPECT_NEAR(m["matches_per_s"].get<double>(), 1000.0 / ms, 1e-6 * 1000.0 / ms) << name;
    EXPECT_GE(m["rank1"].get<double>(), 0.0);
    EXPECT_LE(m["rank1"].get<double>(), 1.0);
    EXPECT_EQ(m["rank1_total"], 4);
    EXPECT_EQ(m["pairs"], 8);  // 4 probes x 2 items
    EXPECT_GT(m["mean_iterations"].get<double>(), 0);
  }
  EXPECT_EQ(j["matchers"]["kdtree"]["ratio_vs_kdtree"], 1.0);
  EXPECT_EQ(j["matchers"]["kdtree"]["cpu_ratio_vs_kdtree"], 1.0);
  EXPECT_GT(j["matchers"]["adaptive-cpu"]["cpu_ms_per_match"].get<double>(), 0);
  EXPECT_GT(j["matchers"]["adaptive-cpu"]["ratio_vs_kdtree"].get<double>(), 0);
  EXPECT_TRUE(j["kdtree_reference"]["listed"]);
  EXPECT_EQ(j["probes"]["total"], 4);
  // Two distinct faces a subject apart: the harness finds the right one for the frontal probes.
  EXPECT_EQ(j["matchers"]["adaptive-cpu"]["rank1_per_category"]["frontal2"]["hits"], 2);
  const std::string table = bench_table(r);
  EXPECT_NE(table.find("| adaptive-cpu | "), std::string::npos) << table;
  EXPECT_NE(table.find("| kdtree | "), std::string::npos) << table;
  EXPECT_NE(table.find(" frontal2 |"), std::string::npos) << table;
}

TEST(MatchSideBySide, RepeatedGalleryAndSmallerGallery) {
  const SideBySideReport base = run_side_by_side(gallery(), probes(), settings({"adaptive-cpu"}));
  SideBySideSettings s = settings({"adaptive-cpu"});
  s.gallery_size = 5;
  const SideBySideReport rep = run_side_by_side(gallery(), probes(), s);
  EXPECT_EQ(rep.gallery_items, 5u);
  EXPECT_EQ(rep.distinct_subjects, 2u);
  EXPECT_TRUE(rep.repeated_gallery);
  ASSERT_EQ(rep.rows.size(), 1u);
  EXPECT_EQ(rep.rows[0].pairs, 4u * 5u);
  // The copies match like their originals: the same rank-1 over the distinct subjects.
  EXPECT_EQ(rep.rows[0].rank1.hits, base.rows[0].rank1.hits);
  EXPECT_EQ(rep.rows[0].rank1.total, 4u);
  EXPECT_NEAR(rep.rows[0].mean_iterations, base.rows[0].mean_iterations, 1.0);
  EXPECT_NE(
      json::parse(bench_json(rep))["gallery"]["rank1_over"].get<std::string>().find("distinct"),
      std::string::npos);
  // kdtree not listed: timed anyway on a subset, so the ratio is there.
  EXPECT_FALSE(rep.kdtree_listed);
  EXPECT_GT(rep.kdtree_reference_pairs, 0u);
  EXPECT_GT(rep.rows[0].ratio_vs_kdtree, 0);
  // Gallery of one: only the first subject's probes, all right by construction.
  s.gallery_size = 1;
  const SideBySideReport one = run_side_by_side(gallery(), probes(), s);
  EXPECT_EQ(one.gallery_items, 1u);
  EXPECT_EQ(one.probes, 2u);
  EXPECT_EQ(one.rows[0].rank1.hits, 2u);
}

TEST(MatchSideBySide, NormalVariantsAndBasinRows) {
  SideBySideSettings s = settings({"adaptive-cpu", "kdtree"});
  s.normal = NormalChoice::kBoth;
  s.basin = true;
  s.basin_settings.angles_deg = {0, 10};
  s.basin_settings.offsets_mm = {0, 10};
  s.basin_settings.trials = 2;
  const SideBySideReport r = run_side_by_side(gallery(), probes(), s);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].name, "adaptive-cpu");
  EXPECT_EQ(r.rows[1].name, "adaptive-cpu[probe]");
  EXPECT_EQ(r.rows[1].normal, CorrespondenceNormal::kProbeNormal);
  EXPECT_EQ(r.rows[2].name, "kdtree");  // baselines get one row
  const json j = json::parse(bench_json(r));
  ASSERT_TRUE(j.contains("basin"));
  for (const MatcherRow& row : r.rows) {
    ASSERT_TRUE(row.has_basin) << row.name << ": " << row.basin_error;
    ASSERT_EQ(row.basin.cells.size(), 4u);
    EXPECT_EQ(row.basin.find(0, 0)->successes, 2) << row.name;
    EXPECT_EQ(j["basin"][row.name]["cells"].size(), 4u);
  }
  EXPECT_NE(bench_table(r).find("convergence basin"), std::string::npos);
}

TEST(MatchSideBySide, NaivePeerOnTheRawCapturesOfTheSamePairs) {
  BenchRun run;
  run.dataset = dataset();
  run.probe_categories = {"frontal2", "sonrisa"};
  run.side.matchers = {"kdtree", "kdtree-centroid"};
  const SideBySideReport r = run_bench(run);
  ASSERT_EQ(r.rows.size(), 2u);
  const MatcherRow& peer = r.rows[1];
  ASSERT_TRUE(peer.error.empty()) << peer.error;
  EXPECT_EQ(peer.pairs, r.rows[0].pairs);  // the same pairs as the kd-tree's
  EXPECT_EQ(peer.rank1.total, 4u);
  EXPECT_EQ(peer.per_category.at("frontal2").hits, 2u);
  EXPECT_GT(peer.ratio_vs_kdtree, 0);
  EXPECT_GT(peer.mean_inlier_fraction, 0.5);
  // Without the raw captures (run_side_by_side on the plain loaders) it is an error row.
  const SideBySideReport bare =
      run_side_by_side(gallery(), probes(), settings({"kdtree-centroid"}));
  EXPECT_NE(bare.rows[0].error.find("raw captures are not loaded"), std::string::npos)
      << bare.rows[0].error;
}

// Fails in prepare(): the harness must show an error row and carry on with the others.
class BrokenMatcher final : public Matcher {
 public:
  std::string name() const override { return "broken"; }
  void prepare(const std::vector<GalleryItem>&) override {
    throw Error(ErrorKind::kInternal, "broken: not built yet");
  }
  MatchResult match(const Scan&, std::size_t, const Eigen::Isometry3d&,
                    const IcpSettings&) const override {
    return {};
  }
};

TEST(MatchSideBySide, AThrowingMatcherIsAnErrorRow) {
  SideBySideSettings s = settings({"embree-ray", "kdtree"});
  s.factory = [](const std::string& name, const MatcherOptions& o) -> std::unique_ptr<Matcher> {
    if (name == "embree-ray") return std::make_unique<BrokenMatcher>();
    return make_matcher(name, o);
  };
  const SideBySideReport r = run_side_by_side(gallery(), probes(), s);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].error, "broken: not built yet");
  EXPECT_TRUE(r.rows[1].error.empty());
  EXPECT_EQ(r.rows[1].ratio_vs_kdtree, 1.0);
  const json j = json::parse(bench_json(r));
  EXPECT_EQ(j["matchers"]["embree-ray"]["error"], "broken: not built yet");
  EXPECT_TRUE(j["matchers"]["embree-ray"]["ms_per_match"].is_null());
  EXPECT_NE(bench_table(r).find("| embree-ray | error: broken"), std::string::npos);
}

TEST(MatchSideBySide, UsageErrors) {
  auto kind_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::kInternal;  // nothing thrown: not what these cases want
  };
  const auto usage = ErrorKind::kUsage;
  EXPECT_EQ(kind_of([] {
              expand_matchers({"adaptive-cpu", "nope"}, NormalChoice::kGradient);
            }),
            usage);
  EXPECT_EQ(kind_of([] { expand_matchers({}, NormalChoice::kGradient); }), usage);
  EXPECT_EQ(kind_of([] { expand_matchers({"kdtree[sideways]"}, NormalChoice::kGradient); }), usage);
  EXPECT_EQ(kind_of([] { run_side_by_side(gallery(), probes(), settings({"nope"})); }), usage);
  EXPECT_EQ(kind_of([] { run_side_by_side(gallery(), probes(), settings({})); }), usage);
  EXPECT_EQ(kind_of([] { run_side_by_side(BenchGallery{}, {}, settings({"kdtree"})); }), usage);
  // run_bench checks the names before enrolling anything (a missing dataset is not reached).
  BenchRun run;
  run.dataset = dataset() / "missing";
  run.side.matchers = {"nope"};
  EXPECT_EQ(kind_of([&] { run_bench(run); }), usage);
  run.side.matchers = {"kdtree"};
  EXPECT_EQ(kind_of([&] { run_bench(run); }), ErrorKind::kIo);
  EXPECT_EQ(kind_of([] { load_bench_gallery(dataset(), "izquierda"); }), usage);
  // Explicit suffixes pin one row each.
  const std::vector<MatcherRow> rows =
      expand_matchers({"adaptive-cpu[probe]", "kdtree", "kdtree"}, NormalChoice::kBoth);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].name, "adaptive-cpu[probe]");
  EXPECT_EQ(rows[1].name, "kdtree");
}

}  // namespace
}  // namespace mpuface
