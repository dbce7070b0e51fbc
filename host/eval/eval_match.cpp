// The matching and scoring steps of run_eval (eval.cpp): every matcher on all pairs, and the
// metrics per category, over all probes and by gallery size.
#include "eval/eval_match.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/clock.hpp"
#include "enroll/calibrate.hpp"
#include "enroll/cohort.hpp"
#include "eval/metrics.hpp"
#include "match/matcher.hpp"

namespace mpuface::eval {

using Clock = std::chrono::steady_clock;

namespace {

// The cohort statistics of every item (the gallery's scans, at most s.cohort_subjects subjects,
// as members) and m.scores normalised by them, in place.
void normalise(MatcherEval& m, const EvalSettings& s, const Matcher& matcher,
               const BenchGallery& gallery, const EvalProgress& progress) {
  const std::vector<std::string> subjects(
      gallery.subjects.begin(),
      gallery.subjects.begin() +
          static_cast<std::ptrdiff_t>(std::min(gallery.subjects.size(), gallery.scans.size())));
  const std::vector<CohortMember> members = cohort_members(
      subjects, [&](std::size_t i) { return gallery.scans[i]; }, s.cohort_subjects,
      s.probe.spacing_mm);
  const std::string stage = "cohort " + m.name;
  const std::vector<double> cohort = cohort_scores(matcher, m.scores.gallery_subjects, members,
                                                   s.icp, [&](std::size_t done, std::size_t all) {
                                                     if (progress) progress(stage, done, all);
                                                   });
  const std::vector<CohortStats> stats =
      cohort_statistics(cohort, members.size(), m.scores.gallery_subjects.size());
  const CohortScale scale = cohort_scale(stats);
  // What `mpuface calibrate` would store for this gallery, from the same matches.
  if (members.size() >= 2) {
    std::vector<std::string> member_subjects;
    for (const CohortMember& c : members) member_subjects.push_back(c.subject);
    m.calibration = calibrate_thresholds(cohort, member_subjects, m.scores.gallery_subjects, stats,
                                         scale, s.norm, CalibrationTargets{}, s.probe_norm);
    m.raw_scores = m.scores.scores;
  }
  const bool any = std::any_of(stats.begin(), stats.end(), [&](const CohortStats& t) {
    return t.members >= s.norm.min_members;
  });
  if (!scale.valid() || !any) return;  // too few members: the raw scores stay
  const std::size_t cols = m.scores.cols();
  for (std::size_t p = 0; p < m.scores.rows(); ++p) {
    for (std::size_t g = 0; g < cols; ++g) {
      double& v = m.scores.scores[p * cols + g];
      v = normalise_score(v, stats[g], scale, s.norm);
    }
  }
  m.cohort_members = members.size();
  m.normalised = true;
}

// The closed-set figures count the mated searches only (every probe without left-out
// subjects); the probes of subjects left out are the non-mated searches of the open set.
// The calibration's decisions on the probes: verify on every (probe, template) pair's raw score,
// identify on the ranks (normalised scores where the matrix is normalised).
CalibratedDecisions calibrated_decisions(const MatcherEval& m,
                                         const std::vector<std::size_t>& mated,
                                         const std::vector<std::size_t>& non_mated) {
  CalibratedDecisions d;
  const GalleryCalibration& c = *m.calibration;
  const ScoreMatrix& s = m.scores;
  std::size_t false_matches = 0, misses = 0;
  for (std::size_t p = 0; p < s.rows(); ++p) {
    for (std::size_t g = 0; g < s.cols(); ++g) {
      const double v = m.raw_scores.empty() ? s.at(p, g) : m.raw_scores[p * s.cols() + g];
      if (std::isnan(v)) continue;
      if (s.probe_subjects[p] == s.gallery_subjects[g]) {
        ++d.genuine;
        misses += v < c.verify_threshold ? 1 : 0;
      } else {
        ++d.impostor;
        false_matches += v >= c.verify_threshold ? 1 : 0;
      }
    }
  }
  d.verify_fmr = d.impostor ? double(false_matches) / double(d.impostor) : 0.0;
  d.verify_fnmr = d.genuine ? double(misses) / double(d.genuine) : 0.0;
  d.mated = mated.size();
  d.non_mated = non_mated.size();
  const OpenSetRates at = open_set_rates(
      m.ranks, mated, non_mated, c.identify_threshold,
      c.probe_norm_weight != 0 ? OpenSetScore::kProbeNormalised : OpenSetScore::kTop);
  d.identify_fnir = at.fnir;
  d.identify_fpir = at.fpir;
  return d;
}

std::vector<std::size_t> mated_rows(const EvalReport& r) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < r.probes.size(); ++i) {
    if (!r.probes[i].non_mated) rows.push_back(i);
  }
  return rows;
}

}  // namespace

