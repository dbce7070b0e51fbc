// Inside HttpServer: the Asio and Beast state that http_server.cpp (accepting, stopping),
// http_connection.cpp (one connection's requests) and http_exchange.cpp (their steps) share.
// Included by those files only, so that Boost's headers compile in three translation units.
#pragma once

// <utility> before Asio: Boost 1.74's asio/awaitable.hpp uses std::exchange without it.
#include <utility>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>

#include "service/http_server.hpp"

namespace mpuface::service {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Strand = asio::strand<asio::io_context::executor_type>;

struct HttpRoute {
  std::string name;
  std::string method;
  std::regex pattern;
  HttpHandler handler;
  bool reads_body = false;
};

// One open connection as stop() sees it. Its fields are touched only on its strand.
struct HttpConnection {
  explicit HttpConnection(Strand s) : strand(std::move(s)) {}
  enum class Phase { kWaiting, kReading, kHandling, kWriting };
  Strand strand;
  Phase phase = Phase::kWaiting;
  std::function<void()> cut;  // cancels the stream's pending operations; empty once it is gone
};

struct HttpServer::Core {
  Core(HttpServerSettings s, HttpHooks h) : settings(std::move(s)), hooks(std::move(h)) {}
  // A connection whose coroutine never ran (dropped by io.stop()) is still in the map; its
  // strand must go while the io_context it belongs to is alive.
  ~Core() {
    const std::lock_guard<std::mutex> lock(mutex);
    connections.clear();
  }
  const HttpServerSettings settings;
  const HttpHooks hooks;
  std::vector<HttpRoute> routes;
  std::optional<asio::ssl::context> tls;
  std::atomic<bool> stopping{false};

  // The open connections (stop() cuts them and waits for the map to empty).
  std::mutex mutex;
  std::condition_variable closed;
  std::map<std::uint64_t, std::shared_ptr<HttpConnection>> connections;
  std::uint64_t next_connection = 0;
  // The accept loop runs (stop() waits for its end too: an accept that completed as the acceptor
  // closed holds a socket that only the loop's next step closes).
  bool accepting = false;

  // After the members the coroutines' frames touch as they are destroyed (with the context).
  asio::io_context io;
  // Keeps io.run() going from start() to stop(): without it, the io threads return as soon as
  // no work is left (the accept loop ended by a connection arriving just as stop() begins, and
  // no connection open), and stop()'s close of the acceptor, posted to them, would never run.
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::optional<Strand> accept_strand;
  std::optional<tcp::acceptor> acceptor;
  std::vector<std::thread> threads;
  std::optional<asio::thread_pool> handlers;
  bool started = false;
};

// Serves one accepted connection until it closes; unregisters it from core.connections at the
// end (or when the io_context destroys the coroutine).
asio::awaitable<void> run_connection(HttpServer::Core& core, tcp::socket socket, std::uint64_t id,
                                     std::shared_ptr<HttpConnection> conn);

}  // namespace mpuface::service
