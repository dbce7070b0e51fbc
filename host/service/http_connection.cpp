// One connection's requests, one after another (pipelined requests wait in the buffer and are
// answered in order): wait for a first byte (keep-alive), read the header under the size and
// count limits, screen it, route it, read its body if the route takes one, run the handler,
// write the answer. One deadline covers a request from its first byte to its last.
#include <chrono>
#include <exception>

#include "service/http_server_core.hpp"

namespace mpuface::service {

namespace {

using Clock = std::chrono::steady_clock;
using Phase = HttpConnection::Phase;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// Removes the connection from the server's map however its coroutine ends (returned, or
// destroyed with the io_context), and wakes a stop() waiting for the map to empty.
class Registration {
 public:
  Registration(HttpServer::Core& core, std::uint64_t id, HttpConnection& conn)
      : core_(core), id_(id), conn_(conn) {}
  ~Registration() {
    conn_.cut = nullptr;
    const std::lock_guard<std::mutex> lock(core_.mutex);
    core_.connections.erase(id_);
    core_.closed.notify_all();
  }
  Registration(const Registration&) = delete;
  Registration& operator=(const Registration&) = delete;

 private:
  HttpServer::Core& core_;
  std::uint64_t id_;
  HttpConnection& conn_;
};

// The answer to a request that failed to arrive whole: status, code, message.
struct Failure {
  int status;
  const char* code;
  std::string message;
};

Failure failure_of(const HttpServer::Core& core, const beast::error_code& ec, bool timed_out,
                   bool in_body) {
  if (core.stopping) return {503, "overloaded", "the server is stopping: retry elsewhere or later"};
  if (timed_out) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", core.settings.request_timeout_s);
    return {408, "timeout",
            std::string("the request did not arrive whole within ") + limit +
                " s of its first byte (--request-timeout-s)"};
  }
  if (ec == http::error::header_limit) {
    return {431, "headers_too_large",
            "the request line and headers are over " +
                std::to_string(core.settings.max_header_bytes) + " bytes"};
  }
  if (ec == http::error::body_limit) {
    return {413, "too_large",
            "body of more than " + std::to_string(core.settings.max_body_bytes) +
                " bytes is over the limit of " + std::to_string(core.settings.max_body_bytes) +
                " bytes (--max-body-mb)"};
  }
  if (in_body) {
    return {400, "bad_request",
            "the request body could not be read (" + ec.message() +
                ": shorter than its Content-Length, or malformed chunks)"};
  }
  return {400, "bad_request", "malformed HTTP request (" + ec.message() + ")"};
}

// The request's line and fields, copied out of Beast's parser.
void fill_request(const http::request<http::string_body>& msg, Request& req) {
  req.method = std::string(msg.method_string());
  req.target = std::string(msg.target());
  split_target(req);
  for (const auto& field : msg) {
    req.headers.emplace(std::string(field.name_string()), std::string(field.value()));
  }
}

// HEAD is answered by the GET route, without the body (RFC 9110 9.3.2).
const HttpRoute* find_route(const HttpServer::Core& core, Request& req) {
  const std::string& method = req.method == "HEAD" ? std::string("GET") : req.method;
  for (const HttpRoute& r : core.routes) {
    std::smatch m;
    if (r.method == method && std::regex_match(req.path, m, r.pattern)) {
      req.matches.assign(m.begin(), m.end());
      return &r;
    }
  }
  return nullptr;
}

// 404 for an unknown path, 405 (with Allow) for a known path and another method.
void no_route(const HttpServer::Core& core, const Request& req, Response& res) {
  std::string allowed;
  for (const HttpRoute& r : core.routes) {
    if (std::regex_match(req.path, r.pattern)) allowed += (allowed.empty() ? "" : ", ") + r.method;
  }
  if (allowed.empty()) {
    return core.hooks.error(req, res, 404, "not_found",
                            "no endpoint " + req.method + " " + req.path);
  }
  res.set_header("Allow", allowed);
  core.hooks.error(req, res, 405, "method_not_allowed",
                   req.method + " " + req.path + ": the methods here are " + allowed);
}

void run_handler(const HttpServer::Core& core, const HttpRoute& route, Request& req,
                 Response& res) {
  try {
    route.handler(req, res);
  } catch (const std::exception& e) {
    core.hooks.error(req, res, 500, "internal", std::string("internal error: ") + e.what());
  } catch (...) {
    core.hooks.error(req, res, 500, "internal", "internal error: an unknown exception");
  }
}

// Runs `work` on the handler threads and resumes the awaiting coroutine on its own executor
// (the connection's strand), so that a blocking handler never holds an I/O thread.
template <class Token>
auto on_handler_thread(asio::thread_pool& pool, std::function<void()> work, Token&& token) {
  return asio::async_initiate<Token, void()>(
      [&pool](auto handler, std::function<void()> w) {
        asio::post(pool, [h = std::move(handler), w = std::move(w)]() mutable {
          w();
          const auto ex = asio::get_associated_executor(h);
          asio::post(ex, std::move(h));
        });
      },
      token, std::move(work));
}

http::response<http::string_body> to_beast(Response& res, unsigned version, bool keep_alive,
                                           bool head) {
  http::response<http::string_body> out;
  out.result(static_cast<unsigned>(res.status));
  out.version(version);
  for (const auto& [name, value] : res.headers) {
    if (!beast::iequals(name, "Connection")) out.insert(name, value);
  }
  out.keep_alive(keep_alive);
  if (head) {
    out.content_length(res.body.size());  // what a GET would get, with no body after it
    return out;
  }
  out.body() = res.body;
  out.prepare_payload();
  return out;
}

bool says_close(const Response& res) {
  return beast::iequals(res.get_header_value("Connection"), "close");
}

// The request's deadline. Beast's own stream timeout closes the socket, which would leave no
// way to answer 408; this timer cancels the reads instead and says so.
class Deadline {
 public:
  template <class Executor>
  explicit Deadline(const Executor& ex) : timer_(ex) {}
  template <class Socket>
  void arm(Clock::time_point at, Socket& socket) {
    expired_ = false;
    timer_.expires_at(at);
    timer_.async_wait([this, &socket](const beast::error_code& ec) {
      if (ec) return;  // cancelled (read done) or destroyed with the connection
      expired_ = true;
      beast::error_code ignored;
      socket.cancel(ignored);
    });
  }
  void disarm() { timer_.cancel(); }
  bool expired() const { return expired_; }

