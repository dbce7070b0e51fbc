// mpuface enroll --gallery G.db (--subject ID SCAN... | --manifest DIR[/manifest.csv] [--role R])
// [--replace]: re-runnable (scans already enrolled for their subject are skipped);
// see gallery/enroll/enroll_batch.hpp; this file parses options and prints the report.
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "cli/scan_options_cli.hpp"
#include "enroll/duplicate_check.hpp"
#include "enroll/enroll_batch.hpp"
#include "mpuface/error.hpp"
#include "service/quality_json.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

namespace {

struct EnrollOptions {
  std::string gallery, subject, manifest, role = "gallery";
  std::vector<std::string> scans;
  EnrollSettings settings;
  bool json = false;
  bool replace = false;
  bool duplicate_check = true;
  double threshold = kDefaultVerifyThreshold;
  ScanOptionsCli read;
};

// The scans to enroll: the manifest's rows of --role (a folder stands for its manifest.csv),
// else the SCAN files of --subject. Checked before the gallery is created or opened: a SCAN
// that is a folder or missing is an error naming it.
std::vector<EnrollJob> enroll_jobs(const EnrollOptions& o) {
  std::vector<EnrollJob> jobs;
  if (!o.manifest.empty()) {
    if (!o.scans.empty()) throw Error(ErrorKind::kUsage, "give either --manifest or SCAN files");
    std::filesystem::path manifest = o.manifest;
    if (std::filesystem::is_directory(manifest)) manifest /= "manifest.csv";
    jobs = manifest_jobs(manifest, o.role);
  } else {
    if (o.subject.empty() || o.scans.empty()) {
      throw Error(ErrorKind::kUsage, "enroll needs --subject ID SCAN... or --manifest FILE");
    }
    for (const std::string& s : o.scans) {
      if (std::filesystem::is_directory(s)) {
        throw Error(ErrorKind::kUsage, s +
                                           " is a folder, not a scan: give its scan files, or "
                                           "--manifest " +
                                           s + " for its manifest.csv");
      }
      if (!std::filesystem::exists(s)) throw Error(ErrorKind::kIo, s + ": no such file");
      jobs.push_back({o.subject, s});
    }
  }
  return jobs;
}

// The summary on stdout: JSON with every template and rejection, else two lines of totals.
void enroll_print_summary(const EnrollOptions& o, std::size_t scans, const EnrollBatchReport& r,
                          const std::vector<DuplicateIdentity>& duplicates) {
  const std::size_t n = r.enrolled.size();
  std::size_t bytes = 0;
  for (const EnrolledTemplate& t : r.enrolled) bytes += t.bytes;
  const double per = n ? 1.0 / static_cast<double>(n) : 0.0;
  if (o.json) {
    nlohmann::json out = {{"enrolled", n},
                          {"seconds", r.seconds},
                          {"rejected", nlohmann::json::array()},
                          {"skipped", nlohmann::json::array()},
                          {"duplicates", nlohmann::json::array()},
                          {"templates", nlohmann::json::array()}};
    for (const auto& [job, reason] : r.rejected) {
      out["rejected"].push_back({{"path", job.path.string()}, {"reason", reason}});
    }
    for (const DuplicateIdentity& d : duplicates) {
      out["duplicates"].push_back({{"subject", d.subject},
                                   {"template_id", d.template_id},
                                   {"matches", d.matches},
                                   {"matched_template_id", d.other_template},
                                   {"score", d.score}});
    }
    for (const SkippedJob& s : r.skipped) {
      out["skipped"].push_back({{"path", s.job.path.string()},
                                {"subject", s.job.subject},
                                {"template_id", s.template_id}});
    }
    for (const EnrolledTemplate& t : r.enrolled) {
      out["templates"].push_back({{"id", t.id},
                                  {"subject", t.job.subject},
                                  {"path", t.job.path.string()},
                                  {"bytes", t.bytes},
                                  {"bricks", t.bricks},
                                  {"fit_ms", t.timings.fit_ms},
                                  {"bake_ms", t.timings.bake_ms},
                                  {"quality", service::quality_json(t.quality)}});
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "enrolled %zu of %zu scans into %s in %.1f s (%zu rejected, %zu already enrolled)\n", n,
        scans, o.gallery.c_str(), r.seconds, r.rejected.size(), r.skipped.size());
    if (n > 0) {
      std::printf(
          "per template: %.0f bytes; preprocess %.0f ms, MPU fit %.0f ms, bake %.0f ms "
          "(one core each)\n",
          static_cast<double>(bytes) * per, r.total.preprocess_ms * per, r.total.fit_ms * per,
          r.total.bake_ms * per);
    }
  }
}

int run_enroll(const EnrollOptions& o, const GlobalOptions& global) {
  const std::vector<EnrollJob> jobs = enroll_jobs(o);
  GalleryStore store = GalleryStore::open(o.gallery, true);
  std::set<std::string> existing;
  for (const SubjectRow& s : store.subjects()) existing.insert(s.label);
  ProgressBar bar("enroll", jobs.size());
  EnrollBatchOptions batch;
  batch.skip_enrolled = true;
  batch.replace = o.replace;
  const EnrollBatchReport r = enroll_batch(
      store, jobs, o.settings, [&bar](std::size_t done) { bar.update(done); },
      scan_read_options(o.read), batch);
  bar.finish();
  for (const SkippedJob& s : r.skipped) {
    std::fprintf(stderr, "skipped: %s is already enrolled for '%s'%s\n", s.job.path.c_str(),
                 s.job.subject.c_str(),
                 s.template_id ? (" (template " + std::to_string(s.template_id) + ")").c_str()
                               : " (given twice)");
  }
  for (const auto& [job, reason] : r.rejected)
    std::fprintf(stderr, "rejected: %s\n", reason.c_str());
  std::vector<DuplicateIdentity> duplicates;
  if (o.duplicate_check) {
    DuplicateCheckSettings dc;
    dc.threshold = o.threshold;
    dc.device = global.device;
    duplicates = find_duplicate_identities(store, r, existing, dc);
  }
  for (const DuplicateIdentity& d : duplicates) {
    std::fprintf(stderr,
                 "warning: new subject '%s' (template %lld) matches enrolled subject '%s' "
                 "(template %lld) at score %.3f >= %.2f: the same person under two ids?\n",
                 d.subject.c_str(), static_cast<long long>(d.template_id), d.matches.c_str(),
                 static_cast<long long>(d.other_template), d.score, o.threshold);
  }
  enroll_print_summary(o, jobs.size(), r, duplicates);
  return r.rejected.empty() ? 0 : exit_code(ErrorKind::kParse);
}

}  // namespace