// The matcher on every (acquired probe x template) pair, in chunks of probes so that progress
// shows; NaN rows for the probes that were not acquired.
void run_matcher(MatcherEval& m, const EvalSettings& s, const std::vector<GalleryItem>& items,
                 const std::vector<BenchProbe>& probes, const EvalProgress& progress,
                 const BenchGallery* cohort) {
  const MatcherOptions options{s.device, s.threads};
  std::unique_ptr<Matcher> matcher = make_matcher(m.name, options);
  matcher->prepare(items);
  // Every frame of every acquired probe (its own, then its alternatives): rows[f] is frame f's
  // probe, whose score on an item is the best over its frames (identify.hpp's ProbeFrames).
  std::vector<std::size_t> rows;
  std::vector<const Scan*> scans;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!probes[i].error.empty()) continue;
    rows.push_back(i);
    scans.push_back(&probes[i].scan);
    for (const Scan& alt : probes[i].alternatives) {
      rows.push_back(i);
      scans.push_back(&alt);
    }
  }
  const std::size_t cols = items.size();
  m.scores.scores.assign(probes.size() * cols, std::numeric_limits<double>::quiet_NaN());
  if (!scans.empty() && cols > 0) {
    matcher->match_batch(scans, {{0, 0, Eigen::Isometry3d::Identity()}}, s.icp);  // warm-up
  }
  // Chunks of about 2,000 pairs: one OpenCL launch each, and a progress step.
  const std::size_t chunk = std::max<std::size_t>(1, 2000 / std::max<std::size_t>(cols, 1));
  const std::string stage = "match " + m.name;
  if (progress) progress(stage, 0, scans.size());
  double wall = 0, cpu = 0;
  for (std::size_t first = 0; first < scans.size(); first += chunk) {
    const std::size_t last = std::min(scans.size(), first + chunk);
    std::vector<MatchPair> pairs;
    pairs.reserve((last - first) * cols);
    for (std::size_t p = first; p < last; ++p) {
      for (std::size_t g = 0; g < cols; ++g) pairs.push_back({p, g, Eigen::Isometry3d::Identity()});
    }
    const double cpu0 = process_cpu_ms();
    const auto t0 = Clock::now();
    const std::vector<MatchResult> results = matcher->match_batch(scans, pairs, s.icp);
    wall += seconds_since(t0);
    cpu += process_cpu_ms() - cpu0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      double& v = m.scores.scores[rows[pairs[k].probe] * cols + pairs[k].item];
      if (std::isnan(v) || results[k].score > v) v = results[k].score;
    }
    m.pairs += pairs.size();
    if (progress) progress(stage, last, scans.size());
  }
  m.wall_s = wall;
  if (m.pairs > 0) {
    m.ms_per_match = 1000.0 * wall / static_cast<double>(m.pairs);
    m.cpu_ms_per_match = cpu / static_cast<double>(m.pairs);
  }
  if (cohort && s.norm.enabled && cols > 0) normalise(m, s, *matcher, *cohort, progress);
}

void score(MatcherEval& m, const EvalReport& r, const EvalSettings& s) {
  m.ranks = probe_ranks(m.scores, s.probe_norm);
  const std::vector<std::size_t> mated = mated_rows(r);
  m.all = identification(m.ranks, mated, s.max_rank);
  for (const std::string& c : r.categories) {
    std::vector<std::size_t> rows;
    for (const std::size_t i : mated) {
      if (r.probes[i].category == c) rows.push_back(i);
    }
    m.categories[c] = identification(m.ranks, rows, s.max_rank);
  }
  std::vector<std::size_t> non_mated;
  for (std::size_t i = 0; i < r.probes.size(); ++i) {
    if (r.probes[i].non_mated) non_mated.push_back(i);
  }
  if (!non_mated.empty()) {
    m.open_set = open_set(m.ranks, mated, non_mated);
    m.open_set_probe_norm = open_set(m.ranks, mated, non_mated, {0.1, 0.05, 0.01, 0.001},
                                     OpenSetScore::kProbeNormalised);
  }
  if (m.calibration) m.calibrated = calibrated_decisions(m, mated, non_mated);
  m.verify = verification(m.scores);
  m.histograms = score_histograms(m.scores, s.histogram_bins);
}

// Rank-1 against the first N gallery columns, for each N asked for (at most the gallery).
void score_scale(EvalReport& r, const EvalSettings& s) {
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty()) continue;
    for (const std::size_t wanted : s.gallery_sizes) {
      const std::size_t n = std::min(wanted, m.scores.cols());
      ScoreMatrix sub;
      sub.probe_labels = m.scores.probe_labels;
      sub.probe_subjects = m.scores.probe_subjects;
      sub.gallery_labels.assign(m.scores.gallery_labels.begin(),
                                m.scores.gallery_labels.begin() + n);
      sub.gallery_subjects.assign(m.scores.gallery_subjects.begin(),
                                  m.scores.gallery_subjects.begin() + n);
      sub.scores.reserve(sub.rows() * n);
      for (std::size_t p = 0; p < sub.rows(); ++p) {
        for (std::size_t g = 0; g < n; ++g) sub.scores.push_back(m.scores.at(p, g));
      }
      const std::vector<std::size_t> all = mated_rows(r);
      ScaleRow row;
      row.matcher = m.name;
      row.gallery_size = n;
      row.id = identification(probe_ranks(sub), all, s.max_rank);
      row.ms_per_probe = m.ms_per_match * static_cast<double>(n);
      r.scale.push_back(std::move(row));
    }
  }
}

}  // namespace mpuface::eval
