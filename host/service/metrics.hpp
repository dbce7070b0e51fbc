// A small thread-safe Prometheus registry for the service's /v1/metrics: counters, gauges and
// histograms with labels, rendered in the text exposition format 0.0.4. Families are declared
// once (name, type, help); samples are created on first use.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace mpuface::service {

// Label pairs in the order they are written, e.g. {{"endpoint", "identify"}, {"code", "200"}}.
using Labels = std::vector<std::pair<std::string, std::string>>;

enum class MetricType { kCounter, kGauge, kHistogram };

class Metrics {
 public:
  // Declares a family; `buckets` (upper bounds, ascending) only for histograms. Declaring a name
  // twice, or using an undeclared one, is a bug and throws Error(kInternal).
  void declare(const std::string& name, MetricType type, const std::string& help,
               std::vector<double> buckets = {});
  void increment(const std::string& name, const Labels& labels = {}, double by = 1);
  // Sets a gauge, or a counter mirrored from a count kept elsewhere (the engine's batches).
  void set(const std::string& name, const Labels& labels, double value);
  void observe(const std::string& name, const Labels& labels, double value);
  // The current value of a counter or gauge sample (0 when it was never touched).
  double value(const std::string& name, const Labels& labels = {}) const;
  // Every family in declaration order, samples sorted by their label text.
  std::string render() const;

 private:
  struct Sample {
    double value = 0;                 // counters and gauges
    std::vector<std::uint64_t> hits;  // histograms: observations per bucket (not cumulative)
    std::uint64_t count = 0;
    double sum = 0;
  };
  struct Family {
    MetricType type = MetricType::kCounter;
    std::string help;
    std::vector<double> buckets;
    std::map<std::string, Sample> samples;  // by rendered label text
  };
  Family& family(const std::string& name, MetricType expected);

  mutable std::mutex mutex_;
  std::vector<std::string> order_;
  std::map<std::string, Family> families_;
};

// `{a="x",b="y"}` with the label values escaped; empty for no labels.
std::string label_text(const Labels& labels);

}  // namespace mpuface::service
