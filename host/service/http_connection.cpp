// One connection's requests, one after another (pipelined requests wait in the buffer and are
// answered in order): wait for a first byte (keep-alive), read the header under the size and
// count limits, screen it, route it, read its body if the route takes one, run the handler,
// write the answer. One deadline covers a request from its first byte to its last.
#include <chrono>
#include <exception>
#include <limits>

#include "service/http_exchange.hpp"

namespace mpuface::service {

namespace {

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

// Requests on an open stream until it closes, fails, is cut or the server stops.
template <class Stream>
asio::awaitable<void> serve(HttpServer::Core& core, Stream& stream, HttpConnection& conn,
                            const std::string& remote) {
  const HttpServerSettings& s = core.settings;
  auto& tcp_layer = beast::get_lowest_layer(stream);
  // Bounded: Beast 1.74 caps neither a chunk's size line nor the trailer, so an unbounded
  // buffer would take in whatever a chunked body sends there.
  beast::flat_buffer buffer(std::max<std::size_t>(s.max_header_bytes, 8192) + (128u << 10));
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
    // A stop() whose cut came while the read above was completing found nothing to cancel.
    if (core.stopping) co_return;
    conn.phase = Phase::kReading;
    tcp_layer.expires_never();
    deadline.arm(Clock::now() + seconds(s.request_timeout_s), tcp_layer.socket());
    http::request_parser<http::string_body> parser;
    parser.header_limit(
        static_cast<std::uint32_t>(std::min<std::size_t>(s.max_header_bytes, UINT32_MAX)));
    // No body limit while the header is read: Beast would refuse a large Content-Length there,
    // before the screen has refused an unauthorised request (401 first). The screen checks the
    // declared length; the limit is set before the body is read, for chunked bodies. (Not
    // boost::none: Beast 1.74 compares the length with the optional, and none is below any.)
    parser.body_limit(std::numeric_limits<std::uint64_t>::max());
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
      if (req.target.size() > kMaxTargetBytes) {
        close = true;
        req.target = req.target.substr(0, 200) + "...";  // what the log shows of it
        core.hooks.error(
            req, res, 414, "uri_too_long",
            "the request target is over " + std::to_string(kMaxTargetBytes) + " bytes");
      } else if (req.headers.size() > s.max_headers) {
        close = true;
        core.hooks.error(req, res, 431, "headers_too_large",
                         "the request has " + std::to_string(req.headers.size()) +
                             " header fields, over the limit of " + std::to_string(s.max_headers));
      } else {
        // Routed first, so that a request the screen refuses is still named by its route (the
        // metrics' endpoint label); it runs only if the screen lets it through.
        route = find_route(core, req);
        if (core.hooks.screen(req, res)) {
          close = true;  // its body, if any, stays unread
          route = nullptr;
        } else if (!route) {
          no_route(core, req, res);
        }
      }
    }
    if (route && route->reads_body && !parser.is_done()) {
      parser.body_limit(s.max_body_bytes);
      if (version >= 11 && beast::iequals(req.get_header_value("Expect"), "100-continue")) {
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

// stop()'s cut: the reading side shut, then the pending operations cancelled. Cancelling alone
// misses a composed read (a body) whose current step has just completed: its next step would
// wait on. A shut reading side makes every later read end at once (end of stream), while the
// writing side stays open for the 503.
void cut_reading(beast::tcp_stream& tcp_layer) {
  beast::error_code ignored;
  tcp_layer.socket().shutdown(tcp::socket::shutdown_receive, ignored);
  tcp_layer.cancel();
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
    conn->cut = [&stream] { cut_reading(stream); };
    co_await serve(core, stream, *conn, remote);
    conn->cut = nullptr;
    if (!core.stopping) co_await linger(stream);
    co_return;
  }
  beast::ssl_stream<beast::tcp_stream> stream(beast::tcp_stream(std::move(socket)), *core.tls);
  beast::tcp_stream& tcp_layer = beast::get_lowest_layer(stream);
  conn->cut = [&tcp_layer] { cut_reading(tcp_layer); };
  if (core.stopping) co_return;
  // A client that opens a connection and says nothing holds a slot no longer than this.
  tcp_layer.expires_after(seconds(std::min(core.settings.request_timeout_s, 10.0)));
  co_await stream.async_handshake(asio::ssl::stream_base::server,
                                  asio::redirect_error(asio::use_awaitable, ec));
  if (ec) co_return;  // not TLS (plain HTTP to the HTTPS port), or too slow
  co_await serve(core, stream, *conn, remote);
  conn->cut = nullptr;
  tcp_layer.expires_after(std::chrono::seconds(1));
  co_await stream.async_shutdown(asio::redirect_error(asio::use_awaitable, ec));
}

}  // namespace mpuface::service
