// `mpuface serve` against hostile clients, over raw sockets (loopback): refused requests are
// answered before their bodies are read (a client that never sends the body still gets its
// answer) and their connections closed; smuggling shapes (a body on GET, Content-Length twice,
// Transfer-Encoding other than chunked) are refused; a body that trickles in is cut at the
// request deadline; and a slow upload holds no scan slot, so others are served meanwhile.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "mpuface/error.hpp"
#include "raw_http_client.hpp"
#include "service/http_errors.hpp"
#include "service/routes.hpp"
#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::count_of;
using testing::Raw;
using testing::resident_mb;
using testing::Served;
using testing::status_of;

ServiceSettings with_token() {
  ServiceSettings s;
  s.token = "hostile-test-token";
  s.keep_alive_s = 1;  // how long a refused request's connection waits before it is closed
  return s;
}

const std::string kAuth = "Authorization: Bearer hostile-test-token\r\n";

TEST(ServiceHostile, UnauthorisedRequestIsAnsweredWithoutItsBody) {
  Served served(with_token());
  Raw c(served.port());
  ASSERT_TRUE(c.connected());
  // 50 MB declared, none sent: an answer can only come before the body is read.
  ASSERT_TRUE(c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\nContent-Length: 50000000\r\n\r\n"));
  const std::string r = c.read_until_closed();
  EXPECT_EQ(status_of(r), 401) << r;
  EXPECT_NE(r.find("Connection: close"), std::string::npos) << r;
  EXPECT_TRUE(c.closed());
}

TEST(ServiceHostile, CompressedAndOversizedBodiesAreRefusedUnread) {
  ServiceSettings s = with_token();
  s.max_body_bytes = 1 << 20;
  Served served(s);
  {
    Raw c(served.port());
    ASSERT_TRUE(c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                       "Content-Encoding: gzip\r\nContent-Length: 970000\r\n\r\n"));
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 415) << r;
    EXPECT_NE(r.find("unsupported_media_type"), std::string::npos) << r;
    EXPECT_TRUE(c.closed());
  }
  {
    Raw c(served.port());
    ASSERT_TRUE(c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                       "Content-Length: 2000000\r\n\r\n"));
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 413) << r;
    EXPECT_NE(r.find("over the limit of 1048576 bytes"), std::string::npos) << r;
    EXPECT_TRUE(c.closed());
  }
}

TEST(ServiceHostile, SmugglingShapesAreRefusedAndTheConnectionClosed) {
  Served served(with_token());
  const std::string smuggled = "DELETE /v1/subjects/x HTTP/1.1\r\nHost: x\r\n" + kAuth + "\r\n";
  const std::pair<std::string, std::string> cases[] = {
      {"GET with a body", "GET /v1/health HTTP/1.1\r\nHost: x\r\n" + kAuth + "Content-Length: " +
                              std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled},
      {"Content-Length twice", "POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                                   "Content-Length: 4\r\nContent-Length: 100\r\n\r\nabcd"},
      {"a negative Content-Length",
       "POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth + "Content-Length: -5\r\n\r\n"},
      {"Transfer-Encoding gzip", "POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                                     "Transfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n"},
      {"Transfer-Encoding with Content-Length",
       "POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
           "Transfer-Encoding: chunked\r\nContent-Length: 5\r\n\r\n0\r\n\r\n"},
  };
  for (const auto& [what, request] : cases) {
    SCOPED_TRACE(what);
    Raw c(served.port());
    ASSERT_TRUE(c.send(request));
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 400) << r;
    EXPECT_EQ(count_of(r, "HTTP/1.1 "), 1) << r;  // one answer: nothing smuggled behind it
    EXPECT_TRUE(c.closed());
  }
  // No DELETE ran: the metrics count no remove request.
  const httplib::Result m = [&] {
    auto cli = served.client();
    cli->set_bearer_token_auth("hostile-test-token");
    return cli->Get("/v1/metrics");
  }();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->body.find("endpoint=\"remove\""), std::string::npos) << m->body;
}

TEST(ServiceHostile, ATricklingBodyIsCutAtTheDeadlineAndHoldsNoSlot) {
  ServiceSettings s = with_token();
  s.request_timeout_s = 0.5;
  s.timeout_s = 10;
  s.max_concurrent = 1;
  Served served(s);
  const double before = resident_mb();
  Raw slow(served.port());
  ASSERT_TRUE(slow.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                        "Content-Length: 400\r\n\r\n"));
  ASSERT_TRUE(slow.send("x"));
  // While it trickles: health is answered, and a complete scan request gets its own answer (a
  // 400 for a body that is no scan), not the 503 of a slot held by the slow upload.
  auto cli = served.client();
  cli->set_bearer_token_auth("hostile-test-token");
  const httplib::Result health = cli->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const httplib::Result other = cli->Post("/v1/identify", "not a scan", "application/octet-stream");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 400) << other->body;
  // A byte every 100 ms: 400 bytes would take 40 s; the answer comes at the 0.5 s deadline.
  std::string r;
  for (int i = 0; i < 399 && r.empty(); ++i) {
    slow.send("x");
    r = slow.read_available(100);
  }
  EXPECT_EQ(status_of(r), 408) << r;
  EXPECT_NE(r.find("--request-timeout-s"), std::string::npos) << r;
  EXPECT_LT(resident_mb() - before, 48.0);
}

