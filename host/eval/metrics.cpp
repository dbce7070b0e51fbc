// Identification and verification rates from a score matrix. Terms after ISO/IEC
// 19795-1 (FMR/FNMR over completed comparisons, CMC(R) = 1 - FNIR(N,R,0)); the EER after
// bob.measure; the Clopper-Pearson interval is in clopper_pearson.cpp.
#include "eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "mpuface/error.hpp"

namespace mpuface::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Subjects as small integers, numbered by first appearance in the gallery, so that the 3.7M
// comparisons of a 366 x 10,000 run compare ints rather than strings.
struct SubjectIndex {
  std::vector<std::string> names;  // id -> subject
  std::vector<int> gallery;        // template -> id
  std::vector<int> probe;          // probe -> id of its mate subject, -1 when none enrolled

  explicit SubjectIndex(const ScoreMatrix& m) {
    std::unordered_map<std::string, int> ids;
    gallery.reserve(m.cols());
    for (const std::string& s : m.gallery_subjects) {
      const auto [it, added] = ids.emplace(s, static_cast<int>(names.size()));
      if (added) names.push_back(s);
      gallery.push_back(it->second);
    }
    probe.reserve(m.rows());
    for (const std::string& s : m.probe_subjects) {
      const auto it = ids.find(s);
      probe.push_back(it == ids.end() ? -1 : it->second);
    }
  }
};

void check_unique(const std::vector<std::string>& labels, const char* what) {
  std::unordered_set<std::string> seen;
  seen.reserve(labels.size());
  for (const std::string& l : labels) {
    if (!seen.insert(l).second) {
      throw Error(ErrorKind::kUsage, std::string("score matrix: ") + what + " label '" + l +
                                         "' appears more than once");
    }
  }
}

void check_rows(const std::vector<std::size_t>& rows, std::size_t n, const char* what) {
  for (std::size_t r : rows) {
    if (r >= n) {
      throw Error(ErrorKind::kUsage, std::string(what) + ": row " + std::to_string(r) +
                                         " is out of range (" + std::to_string(n) + " probes)");
    }
  }
}

double share(std::size_t k, std::size_t n) {
  return n == 0 ? 0.0 : static_cast<double>(k) / static_cast<double>(n);
}

}  // namespace

void ScoreMatrix::validate() const {
  auto fail = [](const std::string& what) {
    throw Error(ErrorKind::kUsage, "score matrix: " + what);
  };
  if (probe_subjects.size() != probe_labels.size()) {
    fail(std::to_string(probe_labels.size()) + " probe labels but " +
         std::to_string(probe_subjects.size()) + " probe subjects");
  }
  if (gallery_subjects.size() != gallery_labels.size()) {
    fail(std::to_string(gallery_labels.size()) + " gallery labels but " +
         std::to_string(gallery_subjects.size()) + " gallery subjects");
  }
  if (scores.size() != rows() * cols()) {
    fail(std::to_string(scores.size()) + " scores for " + std::to_string(rows()) + " probes x " +
         std::to_string(cols()) + " templates");
  }
  check_unique(probe_labels, "probe");
  check_unique(gallery_labels, "gallery");
}

