#include "face/probe.hpp"

#include <chrono>
#include <utility>

#include "face/prepare_face.hpp"

namespace mpuface {

PreparedProbe prepare_probe(const Scan& raw, const std::string& source_name,
                            const ProbeSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  PrepareFaceOptions options;
  options.fit = FaceFit::kCoarse;
  options.upper_face_only = settings.upper_face_only;
  options.spacing_mm = settings.spacing_mm;
  PreparedFace face = prepare_face(raw, source_name, settings.face, options);
  PreparedProbe out;
  out.scan = std::move(face.crop);
  out.landmarks = std::move(face.landmarks);
  out.to_canonical = face.to_canonical;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace mpuface
