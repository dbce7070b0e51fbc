// The scan endpoints of `mpuface serve` in-process (host/service/): enroll, identify, verify and
// remove with good bodies in every format, then every kind of bad body, the limits, and the
// statuses the engine's refusals map to.
#include <chrono>
#include <cmath>
#include <future>
#include <random>
#include <thread>

#include "api/engine_testing.hpp"
#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::expect_error;
using testing::face;
using testing::json_of;
using testing::Served;

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A face-sized object with no face on it: the front half of a 150 mm sphere as a range scan.
Scan sphere_scan() {
  Scan s;
  const int rows = 60, cols = 120;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double theta = M_PI * (0.05 + 0.9 * i / (rows - 1));  // from the top to the bottom
      const double phi = M_PI * (0.05 + 0.9 * j / (cols - 1));    // from one side to the other
      const Eigen::Vector3f n(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::cos(theta)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)));
      s.points.push_back(75.0f * n);
    }
  }
  for (int i = 0; i + 1 < rows; ++i) {
    for (int j = 0; j + 1 < cols; ++j) {
      const auto v = static_cast<std::uint32_t>(i * cols + j);
      const auto c = static_cast<std::uint32_t>(cols);
      s.triangles.push_back({v, v + c, v + 1});
      s.triangles.push_back({v + 1, v + c, v + c + 1});
    }
  }
  return s;
}

// A 150 x 150 mm plane with 0.5 mm noise: face-sized, flat.
Scan noisy_plane_scan() {
  Scan s;
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.5f);
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      s.points.emplace_back(1.5f * static_cast<float>(j) - 75.0f,
                            1.5f * static_cast<float>(i) - 75.0f, noise(rng));
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const auto v = static_cast<std::uint32_t>(i * n + j);
      const auto c = static_cast<std::uint32_t>(n);
      s.triangles.push_back({v, v + 1, v + c});
      s.triangles.push_back({v + 1, v + c + 1, v + c});
    }
  }
  return s;
}