std::vector<ProbeRank> probe_ranks(const ScoreMatrix& m, const ProbeNormSettings& probe_norm) {
  m.validate();
  const SubjectIndex index(m);
  const std::size_t subjects = index.names.size();
  std::vector<ProbeRank> out(m.rows());
  std::vector<double> best(subjects);  // per subject: best score over its templates, NaN = none
  for (std::size_t p = 0; p < m.rows(); ++p) {
    std::fill(best.begin(), best.end(), kNaN);
    for (std::size_t g = 0; g < m.cols(); ++g) {
      const double s = m.at(p, g);
      double& b = best[static_cast<std::size_t>(index.gallery[g])];
      if (!std::isnan(s) && (std::isnan(b) || s > b)) b = s;
    }
    const int mate = index.probe[p];
    ProbeRank& r = out[p];
    r.genuine = mate < 0 ? kNaN : best[static_cast<std::size_t>(mate)];
    r.best_impostor = kNaN;
    std::size_t at_least_as_good = 0;
    for (std::size_t id = 0; id < subjects; ++id) {
      if (static_cast<int>(id) == mate || std::isnan(best[id])) continue;
      // The first subject in gallery order wins a tie for best impostor (deterministic).
      if (std::isnan(r.best_impostor) || best[id] > r.best_impostor) {
        r.best_impostor = best[id];
        r.best_impostor_subject = index.names[id];
      }
      if (!std::isnan(r.genuine) && best[id] >= r.genuine) ++at_least_as_good;
    }
    // Ties count against the mate (a pessimistic rank); no mate or no score -> 0, a miss.
    r.rank = std::isnan(r.genuine) ? 0 : 1 + at_least_as_good;
    std::vector<double> ranked;
    for (const double b : best) {
      if (!std::isnan(b)) ranked.push_back(b);
    }
    std::sort(ranked.begin(), ranked.end(), std::greater<>());
    r.decision =
        ranked.empty()
            ? kNaN
            : probe_normalised(ranked.front(),
                               std::vector<double>(ranked.begin() + 1, ranked.end()), probe_norm);
  }
  return out;
}

Identification identification(const std::vector<ProbeRank>& ranks,
                              const std::vector<std::size_t>& rows, std::size_t max_rank) {
  check_rows(rows, ranks.size(), "identification");
  Identification id;
  id.probes = rows.size();
  // hist[r] = probes whose mate is at rank r (1..max_rank); rank 0 and deeper ranks are misses.
  std::vector<std::size_t> hist(max_rank + 1, 0);
  for (std::size_t row : rows) {
    const std::size_t rank = ranks[row].rank;
    if (rank >= 1 && rank <= max_rank) ++hist[rank];
    if (rank == 1) ++id.hits;
  }
  id.rank1 = share(id.hits, id.probes);
  id.rank1_ci = clopper_pearson(id.hits, id.probes);
  id.cmc.resize(max_rank);
  std::size_t cumulative = 0;
  for (std::size_t r = 1; r <= max_rank; ++r) {
    cumulative += hist[r];
    id.cmc[r - 1] = share(cumulative, id.probes);
  }
  return id;
}

