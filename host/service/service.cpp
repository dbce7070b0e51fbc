#include "service/service.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include "mpuface/error.hpp"
#include "service/http_errors.hpp"
#include "service/request_screen.hpp"
#include "service/routes.hpp"

namespace mpuface::service {

namespace {

using Clock = std::chrono::steady_clock;

// When the request on this worker thread began (its headers were read): set by the pre-routing
// handler, read and cleared by the logger, which httplib calls on the same thread once the
// response is written. Requests refused before routing (a malformed request line) have none.
thread_local std::optional<Clock::time_point> t_request_start;

// Fills the body of the errors httplib answers by itself (unknown path, body over the limit,
// malformed HTTP) with the service's JSON; responses the routes made keep theirs.
httplib::Server::HandlerResponse http_error(const ServiceContext& ctx, const httplib::Request& req,
                                            httplib::Response& res) {
  if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
  if (!authorized(ctx, req)) {
    res.status = 401;
    send_unauthorized(res);
  } else if (res.status == 404) {
    const std::string allowed = allowed_methods(req.path);
    if (allowed.empty()) {
      send_error(res, 404, "not_found", "no endpoint " + req.method + " " + req.path);
    } else {
      res.set_header("Allow", allowed);
      send_error(res, 405, "method_not_allowed",
                 req.method + " " + req.path + ": the methods here are " + allowed);
    }
  } else if (res.status == 413) {
    // Over --max-body-mb, or (not on the scan routes, which read their own bodies) a form body
    // over httplib's 8 KiB cap for application/x-www-form-urlencoded.
    const std::string length = req.get_header_value("Content-Length");
    const bool form =
        req.get_header_value("Content-Type").starts_with("application/x-www-form-urlencoded");
    send_error(res, 413, "too_large",
               form ? "form bodies (application/x-www-form-urlencoded) are limited to 8 KiB"
                    : "body of " + length + " bytes is over the limit of " +
                          std::to_string(ctx.settings.max_body_bytes) + " bytes (--max-body-mb)");
  } else {
    // 400 (malformed request line or headers), 414 (URI too long), 416 (bad Range), ...
    send_error(res, res.status, "bad_request",
               "malformed HTTP request (status " + std::to_string(res.status) + ")");
  }
  return httplib::Server::HandlerResponse::Handled;
}

// One line a request at info, and the request counters and duration histogram.
void log_request(ServiceContext& ctx, const httplib::Request& req, const httplib::Response& res) {
  const std::string endpoint = endpoint_of(req.method, req.path);
  const std::string code = std::to_string(res.status);
  ctx.metrics.increment("mpuface_requests_total", {{"endpoint", endpoint}, {"code", code}});
  double ms = 0;
  if (t_request_start) {
    ms = std::chrono::duration<double, std::milli>(Clock::now() - *t_request_start).count();
    ctx.metrics.observe("mpuface_request_duration_seconds", {{"endpoint", endpoint}}, ms / 1000);
    t_request_start.reset();
  }
  // Scan bodies are read by the route (guarded_scan), not into req.body: the header tells.
  const std::string in = req.has_header("Content-Length") ? req.get_header_value("Content-Length")
                         : req.has_header("Transfer-Encoding") ? "chunked"
                                                               : "0";
  const std::string& id = current_request_id();
  spdlog::info("{} {} {} {} {:.1f} ms ({} bytes in, {} out, {})", id.empty() ? "-" : id,
               printable(req.method), printable(req.path), res.status, ms, printable(in),
               res.body.size(), printable(req.remote_addr));
  set_current_request_id("");
  set_current_token_name("");
}

}  // namespace

// The HTTP server, or with a certificate and key the HTTPS one (httplib's SSLServer, OpenSSL);
// Error(kUsage) naming the files when they do not load.
std::unique_ptr<httplib::Server> make_server(const ServiceSettings& s) {
  if (s.tls_cert.empty() && s.tls_key.empty()) return std::make_unique<httplib::Server>();
  if (s.tls_cert.empty() || s.tls_key.empty()) {
    throw Error(ErrorKind::kUsage,
                "TLS needs both a certificate and a key (--tls-cert, --tls-key)");
  }
  auto server = std::make_unique<httplib::SSLServer>(s.tls_cert.c_str(), s.tls_key.c_str());
  if (!server->is_valid()) {
    throw Error(ErrorKind::kUsage, "cannot load the TLS certificate " + s.tls_cert + " and key " +
                                       s.tls_key +
                                       " (PEM files, the key matching the certificate)");
  }
  return server;
}

struct Service::Impl {
  Impl(Engine& engine, ServiceSettings settings)
      : ctx(engine, std::move(settings)), owned(make_server(ctx.settings)), server(*owned) {}
  ServiceContext ctx;
  std::unique_ptr<httplib::Server> owned;
  httplib::Server& server;
  std::thread thread;
  std::atomic<bool> listen_ended{false};
};

Service::Service(Engine& engine, ServiceSettings settings)
    : impl_(std::make_unique<Impl>(engine, std::move(settings))) {
  ServiceContext& ctx = impl_->ctx;
  httplib::Server& server = impl_->server;
  set_redacted_path(engine.stats().gallery);
  // A keep-alive connection holds a worker for its life, so the pool is larger than the scan
  // limit: connections beyond max_concurrent still reach a handler and get 503, not a queue.
  const std::size_t workers = 2 * std::max<std::size_t>(ctx.settings.max_concurrent, 1) + 8;
  server.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  server.set_payload_max_length(ctx.settings.max_body_bytes);
  const double timeout = std::max(ctx.settings.timeout_s, 0.001);
  const auto sec = static_cast<time_t>(std::floor(timeout));
  const auto usec = static_cast<time_t>((timeout - std::floor(timeout)) * 1e6);
  server.set_read_timeout(sec, usec);
  server.set_write_timeout(sec, usec);
  server.set_keep_alive_max_count(1000);
  server.set_tcp_nodelay(true);  // else Nagle + delayed ACK add ~40 ms to each keep-alive response
  // An idle keep-alive connection holds its worker until this runs out, and stop() waits for it
  // (httplib does not wake idle connections on stop), so it is short.
  server.set_keep_alive_timeout(ctx.settings.keep_alive_s);
  // httplib's default is SO_REUSEPORT, which lets a second server bind the same port and take a
  // share of its connections; SO_REUSEADDR alone still allows a restart past TIME_WAIT.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.set_pre_routing_handler([&ctx](const httplib::Request& req, httplib::Response& res) {
    t_request_start = Clock::now();
    set_current_request_id(new_request_id());
    res.set_header("X-Request-Id", current_request_id());
    // A request with neither Content-Length nor Transfer-Encoding has no body (RFC 9112 6.3),
    // but httplib 0.11 reads a POST / PUT / PATCH body until the client closes the connection
    // (the client waits out the read timeout). Saying "Content-Length: 0" makes it read nothing;
    // the Request is httplib's own mutable local, passed to this handler as const.
    const bool read_until_close =
        req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
    if (read_until_close && !req.has_header("Content-Length") &&
        !req.has_header("Transfer-Encoding")) {
      const_cast<httplib::Request&>(req).set_header("Content-Length", "0");
    }
    return screen_request(ctx, req, res);
  });
  server.set_error_handler(httplib::Server::HandlerWithResponse(
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        return http_error(ctx, req, res);
      }));
  // The routes catch their own; this is for httplib's reading of a body (e.g. out of memory).
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
        std::string what = "an unknown exception";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        send_internal(res, 500, "internal", "internal error: " + what);
      });
  server.set_logger([&ctx](const httplib::Request& req, const httplib::Response& res) {
    log_request(ctx, req, res);
  });
  add_scan_routes(server, ctx);
  add_admin_routes(server, ctx);
}

Service::~Service() {
  stop();
}

int Service::start(const std::string& host, int port) {
  if (impl_->thread.joinable()) throw Error(ErrorKind::kUsage, "the service is already started");
  httplib::Server& server = impl_->server;
  const int bound =
      port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound <= 0) {
    throw Error(ErrorKind::kIo, "cannot listen on " + host + ":" + std::to_string(port) +
                                    " (address in use, or not an address of this host)");
  }
  impl_->listen_ended = false;
  impl_->thread = std::thread([this] {
    impl_->server.listen_after_bind();
    impl_->listen_ended = true;
  });
  // stop() only works once the server runs: wait for it, so start() + stop() never hangs.
  while (!server.is_running() && !impl_->listen_ended) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server.is_running()) {
    impl_->thread.join();
    throw Error(ErrorKind::kIo,
                "the server on " + host + ":" + std::to_string(bound) + " stopped as it started");
  }
  return bound;
}

void Service::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->ctx.stopping = true;  // uploads in progress end at their next chunk
  impl_->server.stop();
  impl_->thread.join();
}

std::size_t Service::scan_requests_in_flight() const {
  return impl_->ctx.scan_in_flight.load();
}

}  // namespace mpuface::service
