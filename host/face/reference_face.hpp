// The reference face the frames are checked and refined against (Salah, Alyuz & Akarun, J.
// Electronic Imaging 17(1), 2008: registration to an average face): the built-in model's mean
// neutral face, captured frontally by the "clean" scanner, put in its canonical frame by the HK
// pipeline, cropped generously to the upper face and resampled to 1 mm. It is data, not code:
// `mpuface_reference_face` (host/tools/) makes face/assets/reference_upper_face.ply with
// synth::build_reference_upper_face(), the build embeds that file, and a test checks that
// building it again gives the same bytes.
#pragma once

namespace mpuface {

inline constexpr const char* kReferenceFaceAsset = "reference_upper_face.ply";

}  // namespace mpuface
