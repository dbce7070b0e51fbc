#include "service/request_screen.hpp"

#include <charconv>
#include <string>
#include <system_error>

#include "service/http_errors.hpp"
#include "service/scan_body.hpp"

namespace mpuface::service {

namespace {

bool refuse(Response& res, int status, const char* code, const std::string& message) {
  send_error(res, status, code, message);
  res.set_header("Connection", "close");
  return true;
}

}  // namespace

bool screen_request(const ServiceContext& ctx, Request& req, Response& res) {
  const ServiceSettings::Token* token = token_of(ctx, req);
  if (!token) {
    send_unauthorized(res);
    res.set_header("Connection", "close");
    return true;
  }
  req.token_name = token->name;
  set_current_token_name(token->name);
  if (needs_write(req.method) && !token->write) {
    return refuse(res, 403, "forbidden",
                  "the token '" + token->name + "' may identify and verify, not enroll or delete");
  }
  const std::size_t lengths = req.get_header_value_count("Content-Length");
  const bool chunked = req.has_header("Transfer-Encoding");
  if (lengths > 1) {
    return refuse(res, 400, "bad_request", "Content-Length is given more than once");
  }
  std::size_t length = 0;
  if (lengths == 1) {
    const std::string text = req.get_header_value("Content-Length");
    const auto r = std::from_chars(text.data(), text.data() + text.size(), length);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size()) {
      return refuse(res, 400, "bad_request", "Content-Length is not a non-negative number");
    }
  }
  if (chunked) {
    if (req.get_header_value_count("Transfer-Encoding") > 1 ||
        lower_trimmed(req.get_header_value("Transfer-Encoding")) != "chunked") {
      return refuse(res, 400, "bad_request", "the only Transfer-Encoding accepted is 'chunked'");
    }
    if (lengths > 0) {
      return refuse(res, 400, "bad_request", "Content-Length and Transfer-Encoding together");
    }
  }
  const bool bodiless = req.method == "GET" || req.method == "HEAD" || req.method == "DELETE";
  if (bodiless && (length > 0 || chunked)) {
    return refuse(res, 400, "bad_request", req.method + " requests take no body");
  }
  if (req.has_header("Content-Encoding") &&
      lower_trimmed(req.get_header_value("Content-Encoding")) != "identity") {
    return refuse(res, 415, "unsupported_media_type",
                  "Content-Encoding is not accepted: send the scan as it is");
  }
  if (req.is_multipart_form_data()) {
    return refuse(res, 415, "unsupported_media_type",
                  "multipart bodies are not accepted: send the scan file itself as the body");
  }
  if (length > ctx.settings.max_body_bytes) {
    return refuse(res, 413, "too_large",
                  "body of " + std::to_string(length) + " bytes is over the limit of " +
                      std::to_string(ctx.settings.max_body_bytes) + " bytes (--max-body-mb)");
  }
  return false;
}

}  // namespace mpuface::service
