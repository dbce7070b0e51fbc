// The one exception type used inside mpuface. Code throws it with context (file, offset, CL
// error code, device) and the public boundaries (CLI main, later the C API) translate it once.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace mpuface {

enum class ErrorKind {
  kUsage,     // bad command line or argument values
  kIo,        // a file could not be opened, read or written
  kParse,     // malformed input data (scan, model, template)
  kNoFace,    // a usable scan on which no face frame (landmarks) was found
  kOpenCl,    // an OpenCL call failed
  kNoDevice,  // no OpenCL platform or no matching device
  kInternal,  // a broken invariant inside mpuface
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

// Exit status for each kind, shared by every command-line entry point.
int exit_code(ErrorKind kind) noexcept;
const char* kind_name(ErrorKind kind) noexcept;

// "file: line 12: what" / "file: byte 4096: what" / "file: what"
[[noreturn]] void throw_parse(const std::string& file, const std::string& what);
// "file: what" as Error(kNoFace).
[[noreturn]] void throw_no_face(const std::string& file, const std::string& what);
[[noreturn]] void throw_parse_at_line(const std::string& file, std::uint64_t line,
                                      const std::string& what);
[[noreturn]] void throw_parse_at_byte(const std::string& file, std::uint64_t offset,
                                      const std::string& what);

}  // namespace mpuface
