#include "face/prepare_face.hpp"

#include <chrono>
#include <optional>
#include <utility>

#include "core/clock.hpp"
#include "core/format.hpp"
#include "face/frame_refine.hpp"
#include "face/locate_face.hpp"
#include "face/scan_quality.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

using Clock = std::chrono::steady_clock;

void check_face_sized(const Scan& scan, const std::string& name, const FaceSettings& s) {
  if (scan.points.size() < s.min_points) {
    throw_parse(name, "too few points for a face scan (" + std::to_string(scan.points.size()) +
                          ", need at least " + std::to_string(s.min_points) + ")");
  }
  Eigen::Vector3f lo = scan.points.front(), hi = lo;
  for (const Eigen::Vector3f& p : scan.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float extent = (hi - lo).maxCoeff();
  if (extent < s.min_extent_mm || extent > s.max_extent_mm) {
    throw_parse(name, "not a face-sized object: its largest extent is " + fixed(extent, 3) +
                          " mm, expected " + fixed(s.min_extent_mm, 0) + "-" +
                          fixed(s.max_extent_mm, 0) + " mm (is it in millimetres?)");
  }
}

// The part of `raw` that `location` says is the face, or `raw` itself where that part would drop
// less than region_min_cut of it; nullptr where it keeps fewer than min_points.
const Scan* face_region(const Scan& raw, const FaceLocation& location, const FaceSettings& s,
                        Scan& region) {
  region = cut_face_region(raw, location, s.locate);
  if (region.points.size() < s.min_points) return nullptr;
  const double kept = double(region.points.size()) / double(raw.points.size());
  return kept <= 1.0 - s.locate.region_min_cut ? &region : &raw;
}

Scan face_crop(const Scan& clean, const Eigen::Isometry3d& to_canonical, const FaceSettings& s,
               const PrepareFaceOptions& options) {
  Scan crop = options.upper_face_only ? crop_upper_face(clean, to_canonical, s.crop)
                                      : transform_scan(clean, to_canonical);
  if (options.spacing_mm > 0 && !crop.empty()) crop = resample_uniform(crop, options.spacing_mm);
  return crop;
}

// The other frames worth matching (PrepareFaceOptions::max_alternatives): the runner-up of the
// frame choice on the same cleaned scan, then the other places the face search offers, each cut,
// cleaned and refined against the mean face on its own. One that cannot be prepared is left out.
void add_alternatives(PreparedFace& out, const std::optional<Eigen::Isometry3d>& runner_up,
                      const Scan& raw, const std::string& source_name, const FaceSettings& s,
                      const PrepareFaceOptions& options) {
  const auto offer = [&](const Scan& clean, const Eigen::Isometry3d& frame, const char* origin) {
    if (out.alternatives.size() >= options.max_alternatives) return;
    Scan crop = face_crop(clean, frame, s, options);
    if (crop.points.size() >= s.min_crop_points) {
      out.alternatives.push_back({frame, std::move(crop), origin});
    }
  };
  if (runner_up) offer(out.clean, *runner_up, "runner-up");
  if (!out.location.found) return;
  for (const Eigen::Isometry3d& place : out.location.alternatives) {
    if (out.alternatives.size() >= options.max_alternatives) return;
    FaceLocation there = out.location;
    there.to_canonical = place;
    Scan region;
    const Scan* face = face_region(raw, there, s, region);
    if (!face) continue;
    try {
      const Scan clean = clean_scan(*face, source_name, s);
      offer(clean, refine_located_frame(clean, place, s), "another place");
    } catch (const Error&) {
      // too few points left after cleaning: no alternative here
    }
  }
}

}  // namespace

Scan clean_scan(const Scan& scan, const std::string& source_name, const FaceSettings& settings) {
  validate_scan(scan, source_name);
  check_face_sized(scan, source_name, settings);
  Scan clean = scan;
  const std::size_t before = clean.points.size();
  const bool estimated = !clean.has_normals();
  // The filters and the smoothing read no normals, and the smoothing re-estimates them (or the
  // scan is refused as too small): estimated before the filters only where nothing smooths.
  if (estimated && !settings.smooth) estimate_normals(clean, settings.normals);
  if (settings.remove_spikes) remove_spikes(clean, settings.spikes);
  if (settings.remove_outliers) remove_statistical_outliers(clean, settings.outliers);
  if (settings.smooth && clean.points.size() >= settings.min_points) {
    smooth_to_local_planes(clean, settings.smoothing);
    if (estimated) estimate_normals(clean, settings.normals);
  }
  if (clean.points.size() < settings.min_points) {
    throw_parse(source_name, "too few points left after cleaning (" +
                                 std::to_string(clean.points.size()) + " of " +
                                 std::to_string(before) + ")");
  }
  return clean;
}

