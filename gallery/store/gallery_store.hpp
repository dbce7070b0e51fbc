// The persistent gallery: one SQLite database (WAL mode) holding subjects, templates (binary
// blobs of bake/template.hpp) with their scan's acquisition quality and, for the baseline
// matchers, each enrolled scan's registered points, normals and mesh. Enrollment of one template
// is one transaction. The schema's versions and how older galleries are read: gallery_schema.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bake/template.hpp"
#include "identify/score_norm.hpp"
#include "mpuface/quality.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

inline constexpr int kGallerySchemaVersion = 4;

struct SubjectRow {
  std::int64_t id = 0;
  std::string label;
  std::string created;  // ISO 8601 UTC
  std::size_t templates = 0;
};

struct ShardTag {
  std::size_t part = 0, parts = 0;  // part of parts (gallery_shard.hpp)
};

struct TemplateRow {
  std::int64_t id = 0;
  std::int64_t subject_id = 0;
  std::string subject;  // label
  std::string source_name;
  std::string created;
  std::uint32_t checksum = 0;  // CRC32 of the blob
  std::size_t bytes = 0;
  std::optional<AcquisitionQuality> quality;  // of the enrolled scan; none before schema 2
};

// One member of the score normalisation's cohort: a subject's probe (identify/score_norm.hpp).
struct CohortMember {
  std::string subject;
  Scan probe;
};

// The cohort as stored: its members, the cohort's typical template and the matcher whose scores
// the statistics are of (empty: no cohort was built).
struct CohortInfo {
  std::size_t members = 0;
  std::size_t normalised_templates = 0;  // templates with statistics
  CohortScale scale;
  std::string matcher;
};

// Decision thresholds measured on the cohort (enroll/calibrate.hpp): every member's probe
// against the templates of the other subjects, as a non-mated search and as impostor pairs.
struct GalleryCalibration {
  double verify_threshold = 0;    // raw score: at most target_fmr of the impostor pairs reach it
  double identify_threshold = 0;  // normalised score: at most target_fpir of the searches have a
                                  // top candidate reaching it
  double target_fmr = 0, target_fpir = 0;
  std::size_t impostor_pairs = 0, searches = 0;
  std::size_t templates = 0;  // the gallery's size when calibrated (a larger one needs a rerun)
  std::string matcher;        // the cohort's
  // The normalisation identify_threshold was measured under (ScoreNormSettings::enabled and
  // weight): identification with other settings ranks on another scale.
  bool normalised = false;
  double norm_weight = 0;
  // The per-probe normalisation of identify_threshold's decision score (probe_norm.hpp:
  // ProbeNormSettings::weight_in_use() and others); weight 0, as calibrations before it were
  // made: the top score itself.
  double probe_norm_weight = 0;
  std::size_t probe_norm_others = 0;
};

struct CheckReport {
  std::size_t templates = 0, scans = 0;
  std::vector<std::string> problems;  // one line each: "template 12 (cara3): checksum mismatch"
  bool ok() const { return problems.empty(); }
};

// What open() did to a gallery of an older schema: migrated it, after a copy of the file as it
// was.
struct GalleryMigration {
  int from_version = 0;
  std::filesystem::path backup;
};

// One GalleryStore (one SQLite connection) is used from one thread at a time; it may move between
// threads. Several stores, in one process or several, may open the same file at once (WAL: readers
// never wait for the writer; writers wait up to a busy timeout for each other).
class GalleryStore {
 public:
  // Opens (create = true: creates when missing) a gallery. A file that is not an mpuface
  // gallery, or has a newer schema, gives Error(kUsage) naming the file; SQLite failures give
  // Error(kIo) with SQLite's message. An older schema is migrated in place, after a copy of the
  // file beside it (migration() says where); where that cannot be written, it is read as it is.
  static GalleryStore open(const std::filesystem::path& path, bool create);
  const std::optional<GalleryMigration>& migration() const;
  ~GalleryStore();
  GalleryStore(GalleryStore&&) noexcept;
  GalleryStore& operator=(GalleryStore&&) noexcept;

  // One transaction: the subject (created if new), the template, its registered scan and the
  // scan's quality (none: stored as NULL). Migrates an older gallery first. Returns the
  // template id. `replace_subject`: the subject's other templates are deleted in the same
  // transaction (a crash leaves either the old templates or the new one, never none).
  // `norm`: the template's statistics against the cohort, stored in the same transaction.
  std::int64_t enroll(const std::string& subject, const Template& t, const Scan& registered,
                      const std::optional<AcquisitionQuality>& quality = std::nullopt,
                      bool replace_subject = false,
                      const std::optional<CohortStats>& norm = std::nullopt);

