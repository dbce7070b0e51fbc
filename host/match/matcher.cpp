// The default batch: one thread a pair (pairs are independent), each pair's loop single-threaded
// inside it, so a batch scales with the cores without nested parallel regions. run_icp's sums
// are fixed-order, so each result is the same as a lone match() of that pair.
#include <string>

#include <omp.h>

#include "match/matcher.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

void Matcher::prepare_streamed(std::size_t, const std::function<Template(std::size_t)>&) {
  throw Error(ErrorKind::kInternal, name() +
                                        ": prepare_streamed on a matcher that reads its "
                                        "templates in place (streams_templates() is false)");
}

std::vector<MatchResult> Matcher::match_batch(const std::vector<const Scan*>& probes,
                                              const std::vector<MatchPair>& pairs,
                                              const IcpSettings& settings) const {
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs[i].probe >= probes.size() || !probes[pairs[i].probe]) {
      throw Error(ErrorKind::kUsage, name() + ": pair " + std::to_string(i) + " names probe " +
                                         std::to_string(pairs[i].probe) + " of " +
                                         std::to_string(probes.size()));
    }
  }
  std::vector<MatchResult> results(pairs.size());
  std::string error;
  ErrorKind error_kind = ErrorKind::kInternal;
  const auto n = static_cast<std::ptrdiff_t>(pairs.size());
  const int threads = threads_ > 0 ? threads_ : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const MatchPair& pair = pairs[static_cast<std::size_t>(i)];
    try {
      results[static_cast<std::size_t>(i)] =
          match(*probes[pair.probe], pair.item, pair.initial, settings);
    } catch (const Error& e) {
#pragma omp critical(mpuface_match_batch_error)
      if (error.empty()) {
        error = e.what();
        error_kind = e.kind();
      }
    }
  }
  if (!error.empty()) throw Error(error_kind, error);
  return results;
}

}  // namespace mpuface
