// The HTTP side of the one error model: an Engine Status (or a request the service refuses
// itself) becomes a status code and the JSON body
// {"error": {"status": 400, "code": "refused_input", "message": "..."}}.
#pragma once

#include <string>

// Eigen (through mpuface/scan.hpp) before httplib.h: httplib includes <resolv.h>, whose `_res`
// macro breaks Eigen headers included after it.
#include "mpuface/engine.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace mpuface::service {

// kRefusedInput 400, kNoLandmarks 422, kNotFound 404, kCorruptGallery 500, kDeviceError 503,
// kInvalidArgument 400, kIoError 500, kInternal 500 (kOk 200).
int http_status(StatusCode code) noexcept;
// "refused_input", "no_landmarks", "not_found", "corrupt_gallery", "device_error", "bad_request",
// "io_error", "internal".
const char* error_code(StatusCode code) noexcept;

void send_json(httplib::Response& res, int status, const nlohmann::json& body);
void send_error(httplib::Response& res, int status, const std::string& code,
                const std::string& message);
// A failed Status, translated once.
void send_status(httplib::Response& res, const Status& status);

}  // namespace mpuface::service
