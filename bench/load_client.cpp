// mpuface_load: a load client for `mpuface serve`, a separate process so that the
// figures include the HTTP stack and the client's costs are not charged to the server. For each
// connection count, that many threads, each with its own keep-alive connection, send the same
// request back to back for a duration (or N requests in all); every latency is recorded and
// reported as p50/p90/p99/max with requests/s, errors by status, the server's RSS around the run
// and, for identify, the means of the server's own figures (batch size, prepare/queue/match ms).
// Exits 1 when any request failed, so it can serve as a test.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string url = "http://127.0.0.1:8080";
  std::string endpoint = "identify";
  std::string scan;
  std::string subject = "load";
  int k = 10;
  std::vector<int> connections{1, 4, 16};
  double duration_s = 10;
  long requests = 0;  // > 0: exactly this many in all, instead of a duration
  int server_pid = 0;
  std::string token;
  double timeout_s = 120;
  bool json = false;
};

// What one run (one connection count) measured.
struct RunResult {
  int connections = 0;
  double wall_s = 0;
  std::vector<double> latencies_ms;    // successful and failed requests alike
  std::map<std::string, long> errors;  // "503", "connection: ..." -> count
  // identify: the server's own figures summed ("batch_probes", "prepare_ms", "match_ms", ...).
  std::map<std::string, double> server_sums;
  long server_seen = 0;
  long rss_before_kb = -1, rss_after_kb = -1;
};

// The request one endpoint sends; `slot` tells enroll threads apart (one subject each).
struct Request {
  std::string method, path, content_type;
};

Request request_for(const Options& o, const std::string& content_type, int slot) {
  if (o.endpoint == "identify") {
    return {"POST", "/v1/identify?k=" + std::to_string(o.k), content_type};
  }
  if (o.endpoint == "verify") return {"POST", "/v1/verify/" + o.subject, content_type};
  if (o.endpoint == "enroll") {
    return {"PUT", "/v1/subjects/" + o.subject + "-" + std::to_string(slot) + "/templates",
            content_type};
  }
  return {"GET", "/v1/health", ""};
}

// The Content-Type the service maps to the scan's format (http contract), by file extension.
std::string content_type_for(const std::string& path) {
  const std::string ext = path.substr(path.find_last_of('.') + 1);
  if (ext == "ply") return "application/ply";
  if (ext == "obj") return "model/obj";
  if (ext == "off") return "model/off";
  if (ext == "wrl") return "model/vrml";
  return "application/octet-stream";
}

