#include "service/http_errors.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>

#include <spdlog/spdlog.h>

#include "api/status.hpp"
#include "service/routes.hpp"

namespace mpuface::service {

int http_status(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kRefusedInput:
    case StatusCode::kInvalidArgument:
      return 400;
    case StatusCode::kNoLandmarks:
      return 422;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kDeviceError:
      return 503;
    case StatusCode::kCorruptGallery:
    case StatusCode::kIoError:
    case StatusCode::kInternal:
      return 500;
  }
  return 500;
}

const char* error_code(StatusCode code) noexcept {
  return api::status_code_key(code);
}

namespace {

thread_local std::string t_request_id;
thread_local std::string t_token_name;
std::mutex g_redact_mutex;
std::vector<std::string> g_redacted;  // the gallery path, as given and absolute

std::string redacted(std::string message) {
  std::lock_guard<std::mutex> lock(g_redact_mutex);
  for (const std::string& path : g_redacted) {
    if (path.empty()) continue;
    for (std::size_t at = message.find(path); at != std::string::npos;
         at = message.find(path, at)) {
      message.replace(at, path.size(), "the gallery");
    }
  }
  return message;
}

}  // namespace

std::string new_request_id() {
  // A random process prefix and a counter: unique in this server's life, unguessable across
  // restarts, short enough to quote.
  static const std::uint32_t prefix = [] {
    std::random_device rd;
    return static_cast<std::uint32_t>(rd()) ^
           static_cast<std::uint32_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  }();
  static std::atomic<std::uint64_t> counter{0};
  char id[32];
  std::snprintf(id, sizeof id, "%08x-%06llx", prefix,
                static_cast<unsigned long long>(counter.fetch_add(1) + 1));
  return id;
}

const std::string& current_request_id() {
  return t_request_id;
}

void set_current_request_id(std::string id) {
  t_request_id = std::move(id);
}

const std::string& current_token_name() {
  return t_token_name;
}

void set_current_token_name(std::string name) {
  t_token_name = std::move(name);
}

void set_redacted_path(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_redact_mutex);
  g_redacted.clear();
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(path, ec).string();
  // The longer first, so that the absolute form is replaced whole.
  if (!ec && absolute != path) g_redacted.push_back(absolute);
  g_redacted.push_back(path);
}

void send_json(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  // Scores and times are doubles; an invalid UTF-8 byte in a message must not throw here.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/json");
}

void send_error(Response& res, int status, const std::string& code, const std::string& message) {
  nlohmann::json error = {{"status", status}, {"code", code}, {"message", message}};
  if (!t_request_id.empty()) error["request_id"] = t_request_id;
  send_json(res, status, {{"error", std::move(error)}});
}

void send_internal(Response& res, int status, const std::string& code, const std::string& detail) {
  spdlog::error("request {}: {} {}", t_request_id.empty() ? "-" : t_request_id, status,
                printable(detail));
  send_error(res, status, code,
             "the server failed (" + std::string(code) + "); its log has the details under " +
                 "request id " + (t_request_id.empty() ? std::string("-") : t_request_id));
}

void send_status(Response& res, const Status& status) {
  const int http = http_status(status.code);
  if (http >= 500 && status.code != StatusCode::kDeviceError) {
    return send_internal(res, http, error_code(status.code), status.message);
  }
  send_error(res, http, error_code(status.code), redacted(status.message));
}

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", u);
      out += hex;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace mpuface::service
