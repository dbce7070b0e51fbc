// The HTTP/JSON service over an Engine (the contract: `mpuface serve --help` and the
// README): enroll, remove, identify, verify, health and Prometheus metrics, on cpp-httplib.
// Requests are served by a pool of worker threads that call the thread-safe Engine directly, so
// concurrent identifies meet in the Engine's batches.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "mpuface/engine.hpp"

namespace mpuface::service {

struct ServiceSettings {
  std::size_t max_body_bytes = 64u << 20;  // a larger request body is refused (413)
  std::size_t max_points = 2'000'000;      // a scan with more points is refused (413)
  double timeout_s = 30;                   // socket read / write timeout (each read, each write)
  // A scan request's body must be in within this of its handler's start (a client sending a
  // byte a second stays under the socket timeout forever); later: 408 and the connection closed.
  double request_timeout_s = 60;
  // Scan requests (enroll, identify, verify) being handled at once; one more gets 503 with
  // Retry-After instead of waiting in a queue.
  std::size_t max_concurrent = 32;
  std::string token;  // non-empty: every request needs `Authorization: Bearer <token>`
  // More tokens, each with a name (for the audit log) and a scope: a read token may identify,
  // verify, and read health and metrics; a write token may also enroll and delete. `token`
  // above is a write token named "default". Any token set: every request needs one of them.
  struct Token {
    std::string name;
    bool write = false;
    std::string secret;
  };
  std::vector<Token> tokens;
  // An idle keep-alive connection is closed after this (seconds). stop() waits for idle
  // connections to close, so it bounds how long a graceful stop takes.
  int keep_alive_s = 2;
  // Both set: HTTPS with this certificate chain and private key (PEM files).
  std::string tls_cert, tls_key;
};

class Service {
 public:
  // The engine must outlive the service.
  Service(Engine& engine, ServiceSettings settings);
  ~Service();  // stops
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds host:port (port 0: a free one) and serves in a background thread; returns the bound
  // port. Error(kIo) when it cannot bind, Error(kUsage) when already started.
  int start(const std::string& host, int port);
  // Stops accepting, lets the requests in flight finish, joins the workers. Idempotent.
  void stop();
  // Scan requests inside their handler now (what --max-concurrent limits).
  std::size_t scan_requests_in_flight() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpuface::service
