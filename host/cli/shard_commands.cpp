#include "cli/shard_commands.hpp"

#include <cstdlib>

#include "api/engine_shard.hpp"
#include "api/status.hpp"
#include "bake/template.hpp"
#include "identify/wire.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cli {

namespace {

void put_quality(wire::Writer& w, const AcquisitionQuality& q) {
  w.put_string(q.landmark_method);
  w.put(q.landmark_confidence);
  w.put<std::uint8_t>(q.fallback_used);
  w.put<std::uint8_t>(q.face_located);
  w.put(q.location_confidence);
  w.put(q.spacing_mm);
  w.put(q.depth_step_mm);
  w.put(q.noise_mm);
  w.put<std::uint64_t>(q.points);
  w.put<std::uint8_t>(q.weak);
}

AcquisitionQuality get_quality(wire::Reader& r) {
  AcquisitionQuality q;
  q.landmark_method = r.get_string();
  q.landmark_confidence = r.get<double>();
  q.fallback_used = r.get<std::uint8_t>() != 0;
  q.face_located = r.get<std::uint8_t>() != 0;
  q.location_confidence = r.get<double>();
  q.spacing_mm = r.get<double>();
  q.depth_step_mm = r.get<double>();
  q.noise_mm = r.get<double>();
  q.points = r.get<std::uint64_t>();
  q.weak = r.get<std::uint8_t>() != 0;
  return q;
}

void put_frames(wire::Writer& w, const std::vector<Scan>& frames) {
  w.put<std::uint64_t>(frames.size());
  for (const Scan& s : frames) wire::put_scan(w, s);
}

std::vector<Scan> get_frames(wire::Reader& r) {
  std::vector<Scan> frames(r.get<std::uint64_t>());
  for (Scan& s : frames) s = wire::get_scan(r);
  return frames;
}

ProbeFrames pointers(const std::vector<Scan>& frames) {
  ProbeFrames out;
  for (const Scan& s : frames) out.push_back(&s);
  return out;
}

wire::Writer command(ShardCommand c) {
  wire::Writer w;
  w.put(c);
  return w;
}

// Every rank's reply at every rank.
std::vector<ShardReply> gather(ShardExchange& x, const ShardReply& mine) {
  std::vector<ShardReply> out;
  for (const std::string& bytes : x.all_gather(encode_reply(mine))) {
    out.push_back(decode_reply(bytes));
  }
  return out;
}

// `body` run as this rank's part: its failure becomes the reply's status; the counts are taken
// after it.
template <class F>
ShardReply part(const Engine& e, F&& body) {
  ShardReply r;
  const Status s = api::guarded([&] { body(r); });
  const ShardReply counts = counts_reply(e);
  r.subjects = counts.subjects;
  r.templates = counts.templates;
  r.code = s.code;
  r.message = s.message;
  return r;
}

}  // namespace

std::string stop_command() {
  return command(ShardCommand::kStop).take();
}

std::string identify_command(const std::vector<std::vector<Scan>>& probes, std::size_t top_k) {
  wire::Writer w = command(ShardCommand::kIdentify);
  w.put<std::uint64_t>(top_k);
  w.put<std::uint64_t>(probes.size());
  for (const std::vector<Scan>& frames : probes) put_frames(w, frames);
  return w.take();
}

std::string enroll_command(std::size_t owner_rank, const EnrollResult& built,
                           const std::string& subject, const std::string& source_name) {
  wire::Writer w = command(ShardCommand::kEnroll);
  w.put<std::uint64_t>(owner_rank);
  w.put_string(subject);
  w.put_string(source_name);
  w.put_string(serialize_template(built.tmpl));
  wire::put_scan(w, built.registered);
  w.put_vector(built.registered.triangles);
  w.put(built.landmarks);
  put_quality(w, built.quality);
  return w.take();
}

std::string remove_command(const std::string& subject) {
  wire::Writer w = command(ShardCommand::kRemove);
  w.put_string(subject);
  return w.take();
}

std::string verify_command(const std::vector<Scan>& frames, const std::string& subject) {
  wire::Writer w = command(ShardCommand::kVerify);
  w.put_string(subject);
  put_frames(w, frames);
  return w.take();
}

ShardReply counts_reply(const Engine& engine) {
  const EngineStats s = engine.stats();
  ShardReply r;
  r.subjects = s.subjects;
  r.templates = s.templates;
  return r;
}