long read_rss_kb(int pid) {
  if (pid <= 0) return -1;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// One request on `client`; returns "" when it succeeded (2xx), else the error label.
std::string send(httplib::Client& client, const Request& r, const std::string& body,
                 const httplib::Headers& headers, RunResult* result, std::mutex* mu) {
  httplib::Result res = r.method == "POST"  ? client.Post(r.path, headers, body, r.content_type)
                        : r.method == "PUT" ? client.Put(r.path, headers, body, r.content_type)
                                            : client.Get(r.path, headers);
  if (!res) return "connection: " + httplib::to_string(res.error());
  if (res->status < 200 || res->status >= 300) return std::to_string(res->status);
  if (result != nullptr && r.path.rfind("/v1/identify", 0) == 0) {
    // The batch each probe was matched in and where its time went (prepare, queue, match):
    // shows whether concurrent probes were batched and what batching can save.
    const auto doc = nlohmann::json::parse(res->body, nullptr, false);
    if (doc.is_object() && doc.contains("batch_probes") &&
        doc.value("ms", nlohmann::json()).is_object()) {
      const std::lock_guard<std::mutex> lock(*mu);
      result->server_sums["batch_probes"] += doc["batch_probes"].get<double>();
      for (const auto& [key, ms] : doc["ms"].items()) {
        if (ms.is_number()) result->server_sums[key + "_ms"] += ms.get<double>();
      }
      ++result->server_seen;
    }
  }
  return "";
}

httplib::Client make_client(const Options& o) {
  httplib::Client client(o.url);
  client.set_keep_alive(true);
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle holds the body for
  // the server's delayed ACK (~40 ms a request on loopback).
  client.set_tcp_nodelay(true);
  const auto timeout = static_cast<time_t>(o.timeout_s);
  client.set_connection_timeout(timeout);
  client.set_read_timeout(timeout);
  client.set_write_timeout(timeout);
  return client;
}

RunResult run(const Options& o, int connections, const std::string& body,
              const std::string& content_type, const httplib::Headers& headers) {
  RunResult result;
  result.connections = connections;
  result.rss_before_kb = read_rss_kb(o.server_pid);
  std::mutex mu;
  std::atomic<long> issued{0};
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(o.duration_s));
  std::vector<std::thread> threads;
  for (int t = 0; t < connections; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client client = make_client(o);
      const Request r = request_for(o, content_type, t);
      std::vector<double> mine;
      std::map<std::string, long> errors;
      while (o.requests > 0 ? issued.fetch_add(1) < o.requests : Clock::now() < deadline) {
        const Clock::time_point t0 = Clock::now();
        const std::string error = send(client, r, body, headers, &result, &mu);
        mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (!error.empty()) ++errors[error];
      }
      const std::lock_guard<std::mutex> lock(mu);
      result.latencies_ms.insert(result.latencies_ms.end(), mine.begin(), mine.end());
      for (const auto& [label, n] : errors) result.errors[label] += n;
    });
  }
  for (std::thread& t : threads) t.join();
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.rss_after_kb = read_rss_kb(o.server_pid);
  std::sort(result.latencies_ms.begin(), result.latencies_ms.end());
  return result;
}

// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * sorted.size()));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

long error_count(const RunResult& r) {
  long n = 0;
  for (const auto& [label, count] : r.errors) n += count;
  return n;
}

nlohmann::json to_json(const RunResult& r) {
  const auto& l = r.latencies_ms;
  nlohmann::json out = {{"connections", r.connections},
                        {"requests", l.size()},
                        {"errors", r.errors},
                        {"error_count", error_count(r)},
                        {"wall_s", r.wall_s},
                        {"requests_per_s", r.wall_s > 0 ? l.size() / r.wall_s : 0.0},
                        {"latency_ms",
                         {{"p50", percentile(l, 50)},
                          {"p90", percentile(l, 90)},
                          {"p99", percentile(l, 99)},
                          {"max", l.empty() ? 0.0 : l.back()}}}};
  for (const auto& [key, sum] : r.server_sums) out["server_mean"][key] = sum / r.server_seen;
  if (r.rss_before_kb >= 0) {
    out["server_rss_kb"] = {{"before", r.rss_before_kb}, {"after", r.rss_after_kb}};
  }
  return out;
}