  // The score normalisation's cohort (gallery_cohort.cpp). set_cohort replaces the cohort, the
  // statistics of the templates named in `norms` (the others lose theirs) and the scale, in one
  // transaction; members name enrolled subjects (Error(kUsage) otherwise).
  void set_cohort(const std::vector<CohortMember>& members,
                  const std::vector<std::pair<std::int64_t, CohortStats>>& norms,
                  const CohortScale& scale, const std::string& matcher);
  void clear_cohort();                            // members, statistics and scale
  std::vector<CohortMember> load_cohort() const;  // in subject id order; empty before schema 4
  CohortInfo cohort_info() const;
  // The thresholds (gallery_calibration.cpp): stored in `meta`, removed with the cohort.
  void set_calibration(const GalleryCalibration& c);
  std::optional<GalleryCalibration> calibration() const;  // nullopt: not calibrated
  // Template id -> statistics; empty before schema 4.
  std::vector<std::pair<std::int64_t, CohortStats>> template_norms() const;

  // The template of `subject` enrolled from a scan whose bytes hash to `source_hash`
  // (fnv1a64), if any: the lowest such id. Templates enrolled before schema 3 are looked up in
  // their blobs' meta.
  std::optional<std::int64_t> find_source(const std::string& subject,
                                          std::uint64_t source_hash) const;

  std::vector<SubjectRow> subjects() const;
  std::vector<TemplateRow> templates() const;
  CheckReport check() const;  // every checksum, every blob decodes
  // Templates stored in an older template format (read and converted exactly on every load;
  // gallery_upgrade.cpp), and their rewrite in the current one, in one transaction: returns how
  // many were rewritten. A template that fails its checksum gives Error(kParse) and nothing is
  // written.
  std::size_t older_templates() const;
  std::size_t upgrade_templates();
  // Templates removed; 0 = unknown. The subject's rows are overwritten in the file, not only
  // unlinked (secure_delete), and the WAL is checkpointed, so its biometric data is gone from
  // the file, not only from the tables.
  std::size_t remove_subject(const std::string& subject);

  struct Loaded {
    TemplateRow row;
    Template tmpl;
    std::uint32_t format_version = 0;  // of the stored blob (older ones are converted)
  };
  std::vector<Loaded> load_templates() const;  // in template id order
  // One template, checked (Error(kParse) for a checksum mismatch, kUsage for no such id); the
  // stored format version in `format_version` where given.
  Template load_template(std::int64_t template_id, std::uint32_t* format_version = nullptr) const;
  Scan load_scan(std::int64_t template_id) const;  // the registered scan of a template

  // A consistent copy of the gallery at `dest` (SQLite's online backup: safe while other
  // processes enroll, match or serve). `dest` must not exist; it is written beside itself and
  // renamed into place once complete, then checked like `check()`. Error(kUsage) when it exists.
  void backup(const std::filesystem::path& dest) const;
  // Replaces this gallery's contents by the gallery in `source` (checked first: a file that is
  // not a gallery, has a newer schema or fails its checksums leaves this one untouched), in one
  // step under the write lock. Open stores (a running server) see the restored contents at
  // their next read; matchers that loaded templates keep theirs until they reload.
  void restore_from(const std::filesystem::path& source);

  // Sharding (gallery_shard.hpp): which part of a split this gallery is (nullopt: a whole
  // gallery); keep_shard deletes every subject of the other parts and gives the shard its own
  // block of new ids; absorb_shard copies another shard's rows in (refusing a subject or a
  // template id that is here already); clear_shard_tag makes a merged gallery whole again.
  std::optional<ShardTag> shard_tag() const;
  void keep_shard(std::size_t part, std::size_t parts);
  void absorb_shard(const std::filesystem::path& shard);
  void clear_shard_tag();

  const std::filesystem::path& path() const;
  // SQLite's PRAGMA data_version: it changes when another connection (this process or another)
  // commits to the file, never for this store's own commits.
  std::int64_t data_version() const;

 private:
  struct Impl;  // gallery_store_impl.hpp
  explicit GalleryStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpuface
