// What the service's routes share: the context (backend, settings, metrics, the in-flight count),
// the route table that both the router and the metrics' endpoint labels read, and the guards
// the handlers run in (auth, the concurrency limit, the body limit, nothing thrown out).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "mpuface/engine.hpp"
#include "service/http_server.hpp"
#include "service/metrics.hpp"
#include "service/service.hpp"

namespace mpuface::service {

struct ServiceContext {
  ServiceContext(Backend& e, ServiceSettings s) : engine(e), settings(std::move(s)) {
    if (!settings.token.empty()) tokens.push_back({"default", true, settings.token});
    tokens.insert(tokens.end(), settings.tokens.begin(), settings.tokens.end());
  }
  Backend& engine;  // an Engine (EngineBackend) or a sharded service's ranks
  const ServiceSettings settings;
  std::vector<ServiceSettings::Token> tokens;  // settings.token (as "default") and settings.tokens
  Metrics metrics;
  std::atomic<std::size_t> scan_in_flight{0};
  const std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

// Path patterns (std::regex, matched on the whole decoded path; groups are subject ids).
inline constexpr const char* kEnrollPath = R"(/v1/subjects/([^/]*)/templates)";
inline constexpr const char* kRemovePath = R"(/v1/subjects/([^/]*))";
inline constexpr const char* kIdentifyPath = "/v1/identify";
inline constexpr const char* kVerifyPath = R"(/v1/verify/([^/]*))";
inline constexpr const char* kHealthPath = "/v1/health";
inline constexpr const char* kMetricsPath = "/v1/metrics";

// Subject ids: 1-128 characters of [A-Za-z0-9._-], at least one of them a letter or a digit.
bool valid_subject(const std::string& id);
// The token the request carries (`Authorization: Bearer <token>`) among the service's, or
// nullptr; without tokens configured every request passes as an unnamed write token.
const ServiceSettings::Token* token_of(const ServiceContext& ctx, const Request& req);
bool authorized(const ServiceContext& ctx, const Request& req);
// Enroll and remove need a write token.
bool needs_write(const std::string& method);
void send_unauthorized(Response& res);

// The request this thread is handling, for the log and the error bodies (current_request_id,
// current_token_name in http_errors.hpp), from construction to destruction.
class RequestScope {
 public:
  explicit RequestScope(const Request& req);
  ~RequestScope();
  RequestScope(const RequestScope&) = delete;
  RequestScope& operator=(const RequestScope&) = delete;
};

using RouteBody = std::function<void(const Request&, Response&)>;
// The handler of remove, health and metrics: auth, then `body`; anything thrown becomes 500
// internal with its message.
HttpHandler guarded(ServiceContext& ctx, RouteBody body);

// The handler of enroll, identify and verify, whose bodies (Request::body) the server has read
// (under max_body_bytes and the request's deadline, after the screen, request_screen.hpp): it takes
// a slot under max_concurrent (else 503), so that a slow upload never holds one, and runs `body`,
// guarded like the others.
HttpHandler guarded_scan(ServiceContext& ctx, RouteBody body);

void add_scan_routes(HttpServer& server, ServiceContext& ctx);
// Also declares every metric family (before the first request).
void add_admin_routes(HttpServer& server, ServiceContext& ctx);

}  // namespace mpuface::service
