#include "service/http_exchange.hpp"

#include <cstdio>
#include <exception>
#include <regex>

namespace mpuface::service {

Failure failure_of(const HttpServer::Core& core, const beast::error_code& ec, bool timed_out,
                   bool in_body) {
  if (core.stopping) return {503, "overloaded", "the server is stopping: retry elsewhere or later"};
  if (timed_out) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", core.settings.request_timeout_s);
    return {408, "timeout",
            std::string("the request did not arrive whole within ") + limit +
                " s of its first byte (--request-timeout-s)"};
  }
  if (ec == http::error::header_limit) {
    return {431, "headers_too_large",
            "the request line and headers are over " +
                std::to_string(core.settings.max_header_bytes) + " bytes"};
  }
  if (ec == http::error::body_limit) {
    return {413, "too_large",
            "body of more than " + std::to_string(core.settings.max_body_bytes) +
                " bytes is over the limit of " + std::to_string(core.settings.max_body_bytes) +
                " bytes (--max-body-mb)"};
  }
  if (in_body) {
    return {400, "bad_request",
            "the request body could not be read (" + ec.message() +
                ": shorter than its Content-Length, or malformed chunks)"};
  }
  return {400, "bad_request", "malformed HTTP request (" + ec.message() + ")"};
}

// The request's line and fields, copied out of Beast's parser.
void fill_request(const http::request<http::string_body>& msg, Request& req) {
  req.method = std::string(msg.method_string());
  req.target = std::string(msg.target());
  split_target(req);
  for (const auto& field : msg) {
    req.headers.emplace(std::string(field.name_string()), std::string(field.value()));
  }
}

// HEAD is answered by the GET route, without the body (RFC 9110 9.3.2).
const HttpRoute* find_route(const HttpServer::Core& core, Request& req) {
  const std::string& method = req.method == "HEAD" ? std::string("GET") : req.method;
  for (const HttpRoute& r : core.routes) {
    std::smatch m;
    if (r.method == method && std::regex_match(req.path, m, r.pattern)) {
      req.matches.assign(m.begin(), m.end());
      req.route = r.name;
      return &r;
    }
  }
  return nullptr;
}

// 404 for an unknown path, 405 (with Allow) for a known path and another method.
void no_route(const HttpServer::Core& core, const Request& req, Response& res) {
  std::string allowed;
  for (const HttpRoute& r : core.routes) {
    if (!std::regex_match(req.path, r.pattern)) continue;
    allowed += (allowed.empty() ? "" : ", ") + r.method + (r.method == "GET" ? ", HEAD" : "");
  }
  if (allowed.empty()) {
    return core.hooks.error(req, res, 404, "not_found",
                            "no endpoint " + req.method + " " + req.path);
  }
  res.set_header("Allow", allowed);
  core.hooks.error(req, res, 405, "method_not_allowed",
                   req.method + " " + req.path + ": the methods here are " + allowed);
}

void run_handler(const HttpServer::Core& core, const HttpRoute& route, Request& req,
                 Response& res) {
  try {
    route.handler(req, res);
  } catch (const std::exception& e) {
    core.hooks.error(req, res, 500, "internal", std::string("internal error: ") + e.what());
  } catch (...) {
    core.hooks.error(req, res, 500, "internal", "internal error: an unknown exception");
  }
}

http::response<http::string_body> to_beast(Response& res, unsigned version, bool keep_alive,
                                           bool head) {
  http::response<http::string_body> out;
  out.result(static_cast<unsigned>(res.status));
  out.version(version);
  for (const auto& [name, value] : res.headers) {
    if (!beast::iequals(name, "Connection")) out.insert(name, value);
  }
  out.keep_alive(keep_alive);
  if (head) {
    out.content_length(res.body.size());  // what a GET would get, with no body after it
    return out;
  }
  out.body() = res.body;
  out.prepare_payload();
  return out;
}

bool says_close(const Response& res) {
  return beast::iequals(res.get_header_value("Connection"), "close");
}

}  // namespace mpuface::service
