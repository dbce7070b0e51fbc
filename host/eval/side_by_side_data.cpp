// The harness's data (side_by_side.hpp): the enrolled gallery of a dataset, cached beside it,
// and the prepared probes.
#include <omp.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "enroll/enroll_batch.hpp"
#include "eval/side_by_side.hpp"
#include "identify/identify.hpp"
#include "mpuface/error.hpp"
#include "mpuface/manifest.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_load.hpp"

namespace mpuface {
namespace {

constexpr const char* kCacheDb = "bench_gallery.db";
constexpr const char* kCacheKey = "bench_gallery.key";
constexpr const char* kRejectedMarker = "-- rejected";

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// What the cached gallery depends on: the manifest, every gallery scan's bytes and the
// enrollment settings that change a template. A different key means re-enrollment.
std::string cache_key(const std::string& key_extra, const std::vector<EnrollJob>& jobs,
                      const EnrollSettings& s) {
  std::ostringstream key;
  key << "mpuface bench gallery v1\n"
      << key_extra << "\nbake voxel " << s.bake.voxel_mm << " band " << s.bake.band_mm
      << " validity " << s.bake.validity_radius_mm << "\nmpu eps " << s.mpu.epsilon_mm << " level "
      << s.mpu.max_level << " nmin " << s.mpu.n_min << "\nfallback " << s.allow_fallback
      << "\ncrop " << s.crop.below_mm << ' ' << s.crop.above_mm << ' ' << s.crop.half_width_mm
      << ' ' << s.crop.depth_mm << ' ' << s.crop.corner_radius_mm << "\nrefine fallback frame "
      << s.refine_fallback_frame << " check hk frame " << s.check_hk_frame << '\n';
  for (const EnrollJob& j : jobs) {
    key << j.subject << ' ' << j.path.filename().string() << ' '
        << hex64(fnv1a64(read_file_bytes(j.path))) << '\n';
  }
  return key.str();
}

// The cache file: the key, then the marker, then one rejected scan a line.
bool read_cache_key(const std::filesystem::path& file, const std::string& key,
                    std::vector<std::string>& rejected) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::size_t mark = text.find(std::string(kRejectedMarker) + "\n");
  if (mark == std::string::npos || text.compare(0, mark, key) != 0 || mark != key.size()) {
    return false;
  }
  std::istringstream lines(text.substr(mark + std::char_traits<char>::length(kRejectedMarker) + 1));
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) rejected.push_back(line);
  }
  return true;
}

void remove_db(const std::filesystem::path& db) {
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::error_code ec;
    std::filesystem::remove(db.string() + suffix, ec);
  }
}

// A prepared probe is cached as DIR/bench_probes/<scan>.ply (binary floats: exact) with a
// <scan>.key holding what it depends on (the source bytes, the probe settings) and the outcome.
std::string probe_key(const std::string& source_bytes, const ProbeSettings& s) {
  std::ostringstream key;
  const FaceSettings& f = s.face;
  key << "mpuface bench probe v3\nsource " << hex64(fnv1a64(source_bytes)) << "\nspacing "
      << s.spacing_mm << "\nupper face " << s.upper_face_only << "\ncrop " << f.crop.below_mm << ' '
      << f.crop.above_mm << ' ' << f.crop.half_width_mm << ' ' << f.crop.depth_mm << ' '
      << f.crop.corner_radius_mm << " min " << f.min_crop_points << "\nmpu eps " << f.mpu.epsilon_mm
      << " level " << f.mpu.max_level << " nmin " << f.mpu.n_min << "\nfallback "
      << f.allow_fallback << "\nclean " << f.min_points << ' ' << f.remove_spikes << ' '
      << f.remove_outliers << "\nrefine fallback frame " << f.refine_fallback_frame
      << " check hk frame " << f.check_hk_frame << '\n';
  // Only where there are any: entries cached without alternatives stay valid for 0.
  if (s.max_alternatives > 0) key << "alternatives " << s.max_alternatives << '\n';
  return key.str();
}
constexpr const char* kResultMarker = "-- result\n";

