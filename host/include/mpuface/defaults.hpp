// The public defaults that several layers share, defined once: the Engine's settings
// (engine.hpp), the C ABI's mpuface_settings_init, identification (identify/identify.hpp) and
// the command line.
#pragma once

#include <cstddef>

namespace mpuface {

// The default verification threshold on the score (registration/score.cpp, height-weighted).
// Measured with "adaptive" on `mpuface synth --subjects 10 --seed 5` (built-in face), frontal1
// enrolled, the 60 non-profile probes of each seed scored against every template (`mpuface eval`):
// seed 5: 540 impostor scores (max 0.785, p99 0.766), 60 genuine ones (min 0.808, median 0.900);
// seed 11: impostors max 0.777, genuine min 0.819. At 0.80 no impostor passes and no genuine
// pair fails on either seed; at the earlier 0.75 (chosen for the unweighted score, whose
// impostors reached 0.742) 10 and 2 impostors pass. The built-in face's identities are closer
// than real faces, so its impostor tail is a pessimistic guide; depth cameras score every pair
// lower (docs/results.md), and a threshold for them is a per-sensor choice.
inline constexpr double kDefaultVerifyThreshold = 0.80;

// The screening cascade's shortlist: the templates of each probe matched in full after every
// template was scored with a sparse probe (0 = every template in full; docs/benchmarks.md).
inline constexpr std::size_t kDefaultRerank = 32;

}  // namespace mpuface