// Starts the engine and service once the test needs them (each ctest process runs one test).
TEST(ServiceScan, EnrollIdentifyVerifyRemoveInEveryFormat) {
  Served served;
  auto cli = served.client();
  // PLY by Content-Type; OBJ sniffed from the bytes (octet-stream); WRL by ?format=; OFF by type.
  const std::string gallery1 = testing::ply_body(face(1, "frontal1"));
  const std::string gallery2 = testing::obj_body(face(2, "frontal1"));
  const std::string probe1 = testing::off_body(face(1, "frontal2"));
  const std::string probe2 = testing::wrl_body(face(2, "frontal2"));
  Clock::time_point t0 = Clock::now();
  const httplib::Result a = cli->Put("/v1/subjects/cara1/templates", gallery1, "application/ply");
  const double enroll_ms = ms_since(t0);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->status, 201) << a->body;
  const nlohmann::json ja = json_of(a);
  EXPECT_EQ(ja["subject"], "cara1");
  EXPECT_GT(ja["template_id"].get<std::int64_t>(), 0);
  EXPECT_TRUE(ja["landmarks"] == "hk" || ja["landmarks"] == "fallback") << a->body;
  EXPECT_GT(ja["ms"].get<double>(), 0.0);
  const httplib::Result b =
      cli->Put("/v1/subjects/cara-2.x_y/templates", gallery2, "application/octet-stream");
  ASSERT_TRUE(b);
  ASSERT_EQ(b->status, 201) << b->body;
  EXPECT_NE(json_of(b)["template_id"], ja["template_id"]);

  t0 = Clock::now();
  const httplib::Result id = cli->Post("/v1/identify?k=0&format=wrl", probe2, "");
  const double identify_ms = ms_since(t0);
  ASSERT_TRUE(id);
  ASSERT_EQ(id->status, 200) << id->body;
  const nlohmann::json ji = json_of(id);
  ASSERT_EQ(ji["candidates"].size(), 2u) << id->body;
  EXPECT_EQ(ji["candidates"][0]["subject"], "cara-2.x_y");
  EXPECT_EQ(ji["candidates"][0]["rank"], 1);
  EXPECT_EQ(ji["candidates"][1]["rank"], 2);
  EXPECT_GT(ji["candidates"][0]["score"].get<double>(), ji["candidates"][1]["score"].get<double>());
  for (const char* key : {"template_id", "score", "mse_mm2", "inlier_fraction"}) {
    EXPECT_TRUE(ji["candidates"][0].contains(key)) << key;
  }
  EXPECT_EQ(ji["templates"], 2);
  EXPECT_GE(ji["batch_probes"].get<int>(), 1);
  for (const char* key : {"total", "prepare", "queue", "match"}) {
    EXPECT_GE(ji["ms"][key].get<double>(), 0.0) << key;
  }

  t0 = Clock::now();
  const httplib::Result genuine = cli->Post("/v1/verify/cara1", probe1, "model/off");
  const double verify_ms = ms_since(t0);
  ASSERT_TRUE(genuine);
  ASSERT_EQ(genuine->status, 200) << genuine->body;
  const nlohmann::json jg = json_of(genuine);
  EXPECT_EQ(jg["subject"], "cara1");
  EXPECT_TRUE(jg["accepted"].get<bool>()) << genuine->body;
  EXPECT_GE(jg["score"].get<double>(), jg["threshold"].get<double>());
  EXPECT_EQ(jg["template_id"], ja["template_id"]);
  const httplib::Result impostor = cli->Post("/v1/verify/cara-2.x_y", probe1, "model/off");
  ASSERT_TRUE(impostor);
  ASSERT_EQ(impostor->status, 200) << impostor->body;
  EXPECT_FALSE(json_of(impostor)["accepted"].get<bool>()) << impostor->body;

  t0 = Clock::now();
  const httplib::Result removed = cli->Delete("/v1/subjects/cara-2.x_y");
  const double remove_ms = ms_since(t0);
  ASSERT_TRUE(removed);
  ASSERT_EQ(removed->status, 200) << removed->body;
  EXPECT_EQ(json_of(removed)["removed_templates"], 1);
  expect_error(cli->Delete("/v1/subjects/cara-2.x_y"), 404, "not_found", "cara-2.x_y");
  expect_error(cli->Post("/v1/verify/cara-2.x_y", probe1, "model/off"), 404, "not_found",
               "cara-2.x_y");
  const httplib::Result after =
      cli->Post("/v1/identify", testing::ply_body(face(2, "frontal2")), "model/x-ply");
  ASSERT_TRUE(after);
  ASSERT_EQ(after->status, 200) << after->body;
  ASSERT_EQ(json_of(after)["candidates"].size(), 1u);
  EXPECT_EQ(json_of(after)["candidates"][0]["subject"], "cara1");
  std::printf("[ service ] client-side ms: enroll %.0f, identify %.0f, verify %.0f, remove %.1f\n",
              enroll_ms, identify_ms, verify_ms, remove_ms);
}

// Identify requests that arrive together are matched in shared batches (the engine's); the
// responses agree with the batch counters of /v1/metrics, and a probe scores the same whatever
// batch it was in.
TEST(ServiceScan, ConcurrentIdentifiesShareBatches) {
  Served served({}, EngineSettings{});
  Enrollment e;
  ASSERT_TRUE(served.engine().enroll(face(1, "frontal1"), "cara1", e).ok());
  const std::string probe = testing::ply_body(face(1, "frontal2"));
  constexpr int kClients = 3;
  // The three requests' probes go into one batch whatever the scheduler does: the batcher holds
  // the next batch until all three are queued (their preparations end at different times).
  EngineTesting::batcher(served.engine()).hold_next_batch_until(kClients);
  std::vector<std::future<httplib::Result>> replies;
  for (int i = 0; i < kClients; ++i) {
    replies.push_back(std::async(std::launch::async, [&] {
      return served.client()->Post("/v1/identify", probe, "application/ply");
    }));
  }
  double batches = 0;
  std::vector<double> scores;
  std::string sizes;
  for (auto& f : replies) {
    const httplib::Result r = f.get();
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const nlohmann::json j = json_of(r);
    ASSERT_EQ(j["candidates"].size(), 1u);
    scores.push_back(j["candidates"][0]["score"].get<double>());
    const int b = j["batch_probes"].get<int>();
    ASSERT_EQ(b, kClients) << "the held batch takes the three probes together";
    batches += 1.0 / b;  // each batch of b probes is counted b times
    sizes += " " + std::to_string(b);
  }
  for (const double s : scores) EXPECT_NEAR(s, scores[0], 1e-6);
  const httplib::Result m = served.client()->Get("/v1/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("mpuface_batched_probes_total 3\n"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("mpuface_batches_total " + std::to_string(std::lround(batches)) + "\n"),
            std::string::npos)
      << "batch sizes" << sizes << "\n"
      << m->body;
  std::printf("[ service ] %d concurrent identifies, batch sizes:%s\n", kClients, sizes.c_str());
}

