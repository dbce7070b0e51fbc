// Replays fuzz inputs through the fuzz targets' entry points in the normal build, so that every
// file of tests/fuzz/corpus/ (the seeds and the regression inputs of earlier findings) runs in
// CTest without clang or libFuzzer:  mpuface_fuzz_replay TARGET FILE...
// Each tests/fuzz/fuzz_<target>.cpp is compiled with its LLVMFuzzerTestOneInput renamed to
// mpuface_fuzz_<target> (tests/CMakeLists.txt); a target's property checks abort on a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

// clang-format off
#define MPUFACE_FUZZ_TARGETS(X) \
  X(abs) X(bnt) X(depth_png) X(http_body) X(manifest) X(obj) X(off) X(pcd) X(ply) X(template) \
  X(vrml) X(wire) X(xyz)
// clang-format on

#define MPUFACE_DECLARE(name) \
  extern "C" int mpuface_fuzz_##name(const std::uint8_t* data, std::size_t size);
MPUFACE_FUZZ_TARGETS(MPUFACE_DECLARE)
#undef MPUFACE_DECLARE

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

struct Target {
  const char* name;
  Entry entry;
};

#define MPUFACE_ROW(name) {#name, &mpuface_fuzz_##name},
const Target kTargets[] = {MPUFACE_FUZZ_TARGETS(MPUFACE_ROW)};
#undef MPUFACE_ROW

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s TARGET FILE...\n", argv[0]);
    return 2;
  }
  Entry entry = nullptr;
  for (const Target& t : kTargets) {
    if (std::strcmp(t.name, argv[1]) == 0) entry = t.entry;
  }
  if (!entry) {
    std::fprintf(stderr, "%s: unknown fuzz target '%s'\n", argv[0], argv[1]);
    return 2;
  }
  for (int i = 2; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "%s: cannot read %s\n", argv[0], argv[i]);
      return 3;
    }
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                  std::istreambuf_iterator<char>()};
    entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    std::printf("replayed %s (%zu bytes)\n", argv[i], bytes.size());
  }
  std::printf("%d passed, 0 failed\n", argc - 2);
  return 0;
}
