#include "service/http_server_core.hpp"

#include <chrono>
#include <future>

#include "mpuface/error.hpp"

namespace mpuface::service {

namespace {

// Accepts until the acceptor is closed. A connection over max_connections is closed at once;
// an accept that fails for want of descriptors waits a little instead of spinning.
asio::awaitable<void> accept_loop(HttpServer::Core& core) {
  // Says the loop ended however it ends (returned, or destroyed with the io_context).
  struct Ended {
    HttpServer::Core& core;
    ~Ended() {
      const std::lock_guard<std::mutex> lock(core.mutex);
      core.accepting = false;
      core.closed.notify_all();
    }
  } ended{core};
  for (;;) {
    beast::error_code ec;
    tcp::socket socket =
        co_await core.acceptor->async_accept(asio::redirect_error(asio::use_awaitable, ec));
    if (core.stopping || ec == asio::error::operation_aborted || !core.acceptor->is_open()) {
      co_return;
    }
    if (ec) {
      asio::steady_timer pause(co_await asio::this_coro::executor, std::chrono::milliseconds(20));
      co_await pause.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      continue;
    }
    std::shared_ptr<HttpConnection> conn;
    std::uint64_t id = 0;
    {
      const std::lock_guard<std::mutex> lock(core.mutex);
      if (core.connections.size() < core.settings.max_connections) {
        id = core.next_connection++;
        conn = std::make_shared<HttpConnection>(asio::make_strand(core.io));
        core.connections.emplace(id, conn);
      }
    }
    if (!conn) continue;                         // the socket closes as it leaves scope
    socket.set_option(tcp::no_delay(true), ec);  // else Nagle + delayed ACK: ~40 ms a response
    asio::co_spawn(conn->strand, run_connection(core, std::move(socket), id, conn), asio::detached);
  }
}

}  // namespace

HttpServer::HttpServer(HttpServerSettings settings, HttpHooks hooks)
    : core_(std::make_unique<Core>(std::move(settings), std::move(hooks))) {
  const HttpServerSettings& s = core_->settings;
  if (s.tls_cert.empty() && s.tls_key.empty()) return;
  if (s.tls_cert.empty() || s.tls_key.empty()) {
    throw Error(ErrorKind::kUsage,
                "TLS needs both a certificate and a key (--tls-cert, --tls-key)");
  }
  core_->tls.emplace(asio::ssl::context::tls_server);
  asio::ssl::context& tls = *core_->tls;
  tls.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                  asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                  asio::ssl::context::no_tlsv1_1);
  beast::error_code ec;
  tls.use_certificate_chain_file(s.tls_cert, ec);
  if (!ec) tls.use_private_key_file(s.tls_key, asio::ssl::context::pem, ec);
  if (ec) {
    throw Error(ErrorKind::kUsage, "cannot load the TLS certificate " + s.tls_cert + " and key " +
                                       s.tls_key + " (PEM files, the key matching the " +
                                       "certificate): " + ec.message());
  }
}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::route(const std::string& name, const std::string& method,
                       const std::string& pattern, HttpHandler handler, bool reads_body) {
  if (core_->started) throw Error(ErrorKind::kUsage, "routes are added before listen()");
  core_->routes.push_back({name, method, std::regex(pattern), std::move(handler), reads_body});
}

int HttpServer::listen(const std::string& host, int port) {
  Core& core = *core_;
  if (core.started) throw Error(ErrorKind::kUsage, "the server is already started");
  const auto cannot = [&](const beast::error_code& ec) {
    return Error(ErrorKind::kIo, "cannot listen on " + host + ":" + std::to_string(port) + " (" +
                                     ec.message() + ")");
  };
  beast::error_code ec;
  const asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) throw cannot(ec);
  core.accept_strand.emplace(asio::make_strand(core.io));
  core.acceptor.emplace(*core.accept_strand);
  tcp::acceptor& acceptor = *core.acceptor;
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  // SO_REUSEADDR alone (no SO_REUSEPORT, which would let a second server share the port): a
  // restart binds past TIME_WAIT, a second server on the same port fails.
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw cannot(ec);
  const int bound = acceptor.local_endpoint().port();
  core.started = true;
  core.accepting = true;
  core.work.emplace(asio::make_work_guard(core.io));
  asio::co_spawn(*core.accept_strand, accept_loop(core), asio::detached);
  core.handlers.emplace(std::max<std::size_t>(core.settings.handler_threads, 1));
  const std::size_t threads = std::max<std::size_t>(core.settings.io_threads, 1);
  for (std::size_t i = 0; i < threads; ++i) core.threads.emplace_back([&core] { core.io.run(); });
  return bound;
}

void HttpServer::stop() {
  Core& core = *core_;
  if (!core.started || core.stopping.exchange(true)) return;
  // Closed on its strand, and waited for: io.stop() below must not drop the close, or a
  // connection still in the listen backlog would stay open, unanswered.
  std::promise<void> acceptor_closed;
  asio::post(*core.accept_strand, [&core, &acceptor_closed] {
    beast::error_code ignored;
    core.acceptor->close(ignored);
    acceptor_closed.set_value();
  });
  acceptor_closed.get_future().wait();
  std::unique_lock<std::mutex> lock(core.mutex);
  for (const auto& [id, conn] : core.connections) {
    asio::post(conn->strand, [conn = conn] {
      const bool idle_or_reading = conn->phase == HttpConnection::Phase::kWaiting ||
                                   conn->phase == HttpConnection::Phase::kReading;
      if (conn->cut && idle_or_reading) conn->cut();
    });
  }
  const auto drain = std::chrono::duration<double>(std::max(core.settings.drain_s, 0.0));
  core.closed.wait_for(lock, drain,
                       [&core] { return !core.accepting && core.connections.empty(); });
  lock.unlock();
  core.io.stop();  // what is left is cut
  core.work.reset();
  core.handlers->join();  // a handler still running finishes (its answer is not written)
  for (std::thread& t : core.threads) t.join();
  core.threads.clear();
}

}  // namespace mpuface::service