std::string encode_reply(const ShardReply& r) {
  wire::Writer w;
  w.put(r.code);
  w.put_string(r.message);
  w.put(r.subjects);
  w.put(r.templates);
  w.put(r.enrollment.template_id);
  w.put_string(r.enrollment.landmarks);
  put_quality(w, r.enrollment.quality);
  w.put(r.removed);
  w.put<std::uint8_t>(r.found);
  const VerifyResult& v = r.verification;
  w.put_string(v.subject);
  w.put(v.score);
  w.put(v.normalised_score);
  w.put(v.threshold);
  w.put<std::uint8_t>(v.accepted);
  w.put<std::uint8_t>(v.calibrated);
  w.put(v.template_id);
  return w.take();
}

ShardReply decode_reply(const std::string& bytes) {
  wire::Reader rd(bytes);
  ShardReply r;
  r.code = rd.get<StatusCode>();
  r.message = rd.get_string();
  r.subjects = rd.get<std::uint64_t>();
  r.templates = rd.get<std::uint64_t>();
  r.enrollment.template_id = rd.get<std::int64_t>();
  r.enrollment.landmarks = rd.get_string();
  r.enrollment.quality = get_quality(rd);
  r.removed = rd.get<std::uint64_t>();
  r.found = rd.get<std::uint8_t>() != 0;
  VerifyResult& v = r.verification;
  v.subject = rd.get_string();
  v.score = rd.get<double>();
  v.normalised_score = rd.get<double>();
  v.threshold = rd.get<double>();
  v.accepted = rd.get<std::uint8_t>() != 0;
  v.calibrated = rd.get<std::uint8_t>() != 0;
  v.template_id = rd.get<std::int64_t>();
  if (!rd.done()) throw Error(ErrorKind::kInternal, "a shard's reply has bytes after its end");
  return r;
}

CommandOutcome run_command(Engine& e, const std::string& bytes, ShardExchange& x) {
  wire::Reader rd(bytes);
  CommandOutcome out;
  out.command = rd.get<ShardCommand>();
  switch (out.command) {
    case ShardCommand::kStop:
      return out;
    case ShardCommand::kIdentify: {
      const auto top_k = rd.get<std::uint64_t>();
      std::vector<std::vector<Scan>> probes(rd.get<std::uint64_t>());
      for (std::vector<Scan>& frames : probes) frames = get_frames(rd);
      // A shard file that another connection changed is loaded first; a failure there is this
      // rank's reply, and no rank goes on to the ranking's exchange.
      out.replies = gather(x, part(e, [&](ShardReply&) { EngineShard::refresh(e); }));
      for (const ShardReply& r : out.replies) {
        if (r.code != StatusCode::kOk) return out;
      }
      std::vector<ProbeFrames> frames;
      for (const std::vector<Scan>& p : probes) frames.push_back(pointers(p));
      out.rankings = EngineShard::identify(e, frames, top_k, x);
      return out;
    }
    case ShardCommand::kEnroll: {
      const auto owner = rd.get<std::uint64_t>();
      const std::string subject = rd.get_string(), source = rd.get_string();
      ShardReply mine = part(e, [&](ShardReply& r) {
        if (owner != static_cast<std::uint64_t>(x.rank())) return;
        EnrollResult built;
        built.tmpl = deserialize_template(rd.get_string(), source);
        built.registered = wire::get_scan(rd);
        built.registered.triangles = rd.get_vector<Triangle>();
        built.landmarks = rd.get<LandmarkMethod>();
        built.quality = get_quality(rd);
        r.enrollment = EngineShard::commit(e, std::move(built), subject, source);
      });
      out.replies = gather(x, mine);
      return out;
    }
    case ShardCommand::kRemove: {
      const std::string subject = rd.get_string();
      out.replies = gather(x, part(e, [&](ShardReply& r) {
                             std::size_t removed = 0;
                             const Status s = e.remove(subject, &removed);
                             if (!s.ok() && s.code != StatusCode::kNotFound) {
                               throw api::StatusError(s.code, s.message);
                             }
                             r.removed = removed;
                           }));
      return out;
    }
    case ShardCommand::kVerify: {
      const std::string subject = rd.get_string();
      const std::vector<Scan> frames = get_frames(rd);
      out.replies = gather(x, part(e, [&](ShardReply& r) {
                             EngineShard::refresh(e);
                             bool calibrated = false;
                             const std::optional<Verification> v =
                                 EngineShard::verify(e, pointers(frames), subject, calibrated);
                             if (!v) return;
                             r.found = true;
                             r.verification.subject = subject;
                             r.verification.score = v->best.result.score;
                             r.verification.normalised_score = v->best.normalised_score;
                             r.verification.threshold = v->threshold;
                             r.verification.accepted = v->accepted;
                             r.verification.calibrated = calibrated;
                             r.verification.template_id = v->best.template_id;
                           }));
      return out;
    }
  }
  throw Error(ErrorKind::kInternal, "a sharded service's command of unknown kind " +
                                        std::to_string(static_cast<int>(out.command)));
}

}  // namespace mpuface::cli
