#include "api/status.hpp"

#include <new>
#include <string>

#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {

const char* status_code_name(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kRefusedInput:
      return "refused input";
    case StatusCode::kNoLandmarks:
      return "no landmarks";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kCorruptGallery:
      return "corrupt gallery";
    case StatusCode::kDeviceError:
      return "device error";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kIoError:
      return "I/O error";
    case StatusCode::kInternal:
      return "internal error";
  }
  return "unknown status";
}

namespace api {

namespace {

StatusCode code_of(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kParse:
      return StatusCode::kRefusedInput;
    case ErrorKind::kNoFace:
      return StatusCode::kNoLandmarks;
    case ErrorKind::kUsage:
      return StatusCode::kInvalidArgument;
    case ErrorKind::kIo:
      return StatusCode::kIoError;
    case ErrorKind::kOpenCl:
    case ErrorKind::kNoDevice:
      return StatusCode::kDeviceError;
    case ErrorKind::kInternal:
      return StatusCode::kInternal;
  }
  return StatusCode::kInternal;
}

}  // namespace

Status status_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const StatusError& e) {
    return make_status(e.code(), e.what());
  } catch (const Error& e) {
    return make_status(code_of(e.kind()), e.what());
  } catch (const std::bad_alloc&) {
    return make_status(StatusCode::kInternal, "out of memory");
  } catch (const std::exception& e) {
    return make_status(StatusCode::kInternal, e.what());
  } catch (...) {
    return make_status(StatusCode::kInternal, "unknown exception");
  }
}

Status guarded(const std::function<void()>& body) noexcept {
  try {
    body();
    return {};
  } catch (...) {
    return status_of(std::current_exception());
  }
}

const char* status_code_key(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kRefusedInput:
      return "refused_input";
    case StatusCode::kInvalidArgument:
      return "bad_request";
    case StatusCode::kNoLandmarks:
      return "no_landmarks";
    case StatusCode::kNotFound:
      return "not_found";
    case StatusCode::kDeviceError:
      return "device_error";
    case StatusCode::kCorruptGallery:
      return "corrupt_gallery";
    case StatusCode::kIoError:
      return "io_error";
    case StatusCode::kInternal:
      return "internal";
  }
  return "internal";
}

}  // namespace api

namespace {

ScanFormat format_from_name(std::string_view format) {
  if (format.empty()) return ScanFormat::kUnknown;
  if (format == "ply") return ScanFormat::kPly;
  if (format == "obj") return ScanFormat::kObj;
  if (format == "off") return ScanFormat::kOff;
  if (format == "wrl" || format == "vrml") return ScanFormat::kVrml;
  if (format == "abs") return ScanFormat::kAbs;
  if (format == "xyz") return ScanFormat::kXyz;
  if (format == "pcd") return ScanFormat::kPcd;
  if (format == "png") return ScanFormat::kPng;
  if (format == "bnt") return ScanFormat::kBnt;
  throw Error(ErrorKind::kUsage,
              "unknown scan format '" + std::string(format) +
                  "' (ply, obj, off, wrl, abs, bnt, xyz, pcd, png, or empty to sniff)");
}

}  // namespace

Status parse_scan_bytes(std::string_view bytes, std::string_view format, const std::string& name,
                        Scan& out) {
  return parse_scan_bytes(bytes, format, name, ScanReadOptions{}, out);
}

Status parse_scan_bytes(std::string_view bytes, std::string_view format, const std::string& name,
                        const ScanReadOptions& options, Scan& out) {
  return api::guarded([&] {
    ScanFormat f = format_from_name(format);
    if (bytes.empty()) throw_parse(name, "empty scan");
    if (f == ScanFormat::kUnknown) f = sniff_format(bytes);
    if (f == ScanFormat::kUnknown) {
      throw_parse(name,
                  "unknown scan format: not PLY, OBJ, OFF, VRML, ABS, XYZ, PCD or PNG by its "
                  "content");
    }
    out = parse_scan(bytes, f, name, options);
  });
}

Status read_scan_file(const std::string& path, Scan& out) {
  return read_scan_file(path, ScanReadOptions{}, out);
}

Status read_scan_file(const std::string& path, const ScanReadOptions& options, Scan& out) {
  return api::guarded([&] { out = read_scan(path, options); });
}

}  // namespace mpuface
