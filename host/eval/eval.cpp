// run_eval (eval.hpp): the protocol's gallery enrolled (cached), its probes prepared (cached),
// every matcher on all (probe, template) pairs from the identity (both are in the canonical
// frame; the raw-scan matchers take the raw captures and align them themselves,
// eval_inputs.hpp), and the metrics (metrics.hpp) per category and over all probes.
#include "eval/eval.hpp"

#include "mpuface_git_describe.h"  // MPUFACE_GIT_DESCRIBE, generated at build time

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/clock.hpp"
#include "eval/eval_inputs.hpp"
#include "eval/eval_match.hpp"
#include "eval/protocol.hpp"
#include "identify/identify.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {
namespace {

using Clock = std::chrono::steady_clock;

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// dataset.json of a `mpuface synth` folder: the seed, model and preset.
void read_dataset_json(const std::filesystem::path& dir, EvalReport& r) {
  std::ifstream in(dir / "dataset.json");
  if (!in) return;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.contains("seed") && j["seed"].is_number_unsigned()) {
      r.seed = j["seed"].get<std::uint64_t>();
      r.has_seed = true;
    }
    std::string model = j.value("model_name", std::string());
    std::string preset;
    if (j.contains("preset") && j["preset"].is_object()) {
      preset = j["preset"].value("name", std::string());
    }
    r.dataset_name = model + (preset.empty() ? "" : ", " + preset + " preset") +
                     (j.contains("subjects") ? ", " + j["subjects"].dump() + " subjects" : "");
  } catch (const nlohmann::json::exception&) {
    r.dataset_name = "(dataset.json unreadable)";
  }
}