 private:
  asio::steady_timer timer_;
  bool expired_ = false;
};

// Requests on an open stream until it closes, fails, is cut or the server stops.
template <class Stream>
asio::awaitable<void> serve(HttpServer::Core& core, Stream& stream, HttpConnection& conn,
                            const std::string& remote) {
  const HttpServerSettings& s = core.settings;
  auto& tcp_layer = beast::get_lowest_layer(stream);
  beast::flat_buffer buffer;
  Deadline deadline(co_await asio::this_coro::executor);
  for (;;) {
    beast::error_code ec;
    if (core.stopping) co_return;
    if (buffer.size() == 0) {  // idle: the next request's first byte, within keep_alive_s
      conn.phase = Phase::kWaiting;
      tcp_layer.expires_after(seconds(s.keep_alive_s));
      const std::size_t n = co_await stream.async_read_some(
          buffer.prepare(4096), asio::redirect_error(asio::use_awaitable, ec));
      if (ec) co_return;
      buffer.commit(n);
    }
    conn.phase = Phase::kReading;
    tcp_layer.expires_never();
    deadline.arm(Clock::now() + seconds(s.request_timeout_s), tcp_layer.socket());
    http::request_parser<http::string_body> parser;
    parser.header_limit(
        static_cast<std::uint32_t>(std::min<std::size_t>(s.max_header_bytes, UINT32_MAX)));
    parser.body_limit(s.max_body_bytes);
    co_await http::async_read_header(stream, buffer, parser,
                                     asio::redirect_error(asio::use_awaitable, ec));
    Request req;
    req.remote_addr = remote;
    req.received = Clock::now();
    Response res;
    const HttpRoute* route = nullptr;
    bool close = true;
    if (ec == http::error::end_of_stream || ec == asio::error::eof ||
        ec == http::error::partial_message || ec == asio::error::connection_reset) {
      co_return;  // the client went away
    }
    const unsigned version = ec ? 11 : parser.get().version();
    core.hooks.begin(req, res);
    if (ec) {
      const Failure f = failure_of(core, ec, deadline.expired(), false);
      core.hooks.error(req, res, f.status, f.code, f.message);
    } else {
      fill_request(parser.get(), req);
      close = !parser.get().keep_alive();
      if (req.headers.size() > s.max_headers) {
        close = true;
        core.hooks.error(req, res, 431, "headers_too_large",
                         "the request has " + std::to_string(req.headers.size()) +
                             " header fields, over the limit of " + std::to_string(s.max_headers));
      } else if (core.hooks.screen(req, res)) {
        close = true;  // its body, if any, stays unread
      } else if (!(route = find_route(core, req))) {
        no_route(core, req, res);
      }
    }
    if (route && route->reads_body && !parser.is_done()) {
      if (beast::iequals(req.get_header_value("Expect"), "100-continue")) {
        http::response<http::empty_body> go_on{http::status::continue_, version};
        co_await http::async_write(stream, go_on, asio::redirect_error(asio::use_awaitable, ec));
      }
      if (!ec && !core.stopping) {
        co_await http::async_read(stream, buffer, parser,
                                  asio::redirect_error(asio::use_awaitable, ec));
      }
      if (ec || core.stopping) {
        const Failure f = failure_of(core, ec, deadline.expired(), true);
        core.hooks.error(req, res, f.status, f.code, f.message);
        route = nullptr;
        close = true;
      } else {
        req.body = std::move(parser.get().body());
      }
    }
    deadline.disarm();
    if (!parser.is_done()) close = true;  // a body left unread cannot be taken for a request
    if (route) {
      conn.phase = Phase::kHandling;
      co_await on_handler_thread(
          *core.handlers, [&core, route, &req, &res] { run_handler(core, *route, req, res); },
          asio::use_awaitable);
    }
    close = close || says_close(res) || core.stopping;
    conn.phase = Phase::kWriting;
    http::response<http::string_body> out = to_beast(res, version, !close, req.method == "HEAD");
    tcp_layer.expires_after(seconds(s.write_timeout_s));
    co_await http::async_write(stream, out, asio::redirect_error(asio::use_awaitable, ec));
    core.hooks.done(req, res);
    if (ec || close) co_return;
  }
}

// Half-closes, then reads and drops what the client still sends (a refused body) for a moment,
// so that the close does not reset the connection before the client has read its answer.
asio::awaitable<void> linger(beast::tcp_stream& tcp_layer) {
  beast::error_code ec;
  tcp_layer.socket().shutdown(tcp::socket::shutdown_send, ec);
  tcp_layer.expires_after(std::chrono::milliseconds(500));
  char sink[16384];
  for (std::size_t dropped = 0; !ec && dropped < (1u << 20);) {
    dropped += co_await tcp_layer.async_read_some(asio::buffer(sink),
                                                  asio::redirect_error(asio::use_awaitable, ec));
  }
}

}  // namespace

