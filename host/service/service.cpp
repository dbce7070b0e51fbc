#include "service/service.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

#include "mpuface/error.hpp"
#include "service/http_errors.hpp"
#include "service/http_server.hpp"
#include "service/request_screen.hpp"
#include "service/routes.hpp"

namespace mpuface::service {

namespace {

using Clock = std::chrono::steady_clock;

// One line a request at info, and the request counters and duration histogram, labelled by the
// route that took it (enroll, remove, identify, verify, health, metrics) or "other" (unknown
// paths, wrong methods, requests refused before routing).
void log_request(ServiceContext& ctx, const Request& req, const Response& res) {
  const std::string endpoint = req.route.empty() ? "other" : req.route;
  const std::string code = std::to_string(res.status);
  ctx.metrics.increment("mpuface_requests_total", {{"endpoint", endpoint}, {"code", code}});
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - req.received).count();
  ctx.metrics.observe("mpuface_request_duration_seconds", {{"endpoint", endpoint}}, ms / 1000);
  const std::string in = req.has_header("Content-Length") ? req.get_header_value("Content-Length")
                         : req.has_header("Transfer-Encoding") ? "chunked"
                                                               : "0";
  spdlog::info("{} {} {} {} {:.1f} ms ({} bytes in, {} out, {})", req.id.empty() ? "-" : req.id,
               printable(req.method), printable(req.target), res.status, ms, printable(in),
               res.body.size(), printable(req.remote_addr));
}

HttpServerSettings server_settings(const ServiceSettings& s) {
  HttpServerSettings out;
  out.max_header_bytes = s.max_header_bytes;
  out.max_headers = s.max_headers;
  out.max_body_bytes = s.max_body_bytes;
  out.request_timeout_s = s.request_timeout_s;
  out.write_timeout_s = std::max(s.timeout_s, 0.001);
  out.keep_alive_s = std::max(s.keep_alive_s, 0);
  out.drain_s = s.drain_s;
  // A handler blocks its thread: one for each scan request admitted, and some for health,
  // metrics, removes and the 503s of requests over the limit.
  out.handler_threads = std::max<std::size_t>(s.max_concurrent, 1) + 4;
  // One I/O thread does for a few cores (parsing and writing are cheap next to a matching; a
  // second one costs more in hand-overs than it gives: health 10.3k against 7.9k requests/s on
  // one keep-alive connection, 2 cores); more on larger machines, for TLS handshakes.
  out.io_threads = 1 + std::thread::hardware_concurrency() / 8;
  out.max_connections = s.max_connections;
  out.tls_cert = s.tls_cert;
  out.tls_key = s.tls_key;
  return out;
}

HttpHooks hooks(ServiceContext& ctx) {
  HttpHooks h;
  h.begin = [](Request& req, Response& res) {
    req.id = new_request_id();
    res.set_header("X-Request-Id", req.id);
  };
  h.screen = [&ctx](Request& req, Response& res) {
    const RequestScope scope(req);
    return screen_request(ctx, req, res);
  };
  h.error = [](const Request& req, Response& res, int status, const std::string& code,
               const std::string& message) {
    const RequestScope scope(req);
    if (status >= 500 && status != 503) return send_internal(res, status, code, message);
    send_error(res, status, code, message);
  };
  h.done = [&ctx](const Request& req, const Response& res) { log_request(ctx, req, res); };
  return h;
}

}  // namespace

struct Service::Impl {
  Impl(std::unique_ptr<Backend> owned_backend, Backend& backend, ServiceSettings settings)
      : owned(std::move(owned_backend)),
        ctx(backend, std::move(settings)),
        server(server_settings(ctx.settings), hooks(ctx)) {}
  std::unique_ptr<Backend> owned;  // the EngineBackend of Service(Engine&, ...)
  ServiceContext ctx;
  HttpServer server;
  bool started = false;
};

namespace {

void add_routes(Service::Impl& impl) {
  set_redacted_path(impl.ctx.engine.stats().gallery);
  add_scan_routes(impl.server, impl.ctx);
  add_admin_routes(impl.server, impl.ctx);
}

}  // namespace

Service::Service(Engine& engine, ServiceSettings settings) {
  auto backend = std::make_unique<EngineBackend>(engine);
  Backend& b = *backend;
  impl_ = std::make_unique<Impl>(std::move(backend), b, std::move(settings));
  add_routes(*impl_);
}

Service::Service(Backend& backend, ServiceSettings settings)
    : impl_(std::make_unique<Impl>(nullptr, backend, std::move(settings))) {
  add_routes(*impl_);
}

Service::~Service() {
  stop();
}

int Service::start(const std::string& host, int port) {
  if (impl_->started) throw Error(ErrorKind::kUsage, "the service is already started");
  const int bound = impl_->server.listen(host, port);
  impl_->started = true;
  return bound;
}

void Service::stop() {
  impl_->server.stop();
}

std::size_t Service::scan_requests_in_flight() const {
  return impl_->ctx.scan_in_flight.load();
}

}  // namespace mpuface::service
