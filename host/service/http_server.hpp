// The HTTP/1.1 server under the service, on Boost.Beast and Asio: bounded requests (the size and
// number of header fields, one deadline from a request's first byte to its last, a body limit),
// pipelined requests answered in order, refused requests answered before their bodies are read,
// idle connections that hold no thread, HTTPS through OpenSSL, and a stop that drains within a
// deadline whatever the clients do. It knows nothing of faces: its owner gives it routes and
// hooks (http_message.hpp has the request and response they see).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "service/http_message.hpp"

namespace mpuface::service {

struct HttpServerSettings {
  std::size_t max_header_bytes = 16u << 10;  // request line and header fields; more: 431
  std::size_t max_headers = 100;             // header fields; more: 431
  std::size_t max_body_bytes = 64u << 20;    // the body of a route that reads one; more: 413
  // From a request's first byte to its last, headers and body: later, 408 and the connection
  // closed (a client sending a byte a second gets no more than this).
  double request_timeout_s = 60;
  double write_timeout_s = 30;  // writing one response; later the connection is closed
  double keep_alive_s = 2;      // an idle connection waits this long for its next request
  double drain_s = 10;          // stop(): connections still open after this are cut
  // Threads that read and write the connections (a connection waiting for bytes holds none),
  // and the threads the handlers run on (a handler may block its thread: a matching).
  std::size_t io_threads = 1;
  std::size_t handler_threads = 8;
  std::size_t max_connections = 1024;  // open at once; more are closed as they are accepted
  std::string tls_cert, tls_key;       // both set: HTTPS with this chain and key (PEM)
};

// What the server asks of its owner. Each is called on the thread handling that request, and
// never two at once for one request.
struct HttpHooks {
  // Once a request's header is in (or failed to come in whole): ids, the start of its clock.
  std::function<void(Request&, Response&)> begin;
  // Before routing and before any body is read; true when it answered, and the connection is
  // then closed, the body never read.
  std::function<bool(Request&, Response&)> screen;
  // The body of an answer the server gives itself: 400, 404, 405, 408, 413, 431, 500, 503.
  std::function<void(const Request&, Response&, int status, const std::string& code,
                     const std::string& message)>
      error;
  // After the response is written, or failed to be.
  std::function<void(const Request&, const Response&)> done;
};

// Sets `res`; anything it throws becomes a 500 through the error hook.
using HttpHandler = std::function<void(Request&, Response&)>;

class HttpServer {
 public:
  // Error(kUsage) when the TLS files do not load or only one is given.
  HttpServer(HttpServerSettings settings, HttpHooks hooks);
  ~HttpServer();  // stops
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // `name` labels the requests it takes (Request::route). `pattern` is a std::regex matched on
  // the whole decoded path; its groups fill Request::matches. With `reads_body` the body is read
  // into Request::body (within max_body_bytes and the request's deadline) before the handler runs;
  // other routes get no body, and a request that brings one has its connection closed after the
  // answer.
  void route(const std::string& name, const std::string& method, const std::string& pattern,
             HttpHandler handler, bool reads_body);
  // Binds host:port (0: a free port), starts the threads and returns the port. Error(kIo) when
  // it cannot bind, Error(kUsage) when already started.
  int listen(const std::string& host, int port);
  // Stops accepting; cuts connections that wait for or are still reading a request (a body
  // being read is answered 503); lets handlers finish and their answers be written; after
  // drain_s closes whatever is left; a handler still running is waited for (its answer is not
  // written). Not to be called from a handler. Idempotent.
  void stop();

  struct Core;

 private:
  std::unique_ptr<Core> core_;
};

}  // namespace mpuface::service
