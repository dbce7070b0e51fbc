// What the C ABI's files (c_api.cpp, c_api_results.cpp) share: the thread's last error, the
// translation of a Status into an mpuface_status, and the guard every exported function runs in.
#pragma once

#include <initializer_list>
#include <string>

#include "api/status.hpp"
#include "mpuface/engine.hpp"
#include "mpuface/mpuface.h"

namespace mpuface::c_api {

// Keeps `message` as this thread's mpuface_last_error() and returns `code`.
mpuface_status fail(mpuface_status code, std::string message);

inline mpuface_status finish(const Status& status) {
  if (status.ok()) return MPUFACE_OK;
  return fail(static_cast<mpuface_status>(status.code), status.message);
}

struct Arg {
  const void* pointer;
  const char* name;
};

// Runs `body` (which returns an mpuface_status) once every pointer argument is non-null (else the
// first null one is named in the message). The Engine throws nothing; what the glue here may throw
// (bad_alloc above all) goes through the Engine's one translation, api::status_of.
template <typename Body>
mpuface_status guarded(const char* function, std::initializer_list<Arg> args,
                       Body&& body) noexcept {
  try {
    for (const Arg& a : args) {
      if (a.pointer == nullptr) {
        return fail(MPUFACE_INVALID_ARGUMENT, std::string(function) + ": " + a.name + " is NULL");
      }
    }
    return body();
  } catch (...) {
    Status status = api::status_of(std::current_exception());
    status.message = std::string(function) + ": " + status.message;
    return finish(status);
  }
}

// The quality of this thread's last enroll, identify or verify (mpuface_last_quality): `q` after
// a call that succeeded, nullptr after one that failed.
void remember_quality(const AcquisitionQuality* q);

// An identify result in one malloc'ed block (candidates, their subjects and the quality with it),
// so that mpuface_identify_result_free is a single free() and a C caller can copy the struct.
mpuface_identify_result* pack(const IdentifyResult& r);

}  // namespace mpuface::c_api
