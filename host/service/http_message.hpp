// The service's own view of an HTTP request and response: what the routes read and write,
// independent of the HTTP library underneath (http_server.hpp). Header names compare without
// case (RFC 9110 5.1); the path is percent-decoded and the query split into parameters.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace mpuface::service {

struct Caseless {
  bool operator()(const std::string& a, const std::string& b) const noexcept;
};
using Headers = std::multimap<std::string, std::string, Caseless>;

struct Request {
  std::string method;  // as sent: "GET", "POST", ...
  std::string target;  // the request target as sent ("/v1/identify?k=3")
  std::string path;    // the target's path, percent-decoded
  std::multimap<std::string, std::string> params;  // the query, decoded ('+' is a space)
  Headers headers;
  std::string remote_addr;
  std::chrono::steady_clock::time_point received;  // when its header was in
  // The whole path and the route pattern's groups (subject ids), and the route's name, once
  // routed ("" for a request no route took).
  std::vector<std::string> matches;
  std::string route;
  // The body, for the routes that read one (the scan routes); empty for the others.
  std::string body;
  // Set by the service as it handles the request: its id (X-Request-Id) and its token's name.
  std::string id;
  std::string token_name;

  bool has_header(const std::string& name) const { return headers.count(name) > 0; }
  // The first value of the header, "" when absent.
  std::string get_header_value(const std::string& name) const;
  std::size_t get_header_value_count(const std::string& name) const { return headers.count(name); }
  bool has_param(const std::string& name) const { return params.count(name) > 0; }
  std::string get_param_value(const std::string& name) const;
  bool is_multipart_form_data() const;
};

struct Response {
  int status = 200;
  std::string body;
  Headers headers;

  // Replaces any value the header had.
  void set_header(const std::string& name, const std::string& value);
  void set_content(std::string content, const std::string& content_type);
  bool has_header(const std::string& name) const { return headers.count(name) > 0; }
  std::string get_header_value(const std::string& name) const;
};

// `text` with %XX sequences decoded (a malformed one stays as it is); with `plus_is_space`
// (queries, HTML forms) '+' becomes ' '.
std::string percent_decoded(std::string_view text, bool plus_is_space);
// Fills `req.path` and `req.params` from `req.target`.
void split_target(Request& req);

}  // namespace mpuface::service
