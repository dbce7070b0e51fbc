#include "service/http_errors.hpp"

#include "api/status.hpp"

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

void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  // Scores and times are doubles; an invalid UTF-8 byte in a message must not throw here.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& code,
                const std::string& message) {
  send_json(res, status, {{"error", {{"status", status}, {"code", code}, {"message", message}}}});
}

void send_status(httplib::Response& res, const Status& status) {
  send_error(res, http_status(status.code), error_code(status.code), status.message);
}

}  // namespace mpuface::service
