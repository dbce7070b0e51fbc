// mpuface serve --gallery G.db [--listen 127.0.0.1:8080] [--token-file F] [limits] [engine]:
// the HTTP/JSON service (host/service/) over an Engine on the gallery, until SIGINT / SIGTERM.
#include <signal.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <spdlog/spdlog.h>

#include "bake/template.hpp"
#include "cli/commands.hpp"
#include "cli/serve_shards.hpp"
#include "mpuface/engine.hpp"
#include "mpuface/error.hpp"
#include "service/service.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

namespace {

struct ServeOptions {
  std::string gallery, shards, listen = "127.0.0.1:8080", token_file;
  bool create = false;  // --create: a missing gallery is created (else refused)
  // The defaults are EngineSettings' and ServiceSettings' own (one definition each).
  EngineSettings engine;
  service::ServiceSettings service;
  double max_body_mb = static_cast<double>(service::ServiceSettings{}.max_body_bytes) / (1 << 20);
  bool log_level_given = false;  // without --log-level a service logs at info (a line a request)
};

// "HOST:PORT" (the last colon splits, so "[::1]:80" keeps its brackets out of the host).
std::pair<std::string, int> parse_listen(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  const std::string port = colon == std::string::npos ? "" : text.substr(colon + 1);
  bool digits = !port.empty() && port.size() <= 5;
  for (const char c : port) digits = digits && c >= '0' && c <= '9';
  if (colon == 0 || !digits || std::stoi(port) > 65535) {
    throw Error(ErrorKind::kUsage, "--listen " + text + ": expected HOST:PORT (PORT 0..65535)");
  }
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return {host, std::stoi(port)};
}

// The token file: one token a line (blank lines and lines starting with # skipped), either the
// token alone (a write token; the first is named "default", later ones "tokenN") or
// "NAME read|write TOKEN". A file without a token is an error: a service that was meant to be
// protected must not start open. Like ssh with its keys, a file that group or others may read
// is refused.
std::vector<service::ServiceSettings::Token> read_tokens(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw Error(ErrorKind::kIo, path + ": cannot read the token file");
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw Error(ErrorKind::kUsage, path + ": the token file is readable by group or others (mode " +
                                       mode + "); chmod 600 it");
  }
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kIo, path + ": cannot read the token file");
  std::vector<service::ServiceSettings::Token> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.empty() || f.front().front() == '#') continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    service::ServiceSettings::Token t;
    if (f.size() == 1) {
      t = {out.empty() ? "default" : "token" + std::to_string(out.size() + 1), true, f[0]};
    } else if (f.size() == 3 && (f[1] == "read" || f[1] == "write")) {
      t = {f[0], f[1] == "write", f[2]};
    } else {
      throw Error(ErrorKind::kUsage, where + "expected TOKEN or 'NAME read|write TOKEN', got " +
                                         std::to_string(f.size()) + " fields");
    }
    for (const auto& o : out) {
      if (o.secret == t.secret) throw Error(ErrorKind::kUsage, where + "a token given twice");
      if (o.name == t.name)
        throw Error(ErrorKind::kUsage, where + "the name '" + t.name + "' twice");
    }
    out.push_back(std::move(t));
  }
  if (out.empty()) throw Error(ErrorKind::kUsage, path + ": the token file holds no token");
  return out;
}

