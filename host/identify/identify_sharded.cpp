#include "identify/identify_sharded.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_set>
#include <utility>

#include "identify/identify_detail.hpp"
#include "identify/wire.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

using namespace identify_detail;

// (screening key, template id): higher key first, then the lower id (the whole gallery's item
// order is template id order).
struct Keyed {
  double key;
  std::int64_t id;
};
bool keyed_before(const Keyed& a, const Keyed& b) {
  return a.key != b.key ? a.key > b.key : a.id < b.id;
}

}  // namespace

std::vector<std::vector<Candidate>> identify_batch_sharded(const Matcher& matcher,
                                                           const LoadedGallery& shard,
                                                           const std::vector<ProbeFrames>& probes,
                                                           const IdentifySettings& settings,
                                                           ShardExchange& exchange) {
  check_gallery(shard);
  const std::size_t n = shard.size();
  const FlatFrames flat = flatten(probes);
  const std::size_t np = probes.size();

  // The whole gallery's size, and its ids unique.
  std::size_t total = 0;  // templates in the whole gallery
  {
    wire::Writer w;
    w.put_vector(shard.template_ids);
    std::unordered_set<std::int64_t> ids;
    for (const std::string& bytes : exchange.all_gather(w.take())) {
      wire::Reader r(bytes);
      for (const std::int64_t id : r.get_vector<std::int64_t>()) {
        if (!ids.insert(id).second) {
          throw Error(ErrorKind::kUsage, "sharded identification: template id " +
                                             std::to_string(id) +
                                             " is in two shards (not shards of one gallery?)");
        }
      }
    }
    total = ids.size();
  }
  const bool cascade = settings.rerank > 0 && total > settings.rerank;

  // Stage 1: screening and the global shortlist.
  std::vector<MatchResult> screened;
  std::vector<MatchPair> pairs;
  if (cascade) {
    if (n > 0) screened = screen(matcher, flat.scans, n, settings);
    std::vector<std::vector<Keyed>> local(np);
    wire::Writer w;
    for (std::size_t p = 0; p < np; ++p) {
      std::vector<Keyed> keys(n);
      for (std::size_t i = 0; i < n; ++i) {
        keys[i] = {-std::numeric_limits<double>::infinity(), shard.template_ids[i]};
        for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
          keys[i].key = std::max(keys[i].key, rank_key(screened[f * n + i].score));
        }
      }
      const std::size_t keep = std::min(settings.rerank, n);
      std::partial_sort(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(keep), keys.end(),
                        keyed_before);
      keys.resize(keep);
      w.put_vector(keys);
    }
    std::vector<std::vector<Keyed>> all(np);
    for (const std::string& bytes : exchange.all_gather(w.take())) {
      wire::Reader r(bytes);
      for (std::size_t p = 0; p < np; ++p) {
        for (const Keyed& k : r.get_vector<Keyed>()) all[p].push_back(k);
      }
    }
    std::map<std::int64_t, std::size_t> item_of;
    for (std::size_t i = 0; i < n; ++i) item_of[shard.template_ids[i]] = i;
    for (std::size_t p = 0; p < np; ++p) {
      std::vector<Keyed>& ks = all[p];
      const std::size_t keep = std::min(settings.rerank, ks.size());
      std::partial_sort(ks.begin(), ks.begin() + static_cast<std::ptrdiff_t>(keep), ks.end(),
                        keyed_before);
      for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
        for (std::size_t k = 0; k < keep; ++k) {
          const auto it = item_of.find(ks[k].id);
          if (it == item_of.end()) continue;  // another rank's template
          const std::size_t i = it->second;
          pairs.push_back({f, i,
                           settings.refine_from_screening_pose ? screened[f * n + i].pose
                                                               : Eigen::Isometry3d::Identity()});
        }
      }
    }
  } else {
    for (std::size_t f = 0; f < flat.scans.size(); ++f) {
      for (std::size_t i = 0; i < n; ++i) pairs.push_back({f, i, Eigen::Isometry3d::Identity()});
    }
  }

  // Stage 2: the full matches of this rank's items, each item's best frame.
  std::vector<MatchResult> results = run_batch(matcher, flat.scans, pairs, settings.icp);
  const ScoreNormSettings* norm =
      n > 0 && normalises(matcher, shard, settings.norm) ? &settings.norm : nullptr;
  std::vector<BestFrames> best(np, BestFrames(n));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t f = pairs[k].probe;
    best[flat.owner[f]].offer(pairs[k].item, f - flat.first[flat.owner[f]], std::move(results[k]));
  }
  if (cascade) {
    for (std::size_t p = 0; p < np; ++p) {
      for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
        for (std::size_t i = 0; i < n; ++i) {
          if (!best[p].refined(i))
            best[p].offer_screened(i, f - flat.first[p], screened[f * n + i]);
        }
      }
    }
  }

  // Stage 3: every subject's best candidate from every rank, ranked as one list.
  wire::Writer w;
  for (std::size_t p = 0; p < np; ++p) {
    // The whole gallery's top k are among each rank's top k (a subject whose best candidate is
    // in the top k has at most k - 1 subjects of its rank above it), so k a rank suffice.
    const std::vector<Candidate> mine =
        rank_candidates(best[p].candidates(shard, norm), settings, Ties::kTemplateId);
    w.put<std::uint64_t>(mine.size());
    for (const Candidate& c : mine) wire::put_candidate(w, c);
  }
  std::vector<std::vector<Candidate>> out(np);
  for (const std::string& bytes : exchange.all_gather(w.take())) {
    wire::Reader r(bytes);
    for (std::size_t p = 0; p < np; ++p) {
      const auto count = r.get<std::uint64_t>();
      for (std::uint64_t k = 0; k < count; ++k) out[p].push_back(wire::get_candidate(r));
    }
  }
  for (std::vector<Candidate>& cs : out) {
    cs = rank_candidates(std::move(cs), settings, Ties::kTemplateId);
  }
  return out;
}

}  // namespace mpuface
