// The bounds of `mpuface serve`'s HTTP layer, over raw sockets (loopback): the size and number
// of header fields (431), one deadline for a request from its first byte (headers included),
// pipelined requests answered in order, and connections that wait for bytes holding no thread,
// so that an authorised health check is answered while the attacks are held open. Each attack
// also bounds the server's resident memory against its start (the server runs in this
// process): a flood of headers or a compressed body must not be taken in.
#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "raw_http_client.hpp"
#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::count_of;
using testing::Raw;
using testing::resident_mb;
using testing::Served;
using testing::status_of;

const std::string kToken = "limits-test-token";
const std::string kTokenHeader = "Authorization: Bearer " + kToken + "\r\n";
constexpr double kMemoryBoundMb = 48;  // what an attack may add to the resident memory

ServiceSettings limited() {
  ServiceSettings s;
  s.token = kToken;
  s.keep_alive_s = 1;
  return s;
}

// An authorised health check on a fresh connection: its status (0 without an answer).
int health_status(const Served& served) {
  auto cli = served.client();
  cli->set_bearer_token_auth(kToken);
  const httplib::Result r = cli->Get("/v1/health");
  return r ? r->status : 0;
}

// 2 M header fields (134 MB) without a token once got a 401 after 7.5 s and 375 MB of resident
// memory never given back. The flood is now cut at the header limit: 431, the connection
// closed, most of the flood never sent. Held open at 8 KiB of headers (under the limit), the
// server answers health.
TEST(ServiceLimits, AFloodOfHeadersGets431AndIsNotTakenIn) {
  Served served(limited());
  ASSERT_EQ(health_status(served), 200);
  const double before = resident_mb();
  Raw attack(served.port());
  ASSERT_TRUE(attack.connected());
  std::string fields;
  while (fields.size() < 8192) fields += "X-Flood-" + std::to_string(fields.size()) + ": a\r\n";
  ASSERT_TRUE(attack.send("GET /v1/health HTTP/1.1\r\nHost: x\r\n" + fields));
  EXPECT_EQ(health_status(served), 200) << "health waited behind a half-sent header";
  std::string chunk;
  while (chunk.size() < 65536)
    chunk += "X-More: bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb\r\n";
  const std::size_t flood = std::size_t{134} << 20;
  const std::size_t sent = attack.flood(chunk, flood);
  const std::string r = attack.read_until_closed();
  EXPECT_EQ(status_of(r), 431) << r;
  EXPECT_NE(r.find("headers_too_large"), std::string::npos) << r;
  EXPECT_TRUE(attack.closed());
  EXPECT_LT(sent, flood) << "the server took in the whole flood";
  EXPECT_LT(resident_mb() - before, kMemoryBoundMb);
  EXPECT_EQ(health_status(served), 200);
}

TEST(ServiceLimits, TooManyHeaderFieldsUnderTheByteLimitGet431) {
  ServiceSettings s = limited();
  s.max_headers = 20;
  Served served(s);
  std::string fields;
  for (int i = 0; i < 21; ++i) fields += "X-" + std::to_string(i) + ": 1\r\n";
  Raw c(served.port());
  ASSERT_TRUE(c.send("GET /v1/health HTTP/1.1\r\nHost: x\r\n" + kTokenHeader + fields + "\r\n"));
  const std::string r = c.read_until_closed();
  EXPECT_EQ(status_of(r), 431) << r;
  EXPECT_NE(r.find("over the limit of 20"), std::string::npos) << r;
  EXPECT_TRUE(c.closed());
}

// A declared body far over the limit, sent without a token, gets the 401 (the screen runs
// before any limit on the body); a path of 40,000 characters gets 414 before any routing (the
// router's regular expressions are never run on it), even with the header limit raised to
// 1 MiB; a chunk whose size line never ends is cut where the connection's buffer ends.
TEST(ServiceLimits, OversizeDeclarationsLongPathsAndEndlessChunkLines) {
  ServiceSettings s = limited();
  s.max_header_bytes = 1 << 20;
  Served served(s);
  const double before = resident_mb();
  {
    Raw c(served.port());
    ASSERT_TRUE(
        c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n"
               "Content-Length: 10000000000\r\n\r\n"));
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 401) << r;
  }
  {
    Raw c(served.port());
    ASSERT_TRUE(c.send("DELETE /v1/subjects/" + std::string(40000, 'a') + " HTTP/1.1\r\n" +
                       "Host: x\r\n" + kTokenHeader + "\r\n"));
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 414) << r.substr(0, 300);
    EXPECT_TRUE(c.closed());
  }
  {
    Raw c(served.port());
    ASSERT_TRUE(c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kTokenHeader +
                       "Transfer-Encoding: chunked\r\n\r\n"));
    const std::size_t sent = c.flood(std::string(65536, '1'), std::size_t{256} << 20);
    const std::string r = c.read_until_closed();
    EXPECT_EQ(status_of(r), 400) << r;
    EXPECT_LT(sent, std::size_t{256} << 20) << "the server took in an endless chunk size line";
  }
  EXPECT_LT(resident_mb() - before, kMemoryBoundMb);
  EXPECT_EQ(health_status(served), 200);
}

