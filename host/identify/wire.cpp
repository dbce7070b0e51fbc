#include "identify/wire.hpp"

#include "mpuface/error.hpp"

namespace mpuface::wire {

void Reader::need(std::uint64_t n) const {
  if (n > bytes_.size() - at_) {
    throw Error(ErrorKind::kInternal,
                "shard exchange: a message of " + std::to_string(bytes_.size()) +
                    " bytes ends early (at byte " + std::to_string(at_) + ")");
  }
}

void put_candidate(Writer& w, const Candidate& c) {
  w.put_string(c.subject);
  w.put<std::int64_t>(c.template_id);
  w.put<std::uint64_t>(c.item);
  w.put<double>(c.normalised_score);
  w.put<std::uint8_t>(c.refined ? 1 : 0);
  w.put<std::uint64_t>(c.frame);
  const MatchResult& m = c.result;
  for (int i = 0; i < 16; ++i) w.put<double>(m.pose.matrix().data()[i]);
  w.put<std::int32_t>(m.iterations);
  w.put<std::uint8_t>(m.converged ? 1 : 0);
  w.put<std::uint64_t>(m.inliers);
  for (const double v : {m.inlier_fraction, m.mse_mm2, m.mean_mm, m.sd_mm, m.weighted_fraction,
                         m.weighted_mse_mm2, m.score}) {
    w.put(v);
  }
  w.put_vector(m.histogram);
}

Candidate get_candidate(Reader& r) {
  Candidate c;
  c.subject = r.get_string();
  c.template_id = r.get<std::int64_t>();
  c.item = r.get<std::uint64_t>();
  c.normalised_score = r.get<double>();
  c.refined = r.get<std::uint8_t>() != 0;
  c.frame = r.get<std::uint64_t>();
  MatchResult& m = c.result;
  for (int i = 0; i < 16; ++i) m.pose.matrix().data()[i] = r.get<double>();
  m.iterations = r.get<std::int32_t>();
  m.converged = r.get<std::uint8_t>() != 0;
  m.inliers = r.get<std::uint64_t>();
  for (double* v : {&m.inlier_fraction, &m.mse_mm2, &m.mean_mm, &m.sd_mm, &m.weighted_fraction,
                    &m.weighted_mse_mm2, &m.score}) {
    *v = r.get<double>();
  }
  m.histogram = r.get_vector<std::uint32_t>();
  return c;
}

void put_scan(Writer& w, const Scan& s) {
  w.put_vector(s.points);
  w.put_vector(s.normals);
}

Scan get_scan(Reader& r) {
  Scan s;
  s.points = r.get_vector<Eigen::Vector3f>();
  s.normals = r.get_vector<Eigen::Vector3f>();
  return s;
}

}  // namespace mpuface::wire
