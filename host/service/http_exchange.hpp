// The steps of one HTTP exchange that http_connection.cpp strings together: the answer to a
// request that did not arrive whole, the request copied out of Beast's parser, routing, the
// handler run on its own threads, the response handed back to Beast, and the request's
// deadline. Internal to the server (http_server.hpp).
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include "service/http_server_core.hpp"

namespace mpuface::service {

using Clock = std::chrono::steady_clock;

// The answer to a request that failed to arrive whole: status, code, message.
// Request targets longer than this get 414 before any routing (std::regex recurses per
// character: a path of ~30,000 would exhaust the stack).
inline constexpr std::size_t kMaxTargetBytes = 4096;

struct Failure {
  int status;
  const char* code;
  std::string message;
};
// 503 when the server stops, 408 past the deadline, 431 / 413 over a limit, else 400.
Failure failure_of(const HttpServer::Core& core, const beast::error_code& ec, bool timed_out,
                   bool in_body);

// The request's line and fields, copied out of Beast's parser.
void fill_request(const http::request<http::string_body>& msg, Request& req);
// The route for the request's method and path (HEAD takes GET's), its groups in req.matches.
const HttpRoute* find_route(const HttpServer::Core& core, Request& req);
// 404 for an unknown path, 405 (with Allow) for a known path and another method.
void no_route(const HttpServer::Core& core, const Request& req, Response& res);
// The route's handler; what it throws becomes a 500 through the error hook.
void run_handler(const HttpServer::Core& core, const HttpRoute& route, Request& req, Response& res);

// The response for Beast; for HEAD the length a GET would get and no body.
http::response<http::string_body> to_beast(Response& res, unsigned version, bool keep_alive,
                                           bool head);
bool says_close(const Response& res);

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

// The request's deadline. Beast's own stream timeout closes the socket, which would leave no
// way to answer 408; this timer cancels the reads instead and says so. A wait that expired just
// before disarm() (its completion already queued with success) must do nothing: each arming has
// a generation, and the completion acts only for the current one, through state it shares, so
// that it never touches a Deadline (or a socket) that is gone.
class Deadline {
 public:
  template <class Executor>
  explicit Deadline(const Executor& ex) : timer_(ex), state_(std::make_shared<State>()) {}
  ~Deadline() { disarm(); }
  Deadline(const Deadline&) = delete;
  Deadline& operator=(const Deadline&) = delete;

  template <class Socket>
  void arm(Clock::time_point at, Socket& socket) {
    state_->expired = false;
    state_->socket_cancel = [&socket] {
      beast::error_code ignored;
      socket.cancel(ignored);
    };
    const std::uint64_t generation = ++state_->generation;
    timer_.expires_at(at);
    timer_.async_wait([state = state_, generation](const beast::error_code& ec) {
      if (ec || state->generation != generation) return;  // disarmed, re-armed or destroyed
      state->expired = true;
      if (state->socket_cancel) state->socket_cancel();
    });
  }
  void disarm() {
    ++state_->generation;
    state_->socket_cancel = nullptr;
    timer_.cancel();
  }
  bool expired() const { return state_->expired; }

 private:
  struct State {
    std::uint64_t generation = 0;
    bool expired = false;
    std::function<void()> socket_cancel;
  };
  asio::steady_timer timer_;
  std::shared_ptr<State> state_;
};

}  // namespace mpuface::service
