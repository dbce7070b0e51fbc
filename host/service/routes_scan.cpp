// The scan endpoints: PUT /v1/subjects/{id}/templates (enroll), DELETE /v1/subjects/{id},
// POST /v1/identify?k=K, POST /v1/verify/{id}. Each validates what it can before the body is
// parsed, then calls the Engine once and translates its Status.
#include <chrono>
#include <cmath>
#include <optional>

#include <spdlog/spdlog.h>

#include "core/clock.hpp"
#include "service/http_errors.hpp"
#include "service/quality_json.hpp"
#include "service/routes.hpp"
#include "service/scan_body.hpp"

namespace mpuface::service {

namespace {

using Clock = std::chrono::steady_clock;

// The audit log: one line an enroll or delete that changed the gallery, with the request id
// and the token's name (ids are checked: no control bytes reach it).
void audit(const char* action, const std::string& subject, const std::string& what) {
  const std::string& token = current_token_name();
  spdlog::info("audit: {} subject '{}' ({}) by token '{}', request {}", action, subject, what,
               token.empty() ? "-" : token,
               current_request_id().empty() ? "-" : current_request_id());
}

// The subject id of the path's first group; sends 400 and returns nullopt when malformed.
std::optional<std::string> subject_of(const Request& req, Response& res) {
  const std::string id = req.matches.size() > 1 ? req.matches[1] : std::string();
  if (!valid_subject(id)) {
    const std::string shown = id.size() > 160 ? id.substr(0, 160) + "..." : id;
    send_error(res, 400, "bad_request",
               "subject id '" + shown +
                   "' is not 1-128 characters of A-Z a-z 0-9 . _ - with a letter or digit");
    return std::nullopt;
  }
  return id;
}

// ?k= as 0..1000 (0 = every subject), default 10; sends 400 and returns nullopt when malformed.
std::optional<std::size_t> top_k_of(const Request& req, Response& res) {
  if (!req.has_param("k")) return 10;
  const std::string text = req.get_param_value("k");
  std::size_t k = 0;
  bool ok = !text.empty() && text.size() <= 4;
  for (const char c : text) {
    ok = ok && c >= '0' && c <= '9';
    if (ok) k = k * 10 + static_cast<std::size_t>(c - '0');
  }
  if (!ok || k > 1000) {
    send_error(res, 400, "bad_request", "k=" + text + " is not a whole number in 0..1000");
    return std::nullopt;
  }
  return k;
}

void enroll(ServiceContext& ctx, const Request& req, Response& res) {
  const Clock::time_point t0 = Clock::now();
  const std::optional<std::string> subject = subject_of(req, res);
  Scan scan;
  if (!subject || !read_scan_body(req, req.body, ctx.settings, scan, res)) return;
  Enrollment e;
  const Status st = ctx.engine.enroll(scan, *subject, e, "request body");
  if (!st.ok()) return send_status(res, st);
  audit("enroll", *subject, "template " + std::to_string(e.template_id));
  send_json(res, 201,
            {{"subject", *subject},
             {"template_id", e.template_id},
             {"landmarks", e.landmarks},
             {"quality", quality_json(e.quality)},
             {"timings_ms", {{"total", ms_since(t0)}}},
             {"ms", ms_since(t0)}});  // deprecated alias of timings_ms.total
}

void remove(ServiceContext& ctx, const Request& req, Response& res) {
  const std::optional<std::string> subject = subject_of(req, res);
  if (!subject) return;
  std::size_t removed = 0;
  const Status st = ctx.engine.remove(*subject, &removed);
  if (!st.ok()) return send_status(res, st);
  audit("delete", *subject, std::to_string(removed) + " templates");
  send_json(res, 200, {{"subject", *subject}, {"removed_templates", removed}});
}

void identify(ServiceContext& ctx, const Request& req, Response& res) {
  const Clock::time_point t0 = Clock::now();
  const std::optional<std::size_t> k = top_k_of(req, res);
  Scan scan;
  if (!k || !read_scan_body(req, req.body, ctx.settings, scan, res)) return;
  const double parse_ms = ms_since(t0);
  IdentifyResult r;
  const Status st = ctx.engine.identify(scan, *k, r, "request body");
  if (!st.ok()) return send_status(res, st);
  nlohmann::json candidates = nlohmann::json::array();
  for (const RankedCandidate& c : r.candidates) {
    candidates.push_back({{"rank", c.rank},
                          {"subject", c.subject},
                          {"template_id", c.template_id},
                          {"score", c.score},
                          {"normalised_score", c.normalised_score},
                          {"mse_mm2", c.mse_mm2},
                          {"inlier_fraction", c.inlier_fraction}});
  }
  // "total" is the whole handling in the service (parse included); the rest are the Engine's.
  const nlohmann::json timings = {{"total", ms_since(t0)},
                                  {"parse", parse_ms},
                                  {"prepare", r.prepare_ms},
                                  {"queue", r.queue_ms},
                                  {"match", r.match_ms}};
  send_json(
      res, 200,
      {{"candidates", std::move(candidates)},
       {"templates", r.templates},
       {"batch_probes", r.batch_probes},
       {"frames", r.frames},
       {"decision",
        {{"mate_found", r.mate_found},
         {"subject",
          r.mate_found ? nlohmann::json(r.candidates.front().subject) : nlohmann::json(nullptr)},
         {"score", std::isfinite(r.decision_score) ? nlohmann::json(r.decision_score)
                                                   : nlohmann::json(nullptr)},
         {"threshold", std::isfinite(r.decision_threshold) ? nlohmann::json(r.decision_threshold)
                                                           : nlohmann::json(nullptr)},
         {"calibrated", r.calibrated}}},
       {"quality", quality_json(r.quality)},
       {"timings_ms", timings},
       {"ms", timings}});  // "ms": the earlier name of timings_ms, a deprecated alias
}

void verify(ServiceContext& ctx, const Request& req, Response& res) {
  const Clock::time_point t0 = Clock::now();
  const std::optional<std::string> subject = subject_of(req, res);
  Scan scan;
  if (!subject || !read_scan_body(req, req.body, ctx.settings, scan, res)) return;
  VerifyResult v;
  const Status st = ctx.engine.verify(scan, *subject, v, "request body");
  if (!st.ok()) return send_status(res, st);
  send_json(res, 200,
            {{"subject", v.subject},
             {"score", v.score},
             {"normalised_score", v.normalised_score},
             {"threshold", v.threshold},
             {"accepted", v.accepted},
             {"calibrated", v.calibrated},
             {"template_id", v.template_id},
             {"frames", v.frames},
             {"quality", quality_json(v.quality)},
             {"timings_ms", {{"total", ms_since(t0)}}},
             {"ms", ms_since(t0)}});  // deprecated alias of timings_ms.total
}

}  // namespace

void add_scan_routes(HttpServer& server, ServiceContext& ctx) {
  using Req = const Request&;
  using Res = Response&;
  server.route("enroll", "PUT", kEnrollPath,
               guarded_scan(ctx, [&ctx](Req req, Res res) { enroll(ctx, req, res); }), true);
  server.route("remove", "DELETE", kRemovePath,
               guarded(ctx, [&ctx](Req req, Res res) { remove(ctx, req, res); }), false);
  server.route("identify", "POST", kIdentifyPath,
               guarded_scan(ctx, [&ctx](Req req, Res res) { identify(ctx, req, res); }), true);
  server.route("verify", "POST", kVerifyPath,
               guarded_scan(ctx, [&ctx](Req req, Res res) { verify(ctx, req, res); }), true);
}

}  // namespace mpuface::service
