// mpuface_reference_face OUT.ply: writes the reference face asset (face/reference_face.hpp) as a
// binary PLY. The repository keeps its output in host/face/assets/; run it after a change to the
// built-in model, the scanner or the landmark pipeline, and commit the new file.
#include <cstdio>
#include <exception>

#include "mpuface/scan_io.hpp"
#include "synth/reference_face.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.ply\n", argv[0]);
    return 2;
  }
  try {
    const mpuface::Scan reference = mpuface::synth::build_reference_upper_face();
    mpuface::write_scan(reference, argv[1]);
    std::printf("%s: %zu points with normals\n", argv[1], reference.points.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpuface_reference_face: %s\n", e.what());
    return 3;
  }
}
