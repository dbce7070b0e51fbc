// The public defaults that several layers share, defined once: the Engine's settings
// (engine.hpp), the C ABI's mpuface_settings_init, identification (identify/identify.hpp) and
// the command line.
#pragma once

#include <cstddef>

namespace mpuface {

// The default verification threshold on the score (registration/score.cpp). Measured with
// adaptive-cpu (the oracle of "adaptive") on `mpuface synth --subjects 10 --seed 5` (built-in
// face), frontal1 enrolled, the 60 non-profile probes identified with -k 0: 540 impostor scores
// (max 0.765, p99 0.716) and 60 genuine ones (median 0.92). At 0.75 one impostor pair in 540 passes
// (0.2 %) and 6 genuine ones in 60 fail (10 %; 3 of them are probes whose landmarks gave a wrong
// frame and score ~0.1 against every template). Checked on seed 11: 0 of 531 impostors pass (max
// 0.734); every genuine pair with a sound frame scores >= 0.78, the 7 failures < 0.23. The built-in
// face's identities are closer than real faces, so its impostor tail is a pessimistic guide.
inline constexpr double kDefaultVerifyThreshold = 0.75;

// The screening cascade's shortlist: the templates of each probe matched in full after every
// template was scored with a sparse probe (0 = every template in full; docs/benchmarks.md).
inline constexpr std::size_t kDefaultRerank = 32;

}  // namespace mpuface