TEST(ServiceHostile, TheSchemeIsCaseInsensitiveAndTokensOfOtherLengthsFail) {
  Served served(with_token());
  const std::pair<std::string, int> cases[] = {
      {"Bearer hostile-test-token", 200},  {"bearer hostile-test-token", 200},
      {"BEARER hostile-test-token", 200},  {"Bearer hostile-test-toke", 401},
      {"Bearer hostile-test-tokenX", 401}, {"Bearer ", 401},
      {"Basic hostile-test-token", 401},   {"Bearerhostile-test-token", 401},
  };
  auto cli = served.client();
  for (const auto& [header, status] : cases) {
    SCOPED_TRACE(header);
    const httplib::Result r = cli->Get("/v1/health", {{"Authorization", header}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, status) << r->body;
  }
}

TEST(ServiceHostile, DotIdsAreNoSubjects) {
  Served served;
  auto cli = served.client();
  for (const std::string id : {".", "..", "...", "-", "_.-"}) {
    SCOPED_TRACE(id);
    const httplib::Result r = cli->Delete("/v1/subjects/" + id);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << r->body;
    EXPECT_NE(r->body.find("with a letter or digit"), std::string::npos) << r->body;
  }
  EXPECT_TRUE(valid_subject("a.b"));
  EXPECT_TRUE(valid_subject("7"));
}

TEST(ServiceHostile, ClientValuesAreLoggedWithoutControlBytes) {
  EXPECT_EQ(printable("/v1/x\n[info] DELETE /v1/subjects/cara1"),
            "/v1/x\\x0a[info] DELETE /v1/subjects/cara1");
  EXPECT_EQ(printable(std::string("a\0b\x1b[31m\x7f", 9)), "a\\x00b\\x1b[31m\\x7f");
  EXPECT_EQ(printable("plain /v1/identify?k=3"), "plain /v1/identify?k=3");
}

// A %0A in a path, sent without a token, once forged a log line "[info] DELETE ...": the log
// now has one line for the request, the forged text inside it, escaped or still encoded.
TEST(ServiceHostile, AnEncodedNewlineInAPathForgesNoLogLine) {
  Served served(with_token());
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>(
      "log-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  logger->set_pattern("[%l] %v");
  spdlog::set_default_logger(logger);
  Raw c(served.port());
  ASSERT_TRUE(
      c.send("GET /v1/x%0A[info]%20DELETE%20/v1/subjects/cara1%00 HTTP/1.1\r\n"
             "Host: x\r\nConnection: close\r\n\r\n"));
  const std::string r = c.read_until_closed();
  spdlog::set_default_logger(previous);
  EXPECT_EQ(status_of(r), 401) << r;
  std::istringstream lines(log.str());
  int requests = 0;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_FALSE(line.starts_with("[info] DELETE")) << log.str();
    EXPECT_EQ(line.find('\0'), std::string::npos) << log.str();
    requests += line.find("/v1/x") != std::string::npos;
  }
  EXPECT_EQ(requests, 1) << log.str();
}

TEST(ServiceHostile, ErrorsCarryARequestIdAndNoInternals) {
  Served served;
  auto cli = served.client();
  const httplib::Result r = cli->Delete("/v1/subjects/nobody");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  const nlohmann::json j = nlohmann::json::parse(r->body);
  const std::string id = r->get_header_value("X-Request-Id");
  EXPECT_FALSE(id.empty());
  EXPECT_EQ(j["error"]["request_id"], id);
  const std::string message = j["error"]["message"];
  EXPECT_NE(message.find("the gallery"), std::string::npos) << message;
  EXPECT_EQ(message.find("gallery.db"), std::string::npos) << message;  // no path
  EXPECT_EQ(message.find('/'), std::string::npos) << message;
  // Every request gets its own id.
  const httplib::Result again = cli->Delete("/v1/subjects/nobody");
  ASSERT_TRUE(again);
  EXPECT_NE(again->get_header_value("X-Request-Id"), id);
}

TEST(ServiceHostile, ServerFailuresTellOnlyTheRequestId) {
  set_current_request_id("test-id-42");
  Response res;
  send_status(res, Status{StatusCode::kIoError,
                          "/srv/secret/gallery.db: disk I/O error (SELECT blob FROM templates)"});
  EXPECT_EQ(res.status, 500);
  const nlohmann::json j = nlohmann::json::parse(res.body);
  EXPECT_EQ(j["error"]["code"], "io_error");
  EXPECT_EQ(j["error"]["request_id"], "test-id-42");
  const std::string message = j["error"]["message"];
  EXPECT_NE(message.find("request id test-id-42"), std::string::npos) << message;
  for (const char* secret : {"/srv", "secret", "SELECT", "disk I/O"}) {
    EXPECT_EQ(message.find(secret), std::string::npos) << message;
  }
  set_current_request_id("");
}

// Token scopes: a read token identifies and verifies, a write token also enrolls and deletes;
// every enroll and delete leaves an audit line with its request id and the token's name.
TEST(ServiceHostile, ReadTokensCannotWriteAndWritesAreAudited) {
  ServiceSettings s;
  s.tokens = {{"reader", false, "r-secret-1"}, {"writer", true, "w-secret-2"}};
  Served served(s);
  auto reader = served.client();
  reader->set_bearer_token_auth("r-secret-1");
  auto writer = served.client();
  writer->set_bearer_token_auth("w-secret-2");
  const httplib::Result health = reader->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const httplib::Result denied = reader->Delete("/v1/subjects/ana");
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->status, 403) << denied->body;
  EXPECT_NE(denied->body.find("'reader' may identify and verify"), std::string::npos);
  const httplib::Result put_denied = reader->Put("/v1/subjects/ana/templates", "x", "model/ply");
  ASSERT_TRUE(put_denied);
  EXPECT_EQ(put_denied->status, 403);

  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "audit-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log)));
  const httplib::Result put =
      writer->Put("/v1/subjects/ana/templates", testing::ply_body(testing::face(1, "frontal1")),
                  "application/ply");
  const httplib::Result del = writer->Delete("/v1/subjects/ana");
  spdlog::set_default_logger(previous);
  ASSERT_TRUE(put);
  ASSERT_EQ(put->status, 201) << put->body;
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 200) << del->body;
  const std::string lines = log.str();
  const std::string id =
      std::to_string(nlohmann::json::parse(put->body)["template_id"].get<long long>());
  EXPECT_NE(lines.find("audit: enroll subject 'ana' (template " + id +
                       ") by token 'writer', request " + put->get_header_value("X-Request-Id")),
            std::string::npos)
      << lines;
  EXPECT_NE(lines.find("audit: delete subject 'ana' (1 templates) by token 'writer', request " +
                       del->get_header_value("X-Request-Id")),
            std::string::npos)
      << lines;
}