PreparedFace prepare_face(const Scan& raw, const std::string& source_name,
                          const FaceSettings& given, const PrepareFaceOptions& options) {
  PreparedFace out;
  auto t = Clock::now();
  validate_scan(raw, source_name);
  check_face_sized(raw, source_name, given);
  out.quality = measure_scan(raw);
  const FaceSettings settings =
      adapt_face_settings(given, out.quality);  // kept as given where adapt_to_scan is off
  // The face first: a depth camera sees hair, neck, shoulders and the room too.
  const Scan* face = &raw;
  Scan region;
  if (settings.locate.enabled) {
    out.location = locate_face(raw, out.quality, settings.locate);
    if (out.location.found) {
      if (const Scan* cut = face_region(raw, out.location, settings, region)) {
        face = cut;
      } else {
        out.location.found = false;  // a region that small is no face: search the whole scan
        out.location.reason = "the located face's region keeps only " +
                              std::to_string(region.points.size()) + " points (" +
                              out.location.reason + ")";
      }
    }
  }
  out.region_points = face->points.size();
  out.locate_ms = ms_since(t);

  t = Clock::now();
  out.clean = clean_scan(*face, source_name, settings);
  out.removed_points = face->points.size() - out.clean.points.size();
  out.clean_ms = ms_since(t);

  // Hu & Liu, Sect. 2.2: landmarks on the coarse levels give the canonical frame. Enrollment fits
  // every level (it bakes the fit) and reads the coarse ones; probes fit only the coarse ones.
  // With a located face the symmetry fallback is not needed: the mean face's registration
  // stands in for a detector that fails.
  FaceSettings detect = settings;
  if (out.location.found) detect.landmarks.fallback = false;  // offered later, beside it
  t = Clock::now();
  if (options.fit == FaceFit::kFull) {
    out.mpu = std::make_unique<MpuImplicit>(
        MpuImplicit::fit(out.clean.points, out.clean.normals, settings.mpu));
    out.fit_ms = ms_since(t);
    t = Clock::now();
    out.landmarks = detect_landmarks(*out.mpu, out.clean, detect.landmarks);
  } else {
    out.landmarks = locate_landmarks(out.clean, settings.mpu, detect.landmarks);
  }
  std::optional<Eigen::Isometry3d> runner_up;
  if (out.location.found) {
    runner_up =
        confirm_or_replace_frame(out.landmarks, out.location, out.quality, out.clean, settings);
  } else {
    // A misdetected HK frame gives way to the fallback, and a fallback frame, which follows
    // another convention than HK frames, is brought over to theirs (Salah, Alyuz & Akarun 2008).
    check_and_refine_frame(out.landmarks, out.clean, settings);
    if (!out.location.reason.empty()) {
      out.landmarks.reason += (out.landmarks.reason.empty() ? "" : "; ") + out.location.reason;
    }
  }
  if (!out.landmarks.ok()) {
    throw_no_face(source_name, "no landmarks found: " + out.landmarks.reason);
  }
  if (out.landmarks.method == LandmarkMethod::kFallback && !settings.allow_fallback) {
    throw_no_face(source_name, "only the symmetry fallback found a frame (" + out.landmarks.reason +
                                   ") and the fallback is off");
  }
  out.to_canonical = out.landmarks.to_canonical;
  out.landmarks_ms = ms_since(t);

  t = Clock::now();
  out.crop = face_crop(out.clean, out.to_canonical, settings, options);
  if (out.crop.points.size() < settings.min_crop_points) {
    throw_parse(source_name,
                std::string(options.upper_face_only ? "the upper-face crop" : "the face") +
                    " keeps " + std::to_string(out.crop.points.size()) + " points (fewer than " +
                    std::to_string(settings.min_crop_points) + ") in the frame of the " +
                    landmark_method_name(out.landmarks.method) + " landmarks (" +
                    out.landmarks.reason + ")");
  }
  out.crop_ms = ms_since(t);
  if (options.max_alternatives > 0) {
    t = Clock::now();
    add_alternatives(out, runner_up, raw, source_name, settings, options);
    out.alternatives_ms = ms_since(t);
  }
  return out;
}

}  // namespace mpuface
