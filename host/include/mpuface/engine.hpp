// The library API: an Engine opened on a persistent gallery enrolls, removes, identifies
// (1:N) and verifies (1:1). Its shape follows NIST FRTE 1:N (enroll -> finalize -> identify with
// a candidate list of descending similarity), with the gallery kept up to date in place.
//
// Thread safety: every member may be called from any thread at once.
//  - identify() and verify() run in parallel: each prepares its own probe (cleaning, landmarks,
//    canonical frame, upper-face crop) in the calling thread; the matching of probes that are
//    ready together runs in ONE batch (one OpenCL launch for "adaptive"), see EngineSettings.
//  - enroll() and remove() are serialised with each other. The template is built in the calling
//    thread (in parallel with identifies); the store write and the switch to the new gallery are
//    one step, after which the call returns: an identify that starts after enroll() / remove()
//    returned sees the change, one that started before sees the gallery as it was.
//  - The gallery file is the truth: what another process or Engine commits to it (the CLI's
//    `gallery remove`, a second server) is loaded before the next identify or verify matches.
// No exception leaves a member: every failure is a Status with a code and a message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mpuface/defaults.hpp"
#include "mpuface/quality.hpp"
#include "mpuface/scan.hpp"
#include "mpuface/scan_options.hpp"

namespace mpuface {

// Mirrors FRTE's ReturnCode: what went wrong, for a program to act on.
enum class StatusCode : int {
  kOk = 0,
  kRefusedInput = 1,     // a malformed or unusable scan (not a face-sized object, too few points)
  kNoLandmarks = 2,      // a face-sized scan on which no face frame was found
  kNotFound = 3,         // an unknown subject
  kCorruptGallery = 4,   // the gallery file is not an mpuface gallery, or a template is damaged
  kDeviceError = 5,      // the OpenCL device failed or there is none
  kInvalidArgument = 6,  // a bad argument (empty subject, unknown matcher, ...)
  kIoError = 7,          // a file could not be read or written
  kInternal = 8,         // a broken invariant inside mpuface (a bug: please report it)
};

// "ok", "refused input", "no landmarks", "not found", "corrupt gallery", "device error",
// "invalid argument", "I/O error", "internal error".
const char* status_code_name(StatusCode code) noexcept;

struct Status {
  StatusCode code = StatusCode::kOk;
  std::string message;  // empty when ok; else names the input and what is wrong
  bool ok() const noexcept { return code == StatusCode::kOk; }
};

struct EngineSettings {
  // "adaptive" (OpenCL, the default), "adaptive-cpu" (its CPU oracle), "kdtree", "embree-closest",
  // "embree-ray".
  std::string matcher = "adaptive";
  std::string device;  // OpenCL device ("cpu", "gpu", "0:1", a name part); empty = the default
  int threads = 0;     // OpenMP threads of the CPU matchers; 0 = the OpenMP default
  bool create = true;  // create the gallery file when it does not exist
  // verify(): accept when the best score of the subject's templates is at least this (score in
  // [0, 1], higher = more similar). The default, 0.80, and how it was measured: defaults.hpp.
  double verify_threshold = kDefaultVerifyThreshold;
  // Where the gallery is calibrated for this matcher (`mpuface calibrate`), verify accepts at its
  // calibrated threshold and identify decides mate / no mate at its identification threshold;
  // false, or an uncalibrated gallery: verify_threshold for both (and the results say so).
  bool use_calibration = true;
  std::size_t max_points = 2'000'000;  // a scan with more points is refused (kRefusedInput)
  // Batching of concurrent identifies: probes that are ready while a batch runs wait and go
  // together into the next one (no added latency when the engine is idle). A batch takes at most
  // max_batch probes; batch_window_ms > 0 also waits that long after the first probe of a batch
  // for more to arrive.
  std::size_t max_batch = 64;
  double batch_window_ms = 0;
  // Scans prepared at once (identify, verify: cleaning, MPU fit of the coarse levels, landmarks;
  // enroll: the whole template); more callers wait their turn. Preparation is CPU-bound, so more
  // than the cores adds memory (~50 MB a scan) and latency, not throughput. 0 = the hardware
  // threads.
  std::size_t max_preparations = 0;
  // Two-stage identification for large galleries: every template scored with a sparse probe,
  // the rerank best matched in full. 0 = every template matched in full.
  std::size_t rerank = kDefaultRerank;
};

struct RankedCandidate {
  std::size_t rank = 0;  // 1 = best
  std::string subject;
  std::int64_t template_id = 0;
  double score = 0;  // similarity in [0, 1], higher = more similar
  // The score normalised against the gallery's cohort (`mpuface gallery cohort`): Z-norm blended
  // with the raw score, on the raw score's scale; candidates are ranked by it. Equal to score
  // where the gallery has no cohort or the template no statistics.
  double normalised_score = 0;
  double mse_mm2 = 0;          // mean squared point deviation of the inliers (mm^2)
  double inlier_fraction = 0;  // probe points within the tolerance
};

struct IdentifyResult {
  std::vector<RankedCandidate> candidates;  // descending normalised score; one a subject
  std::size_t templates = 0;                // templates the probe was matched against
  std::size_t batch_probes = 0;             // probes in the batch this probe was matched in
  // Frames the probe was matched in: 1, or more where its face frame was uncertain (the frame
  // of the landmarks and the mean face's disagreed, or another place of the scan looked as much
  // like a face); every template kept the best of them.
  std::size_t frames = 1;
  // The open-set decision: the first candidate is the probe's mate when decision_score reaches
  // decision_threshold. Calibrated: the gallery's threshold, on the first candidate's
  // normalised score centred on the next candidates' (per-probe normalisation:
  // s1 + (s1 - mean of the next 20)). Else EngineSettings::verify_threshold on the first
  // candidate's normalised score. NaN without candidates.
  bool mate_found = false;
  double decision_score = 0;
  double decision_threshold = 0;
  bool calibrated = false;
  double prepare_ms = 0;       // probe preparation (cleaning, landmarks, crop)
  double queue_ms = 0;         // waiting for the batch to start
  double match_ms = 0;         // the batch's matching
  double total_ms = 0;         // the whole call
  AcquisitionQuality quality;  // of the probe: weak = a less reliable answer
};

struct VerifyResult {
  std::string subject;
  double score = 0;             // best score of the subject's templates
  double normalised_score = 0;  // its normalised score (RankedCandidate); the decision is on score
  double threshold = 0;
  bool accepted = false;         // score >= threshold
  bool calibrated = false;       // threshold is the gallery's calibrated one
  std::int64_t template_id = 0;  // the best template
  std::size_t frames = 1;        // as IdentifyResult::frames
  double total_ms = 0;
  AcquisitionQuality quality;  // of the probe: weak = a less reliable answer
};

struct Enrollment {
  std::int64_t template_id = 0;
  std::string landmarks;  // "hk", "fallback" or "reference": how the face frame was found
  double ms = 0;
  AcquisitionQuality quality;  // of the scan, stored with the template
};

// One stored template, as Engine::templates() lists them.
struct TemplateInfo {
  std::int64_t template_id = 0;
  std::string subject;
  std::string source_name;  // the scan's name at enrollment
  std::string created;      // ISO 8601 UTC
  // Of the enrolled scan; none for templates enrolled before mpuface kept it.
  std::optional<AcquisitionQuality> quality;
};

struct EngineStats {
  std::string gallery;  // the gallery file
  std::string matcher, device;
  std::size_t subjects = 0, templates = 0;
  std::uint64_t enrolls = 0, removes = 0, identifies = 0, verifies = 0;
  std::uint64_t batches = 0;         // matching batches run for identifies
  std::uint64_t batched_probes = 0;  // probes in them (batched_probes / batches = mean batch)
  std::uint64_t failures = 0;        // calls that returned a status other than ok
};

class Engine {
 public:
  // Opens (EngineSettings::create: creates) the gallery and loads every template onto the
  // matcher's device. kCorruptGallery for a file that is not a gallery or holds a damaged
  // template, kDeviceError when the matcher's device cannot be opened.
  static Status open(const std::string& gallery_path, const EngineSettings& settings,
                     std::unique_ptr<Engine>& out);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Builds the template (cleaning, MPU fit, landmarks, baking) and stores it with the subject
  // (created when new) in one transaction. `source_name` names the scan in error messages.
  Status enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                const std::string& source_name = "scan");
  // Removes the subject and all its templates; kNotFound when there is none.
  Status remove(const std::string& subject, std::size_t* templates_removed = nullptr);
  // Ranks the gallery's subjects against the probe: at most k candidates (0 = every subject).
  // An empty gallery gives no candidates and ok.
  Status identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                  const std::string& source_name = "probe");
  // Matches the probe against the subject's templates only; kNotFound for an unknown subject.
  Status verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                const std::string& source_name = "probe");
  EngineStats stats() const;
  // Every stored template in id order, with its scan's quality.
  Status templates(std::vector<TemplateInfo>& out) const;
  // Every template's checksum and decoding (the CLI's `gallery check`); problems in the message.
  Status check() const;

  struct Impl;

 private:
  friend struct EngineTesting;  // the library's own tests (host/api/engine_testing.hpp)
  friend struct EngineShard;    // one shard of a sharded service (host/api/engine_shard.hpp)
  explicit Engine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Parses a scan held in memory. `format` is "ply", "obj", "off", "wrl" (or "vrml"), "abs", "xyz",
// "pcd", "png" (a depth image), or empty to tell by the content; `name` is used in messages.
// kRefusedInput with the parser's message (naming `name` and where) for malformed bytes;
// kInvalidArgument for an unknown format or a depth image without options.intrinsics.
// `options` (mpuface/scan_options.hpp): the camera of a depth image, the file's units and up axis.
Status parse_scan_bytes(std::string_view bytes, std::string_view format, const std::string& name,
                        Scan& out);
Status parse_scan_bytes(std::string_view bytes, std::string_view format, const std::string& name,
                        const ScanReadOptions& options, Scan& out);
// Reads a scan file (the format by extension, else by content); kIoError / kRefusedInput.
Status read_scan_file(const std::string& path, Scan& out);
Status read_scan_file(const std::string& path, const ScanReadOptions& options, Scan& out);

// "0.1.0 (commit)".
const char* version_string() noexcept;

}  // namespace mpuface