int run_serve(const ServeOptions& o, const GlobalOptions& global) {
  if (o.gallery.empty() == o.shards.empty()) {
    throw Error(ErrorKind::kUsage, "serve: give the gallery either as --gallery or as --shards");
  }
  if (!o.log_level_given) spdlog::set_level(spdlog::level::info);
  // Every thread started from here on (engine, OpenCL, HTTP workers) inherits the blocked
  // signals, so SIGINT / SIGTERM reach only the sigwait() below: a graceful stop, not a kill.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  const auto [host, port] = parse_listen(o.listen);
  service::ServiceSettings ss = o.service;
  ss.max_body_bytes = static_cast<std::size_t>(o.max_body_mb * 1024 * 1024);
  ss.max_points = o.engine.max_points;  // one limit: the body's parse and the Engine's check
  if (!o.token_file.empty()) ss.tokens = read_tokens(o.token_file);
  const bool loopback =
      host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
  if (ss.tokens.empty() && !loopback) {
    spdlog::warn(
        "listening on {} without a token: anyone who reaches this address may enroll, delete "
        "and match (--token-file)",
        host);
  }

  if (!o.shards.empty()) {
    ServeShardsSettings sh;
    sh.shards = o.shards;
    sh.host = host;
    sh.port = port;
    sh.engine = o.engine;
    sh.engine.device = global.device;
    sh.service = ss;
    sh.stop_signals = stop_signals;
    return serve_shards(sh);
  }
  if (!o.create && !std::filesystem::exists(o.gallery)) {
    throw Error(ErrorKind::kIo, o.gallery +
                                    ": no such gallery (serve creates a new one only with "
                                    "--create)");
  }
  EngineSettings es = o.engine;
  es.device = global.device;
  es.create = o.create;
  std::unique_ptr<Engine> engine;
  const Status opened = Engine::open(o.gallery, es, engine);
  if (!opened.ok()) throw_status(opened);
  if (const std::size_t older = GalleryStore::open(o.gallery, false).older_templates()) {
    spdlog::warn(
        "{}: {} templates are in an older template format; they are converted (exactly) every "
        "time the gallery is loaded. `mpuface gallery upgrade --gallery {}` stores them in "
        "format {} once.",
        o.gallery, older, o.gallery, kTemplateFormatVersion);
  }

  service::Service service(*engine, ss);
  const int bound = service.start(host, port);
  const EngineStats stats = engine->stats();
  spdlog::info("serving {} ({} subjects, {} templates) with matcher {} on {}; auth {}", o.gallery,
               stats.subjects, stats.templates, stats.matcher, stats.device,
               ss.tokens.empty() ? "off" : std::to_string(ss.tokens.size()) + " tokens");
  const std::string url_host = host.find(':') == std::string::npos ? host : "[" + host + "]";
  std::printf(
      "mpuface serve: listening on %s://%s:%d (gallery %s: %zu subjects, %zu templates, "
      "matcher %s)\n",
      ss.tls_cert.empty() ? "http" : "https", url_host.c_str(), bound, o.gallery.c_str(),
      stats.subjects, stats.templates, stats.matcher.c_str());
  std::fflush(stdout);

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  spdlog::info("signal {}: stopping (requests in flight finish)", signal_number);
  service.stop();
  return 0;
}

}  // namespace

// Engine::open's Status as the CLI's error, so the exit status is that of its kind.
[[noreturn]] void throw_status(const Status& s) {
  switch (s.code) {
    case StatusCode::kRefusedInput:
    case StatusCode::kCorruptGallery:
      throw Error(ErrorKind::kParse, s.message);
    case StatusCode::kNoLandmarks:
      throw Error(ErrorKind::kNoFace, s.message);
    case StatusCode::kDeviceError:
      throw Error(ErrorKind::kOpenCl, s.message);
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
      throw Error(ErrorKind::kUsage, s.message);
    case StatusCode::kIoError:
      throw Error(ErrorKind::kIo, s.message);
    case StatusCode::kOk:
    case StatusCode::kInternal:
      break;
  }
  throw Error(ErrorKind::kInternal, s.message);
}

