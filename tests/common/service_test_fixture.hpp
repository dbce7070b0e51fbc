// What the service tests share: an Engine on a temporary gallery with a Service on 127.0.0.1
// (port 0), a keep-alive client for it, built-in face scans (cached per process) and their bodies
// in every format the service reads.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "mpuface/engine.hpp"
#include "mpuface/scan_io.hpp"
#include "service/service.hpp"
#include "synth/capture.hpp"

// After Eigen (mpuface headers above): httplib's <resolv.h> defines `_res`, a name Eigen uses.
#include <httplib.h>
#include <nlohmann/json.hpp>

namespace mpuface::service::testing {

// A built-in face: subject N of the gavabdb preset (seed 3) in a GavabDB category.
inline const Scan& face(int subject, const std::string& category) {
  static std::mutex mutex;
  static std::map<std::pair<int, std::string>, Scan> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(subject, category);
  auto it = cache.find(key);
  if (it == cache.end()) {
    static const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    Scan scan =
        synth::capture_scan(model, synth::make_preset("gavabdb"), 3, subject, category).scan;
    it = cache.emplace(key, std::move(scan)).first;
  }
  return it->second;
}

inline std::string ply_body(const Scan& s) {
  return format_scan(s, ScanFormat::kPly);
}
inline std::string wrl_body(const Scan& s) {
  return format_scan(s, ScanFormat::kVrml);
}

// OBJ and OFF have no writer in mpuface; these are the plain forms of both.
inline std::string obj_body(const Scan& s) {
  std::string out = "# mpuface service test\n";
  char line[128];
  for (const Eigen::Vector3f& p : s.points) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out += line;
  }
  for (const Triangle& t : s.triangles) {
    std::snprintf(line, sizeof line, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
    out += line;
  }
  return out;
}

inline std::string off_body(const Scan& s) {
  std::string out =
      "OFF\n" + std::to_string(s.points.size()) + " " + std::to_string(s.triangles.size()) + " 0\n";
  char line[128];
  for (const Eigen::Vector3f& p : s.points) {
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out += line;
  }
  for (const Triangle& t : s.triangles) {
    std::snprintf(line, sizeof line, "3 %u %u %u\n", t[0], t[1], t[2]);
    out += line;
  }
  return out;
}

// An Engine on a fresh gallery under the test temp dir and a Service on 127.0.0.1:<free port>.
class Served {
 public:
  explicit Served(ServiceSettings settings = {}, EngineSettings engine_settings = {}) {
    static std::atomic<int> counter{0};
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("mpuface_service_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const Status st = Engine::open((dir_ / "gallery.db").string(), engine_settings, engine_);
    if (!st.ok()) throw std::runtime_error("Engine::open: " + st.message);
    service_ = std::make_unique<Service>(*engine_, std::move(settings));
    port_ = service_->start("127.0.0.1", 0);
  }
  ~Served() {
    service_.reset();
    engine_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  Served(const Served&) = delete;
  Served& operator=(const Served&) = delete;

  Engine& engine() { return *engine_; }
  Service& service() { return *service_; }
  const Service& service() const { return *service_; }
  int port() const { return port_; }
  std::string gallery_path() const { return (dir_ / "gallery.db").string(); }
  // A keep-alive client: its requests run one after another on one server worker, so a
  // request's metrics are recorded before the next one on the same client is answered.
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_keep_alive(true);
    c->set_read_timeout(60, 0);
    c->set_write_timeout(60, 0);
    return c;
  }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<Service> service_;
  int port_ = 0;
};

// The body as JSON (a failed test, not an exception, when it is not JSON).
inline nlohmann::json json_of(const httplib::Result& r) {
  if (!r) {
    ADD_FAILURE() << "no response: " << httplib::to_string(r.error());
    return nlohmann::json();
  }
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << r->body;
  const nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r->body;
  return j;
}

// Expects the service's JSON error with this status and code and a message containing
// `fragment`; returns the message.
inline std::string expect_error(const httplib::Result& r, int status, const std::string& code,
                                const std::string& fragment = "") {
  if (!r) {
    ADD_FAILURE() << "no response: " << httplib::to_string(r.error());
    return "";
  }
  EXPECT_EQ(r->status, status) << r->body;
  const nlohmann::json j = json_of(r);
  if (!j.contains("error")) {
    ADD_FAILURE() << "no error object: " << r->body;
    return "";
  }
  EXPECT_EQ(j["error"].value("status", 0), status) << r->body;
  EXPECT_EQ(j["error"].value("code", ""), code) << r->body;
  const std::string message = j["error"].value("message", "");
  EXPECT_NE(message.find(fragment), std::string::npos)
      << "message '" << message << "' lacks '" << fragment << "'";
  return message;
}

}  // namespace mpuface::service::testing