std::vector<std::string> ordered_categories(const std::vector<BenchProbe>& probes) {
  std::vector<std::string> present, out;
  for (const BenchProbe& p : probes) {
    if (std::find(present.begin(), present.end(), p.category) == present.end()) {
      present.push_back(p.category);
    }
  }
  for (const CategoryName& c : kCategoryNames) {
    if (std::find(present.begin(), present.end(), c.category) != present.end()) {
      out.push_back(c.category);
    }
  }
  for (const std::string& c : present) {
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

std::string stem_of(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

// The gallery scans of `dir` (its own protocol) appended as distractor identities.
void add_distractors(BenchGallery& g, const std::filesystem::path& dir, const EvalSettings& s,
                     const EvalProgress& progress) {
  const Protocol p = make_protocol(dir, s.gallery_category, {}, s.use_manifest_roles, false);
  const std::filesystem::path cache = s.cache_dir / ("distractors_" + dir.filename().string());
  std::filesystem::create_directories(cache);
  BenchGallery d = load_gallery_jobs(p.gallery, cache, "eval_gallery", "eval gallery", s.enroll,
                                     progress, false);
  const std::string prefix = std::filesystem::absolute(dir).lexically_normal().filename().string();
  for (std::size_t i = 0; i < d.templates.size(); ++i) {
    g.subjects.push_back(prefix + "/" + d.subjects[i]);
    g.sources.push_back(prefix + "/" + std::filesystem::path(d.sources[i]).filename().string());
    g.templates.push_back(std::move(d.templates[i]));
    g.scans.push_back(std::move(d.scans[i]));
    g.paths.push_back(i < d.paths.size() ? d.paths[i] : std::filesystem::path());
  }
  for (const std::string& why : d.rejected) g.rejected.push_back(prefix + "/" + why);
}

}  // namespace

std::string category_label(const std::string& category) {
  for (const CategoryName& c : kCategoryNames) {
    if (category == c.category) return c.label;
  }
  return category;
}

namespace {

// The protocol's gallery enrolled (failures to enroll are counted; their subjects' probes have no
// mate), with the distractor folders' gallery scans appended.
BenchGallery enroll_gallery(EvalReport& r, const EvalSettings& s, const Protocol& protocol,
                            const std::filesystem::path& cache, const EvalProgress& progress,
                            std::size_t& own_templates) {
  const auto t0 = Clock::now();
  BenchGallery gallery = load_gallery_jobs(protocol.gallery, cache, "eval_gallery", "eval gallery",
                                           s.enroll, progress, false);
  own_templates = gallery.templates.size();
  for (const std::filesystem::path& dir : s.distractors) add_distractors(gallery, dir, s, progress);
  r.stages.push_back({gallery.from_cache ? "enroll (cached)" : "enroll", seconds_since(t0)});
  r.distractor_templates = gallery.templates.size() - own_templates;
  r.gallery_scans = protocol.gallery.size();
  r.failed_to_enroll = gallery.rejected;
  r.gallery_subjects = gallery.subjects;
  if (gallery.templates.empty()) {
    throw Error(ErrorKind::kUsage,
                "eval: every gallery scan was refused (" +
                    (r.failed_to_enroll.empty() ? std::string() : r.failed_to_enroll.front()) +
                    ")");
  }
  return gallery;
}

// One outcome a probe (acquired or not, with a mate in the gallery or not) and the mean points.
// The subjects non_mated_subjects() picks leave the gallery; their probes stay, as non-mated
// searches.
void leave_out(Protocol& protocol, std::size_t count, EvalReport& r) {
  std::vector<std::string> subjects;
  for (const EnrollJob& j : protocol.gallery) {
    if (std::find(subjects.begin(), subjects.end(), j.subject) == subjects.end()) {
      subjects.push_back(j.subject);
    }
  }
  r.non_mated_subjects = non_mated_subjects(subjects, count);
  const auto left_out = [&](const EnrollJob& j) {
    return std::find(r.non_mated_subjects.begin(), r.non_mated_subjects.end(), j.subject) !=
           r.non_mated_subjects.end();
  };
  protocol.gallery.erase(std::remove_if(protocol.gallery.begin(), protocol.gallery.end(), left_out),
                         protocol.gallery.end());
  std::string names;
  for (const std::string& n : r.non_mated_subjects) names += (names.empty() ? "" : ", ") + n;
  protocol.description += "; " + std::to_string(count) +
                          " subjects left out of the gallery (non-mated searches): " + names;
}

void record_probes(EvalReport& r, const std::vector<BenchProbe>& main,
                   const BenchGallery& gallery) {
  r.categories = ordered_categories(main);
  double points = 0;
  std::size_t acquired = 0;
  for (const BenchProbe& p : main) {
    ProbeOutcome o;
    o.label = stem_of(p.path);
    o.subject = p.subject;
    o.category = p.category;
    o.path = p.path;
    o.acquired = p.error.empty();
    o.landmarks = o.acquired ? (p.landmarks.empty() ? "ok" : p.landmarks) : "failed: " + p.error;
    o.has_mate = std::find(gallery.subjects.begin(), gallery.subjects.end(), p.subject) !=
                 gallery.subjects.end();
    o.frames = o.acquired ? 1 + p.alternatives.size() : 0;
    o.non_mated = std::find(r.non_mated_subjects.begin(), r.non_mated_subjects.end(), p.subject) !=
                  r.non_mated_subjects.end();
    if (!o.acquired) ++r.failed_to_acquire;
    if (o.acquired) {
      points += static_cast<double>(p.scan.points.size());
      ++acquired;
    }
    r.probes.push_back(std::move(o));
  }
  r.probe_points = acquired ? points / static_cast<double>(acquired) : 0;
}

// The score matrix's labels: a row a probe, a column a template.
ScoreMatrix labelled_matrix(const EvalReport& r, const BenchGallery& gallery,
                            std::size_t own_templates) {
  ScoreMatrix base;
  for (const ProbeOutcome& o : r.probes) {
    base.probe_labels.push_back(o.label);
    base.probe_subjects.push_back(o.subject);
  }
  for (std::size_t i = 0; i < gallery.templates.size(); ++i) {
    // Distractors keep their folder prefix: their file names repeat the enrolled subjects'.
    std::string label =
        i < own_templates ? stem_of(gallery.sources[i])
                          : std::filesystem::path(gallery.sources[i]).replace_extension().string();
    if (label.empty()) label = gallery.subjects[i] + "#" + std::to_string(i);
    base.gallery_labels.push_back(label);
    base.gallery_subjects.push_back(gallery.subjects[i]);
  }
  return base;
}

std::string eval_device(const EvalSettings& s) {
  if (std::find(s.matchers.begin(), s.matchers.end(), "adaptive") == s.matchers.end()) {
    return "cpu";
  }
  return opencl_device_label(s.device);
}

}  // namespace

std::vector<std::string> non_mated_subjects(const std::vector<std::string>& subjects,
                                            std::size_t count) {
  const std::size_t n = subjects.size();
  if (count >= n) {
    throw Error(ErrorKind::kUsage, "eval: cannot leave " + std::to_string(count) + " of " +
                                       std::to_string(n) +
                                       " subjects out of the gallery (--non-mated)");
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) {
    if ((i + 1) * count / n > i * count / n) out.push_back(subjects[i]);
  }
  return out;
}

EvalReport run_eval(const EvalSettings& s, const EvalProgress& progress) {
  if (s.matchers.empty()) throw Error(ErrorKind::kUsage, "eval: no matchers given (--matchers)");
  for (const std::string& name : s.matchers) matcher_info(name);  // Error(kUsage) when unknown
  if (s.threads > 0) omp_set_num_threads(s.threads);
  EvalReport r;
  r.dataset = s.dataset.string();
  r.started_utc = utc_now();
  r.version = std::string("mpuface ") + MPUFACE_VERSION + " (" + MPUFACE_GIT_DESCRIBE + ")";
  r.threads = s.threads > 0 ? s.threads : omp_get_max_threads();
  r.weighting = weighting_name(s.icp.weighting);
  r.normalisation = s.norm.enabled ? "znorm-blend" : "none";
  read_dataset_json(s.dataset, r);
  Protocol protocol =
      make_protocol(s.dataset, s.gallery_category, s.probe_categories, s.use_manifest_roles);
  if (s.non_mated_subjects > 0) leave_out(protocol, s.non_mated_subjects, r);
  r.protocol = protocol.description;
  // The caches live in cache_dir, never in the user's dataset folder.
  if (s.cache_dir.empty()) throw Error(ErrorKind::kUsage, "eval: no cache folder given");
  const std::filesystem::path cache = s.cache_dir;
  std::filesystem::create_directories(cache);
  std::size_t own_templates = 0;
  const BenchGallery gallery = enroll_gallery(r, s, protocol, cache, progress, own_templates);
  const ProbeSets probes = prepare_probes(r, s, protocol, gallery, cache, progress);
  record_probes(r, probes.main(), gallery);
  const GalleryItems items = gallery_items(gallery, probes);
  const ScoreMatrix base = labelled_matrix(r, gallery, own_templates);
  for (const std::string& name : s.matchers) {
    MatcherEval m;
    m.name = name;
    m.scores = base;
    const auto t0 = Clock::now();
    try {
      if (matcher_raw_scans(name) && !items.raw_error.empty()) {
        throw Error(ErrorKind::kParse, items.raw_error);
      }
      // The engine's rule: the cohort's statistics normalise the adaptive matchers' scores.
      run_matcher(m, s, items.of(name), probes.of(name), progress,
                  norms_apply(name, "adaptive") ? &gallery : nullptr);
      // A probe acquired for one probe set but not the other is a miss for the matcher whose
      // set lost it: its row stays NaN. The raw captures need no landmarks: a probe without
      // them is still matched by a raw-scan matcher.
      score(m, r, s);
    } catch (const std::exception& e) {
      m.error = e.what();
    }
    r.stages.push_back({"match " + name, seconds_since(t0)});
    r.matchers.push_back(std::move(m));
  }
  if (!s.gallery_sizes.empty()) score_scale(r, s);
  r.device = eval_device(s);
  return r;
}

}  // namespace mpuface::eval