void add_serve_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "serve",
      "Serve the gallery over HTTP/JSON until SIGINT or SIGTERM.\n"
      "PUT /v1/subjects/{id}/templates (body: a scan) enrolls, DELETE /v1/subjects/{id} removes, "
      "POST /v1/identify?k=10 and POST /v1/verify/{id} (body: a scan) match, GET /v1/health, "
      "GET /v1/metrics (Prometheus). Scan bodies: PLY, OBJ, OFF or VRML, by Content-Type "
      "(application/ply, model/obj, model/off, model/vrml), else ?format=, else sniffed. Errors "
      "are JSON {\"error\": {\"status\", \"code\", \"message\"}}. Once listening it prints one "
      "line 'mpuface serve: listening on http://HOST:PORT (...)'.");
  auto o = std::make_shared<ServeOptions>();
  CLI::Option* gallery = cmd->add_option("--gallery", o->gallery, "Gallery database");
  CLI::Option* create =
      cmd->add_flag("--create", o->create, "Create the gallery when it does not exist");
  CLI::Option* shards = cmd->add_option(
      "--shards", o->shards,
      "Instead of --gallery: the folder of a split (`gallery shard --parts R`), served by "
      "`mpirun -np R mpuface serve --shards DIR`, one shard a rank: rank 0 speaks HTTP, an "
      "identify is matched on every shard, an enroll stored in its subject's shard");
  gallery->excludes(shards);
  create->excludes(shards);
  cmd->add_option("--listen", o->listen, "HOST:PORT to bind (PORT 0: a free port)")
      ->capture_default_str();
  cmd->add_option("--token-file", o->token_file,
                  "Require 'Authorization: Bearer <token>': one token a line, the token alone (may "
                  "enroll and delete) or 'NAME read|write TOKEN' (read: identify and verify "
                  "only); mode 600");
  cmd->add_option("--tls-cert", o->service.tls_cert, "HTTPS: the certificate chain (PEM)");
  cmd->add_option("--tls-key", o->service.tls_key, "HTTPS: the private key (PEM)");
  cmd->add_option("--max-body-mb", o->max_body_mb, "Largest request body (MiB; larger: 413)")
      ->check(CLI::Range(0.001, 4096.0))
      ->capture_default_str();
  cmd->add_option("--max-points", o->engine.max_points, "Most points in a scan (more: 413)")
      ->check(CLI::Range(1, 1'000'000'000))
      ->capture_default_str();
  cmd->add_option("--timeout-s", o->service.timeout_s,
                  "Writing one response may take this long (seconds; later the connection closes)")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--request-timeout-s", o->service.request_timeout_s,
                  "A request, headers and body, must be in within this of its first byte "
                  "(seconds; later: 408)")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--max-header-bytes", o->service.max_header_bytes,
                  "Largest request line and headers (bytes; larger: 431)")
      ->check(CLI::Range(1024, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--max-headers", o->service.max_headers, "Most header fields (more: 431)")
      ->check(CLI::Range(8, 10000))
      ->capture_default_str();
  cmd->add_option("--max-connections", o->service.max_connections,
                  "Connections open at once (more are closed as they are accepted)")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--drain-s", o->service.drain_s,
                  "On SIGTERM / SIGINT, connections still open after this are closed (seconds)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--max-concurrent", o->service.max_concurrent,
                  "Scan requests (enroll, identify, verify) handled at once; more get 503 with "
                  "Retry-After: 1")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--max-batch", o->engine.max_batch,
                  "Most identify probes matched in one batch (1: no batching)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--max-preparations", o->engine.max_preparations,
                  "Scans prepared at once (landmarks, templates); the rest wait (0: the "
                  "hardware threads; more adds memory and latency, not throughput)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_option("--batch-window-ms", o->engine.batch_window_ms,
                  "Wait this long after a batch's first probe for more (0: batch only what "
                  "queued while the previous batch ran)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  cmd->add_option("--matcher", o->engine.matcher,
                  "adaptive (OpenCL), adaptive-cpu, kdtree, embree-closest or embree-ray")
      ->capture_default_str();
  cmd->add_option("--rerank", o->engine.rerank,
                  "Templates matched in full after the sparse screening of every template (0: "
                  "all in full)")
      ->capture_default_str();
  CLI::Option* threshold =
      cmd->add_option("--threshold", o->engine.verify_threshold,
                      "verify and identify's decision: accept when the score reaches this (given, "
                      "it wins over the gallery's calibration; else the calibration, else this "
                      "default)")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
  CLI::Option* log_level = app.get_option("--log-level");
  cmd->callback([&global, &handler, o, log_level, threshold] {
    o->log_level_given = log_level->count() > 0;
    o->engine.use_calibration = threshold->count() == 0;
    handler = [&global, o] { return run_serve(*o, global); };
  });
}

}  // namespace mpuface::cli