bool load_cached_probe(const std::filesystem::path& stem, const std::string& key, BenchProbe& p) {
  std::ifstream in(stem.string() + ".key", std::ios::binary);
  if (!in) return false;
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (text.compare(0, key.size(), key) != 0 || text.compare(key.size(), 10, kResultMarker) != 0) {
    return false;
  }
  std::istringstream result(text.substr(key.size() + 10));
  std::string word;
  result >> word >> p.prep_ms;  // "ms <x>"
  std::getline(result, word);
  if (std::getline(result, word) && word.rfind("error ", 0) == 0) {
    p.error = word.substr(6);
    return true;
  }
  if (word.rfind("landmarks ", 0) == 0) p.landmarks = word.substr(10);
  std::size_t alternatives = 0;
  if (std::getline(result, word) && word.rfind("alternatives ", 0) == 0) {
    const char* first = word.data() + 13;
    if (std::from_chars(first, word.data() + word.size(), alternatives).ec != std::errc{} ||
        alternatives > 16) {
      return false;  // a broken cache entry: prepare again
    }
  }
  try {
    p.scan = read_scan(stem.string() + ".ply");
    for (std::size_t k = 1; k <= alternatives; ++k) {
      p.alternatives.push_back(read_scan(stem.string() + ".alt" + std::to_string(k) + ".ply"));
    }
  } catch (const Error&) {
    p.alternatives.clear();
    return false;  // a broken cache entry: prepare again
  }
  return true;
}

void store_cached_probe(const std::filesystem::path& stem, const std::string& key,
                        const BenchProbe& p) {
  try {
    if (p.error.empty()) write_scan(p.scan, stem.string() + ".ply");
    for (std::size_t k = 0; k < p.alternatives.size(); ++k) {
      write_scan(p.alternatives[k], stem.string() + ".alt" + std::to_string(k + 1) + ".ply");
    }
    std::string text = key + kResultMarker + "ms " + std::to_string(p.prep_ms) + "\n";
    if (!p.error.empty()) text += "error " + p.error + "\n";
    if (p.error.empty()) text += "landmarks " + p.landmarks + "\n";
    if (!p.alternatives.empty()) {
      text += "alternatives " + std::to_string(p.alternatives.size()) + "\n";
    }
    write_file_bytes(stem.string() + ".key", text);  // last: a half-written entry has no key
  } catch (const Error&) {
    // A read-only dataset only loses the cache.
  }
}

}  // namespace

std::string probe_cache_dir(const ProbeSettings& settings) {
  std::string dir = settings.upper_face_only ? "bench_probes" : "bench_probes_whole";
  if (settings.spacing_mm != 2.0f) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%.2gmm", static_cast<double>(settings.spacing_mm));
    dir += buf;
  }
  return dir;
}

BenchGallery load_gallery_jobs(const std::vector<EnrollJob>& jobs,
                               const std::filesystem::path& cache_dir,
                               const std::string& cache_name, const std::string& key_extra,
                               const EnrollSettings& enroll, const BenchProgress& progress,
                               bool one_per_subject) {
  const std::string key = cache_key(key_extra, jobs, enroll);
  const std::filesystem::path db = cache_dir / (cache_name + ".db");
  const std::filesystem::path key_file = cache_dir / (cache_name + ".key");
  BenchGallery g;
  g.from_cache = std::filesystem::exists(db) && read_cache_key(key_file, key, g.rejected);
  if (!g.from_cache) {
    g.rejected.clear();
    remove_db(db);
    std::error_code ec;
    std::filesystem::remove(key_file, ec);
    GalleryStore store = GalleryStore::open(db, true);
    if (progress) progress("enroll", 0, jobs.size());
    const EnrollBatchReport r = enroll_batch(store, jobs, enroll, [&](std::size_t done) {
      if (progress) progress("enroll", done, jobs.size());
    });
    for (const auto& [job, reason] : r.rejected) g.rejected.push_back(reason);
    g.enroll_seconds = r.seconds;
    std::string text = key + kRejectedMarker + "\n";
    for (const std::string& line : g.rejected) text += line + "\n";
    write_file_bytes(key_file, text);  // written last: an interrupted run re-enrolls
  }
  LoadedGallery loaded = load_gallery(GalleryStore::open(db, false), true);
  std::map<std::string, std::filesystem::path> path_of;  // the source names enrollment stores
  for (const EnrollJob& j : jobs) path_of.emplace(j.path.filename().string(), j.path);
  std::set<std::string> have;
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    if (one_per_subject && !have.insert(loaded.subjects[i]).second) continue;
    g.subjects.push_back(loaded.subjects[i]);
    g.sources.push_back(i < loaded.sources.size() ? loaded.sources[i] : std::string());
    const auto path = path_of.find(g.sources.back());
    g.paths.push_back(path == path_of.end() ? std::filesystem::path() : path->second);
    g.templates.push_back(std::move(loaded.templates[i]));
    g.scans.push_back(std::move(loaded.scans[i]));
  }
  return g;
}