TEST(ServiceScan, BadBodiesGetClearErrorsQuickly) {
  Served served;
  auto cli = served.client();
  const std::string ply = testing::ply_body(face(1, "frontal1"));
  expect_error(cli->Post("/v1/identify", "", "application/ply"), 400, "bad_request", "empty body");
  expect_error(cli->Put("/v1/subjects/a/templates", "", "model/obj"), 400, "bad_request",
               "empty body");
  // Truncated: the header and half of the binary vertex data.
  expect_error(cli->Post("/v1/identify", ply.substr(0, ply.size() / 2), "application/ply"), 400,
               "refused_input", "request body");
  expect_error(cli->Put("/v1/subjects/a/templates", ply.substr(0, ply.size() / 2), ""), 400,
               "refused_input", "request body");
  std::mt19937 rng(7);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  expect_error(cli->Post("/v1/identify", garbage, "application/octet-stream"), 400, "refused_input",
               "request body");
  expect_error(cli->Post("/v1/verify/a", garbage, "application/ply"), 400, "refused_input",
               "request body");
  // A header that claims 4e9 vertices: refused from the declared count (over --max-points)
  // before the body is decoded, never allocated.
  const std::string huge =
      "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n";
  const Clock::time_point t0 = Clock::now();
  expect_error(cli->Post("/v1/identify", huge, "text/plain"), 413, "too_large", "4000000000");
  EXPECT_LT(ms_since(t0), 1000.0);
  // Types: an unknown one, a form (curl's default), and one that disagrees with the bytes.
  expect_error(cli->Post("/v1/identify", ply, "image/png"), 415, "unsupported_media_type",
               "image/png");
  expect_error(cli->Post("/v1/identify", ply, "application/x-www-form-urlencoded"), 415,
               "unsupported_media_type", "with curl: -H 'Content-Type: application/ply'");
  expect_error(cli->Post("/v1/identify", "v 1 2 3\n", "application/x-www-form-urlencoded"), 415,
               "unsupported_media_type", "Content-Type");
  expect_error(cli->Post("/v1/identify", ply, "model/obj; charset=utf-8"), 400, "refused_input",
               "request body: ");
  expect_error(cli->Post("/v1/identify?format=stl", ply, ""), 400, "bad_request", "format=stl");
  const std::string obj = testing::obj_body(face(1, "frontal1"));
  expect_error(cli->Post("/v1/identify?format=ply", obj, ""), 400, "refused_input",
               "request body: line 1: not a PLY file");
  // The Content-Type wins over ?format=: the OFF reader refuses the OBJ text.
  expect_error(cli->Post("/v1/identify?format=obj", obj, "model/off"), 400, "refused_input",
               "request body: line 2: expected an OFF header");
  // The connection is still in step after all that.
  const httplib::Result health = cli->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST(ServiceScan, LimitsOnBodySizeAndPointsAnswer413) {
  ServiceSettings settings;
  settings.max_body_bytes = 64 * 1024;
  settings.max_points = 500;
  Served served(settings);
  auto cli = served.client();
  const std::string big(100 * 1024, 'x');
  expect_error(cli->Post("/v1/identify", big, "application/ply"), 413, "too_large", "65536");
  expect_error(cli->Put("/v1/subjects/a/templates", big, "application/ply"), 413, "too_large",
               "--max-body-mb");
  // Chunked (no Content-Length): cut off at the limit while reading, not buffered whole.
  const httplib::Result chunked = cli->Post(
      "/v1/identify",
      [&big](std::size_t offset, httplib::DataSink& sink) {
        if (offset < big.size()) {
          sink.write(big.data() + offset, std::min<std::size_t>(8192, big.size() - offset));
        } else {
          sink.done();
        }
        return true;
      },
      "application/ply");
  expect_error(chunked, 413, "too_large", "more than 65536");
  // A well-formed scan under the byte limit with more points than allowed.
  Scan many;
  for (int i = 0; i < 800; ++i) {
    many.points.emplace_back(static_cast<float>(i % 40), static_cast<float>(i / 40), 0.0f);
  }
  const std::string body = testing::ply_body(many);
  ASSERT_LT(body.size(), settings.max_body_bytes);
  expect_error(cli->Post("/v1/identify", body, "application/ply"), 413, "too_large", "800 points");
  const httplib::Result health = cli->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

// Face-sized scans with nothing like a nose: 422 no_landmarks for enroll, identify and verify
// (the engine's kNoLandmarks), and nothing is stored.
TEST(ServiceScan, ScanWithoutAFaceIsRefused) {
  Served served;
  auto cli = served.client();
  const std::string sphere = testing::ply_body(sphere_scan());
  const std::string plane = testing::ply_body(noisy_plane_scan());
  expect_error(cli->Put("/v1/subjects/ball/templates", sphere, "application/ply"), 422,
               "no_landmarks", "request body: no landmarks");
  expect_error(cli->Put("/v1/subjects/plane/templates", plane, "application/ply"), 422,
               "no_landmarks", "nothing stands out like a nose");
  expect_error(cli->Post("/v1/identify", sphere, "application/ply"), 422, "no_landmarks",
               "request body: no landmarks");
  Enrollment e;
  ASSERT_TRUE(served.engine().enroll(face(1, "frontal1"), "cara1", e).ok());
  expect_error(cli->Post("/v1/verify/cara1", plane, "application/ply"), 422, "no_landmarks",
               "request body: no landmarks");
  const httplib::Result health = cli->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(json_of(health)["templates"], 1);
  EXPECT_EQ(json_of(health)["subjects"], 1);
}

TEST(ServiceScan, BadIdsBadKUnknownSubjectsAndPaths) {
  Served served;
  auto cli = served.client();
  const std::string ply = testing::ply_body(face(1, "frontal1"));
  expect_error(cli->Put("/v1/subjects/bad%20id/templates", ply, "application/ply"), 400,
               "bad_request", "bad id");
  expect_error(cli->Put("/v1/subjects//templates", ply, "application/ply"), 400, "bad_request",
               "subject id ''");
  expect_error(
      cli->Put("/v1/subjects/" + std::string(129, 'a') + "/templates", ply, "application/ply"), 400,
      "bad_request", "1-128");
  expect_error(cli->Post("/v1/verify/no!pe", ply, "application/ply"), 400, "bad_request", "no!pe");
  expect_error(cli->Delete("/v1/subjects/%C3%A9"), 400, "bad_request", "subject id");
  for (const char* k : {"-1", "1001", "abc", "", "1e3", "00010"}) {
    expect_error(cli->Post(std::string("/v1/identify?k=") + k, ply, "application/ply"), 400,
                 "bad_request", "k=");
  }
  expect_error(cli->Delete("/v1/subjects/nobody"), 404, "not_found", "nobody");
  expect_error(cli->Post("/v1/verify/nobody", ply, "application/ply"), 404, "not_found", "nobody");
  expect_error(cli->Get("/v1/nothing"), 404, "not_found", "/v1/nothing");
  expect_error(cli->Post("/v2/identify", ply, "application/ply"), 404, "not_found");
  const httplib::Result wrong = cli->Get("/v1/identify");
  expect_error(wrong, 405, "method_not_allowed", "POST");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->get_header_value("Allow"), "POST");
  expect_error(cli->Post("/v1/subjects/a", ply, "application/ply"), 405, "method_not_allowed",
               "DELETE");
  // k=0 on an empty gallery: every subject of none.
  const httplib::Result empty = cli->Post("/v1/identify?k=0", ply, "application/ply");
  ASSERT_TRUE(empty);
  ASSERT_EQ(empty->status, 200) << empty->body;
  EXPECT_TRUE(json_of(empty)["candidates"].empty());
  EXPECT_EQ(json_of(empty)["templates"], 0);
}

}  // namespace
}  // namespace mpuface::service
