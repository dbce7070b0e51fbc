// The one translation of mpuface's internal errors into the public Status (engine.hpp): every
// Engine member and the C ABI run their body through guarded(), so no exception crosses them.
#pragma once

#include <exception>
#include <functional>

#include "mpuface/engine.hpp"
#include "mpuface/error.hpp"

namespace mpuface::api {

// An error whose public code is not the one its kind maps to (kNotFound, kCorruptGallery).
class StatusError : public Error {
 public:
  StatusError(StatusCode code, const std::string& message)
      : Error(ErrorKind::kUsage, message), code_(code) {}
  StatusCode code() const noexcept { return code_; }

 private:
  StatusCode code_;
};

// Error kinds -> StatusCode: kParse -> kRefusedInput, kNoFace -> kNoLandmarks, kUsage ->
// kInvalidArgument, kIo -> kIoError, kOpenCl / kNoDevice -> kDeviceError, kInternal and any other
// exception -> kInternal (std::bad_alloc: "out of memory").
Status status_of(const std::exception_ptr& error);

// Runs `body`; an exception becomes its Status.
Status guarded(const std::function<void()>& body) noexcept;

// The code's key in every JSON error, {"error": {"code": KEY, "message": ...}}: the service's
// bodies and the CLI's --json output ("refused_input", "no_landmarks", "not_found",
// "corrupt_gallery", "device_error", "bad_request", "io_error", "internal"; "ok" for kOk).
const char* status_code_key(StatusCode code) noexcept;

inline Status make_status(StatusCode code, std::string message) {
  return Status{code, std::move(message)};
}

}  // namespace mpuface::api
