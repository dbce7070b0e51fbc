// `mpuface serve` in-process beyond the scan bodies: health, metrics after requests, bearer-token
// auth, the concurrency limit (503), a graceful stop with a request in flight, bind failures.
#include <future>
#include <thread>

#include "mpuface/error.hpp"
#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::expect_error;
using testing::face;
using testing::json_of;
using testing::Served;

// Waits (up to 20 s) until `n` scan requests are inside their handlers.
bool wait_in_flight(const Served& served, std::size_t n) {
  for (int i = 0; i < 20000; ++i) {
    if (served.service().scan_requests_in_flight() == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST(ServiceAdmin, HealthDescribesTheGallery) {
  Served served;
  auto cli = served.client();
  const httplib::Result r = cli->Get("/v1/health");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const nlohmann::json j = json_of(r);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["subjects"], 0);
  EXPECT_EQ(j["templates"], 0);
  EXPECT_EQ(j["matcher"], "adaptive");
  EXPECT_FALSE(j["device"].get<std::string>().empty());
  EXPECT_EQ(j["version"], version_string());
  EXPECT_GE(j["uptime_s"].get<double>(), 0.0);
}

TEST(ServiceAdmin, MetricsCountRequestsByEndpointAndCode) {
  Served served;
  auto cli = served.client();
  ASSERT_TRUE(cli->Get("/v1/health"));
  ASSERT_TRUE(cli->Get("/v1/health"));
  ASSERT_TRUE(cli->Get("/v1/nowhere"));
  ASSERT_TRUE(cli->Post("/v1/identify", "", "application/ply"));
  ASSERT_TRUE(cli->Post("/v1/identify", "x", "image/png"));
  ASSERT_TRUE(cli->Delete("/v1/subjects/nobody"));
  const httplib::Result r = cli->Get("/v1/metrics");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; version=0.0.4");
  const std::string& text = r->body;
  for (const char* line : {
           "# TYPE mpuface_requests_total counter\n",
           "mpuface_requests_total{endpoint=\"health\",code=\"200\"} 2\n",
           "mpuface_requests_total{endpoint=\"other\",code=\"404\"} 1\n",
           "mpuface_requests_total{endpoint=\"identify\",code=\"400\"} 1\n",
           "mpuface_requests_total{endpoint=\"identify\",code=\"415\"} 1\n",
           "mpuface_requests_total{endpoint=\"remove\",code=\"404\"} 1\n",
           "# TYPE mpuface_request_duration_seconds histogram\n",
           "mpuface_request_duration_seconds_bucket{endpoint=\"health\",le=\"0.005\"} ",
           "mpuface_request_duration_seconds_bucket{endpoint=\"health\",le=\"30\"} 2\n",
           "mpuface_request_duration_seconds_bucket{endpoint=\"health\",le=\"+Inf\"} 2\n",
           "mpuface_request_duration_seconds_count{endpoint=\"health\"} 2\n",
           "mpuface_request_duration_seconds_sum{endpoint=\"identify\"} ",
           "mpuface_gallery_subjects 0\n",
           "mpuface_gallery_templates 0\n",
           "mpuface_in_flight_requests 0\n",
           "mpuface_batches_total 0\n",
           "mpuface_batched_probes_total 0\n",
           "mpuface_device_info{matcher=\"adaptive\",device=\"",
       }) {
    EXPECT_NE(text.find(line), std::string::npos) << "no '" << line << "' in\n" << text;
  }
  // The scrape itself is counted once it is answered.
  const httplib::Result again = cli->Get("/v1/metrics");
  ASSERT_TRUE(again);
  EXPECT_NE(again->body.find("mpuface_requests_total{endpoint=\"metrics\",code=\"200\"} 1\n"),
            std::string::npos);
}

TEST(ServiceAdmin, BearerTokenGuardsEveryRequest) {
  ServiceSettings settings;
  settings.token = "s3cret-token";
  Served served(settings);
  auto cli = served.client();
  const httplib::Result none = cli->Get("/v1/health");
  expect_error(none, 401, "unauthorized", "Bearer");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
  expect_error(cli->Get("/v1/metrics"), 401, "unauthorized");
  expect_error(cli->Get("/v1/nowhere"), 401, "unauthorized");
  expect_error(cli->Delete("/v1/subjects/a"), 401, "unauthorized");
  // A refused upload is still read to its end: the keep-alive connection stays usable.
  expect_error(cli->Put("/v1/subjects/a/templates", std::string(200000, 'x'), "application/ply"),
               401, "unauthorized");
  cli->set_bearer_token_auth("s3cret-tokeN");
  expect_error(cli->Get("/v1/health"), 401, "unauthorized");
  cli->set_bearer_token_auth("s3cret-token");
  const httplib::Result ok = cli->Get("/v1/health");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  expect_error(cli->Get("/v1/nowhere"), 404, "not_found");
  expect_error(cli->Post("/v1/identify", "", "application/ply"), 400, "bad_request");
}

TEST(ServiceAdmin, OverMaxConcurrentScanRequestsAnswer503) {
  ServiceSettings settings;
  settings.max_concurrent = 1;
  Served served(settings);
  const std::string gallery = testing::ply_body(face(1, "frontal1"));
  const std::string probe = testing::ply_body(face(1, "frontal2"));
  // An enrollment (~1 s) holds the only slot while a second scan request arrives.
  std::future<httplib::Result> slow = std::async(std::launch::async, [&] {
    return served.client()->Put("/v1/subjects/cara1/templates", gallery, "application/ply");
  });
  ASSERT_TRUE(wait_in_flight(served, 1));
  auto cli = served.client();
  const httplib::Result busy = cli->Post("/v1/identify", probe, "application/ply");
  expect_error(busy, 503, "overloaded", "--max-concurrent");
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->get_header_value("Retry-After"), "1");
  const httplib::Result health = cli->Get("/v1/health");  // not a scan request: not limited
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(json_of(health)["scan_requests_in_flight"], 1);
  const httplib::Result first = slow.get();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->status, 201) << first->body;
  // The slot is free again.
  const httplib::Result later = cli->Post("/v1/verify/cara1", probe, "application/ply");
  ASSERT_TRUE(later);
  EXPECT_EQ(later->status, 200) << later->body;
  EXPECT_EQ(served.service().scan_requests_in_flight(), 0u);
}