// --max-points is checked against the count the header declares, before the body is decoded.
TEST(ServiceHostile, DeclaredPointCountsOverTheLimitAreRefusedBeforeDecoding) {
  ServiceSettings s;
  s.max_points = 1000;
  Served served(s);
  auto cli = served.client();
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
      std::string(36, '\0');
  const httplib::Result r = cli->Post("/v1/identify", ply, "application/ply");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413) << r->body;
  EXPECT_NE(r->body.find("scan declaring 3000000 points is over the limit of 1000"),
            std::string::npos)
      << r->body;
}

// HTTPS with a certificate and key (a self-signed pair made here with the openssl command).
TEST(ServiceHostile, ServesHttpsWithACertificateAndKey) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("mpuface_tls_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string cert = (dir / "cert.pem").string(), key = (dir / "key.pem").string();
  const std::string make =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-keyout " +
      key + " -out " + cert + " > /dev/null 2>&1";
  if (std::system(make.c_str()) != 0) GTEST_SKIP() << "no openssl command to make a certificate";
  ServiceSettings s = with_token();
  s.tls_cert = cert;
  s.tls_key = key;
  Served served(s);
  httplib::SSLClient tls("127.0.0.1", served.port());
  tls.enable_server_certificate_verification(false);  // self-signed
  tls.set_bearer_token_auth("hostile-test-token");
  const httplib::Result health = tls.Get("/v1/health");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  // Plain HTTP to the HTTPS port gets no HTTP answer.
  Raw plain(served.port());
  ASSERT_TRUE(plain.send("GET /v1/health HTTP/1.1\r\nHost: x\r\n" + kAuth + "\r\n"));
  EXPECT_EQ(status_of(plain.read_until_closed(5000)), 0);

  ServiceSettings broken;
  broken.tls_cert = cert;
  broken.tls_key = cert;  // not a key
  try {
    Served fails(broken);
    FAIL() << "started with a certificate as its key";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot load the TLS certificate"), std::string::npos)
        << e.what();
  }
}

// A graceful stop does not wait for a slow upload: the body is cut at its next chunk. The slow
// client is held open (sending a byte at a time) while stop() runs in another thread, which
// must return while the client still sends.
TEST(ServiceHostile, StopDoesNotWaitForATricklingUpload) {
  ServiceSettings s = with_token();
  s.request_timeout_s = 600;  // the deadline must not be what ends it
  s.timeout_s = 600;
  auto served = std::make_unique<Served>(s);
  Raw slow(served->port());
  ASSERT_TRUE(slow.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kAuth +
                        "Content-Length: 100000\r\n\r\nx"));
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    served->service().stop();
    stopped = true;
  });
  std::string r;
  for (int i = 0; i < 2000 && !stopped; ++i) {  // 200 s of trickling at most
    slow.send("x");
    r += slow.read_available(100);
  }
  stopper.join();
  EXPECT_TRUE(stopped);
  // The upload ends with the connection: a 503 "stopping" where the answer could still be
  // written, else closed unanswered; never a matched result.
  r += slow.read_until_closed(5000);
  EXPECT_TRUE(slow.closed());
  const int status = status_of(r);
  EXPECT_TRUE(status == 503 || status == 0) << r;
}

}  // namespace
}  // namespace mpuface::service
