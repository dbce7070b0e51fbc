// libFuzzer target for the service's request-body path: the Content-Type, the
// ?format= parameter and the body, as `mpuface serve` sees them after its HTTP server has read
// the request, go through read_scan_body (type routing, sniffing, every reader, the point limit and
// the JSON error translation).
//
// Input: line 1 is the Content-Type header, line 2 the ?format= value ("-" for none), optionally
// followed by "&key=value" query parameters (intrinsics=, units=, up_axis=), the rest the body.
// The second line also goes through split_target as a request target's query.
// Properties checked on every input, beyond "no crash, no sanitizer report":
//  - accepted: the scan is valid (validate_scan) and within max_points;
//  - refused: the response is 400, 413, 415 or 422 (never 500: every malformed body is the
//    client's error) with a JSON body {"error": {"status": <same>, "code", "message"}} whose
//    message is not empty.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "service/http_message.hpp"
#include "service/scan_body.hpp"

namespace {

constexpr std::size_t kMaxPoints = 64;  // small, so that the 413 path is reached

std::string_view take_line(std::string_view& rest) {
  const std::size_t end = rest.find('\n');
  const std::string_view line = rest.substr(0, end);
  rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
  return line;
}

[[noreturn]] void fail(const char* what, const mpuface::service::Response& res) {
  std::fprintf(stderr, "fuzz_http_body: %s (status %d, body %s)\n", what, res.status,
               res.body.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  const std::string_view content_type = take_line(rest);
  std::string_view query = take_line(rest);
  {
    // The same line as a request target's query, through the server's own splitting: the
    // path stays what it was, and no parameter is longer than the query it came from.
    mpuface::service::Request target;
    target.target = "/v1/identify?" + std::string(query);
    mpuface::service::split_target(target);
    mpuface::service::Response none;
    if (target.path != "/v1/identify") fail("split_target changed the path", none);
    for (const auto& [key, value] : target.params) {
      if (key.size() + value.size() > query.size()) fail("a parameter outgrew its query", none);
    }
  }
  const std::string_view format = query.substr(0, query.find('&'));
  query.remove_prefix(format.size());

  mpuface::service::Request req;
  if (!content_type.empty()) req.headers.emplace("Content-Type", std::string(content_type));
  if (format != "-") req.params.emplace("format", std::string(format));
  while (!query.empty()) {  // "&key=value" pairs
    query.remove_prefix(1);
    const std::string_view pair = query.substr(0, query.find('&'));
    query.remove_prefix(pair.size());
    const std::size_t equals = pair.find('=');
    req.params.emplace(
        std::string(pair.substr(0, equals)),
        equals == std::string_view::npos ? "" : std::string(pair.substr(equals + 1)));
  }
  const std::string body(rest);

  mpuface::service::ServiceSettings settings;
  settings.max_points = kMaxPoints;
  mpuface::Scan scan;
  mpuface::service::Response res;
  if (mpuface::service::read_scan_body(req, body, settings, scan, res)) {
    if (scan.points.size() > kMaxPoints) fail("accepted a scan over max_points", res);
    try {
      mpuface::validate_scan(scan, "fuzz");
    } catch (...) {
      fail("accepted an invalid scan", res);
    }
    return 0;
  }
  if (res.status != 400 && res.status != 413 && res.status != 415 && res.status != 422) {
    fail("refused with an unexpected status", res);
  }
  const nlohmann::json json = nlohmann::json::parse(res.body, nullptr, false);
  if (json.is_discarded() || !json.contains("error")) fail("error body is not JSON", res);
  const nlohmann::json& error = json["error"];
  if (!error.contains("status") || error["status"] != res.status) fail("status mismatch", res);
  if (!error.contains("code") || !error["code"].is_string()) fail("no error code", res);
  if (!error.contains("message") || !error["message"].is_string() ||
      error["message"].get<std::string>().empty()) {
    fail("no error message", res);
  }
  return 0;
}