asio::awaitable<void> run_connection(HttpServer::Core& core, tcp::socket socket, std::uint64_t id,
                                     std::shared_ptr<HttpConnection> conn) {
  const Registration registration(core, id, *conn);
  beast::error_code ec;
  const tcp::endpoint peer = socket.remote_endpoint(ec);
  const std::string remote = ec ? std::string("-") : peer.address().to_string();
  if (!core.tls) {
    beast::tcp_stream stream(std::move(socket));
    conn->cut = [&stream] { stream.cancel(); };
    co_await serve(core, stream, *conn, remote);
    conn->cut = nullptr;
    if (!core.stopping) co_await linger(stream);
    co_return;
  }
  beast::ssl_stream<beast::tcp_stream> stream(beast::tcp_stream(std::move(socket)), *core.tls);
  beast::tcp_stream& tcp_layer = beast::get_lowest_layer(stream);
  conn->cut = [&tcp_layer] { tcp_layer.cancel(); };
  tcp_layer.expires_after(seconds(core.settings.request_timeout_s));
  co_await stream.async_handshake(asio::ssl::stream_base::server,
                                  asio::redirect_error(asio::use_awaitable, ec));
  if (ec) co_return;  // not TLS (plain HTTP to the HTTPS port), or too slow
  co_await serve(core, stream, *conn, remote);
  conn->cut = nullptr;
  tcp_layer.expires_after(std::chrono::seconds(1));
  co_await stream.async_shutdown(asio::redirect_error(asio::use_awaitable, ec));
}

}  // namespace mpuface::service