BenchGallery load_bench_gallery(const std::filesystem::path& dataset,
                                const std::string& gallery_category, const EnrollSettings& enroll,
                                const BenchProgress& progress) {
  const std::filesystem::path manifest_path = dataset / "manifest.csv";
  const std::string manifest_bytes = read_file_bytes(manifest_path);
  const Manifest manifest = parse_manifest(manifest_bytes, manifest_path.string());
  std::vector<EnrollJob> jobs;
  std::set<std::string> seen;
  for (const ManifestEntry& e : manifest.entries) {
    if (e.category == gallery_category && seen.insert(e.subject).second) {
      jobs.push_back({e.subject, dataset / e.path});
    }
  }
  if (jobs.empty()) {
    throw Error(ErrorKind::kUsage, manifest_path.string() + " has no '" + gallery_category +
                                       "' scans to enroll as the gallery");
  }
  const std::string extra =
      "category " + gallery_category + "\nmanifest " + hex64(fnv1a64(manifest_bytes));
  return load_gallery_jobs(jobs, dataset, "bench_gallery", extra, enroll, progress, true);
}

std::vector<BenchProbe> load_probe_jobs(const std::vector<ProbeJob>& jobs,
                                        const std::filesystem::path& cache_root,
                                        const ProbeSettings& settings,
                                        const BenchProgress& progress, const std::string& stage) {
  std::vector<BenchProbe> probes;
  probes.reserve(jobs.size());
  for (const ProbeJob& j : jobs) {
    BenchProbe p;
    p.subject = j.subject;
    p.category = j.category;
    p.path = j.path.string();
    probes.push_back(std::move(p));
  }
  const std::filesystem::path cache_dir = cache_root / probe_cache_dir(settings);
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  std::size_t done = 0;
  if (progress) progress(stage, 0, probes.size());
  const auto n = static_cast<std::ptrdiff_t>(probes.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    BenchProbe& p = probes[static_cast<std::size_t>(i)];
    const std::filesystem::path stem = cache_dir / std::filesystem::path(p.path).stem();
    std::string bytes, key;
    try {
      bytes = read_file_bytes(p.path);
      key = probe_key(bytes, settings);
      p.cached = load_cached_probe(stem, key, p);
      if (!p.cached) {
        const Scan raw = parse_scan(bytes, detect_format(p.path, bytes), p.path);
        PreparedProbe prepared = prepare_probe(raw, p.path, settings);
        p.scan = std::move(prepared.scan);
        for (FrameAlternative& a : prepared.alternatives)
          p.alternatives.push_back(std::move(a.crop));
        p.prep_ms = prepared.ms;
        p.landmarks = landmark_method_name(prepared.landmarks.method);
      }
    } catch (const Error& e) {
      p.error = e.what();
    }
    // Cached only once the source was read: a missing file is not remembered as a failure.
    if (!p.cached && !key.empty()) store_cached_probe(stem, key, p);
#pragma omp critical(mpuface_bench_probe_progress)
    if (progress) progress(stage, ++done, probes.size());
  }
  return probes;
}

std::vector<BenchProbe> load_bench_probes(const std::filesystem::path& dataset,
                                          const std::vector<std::string>& categories,
                                          const std::vector<std::string>& subjects,
                                          const ProbeSettings& settings,
                                          const BenchProgress& progress) {
  const Manifest manifest = read_manifest(dataset / "manifest.csv");
  const std::set<std::string> wanted(subjects.begin(), subjects.end());
  std::vector<ProbeJob> jobs;
  for (const ManifestEntry& e : manifest.entries) {
    if (!wanted.count(e.subject)) continue;
    if (std::find(categories.begin(), categories.end(), e.category) == categories.end()) continue;
    jobs.push_back({e.subject, e.category, dataset / e.path});
  }
  return load_probe_jobs(jobs, dataset, settings, progress);
}

}  // namespace mpuface
