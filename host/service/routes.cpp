#include "service/routes.hpp"

#include <array>
#include <exception>
#include <optional>
#include <regex>

#include "service/http_errors.hpp"

namespace mpuface::service {

namespace {

struct Route {
  const char* method;
  std::regex path;
  const char* endpoint;
};

const std::array<Route, 6>& route_table() {
  static const std::array<Route, 6> table = {{
      {"PUT", std::regex(kEnrollPath), "enroll"},
      {"DELETE", std::regex(kRemovePath), "remove"},
      {"POST", std::regex(kIdentifyPath), "identify"},
      {"POST", std::regex(kVerifyPath), "verify"},
      {"GET", std::regex(kHealthPath), "health"},
      {"GET", std::regex(kMetricsPath), "metrics"},
  }};
  return table;
}

// Compares without an early exit, so the time taken does not tell how much of a guess was right.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

// A place among the scan requests in flight, counted from construction to destruction, so the
// count is right however the handler ends.
class ScanSlot {
 public:
  explicit ScanSlot(std::atomic<std::size_t>& count) : count_(count), before_(count.fetch_add(1)) {}
  ~ScanSlot() { count_.fetch_sub(1); }
  ScanSlot(const ScanSlot&) = delete;
  ScanSlot& operator=(const ScanSlot&) = delete;
  // Within the limit: fewer than `limit` requests were in flight when this one arrived.
  bool admitted(std::size_t limit) const { return before_ < limit; }

 private:
  std::atomic<std::size_t>& count_;
  const std::size_t before_;
};

// Runs a route's body; whatever it throws becomes 500 internal, never a dead worker.
void run_guarded(httplib::Response& res, const std::function<void()>& body) {
  try {
    body();
  } catch (const std::exception& e) {
    send_error(res, 500, "internal", std::string("internal error: ") + e.what());
  } catch (...) {
    send_error(res, 500, "internal", "internal error: an unknown exception");
  }
}

}  // namespace

std::string endpoint_of(const std::string& method, const std::string& path) {
  for (const Route& r : route_table()) {
    if (method == r.method && std::regex_match(path, r.path)) return r.endpoint;
  }
  return "other";
}

std::string allowed_methods(const std::string& path) {
  std::string out;
  for (const Route& r : route_table()) {
    if (std::regex_match(path, r.path)) out += (out.empty() ? "" : ", ") + std::string(r.method);
  }
  return out;
}

bool valid_subject(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  for (const char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool authorized(const ServiceContext& ctx, const httplib::Request& req) {
  if (ctx.settings.token.empty()) return true;
  const std::string header = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  if (header.compare(0, prefix.size(), prefix) != 0) return false;
  return same_secret(header.substr(prefix.size()), ctx.settings.token);
}

void send_unauthorized(httplib::Response& res) {
  res.set_header("WWW-Authenticate", "Bearer");
  send_error(res, 401, "unauthorized", "missing or wrong 'Authorization: Bearer <token>' header");
}

httplib::Server::Handler guarded(ServiceContext& ctx, RouteBody body) {
  return [&ctx, body = std::move(body)](const httplib::Request& req, httplib::Response& res) {
    if (!authorized(ctx, req)) return send_unauthorized(res);
    run_guarded(res, [&] { body(req, res); });
  };
}

httplib::Server::HandlerWithContentReader guarded_scan(ServiceContext& ctx, ScanRouteBody body) {
  return [&ctx, body = std::move(body)](const httplib::Request& req, httplib::Response& res,
                                        const httplib::ContentReader& reader) {
    const bool allowed = authorized(ctx, req);
    std::optional<ScanSlot> slot;  // only an authorized request may take one
    if (allowed) slot.emplace(ctx.scan_in_flight);
    const bool admitted = slot && slot->admitted(ctx.settings.max_concurrent);

    std::string bytes;
    bool over_limit = false;
    const auto keep = [&](const char* data, std::size_t n) {
      if (!admitted || over_limit) return true;  // read on, keep nothing
      if (bytes.size() + n > ctx.settings.max_body_bytes) {
        over_limit = true;
        std::string().swap(bytes);
      } else {
        bytes.append(data, n);
      }
      return true;
    };
    // A multipart body must go through httplib's multipart reader; it is dropped (415 below).
    const bool read = req.is_multipart_form_data()
                          ? reader([](const httplib::MultipartFormData&) { return true; },
                                   [](const char*, std::size_t) { return true; })
                          : reader(keep);
    if (!allowed) return send_unauthorized(res);
    if (!admitted) {
      res.set_header("Retry-After", "1");
      return send_error(res, 503, "overloaded",
                        std::to_string(ctx.settings.max_concurrent) +
                            " scan requests are in flight (--max-concurrent): retry later");
    }
    if (over_limit || (!read && res.status == 413)) {
      const std::string size = over_limit
                                   ? "more than " + std::to_string(ctx.settings.max_body_bytes)
                                   : req.get_header_value("Content-Length");
      return send_error(res, 413, "too_large",
                        "body of " + size + " bytes is over the limit of " +
                            std::to_string(ctx.settings.max_body_bytes) + " bytes (--max-body-mb)");
    }
    if (!read) {
      return send_error(res, 400, "bad_request",
                        "the request body could not be read (shorter than its Content-Length, "
                        "malformed chunks, or the client stalled past --timeout-s)");
    }
    run_guarded(res, [&] { body(req, bytes, res); });
  };
}

}  // namespace mpuface::service
