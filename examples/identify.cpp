// mpuface from C++: the same as identify.c with the Engine API (mpuface/engine.hpp).
//
//   identify_cpp GALLERY PROBE SUBJECT=SCAN...
#include <mpuface/engine.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace {

bool failed(const mpuface::Status& status, const std::string& what) {
  if (status.ok()) return false;
  std::fprintf(stderr, "%s: %s: %s\n", what.c_str(), mpuface::status_code_name(status.code),
               status.message.c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s GALLERY PROBE SUBJECT=SCAN...\n", argv[0]);
    return 2;
  }
  std::printf("mpuface %s\n", mpuface::version_string());
  std::unique_ptr<mpuface::Engine> engine;
  if (failed(mpuface::Engine::open(argv[1], mpuface::EngineSettings{}, engine), argv[1])) return 1;

  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "'%s' is not SUBJECT=SCAN\n", argv[i]);
      return 2;
    }
    const std::string subject = arg.substr(0, eq), path = arg.substr(eq + 1);
    mpuface::Scan scan;
    mpuface::Enrollment enrolled;
    if (failed(mpuface::read_scan_file(path, scan), path) ||
        failed(engine->enroll(scan, subject, enrolled, path), path)) {
      return 1;
    }
    std::printf("enrolled %s as %s: template %lld (landmarks: %s)\n", path.c_str(), subject.c_str(),
                static_cast<long long>(enrolled.template_id), enrolled.landmarks.c_str());
  }

  mpuface::Scan probe;
  mpuface::IdentifyResult result;
  if (failed(mpuface::read_scan_file(argv[2], probe), argv[2]) ||
      failed(engine->identify(probe, 5, result, argv[2]), argv[2])) {
    return 1;
  }
  std::printf("%s: %zu candidates from %zu templates in %.1f ms\n", argv[2],
              result.candidates.size(), result.templates, result.total_ms);
  for (const mpuface::RankedCandidate& c : result.candidates) {
    std::printf("%3zu. %-12s score %.4f  mse %.4f mm^2  inliers %.3f  template %lld\n", c.rank,
                c.subject.c_str(), c.score, c.mse_mm2, c.inlier_fraction,
                static_cast<long long>(c.template_id));
  }
  const mpuface::EngineStats stats = engine->stats();
  std::printf("gallery: %zu subjects, %zu templates\n", stats.subjects, stats.templates);
  return 0;
}
