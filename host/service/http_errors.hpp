// The HTTP side of the one error model: an Engine Status (or a request the service refuses
// itself) becomes a status code and the JSON body
// {"error": {"status": 400, "code": "refused_input", "message": "..."}}.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "mpuface/engine.hpp"
#include "service/http_message.hpp"

namespace mpuface::service {

// kRefusedInput 400, kNoLandmarks 422, kNotFound 404, kCorruptGallery 500, kDeviceError 503,
// kInvalidArgument 400, kIoError 500, kInternal 500 (kOk 200).
int http_status(StatusCode code) noexcept;
// "refused_input", "no_landmarks", "not_found", "corrupt_gallery", "device_error", "bad_request",
// "io_error", "internal".
const char* error_code(StatusCode code) noexcept;

// The request this thread handles (RequestScope, routes.hpp, sets it from Request::id), named in
// every error body and in the log's lines about it. Empty outside a request.
std::string new_request_id();
const std::string& current_request_id();
void set_current_request_id(std::string id);
// The name of the token the request came with (empty: no tokens configured), for the audit log.
const std::string& current_token_name();
void set_current_token_name(std::string name);
// The gallery's path as the messages of the Engine name it: replaced by "the gallery" in what
// clients see (set once by the Service).
void set_redacted_path(const std::string& path);

void send_json(Response& res, int status, const nlohmann::json& body);
void send_error(Response& res, int status, const std::string& code, const std::string& message);
// A failed Status, translated once. Nothing internal leaves: a 5xx says only that it failed and
// under which request id the log has the message (paths, SQLite's text); a 4xx message names
// the gallery "the gallery", never its path.
void send_status(Response& res, const Status& status);
// A 5xx whose details (`detail`) go to the log only, under the request id.
void send_internal(Response& res, int status, const std::string& code, const std::string& detail);
// `text` with every control byte and DEL written \xNN: what the log may show of a client's value.
std::string printable(const std::string& text);

}  // namespace mpuface::service