void add_enroll_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("enroll", "Build templates from gallery scans into a gallery");
  auto o = std::make_shared<EnrollOptions>();
  cmd->add_option("--gallery", o->gallery, "Gallery database (created if missing)")->required();
  auto* subject = cmd->add_option("--subject", o->subject, "Subject id for the SCAN files");
  auto* manifest = cmd->add_option("--manifest", o->manifest,
                                   "A dataset's manifest.csv, or the folder that holds it");
  cmd->add_option("--role", o->role, "Manifest rows to enroll (empty = all)")
      ->capture_default_str();
  cmd->add_option("SCAN", o->scans, "Scan files of --subject");
  subject->excludes(manifest);
  cmd->add_option("--voxel", o->settings.bake.voxel_mm, "Template voxel size (mm)")
      ->check(CLI::Range(0.25, 8.0))
      ->capture_default_str();
  cmd->add_option("--band", o->settings.bake.band_mm, "Narrow band half-width (mm)")
      ->check(CLI::Range(0.5, 32.0))
      ->capture_default_str();
  cmd->add_option("--epsilon", o->settings.mpu.epsilon_mm, "MPU error tolerance (mm)")
      ->check(CLI::Range(0.01, 10.0))
      ->capture_default_str();
  cmd->add_option("--max-level", o->settings.mpu.max_level, "MPU octree depth cap")
      ->check(CLI::Range(2, 16))
      ->capture_default_str();
  cmd->add_flag("--replace", o->replace,
                "Replace each subject's templates by this run's (default: scans already "
                "enrolled for their subject are skipped, so the same command resumes)");
  cmd->add_flag("--json", o->json, "Machine-readable summary");
  add_scan_read_options(cmd, o->read);
  cmd->add_flag("!--no-duplicate-check", o->duplicate_check,
                "Skip matching each new subject against the other subjects (a match at or above "
                "--threshold is reported as a likely duplicate identity)");
  cmd->add_option("--threshold", o->threshold, "Score of a likely duplicate identity")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_enroll(*o, global); }; });
}

}  // namespace mpuface::cli