// stop() while an enrollment is being handled and another client idles on a keep-alive
// connection: the enrollment completes and is stored, the idle connection does not hold the stop.
TEST(ServiceAdmin, StopLetsTheRequestInFlightFinish) {
  Served served;
  const std::string gallery = testing::ply_body(face(1, "frontal1"));
  std::future<httplib::Result> slow = std::async(std::launch::async, [&] {
    return served.client()->Put("/v1/subjects/cara1/templates", gallery, "application/ply");
  });
  auto idle = served.client();  // a keep-alive connection with nothing more to send
  ASSERT_TRUE(idle->Get("/v1/health"));
  ASSERT_TRUE(wait_in_flight(served, 1));
  const auto t0 = std::chrono::steady_clock::now();
  served.service().stop();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(stop_s, 4.0) << "the idle connection held stop() past its keep-alive time";
  const httplib::Result r = slow.get();
  ASSERT_TRUE(r) << "the request in flight was cut off";
  EXPECT_EQ(r->status, 201) << r->body;
  EXPECT_FALSE(served.client()->Get("/v1/health")) << "still answering after stop()";
  EXPECT_EQ(served.engine().stats().templates, 1u);
  served.service().stop();  // idempotent
}

TEST(ServiceAdmin, StartFailsClearlyOnAPortInUse) {
  Served served;
  Service second(served.engine(), ServiceSettings{});
  try {
    second.start("127.0.0.1", served.port());
    ADD_FAILURE() << "bound a port in use";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find(std::to_string(served.port())), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(served.service().start("127.0.0.1", 0), Error);  // already started
}

}  // namespace
}  // namespace mpuface::service
