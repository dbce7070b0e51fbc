#include "mpuface/error.hpp"

namespace mpuface {

int exit_code(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::kUsage:
      return 2;
    case ErrorKind::kIo:
      return 3;
    case ErrorKind::kParse:
    case ErrorKind::kNoFace:  // the same exit status as before the kind existed
      return 4;
    case ErrorKind::kOpenCl:
      return 5;
    case ErrorKind::kNoDevice:
      return 6;
    case ErrorKind::kInternal:
      return 70;
  }
  return 1;
}

const char* kind_name(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::kUsage:
      return "usage error";
    case ErrorKind::kIo:
      return "I/O error";
    case ErrorKind::kParse:
      return "bad input";
    case ErrorKind::kNoFace:
      return "no face found";
    case ErrorKind::kOpenCl:
      return "OpenCL error";
    case ErrorKind::kNoDevice:
      return "no OpenCL device";
    case ErrorKind::kInternal:
      return "internal error";
  }
  return "error";
}

void throw_parse(const std::string& file, const std::string& what) {
  throw Error(ErrorKind::kParse, file + ": " + what);
}

void throw_no_face(const std::string& file, const std::string& what) {
  throw Error(ErrorKind::kNoFace, file + ": " + what);
}

void throw_parse_at_line(const std::string& file, std::uint64_t line, const std::string& what) {
  throw Error(ErrorKind::kParse, file + ": line " + std::to_string(line) + ": " + what);
}

void throw_parse_at_byte(const std::string& file, std::uint64_t offset, const std::string& what) {
  throw Error(ErrorKind::kParse, file + ": byte " + std::to_string(offset) + ": " + what);
}

}  // namespace mpuface
