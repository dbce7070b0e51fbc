#include "eval/basin.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "face/crop.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

// SplitMix64 (Steele, Lea & Flood 2014): a portable counter-based stream, so the offsets are the
// same on every standard library (std::*_distribution are implementation-defined).
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double unit_uniform(std::uint64_t& state) {  // [0, 1) with 53 random bits
  return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
}

// Uniform on the unit sphere (Archimedes: z uniform in [-1, 1], azimuth uniform).
Eigen::Vector3d unit_vector(std::uint64_t& state) {
  const double z = 2 * unit_uniform(state) - 1;
  const double phi = 2 * std::numbers::pi * unit_uniform(state);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

const BasinCell* BasinTable::find(double angle_deg, double offset_mm) const {
  for (const BasinCell& c : cells) {
    if (c.angle_deg == angle_deg && c.offset_mm == offset_mm) return &c;
  }
  return nullptr;
}

Eigen::Isometry3d random_rigid_offset(double angle_deg, double offset_mm, std::uint64_t seed,
                                      std::uint64_t stream) {
  std::uint64_t state = seed ^ (stream * 0xd1b54a32d192ed03ull);
  splitmix64(state);  // decorrelate neighbouring streams
  const Eigen::Vector3d axis = unit_vector(state);
  const Eigen::Vector3d direction = unit_vector(state);
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180, axis).toRotationMatrix();
  m.translation() = offset_mm * direction;
  return m;
}

double pose_rms(const Eigen::Isometry3d& pose, const Scan& probe, const Scan& truth) {
  if (probe.points.size() != truth.points.size()) {
    throw Error(ErrorKind::kUsage, "pose_rms: " + std::to_string(probe.points.size()) +
                                       " probe points against " +
                                       std::to_string(truth.points.size()) + " truth points");
  }
  if (truth.points.empty()) return 0;
  double sum2 = 0;
  for (std::size_t i = 0; i < truth.points.size(); ++i) {
    sum2 += (pose * probe.points[i].cast<double>() - truth.points[i].cast<double>()).squaredNorm();
  }
  return std::sqrt(sum2 / static_cast<double>(truth.points.size()));
}

BasinTable run_basin(const Matcher& matcher, const std::vector<BasinCase>& cases,
                     const BasinSettings& settings, const IcpSettings& icp) {
  if (cases.empty()) throw Error(ErrorKind::kUsage, "basin study: no probes");
  if (settings.angles_deg.empty() || settings.offsets_mm.empty() || settings.trials < 1) {
    throw Error(ErrorKind::kUsage, "basin study: no offsets (angles, mm and trials >= 1 needed)");
  }
  // Every (cell, trial) gets its own perturbed copy of a case; stream = its running index, so a
  // cell's offsets do not change when other cells are added.
  struct Trial {
    std::size_t cell, source;
    Eigen::Isometry3d offset;
  };
  std::vector<Trial> trials;
  std::vector<Scan> probes;
  std::size_t cell = 0;
  for (const double angle : settings.angles_deg) {
    for (const double mm : settings.offsets_mm) {
      for (int t = 0; t < settings.trials; ++t) {
        const std::size_t source = static_cast<std::size_t>(t) % cases.size();
        const std::uint64_t stream = cell * 1009 + static_cast<std::uint64_t>(t);
        const Eigen::Isometry3d m = random_rigid_offset(angle, mm, settings.seed, stream);
        trials.push_back({cell, source, m});
        probes.push_back(transform_scan(cases[source].truth, m));
      }
      ++cell;
    }
  }
  std::vector<const Scan*> probe_ptrs;
  std::vector<MatchPair> pairs;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    probe_ptrs.push_back(&probes[i]);
    pairs.push_back({i, cases[trials[i].source].item, Eigen::Isometry3d::Identity()});
  }
  const std::vector<MatchResult> results = matcher.match_batch(probe_ptrs, pairs, icp);

  BasinTable table;
  std::vector<std::vector<double>> rms(cell);
  for (const double angle : settings.angles_deg) {
    for (const double mm : settings.offsets_mm) table.cells.push_back({angle, mm});
  }
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const Trial& t = trials[i];
    const Scan& truth = cases[t.source].truth;
    const double got = pose_rms(results[i].pose, probes[i], truth);
    // The true pose undoes the offset; its RMS is ~0 up to rounding for the same points.
    const double ideal = pose_rms(t.offset.inverse(), probes[i], truth);
    BasinCell& c = table.cells[t.cell];
    const bool success = std::isfinite(got) && got <= ideal + settings.success_mm;
    ++c.trials;
    c.successes += success ? 1 : 0;
    c.mean_iterations += results[i].iterations;
    rms[t.cell].push_back(std::isfinite(got) ? got : 1e9);
    table.trials.push_back({t.cell, cases[t.source].item, t.offset, got, results[i].iterations,
                            results[i].inlier_fraction, success});
  }
  for (std::size_t k = 0; k < table.cells.size(); ++k) {
    BasinCell& c = table.cells[k];
    if (c.trials) c.mean_iterations /= c.trials;
    c.median_rms_mm = median(rms[k]);
    c.max_rms_mm = rms[k].empty() ? 0 : *std::max_element(rms[k].begin(), rms[k].end());
  }
  return table;
}

}  // namespace mpuface
