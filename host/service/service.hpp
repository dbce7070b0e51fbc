// The HTTP/JSON service over an Engine (or another Backend) (the contract: `mpuface serve --help`
// and the README): enroll, remove, identify, verify, health and Prometheus metrics, over the HTTP
// server of http_server.hpp (Boost.Beast). Handlers run on the server's threads and call the
// thread-safe Engine directly, so concurrent identifies meet in the Engine's batches.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "mpuface/engine.hpp"
#include "service/backend.hpp"

namespace mpuface::service {

struct ServiceSettings {
  std::size_t max_body_bytes = 64u << 20;  // a larger request body is refused (413)
  std::size_t max_points = 2'000'000;      // a scan with more points is refused (413)
  double timeout_s = 30;                   // writing one response (a client that does not read it)
  // A request must be in whole, headers and body, within this of its first byte (a client
  // sending a byte a second gets no more); later: 408 and the connection closed.
  double request_timeout_s = 60;
  std::size_t max_header_bytes = 16u << 10;  // request line and header fields; more: 431
  std::size_t max_headers = 100;             // header fields; more: 431
  std::size_t max_connections = 1024;        // open at once; more are closed as accepted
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
  // An idle keep-alive connection is closed after this (seconds).
  int keep_alive_s = 2;
  // stop() cuts idle connections and uploads at once and lets handlers finish; connections still
  // open after this (a client not reading its answer) are closed (seconds).
  double drain_s = 10;
  // Both set: HTTPS with this certificate chain and private key (PEM files).
  std::string tls_cert, tls_key;
};

class Service {
 public:
  // The engine (the backend) must outlive the service.
  Service(Engine& engine, ServiceSettings settings);
  Service(Backend& backend, ServiceSettings settings);
  ~Service();  // stops
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds host:port (port 0: a free one) and serves in a background thread; returns the bound
  // port. Error(kIo) when it cannot bind, Error(kUsage) when already started.
  int start(const std::string& host, int port);
  // Stops accepting, answers uploads still arriving 503, lets the requests in flight finish
  // (within drain_s), joins the threads. Idempotent.
  void stop();
  // Scan requests inside their handler now (what --max-concurrent limits).
  std::size_t scan_requests_in_flight() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpuface::service