Verification verification(const ScoreMatrix& m, const std::vector<std::size_t>& rows) {
  m.validate();
  check_rows(rows, m.rows(), "verification");
  const SubjectIndex index(m);
  std::vector<double> gen, imp;
  Verification v;
  auto collect = [&](std::size_t p) {
    const int mate = index.probe[p];
    for (std::size_t g = 0; g < m.cols(); ++g) {
      const double s = m.at(p, g);
      if (std::isnan(s)) {
        ++v.not_compared;  // failure to acquire: not a completed comparison (19795-1)
      } else if (index.gallery[g] == mate) {
        gen.push_back(s);
      } else {
        imp.push_back(s);
      }
    }
  };
  if (rows.empty()) {
    gen.reserve(m.rows());
    imp.reserve(m.scores.size());
    for (std::size_t p = 0; p < m.rows(); ++p) collect(p);
  } else {
    for (std::size_t p : rows) collect(p);
  }
  v.genuine = gen.size();
  v.impostor = imp.size();
  v.eer = v.eer_threshold = kNaN;
  v.fnmr_at_fmr_1e2 = v.fnmr_at_fmr_1e3 = kNaN;
  v.threshold_at_fmr_1e2 = v.threshold_at_fmr_1e3 = kNaN;
  // FMR or FNMR has no denominator: no curve, every rate undefined (NaN).
  if (gen.empty() || imp.empty()) return v;

  // Sort once, then sweep the distinct scores upwards: at threshold t, the genuine scores
  // already passed are < t (false non-matches), the impostor scores not yet passed are >= t.
  std::sort(gen.begin(), gen.end());
  std::sort(imp.begin(), imp.end());
  const double ng = static_cast<double>(gen.size()), ni = static_cast<double>(imp.size());
  v.curve.reserve(gen.size() + imp.size() + 1);  // at most one point per score
  std::size_t i = 0, j = 0;
  while (i < gen.size() || j < imp.size()) {
    const double t = i == gen.size() ? imp[j] : j == imp.size() ? gen[i] : std::min(gen[i], imp[j]);
    v.curve.push_back({t, static_cast<double>(imp.size() - j) / ni, static_cast<double>(i) / ng});
    while (i < gen.size() && gen[i] == t) ++i;
    while (j < imp.size() && imp[j] == t) ++j;
  }
  // The lowest score already gives FMR = 1, FNMR = 0; just above the highest: FMR 0, FNMR 1.
  const double top = std::max(gen.back(), imp.back());
  v.curve.push_back({std::nextafter(top, kInf), 0.0, 1.0});

  // bob.measure: the EER is (FMR + FNMR) / 2 at the point where they are closest (the first
  // such point, by ascending threshold, on a tie).
  double gap = kInf;
  for (const OperatingPoint& pt : v.curve) {
    const double d = std::abs(pt.fmr - pt.fnmr);
    if (d < gap) {
      gap = d;
      v.eer = (pt.fmr + pt.fnmr) / 2;
      v.eer_threshold = pt.threshold;
    }
  }
  const OperatingPoint at2 = fnmr_at_fmr(v.curve, 1e-2), at3 = fnmr_at_fmr(v.curve, 1e-3);
  v.fnmr_at_fmr_1e2 = at2.fnmr;
  v.threshold_at_fmr_1e2 = at2.threshold;
  v.fnmr_at_fmr_1e3 = at3.fnmr;
  v.threshold_at_fmr_1e3 = at3.threshold;
  return v;
}

OperatingPoint fnmr_at_fmr(const std::vector<OperatingPoint>& curve, double target_fmr) {
  // No qualifying point: the threshold that accepts nothing (FMR 0, FNMR 1).
  OperatingPoint best{kInf, 0.0, 1.0};
  bool found = false;
  for (const OperatingPoint& pt : curve) {
    if (pt.fmr <= target_fmr && (!found || pt.fnmr < best.fnmr)) {
      best = pt;
      found = true;
    }
  }
  return best;
}

ScoreHistograms score_histograms(const ScoreMatrix& m, std::size_t bins) {
  if (bins == 0) throw Error(ErrorKind::kUsage, "score histograms: bins must be at least 1");
  m.validate();
  const SubjectIndex index(m);
  ScoreHistograms h;
  h.genuine.assign(bins, 0);
  h.impostor.assign(bins, 0);
  bool any = false;
  for (double s : m.scores) {
    if (!std::isfinite(s)) continue;
    h.lo = any ? std::min(h.lo, s) : s;
    h.hi = any ? std::max(h.hi, s) : s;
    any = true;
  }
  if (!any) return h;  // nothing finite: the default range [0, 1], empty bins
  const double width = h.hi - h.lo;
  for (std::size_t p = 0; p < m.rows(); ++p) {
    for (std::size_t g = 0; g < m.cols(); ++g) {
      const double s = m.at(p, g);
      if (!std::isfinite(s)) continue;
      // Bins are [lo + k w, lo + (k+1) w); the maximum (and a zero-width range) go last.
      std::size_t bin = bins - 1;
      if (width > 0) {
        bin = std::min(bins - 1,
                       static_cast<std::size_t>((s - h.lo) / width * static_cast<double>(bins)));
      }
      ++(index.gallery[g] == index.probe[p] ? h.genuine : h.impostor)[bin];
    }
  }
  return h;
}

}  // namespace mpuface::eval
