#include "service/routes.hpp"

#include <cctype>
#include <chrono>
#include <exception>
#include <optional>

#include "service/http_errors.hpp"

namespace mpuface::service {

namespace {

// Compares without an early exit, the lengths included, so the time taken tells neither how
// much of a guess was right nor how long the token is: every byte of the guess is compared
// against the token's byte at that place (cycling), and the lengths' difference joins the result.
bool same_secret(const std::string& guess, const std::string& token) {
  if (token.empty()) return false;
  std::size_t diff = guess.size() ^ token.size();
  for (std::size_t i = 0; i < guess.size(); ++i) {
    diff |= static_cast<unsigned char>(guess[i] ^ token[i % token.size()]);
  }
  return diff == 0;
}

// The auth scheme is case-insensitive (RFC 7235 2.1): "Bearer", "bearer", "BEARER".
bool starts_with_bearer(const std::string& header) {
  static const char kScheme[] = "bearer ";
  if (header.size() < sizeof kScheme - 1) return false;
  for (std::size_t i = 0; i + 1 < sizeof kScheme; ++i) {
    if (std::tolower(static_cast<unsigned char>(header[i])) != kScheme[i]) return false;
  }
  return true;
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
void run_guarded(Response& res, const std::function<void()>& body) {
  try {
    body();
  } catch (const std::exception& e) {
    send_internal(res, 500, "internal", std::string("internal error: ") + e.what());
  } catch (...) {
    send_internal(res, 500, "internal", "internal error: an unknown exception");
  }
}

}  // namespace

bool valid_subject(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  bool alnum = false;  // "." and ".." are no ids: clients that normalise paths cannot reach them
  for (const char c : id) {
    const bool letter_or_digit =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (!letter_or_digit && c != '.' && c != '_' && c != '-') return false;
    alnum = alnum || letter_or_digit;
  }
  return alnum;
}

const ServiceSettings::Token* token_of(const ServiceContext& ctx, const Request& req) {
  static const ServiceSettings::Token kOpen{"", true, ""};
  if (ctx.tokens.empty()) return &kOpen;
  const std::string header = req.get_header_value("Authorization");
  if (!starts_with_bearer(header)) return nullptr;
  const std::string guess = header.substr(7);
  // Every token is compared (no early exit on a match), so the time does not tell which.
  const ServiceSettings::Token* found = nullptr;
  for (const ServiceSettings::Token& t : ctx.tokens) {
    if (same_secret(guess, t.secret) && !found) found = &t;
  }
  return found;
}

bool authorized(const ServiceContext& ctx, const Request& req) {
  return token_of(ctx, req) != nullptr;
}

bool needs_write(const std::string& method) {
  return method == "PUT" || method == "DELETE";
}

void send_unauthorized(Response& res) {
  res.set_header("WWW-Authenticate", "Bearer");
  send_error(res, 401, "unauthorized", "missing or wrong 'Authorization: Bearer <token>' header");
}

RequestScope::RequestScope(const Request& req) {
  set_current_request_id(req.id);
  set_current_token_name(req.token_name);
}

RequestScope::~RequestScope() {
  set_current_request_id("");
  set_current_token_name("");
}

HttpHandler guarded(ServiceContext& ctx, RouteBody body) {
  return [&ctx, body = std::move(body)](Request& req, Response& res) {
    const RequestScope scope(req);
    if (!authorized(ctx, req)) return send_unauthorized(res);
    run_guarded(res, [&] { body(req, res); });
  };
}

HttpHandler guarded_scan(ServiceContext& ctx, RouteBody body) {
  return [&ctx, body = std::move(body)](Request& req, Response& res) {
    const RequestScope scope(req);
    // The screen (request_screen.hpp) refused unauthorised requests before their bodies; this
    // stays for a handler reached some other way.
    if (!authorized(ctx, req)) return send_unauthorized(res);
    // A place among the scan requests in flight, taken once the body is in: a slow upload
    // holds no slot that a complete request could use.
    const ScanSlot slot(ctx.scan_in_flight);
    if (!slot.admitted(ctx.settings.max_concurrent)) {
      res.set_header("Retry-After", "1");
      return send_error(res, 503, "overloaded",
                        std::to_string(ctx.settings.max_concurrent) +
                            " scan requests are in flight (--max-concurrent): retry later");
    }
    run_guarded(res, [&] { body(req, res); });
  };
}

}  // namespace mpuface::service