// "12.3", or "-" when not measured (negative).
std::string cell(double value, const char* format = "%.1f") {
  if (value < 0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

void print_table(const Options& o, const std::vector<RunResult>& runs) {
  std::printf("%s %s%s\n", o.endpoint.c_str(), o.url.c_str(),
              o.scan.empty() ? "" : (" (" + o.scan + ")").c_str());
  std::printf("%5s %8s %6s %8s %8s %8s %8s %8s %6s %8s %8s %8s\n", "conns", "requests", "errors",
              "req/s", "p50 ms", "p90 ms", "p99 ms", "max ms", "batch", "match ms", "rss0 MB",
              "rss1 MB");
  for (const RunResult& r : runs) {
    const nlohmann::json j = to_json(r);
    const auto& lat = j["latency_ms"];
    const nlohmann::json server = j.value("server_mean", nlohmann::json::object());
    std::printf("%5d %8zu %6ld %8.2f %8.1f %8.1f %8.1f %8.1f %6s %8s %8s %8s\n", r.connections,
                r.latencies_ms.size(), error_count(r), j["requests_per_s"].get<double>(),
                lat["p50"].get<double>(), lat["p90"].get<double>(), lat["p99"].get<double>(),
                lat["max"].get<double>(), cell(server.value("batch_probes", -1.0), "%.2f").c_str(),
                cell(server.value("match_ms", -1.0)).c_str(),
                cell(r.rss_before_kb / 1024.0).c_str(), cell(r.rss_after_kb / 1024.0).c_str());
    for (const auto& [label, n] : r.errors) std::printf("      %ld x %s\n", n, label.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"mpuface_load: latency and throughput of `mpuface serve` by connection count"};
  app.add_option("--url", o.url, "Server base URL")->capture_default_str();
  app.add_option("--endpoint", o.endpoint, "Request to send")
      ->check(CLI::IsMember({"identify", "verify", "enroll", "health"}))
      ->capture_default_str();
  app.add_option("--scan", o.scan, "Scan file sent as the body (identify, verify, enroll)")
      ->check(CLI::ExistingFile);
  app.add_option("--subject", o.subject,
                 "verify: the claimed subject; enroll: the prefix of one subject per connection")
      ->capture_default_str();
  app.add_option("--k", o.k, "identify: candidates")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--connections", o.connections, "Connection counts, one run each")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024));
  app.add_option("--duration-s", o.duration_s, "Seconds a run")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  auto* requests =
      app.add_option("--requests", o.requests, "Requests a run in all (instead of a duration)")
          ->check(CLI::PositiveNumber);
  app.add_option("--server-pid", o.server_pid,
                 "Server process: its VmRSS before and after each run");
  app.add_option("--token", o.token, "Bearer token");
  app.add_option("--timeout-s", o.timeout_s, "Connect/read/write timeout a request")
      ->capture_default_str();
  app.add_flag("--json", o.json, "Print a JSON document instead of the table");
  CLI11_PARSE(app, argc, argv);
  if (requests->count() == 0) o.requests = 0;
  if (o.endpoint != "health" && o.scan.empty()) {
    std::fprintf(stderr, "mpuface_load: --endpoint %s needs --scan FILE\n", o.endpoint.c_str());
    return 2;
  }

  std::string body;
  if (!o.scan.empty()) {
    std::ifstream in(o.scan, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    body = bytes.str();
    if (!in || body.empty()) {
      std::fprintf(stderr, "mpuface_load: %s: cannot read the scan\n", o.scan.c_str());
      return 3;
    }
  }
  const std::string content_type = o.scan.empty() ? "" : content_type_for(o.scan);
  httplib::Headers headers;
  if (!o.token.empty()) headers.emplace("Authorization", "Bearer " + o.token);

  // Warm-up: one request before timing (first connection, kernels and caches on the server).
  {
    httplib::Client client = make_client(o);
    const std::string error =
        send(client, request_for(o, content_type, 0), body, headers, nullptr, nullptr);
    if (!error.empty()) {
      std::fprintf(stderr, "mpuface_load: the warm-up %s request failed: %s\n", o.endpoint.c_str(),
                   error.c_str());
      return 1;
    }
  }

  std::vector<RunResult> runs;
  for (int c : o.connections) runs.push_back(run(o, c, body, content_type, headers));

  long failed = 0;
  for (const RunResult& r : runs) failed += error_count(r);
  if (o.json) {
    nlohmann::json doc = {{"url", o.url},
                          {"endpoint", o.endpoint},
                          {"scan", o.scan},
                          {"runs", nlohmann::json::array()}};
    for (const RunResult& r : runs) doc["runs"].push_back(to_json(r));
    std::printf("%s\n", doc.dump(2).c_str());
  } else {
    print_table(o, runs);
  }
  if (failed > 0) std::fprintf(stderr, "mpuface_load: %ld requests failed\n", failed);
  return failed > 0 ? 1 : 0;
}
