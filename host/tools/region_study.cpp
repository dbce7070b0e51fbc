// mpuface_region_study: where on the face identity survives expressions, measured on an
// evaluation dataset (`mpuface synth` output with eval's caches, or any folder `mpuface eval`
// takes). Every (probe, template) pair is aligned by the "adaptive" matcher with the plain,
// unweighted loop (HeightWeighting off); the aligned probe's deviations are then binned into
// 10 mm cells of its canonical frame, so that regions (unions of cells) and fusion rules can be
// scored offline (scripts/region_study.py) without re-running a match.
//
//   mpuface_region_study DATASET OUT.bin [CACHE]
//
// CACHE: where `mpuface eval` keeps the dataset's enrolled gallery and prepared probes
// (REPORT_DIR/cache, or its --cache); default DATASET/cache. Missing ones are made there.
// OUT.bin: float32 [pairs][8 rows y = -20..60 mm][12 columns x = -60..60 mm][5]: points,
// inliers at 2 mm, their sum of squared deviations, inliers at 4 mm, theirs. OUT.bin.csv: one
// row a pair in the same order (probe, subject, category, gallery_subject, the plain score, the
// "score" and "full" weighted scores from adaptive-cpu). Pairs are probe-major; probes that
// failed to acquire are left out.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "eval/protocol.hpp"
#include "match/matcher.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

constexpr int kCols = 12, kRows = 8, kTerms = 5;
constexpr float kCellMm = 10, kX0 = -60, kY0 = -20;

// The per-cell sums of one aligned pair.
std::vector<float> cell_sums(const Scan& probe, const Eigen::Isometry3d& pose,
                             const TemplateGrid& grid) {
  std::vector<float> cells(kCols * kRows * kTerms, 0.0f);
  for (const Eigen::Vector3f& q : probe.points) {
    const int cx = static_cast<int>(std::floor((q.x() - kX0) / kCellMm));
    const int cy = static_cast<int>(std::floor((q.y() - kY0) / kCellMm));
    if (cx < 0 || cx >= kCols || cy < 0 || cy >= kRows) continue;
    float* c = &cells[static_cast<std::size_t>((cy * kCols + cx) * kTerms)];
    c[0] += 1;
    const TemplateSample s = sample(grid, (pose * q.cast<double>()).cast<float>());
    if (!s.valid) continue;
    const float f = s.value;
    if (std::abs(f) <= 2) c[1] += 1, c[2] += f * f;
    if (std::abs(f) <= 4) c[3] += 1, c[4] += f * f;
  }
  return cells;
}

int run(const std::filesystem::path& dataset, const std::string& out_path,
        const std::filesystem::path& cache) {
  const eval::Protocol protocol = eval::make_protocol(dataset, "frontal1", {}, true);
  std::filesystem::create_directories(cache);
  BenchGallery g = load_gallery_jobs(protocol.gallery, cache, "eval_gallery", "eval gallery",
                                     EnrollSettings{}, {}, false);
  const std::vector<BenchProbe> probes =
      load_probe_jobs(protocol.probes, cache, ProbeSettings{}, {}, "probes");
  std::vector<GalleryItem> items;
  for (std::size_t i = 0; i < g.templates.size(); ++i)
    items.push_back({&g.templates[i], &g.scans[i]});
  const std::unique_ptr<Matcher> ocl = make_matcher("adaptive", {});
  const std::unique_ptr<Matcher> cpu = make_matcher("adaptive-cpu", {});
  ocl->prepare(items);
  cpu->prepare(items);
  IcpSettings plain, score, full;
  plain.weighting = weighting_from_name("off");
  score.weighting = weighting_from_name("score");
  full.weighting = weighting_from_name("full");

  std::ofstream bin(out_path, std::ios::binary);
  std::ofstream csv(out_path + ".csv");
  if (!bin || !csv) throw Error(ErrorKind::kIo, out_path + ": cannot write");
  csv << "probe,subject,category,gallery_subject,score,score_weighted,score_full\n";
  for (std::size_t p = 0; p < probes.size(); ++p) {
    if (!probes[p].error.empty()) continue;
    const Scan& probe = probes[p].scan;
    std::vector<MatchPair> pairs;
    for (std::size_t j = 0; j < items.size(); ++j) {
      pairs.push_back({0, j, Eigen::Isometry3d::Identity()});
    }
    const std::vector<MatchResult> res = ocl->match_batch({&probe}, pairs, plain);
    const std::string label = std::filesystem::path(probes[p].path).stem().string();
    for (std::size_t j = 0; j < items.size(); ++j) {
      const std::vector<float> cells = cell_sums(probe, res[j].pose, g.templates[j].grid);
      bin.write(reinterpret_cast<const char*>(cells.data()),
                static_cast<std::streamsize>(cells.size() * sizeof(float)));
      const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
      csv << label << "," << probes[p].subject << "," << probes[p].category << "," << g.subjects[j]
          << "," << res[j].score << "," << cpu->match(probe, j, id, score).score << ","
          << cpu->match(probe, j, id, full).score << "\n";
    }
    std::fprintf(stderr, "\rprobes: %zu/%zu", p + 1, probes.size());
  }
  std::fprintf(stderr, "\n");
  return 0;
}

}  // namespace
}  // namespace mpuface

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: mpuface_region_study DATASET OUT.bin [CACHE]\n";
    return 2;
  }
  try {
    const std::filesystem::path dataset = argv[1];
    return mpuface::run(dataset, argv[2], argc == 4 ? argv[3] : dataset / "cache");
  } catch (const std::exception& e) {
    std::cerr << "mpuface_region_study: " << e.what() << "\n";
    return 1;
  }
}
