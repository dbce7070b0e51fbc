// GET /v1/health and GET /v1/metrics (Prometheus text format 0.0.4), and the metric families.
#include "service/http_errors.hpp"
#include "service/routes.hpp"

namespace mpuface::service {

namespace {

double uptime_s(const ServiceContext& ctx) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count();
}

void health(ServiceContext& ctx, Response& res) {
  const EngineStats s = ctx.engine.stats();
  send_json(res, 200,
            {{"status", "ok"},
             {"subjects", s.subjects},
             {"templates", s.templates},
             {"matcher", s.matcher},
             {"device", s.device},
             {"version", version_string()},
             {"uptime_s", uptime_s(ctx)},
             {"scan_requests_in_flight", ctx.scan_in_flight.load()}});
}

void metrics(ServiceContext& ctx, Response& res) {
  // Gauges and the engine's own counters are read at scrape time; request counts and
  // durations are recorded by the service's logger as each response is written.
  const EngineStats s = ctx.engine.stats();
  Metrics& m = ctx.metrics;
  m.set("mpuface_gallery_subjects", {}, static_cast<double>(s.subjects));
  m.set("mpuface_gallery_templates", {}, static_cast<double>(s.templates));
  m.set("mpuface_in_flight_requests", {}, static_cast<double>(ctx.scan_in_flight.load()));
  m.set("mpuface_batches_total", {}, static_cast<double>(s.batches));
  m.set("mpuface_batched_probes_total", {}, static_cast<double>(s.batched_probes));
  m.set("mpuface_device_info", {{"matcher", s.matcher}, {"device", s.device}}, 1);
  m.set("mpuface_uptime_seconds", {}, uptime_s(ctx));
  res.status = 200;
  res.set_content(m.render(), "text/plain; version=0.0.4");
}

}  // namespace

void add_admin_routes(HttpServer& server, ServiceContext& ctx) {
  Metrics& m = ctx.metrics;
  m.declare("mpuface_requests_total", MetricType::kCounter,
            "HTTP requests answered, by endpoint and status code.");
  m.declare("mpuface_request_duration_seconds", MetricType::kHistogram,
            "Time from the request's headers to its response, by endpoint.",
            {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30});
  m.declare("mpuface_gallery_subjects", MetricType::kGauge, "Subjects in the gallery.");
  m.declare("mpuface_gallery_templates", MetricType::kGauge, "Templates in the gallery.");
  m.declare("mpuface_in_flight_requests", MetricType::kGauge,
            "Scan requests (enroll, identify, verify) being handled; --max-concurrent caps it.");
  m.declare("mpuface_batches_total", MetricType::kCounter,
            "Matching batches the engine ran for identify requests.");
  m.declare("mpuface_batched_probes_total", MetricType::kCounter,
            "Probes matched in those batches (divided by batches: the mean batch size).");
  m.declare("mpuface_device_info", MetricType::kGauge, "The matcher and its device (always 1).");
  m.declare("mpuface_uptime_seconds", MetricType::kGauge, "Seconds since the service started.");

  using Req = const Request&;
  using Res = Response&;
  server.route("health", "GET", kHealthPath,
               guarded(ctx, [&ctx](Req, Res res) { health(ctx, res); }), false);
  server.route("metrics", "GET", kMetricsPath,
               guarded(ctx, [&ctx](Req, Res res) { metrics(ctx, res); }), false);
}

}  // namespace mpuface::service