// Three requests in one write: three answers, in the order asked, the last one closing.
TEST(ServiceLimits, PipelinedRequestsAreAnsweredInOrder) {
  Served served(limited());
  Raw c(served.port());
  ASSERT_TRUE(c.send("GET /v1/health HTTP/1.1\r\nHost: x\r\n" + kTokenHeader + "\r\n" +
                     "DELETE /v1/subjects/nobody HTTP/1.1\r\nHost: x\r\n" + kTokenHeader + "\r\n" +
                     "GET /v1/metrics HTTP/1.1\r\nHost: x\r\n" + kTokenHeader +
                     "Connection: close\r\n\r\n"));
  const std::string r = c.read_until_closed();
  EXPECT_EQ(count_of(r, "HTTP/1.1 "), 3) << r;
  const std::size_t health = r.find("HTTP/1.1 200"), missing = r.find("HTTP/1.1 404"),
                    metrics = r.find("HTTP/1.1 200", health + 1);
  ASSERT_NE(health, std::string::npos) << r;
  ASSERT_NE(missing, std::string::npos) << r;
  ASSERT_NE(metrics, std::string::npos) << r;
  EXPECT_LT(health, missing);
  EXPECT_LT(missing, metrics);
  EXPECT_NE(r.find("\"templates\"", health), std::string::npos) << r;  // health's body first
  EXPECT_NE(r.find("mpuface_requests_total", metrics), std::string::npos) << r;
  EXPECT_TRUE(c.closed());
}

// HEAD gets the GET route's status and length, no body; the connection goes on after it.
TEST(ServiceLimits, HeadIsAnsweredLikeGetWithoutTheBody) {
  Served served(limited());
  Raw c(served.port());
  ASSERT_TRUE(c.send("HEAD /v1/health HTTP/1.1\r\nHost: x\r\n" + kTokenHeader + "\r\n" +
                     "GET /v1/health HTTP/1.1\r\nHost: x\r\n" + kTokenHeader +
                     "Connection: close\r\n\r\n"));
  const std::string r = c.read_until_closed();
  ASSERT_EQ(count_of(r, "HTTP/1.1 200"), 2) << r;
  const std::size_t second = r.find("HTTP/1.1 200", 1);
  const std::string head = r.substr(0, second);
  EXPECT_TRUE(head.ends_with("\r\n\r\n")) << head;  // nothing after the header
  EXPECT_EQ(head.find("Content-Length: 0"), std::string::npos) << head;
  EXPECT_NE(r.find("\"status\":\"ok\"", second), std::string::npos) << r;
}

// Headers that trickle in are cut at the request's deadline (408), like a trickling body; and
// 16 tokenless clients trickling theirs hold no thread: health is answered meanwhile.
TEST(ServiceLimits, TricklingHeadersAreCutAtTheDeadlineAndHoldNoThread) {
  ServiceSettings s = limited();
  s.request_timeout_s = 0.5;
  s.max_concurrent = 1;  // the fewest threads
  Served served(s);
  const double before = resident_mb();
  std::vector<std::unique_ptr<Raw>> slow;
  for (int i = 0; i < 16; ++i) {
    slow.push_back(std::make_unique<Raw>(served.port()));
    ASSERT_TRUE(slow.back()->send("G"));
  }
  EXPECT_EQ(health_status(served), 200) << "health waited behind clients sending headers";
  const std::string line = "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Slow: ";
  std::string r;
  for (std::size_t i = 1; i < 400 && r.empty(); ++i) {  // a byte every 50 ms: 20 s at most
    slow.front()->send(std::string(1, i < line.size() ? line[i] : 'z'));
    r = slow.front()->read_available(50);
  }
  EXPECT_EQ(status_of(r), 408) << r;
  EXPECT_NE(r.find("--request-timeout-s"), std::string::npos) << r;
  for (auto& c : slow) c->read_until_closed(5000);
  EXPECT_LT(resident_mb() - before, kMemoryBoundMb);
  EXPECT_EQ(health_status(served), 200);
}

// A compressed body (a 970 KB gzip that would inflate to 1 GB) is refused unread and
// uninflated, with the memory where it was; health is answered while its sender holds the
// connection open before sending it.
TEST(ServiceLimits, ACompressedBodyIsRefusedWithoutBeingTakenIn) {
  Served served(limited());
  ASSERT_EQ(health_status(served), 200);
  const double before = resident_mb();
  Raw c(served.port());
  ASSERT_TRUE(c.send("POST /v1/identify HTTP/1.1\r\nHost: x\r\n" + kTokenHeader +
                     "Content-Encoding: gzip\r\nContent-Length: 970000\r\n"));
  EXPECT_EQ(health_status(served), 200);
  ASSERT_TRUE(c.send("\r\n"));
  const std::string part(65536, '\x1f');
  c.flood(part, 970000);
  const std::string r = c.read_until_closed();
  EXPECT_EQ(status_of(r), 415) << r;
  EXPECT_TRUE(c.closed());
  EXPECT_LT(resident_mb() - before, kMemoryBoundMb);
}

// A client that asks for answers and never reads them holds its connection in a write that
// cannot finish; stop() does not wait for it beyond drain_s (the write timeout is far longer).
TEST(ServiceLimits, StopDrainsWithinItsDeadlineWhenAClientReadsNothing) {
  ServiceSettings s = limited();
  s.timeout_s = 600;
  s.drain_s = 0.5;
  auto served = std::make_unique<Served>(s);
  Raw c(served->port());
  std::string requests;
  for (int i = 0; i < 256; ++i) {
    requests += "GET /v1/metrics HTTP/1.1\r\nHost: x\r\n" + kTokenHeader + "\r\n";
  }
  // Until the server stops taking them: its answers, unread, have filled both socket buffers.
  const std::size_t sent = c.flood(requests, std::size_t{256} << 20, 2000);
  EXPECT_GT(sent, requests.size());
  EXPECT_EQ(health_status(*served), 200);
  served->service().stop();  // returns: the test would hang (and time out) otherwise
  EXPECT_NE(health_status(*served), 200);
}

}  // namespace
}  // namespace mpuface::service
