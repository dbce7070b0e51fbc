#include "service/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mpuface/error.hpp"

namespace mpuface::service {

namespace {

// Prometheus numbers: integers without a fraction (counts read better), others with %.9g.
std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.9g", v);
  }
  return buf;
}

// The exposition format escapes backslash, double quote and line feed in label values.
std::string escape(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

const char* type_name(MetricType type) {
  switch (type) {
    case MetricType::kCounter:
      return "counter";
    case MetricType::kGauge:
      return "gauge";
    case MetricType::kHistogram:
      return "histogram";
  }
  return "untyped";
}

// `{a="x",le="0.5"}`: a sample's labels with one more pair appended.
std::string with_label(const std::string& labels, const std::string& key,
                       const std::string& value) {
  const std::string pair = key + "=\"" + value + "\"";
  if (labels.empty()) return "{" + pair + "}";
  return labels.substr(0, labels.size() - 1) + "," + pair + "}";
}

}  // namespace

std::string label_text(const Labels& labels) {
  if (labels.empty()) return "";
  std::string out = "{";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i > 0) out += ",";
    out += labels[i].first + "=\"" + escape(labels[i].second) + "\"";
  }
  return out + "}";
}

void Metrics::declare(const std::string& name, MetricType type, const std::string& help,
                      std::vector<double> buckets) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (families_.count(name) != 0) {
    throw Error(ErrorKind::kInternal, "metric " + name + " declared twice");
  }
  if (!std::is_sorted(buckets.begin(), buckets.end()) ||
      (type == MetricType::kHistogram) == buckets.empty()) {
    throw Error(ErrorKind::kInternal, "metric " + name + ": buckets are for histograms, ascending");
  }
  Family& f = families_[name];
  f.type = type;
  f.help = help;
  f.buckets = std::move(buckets);
  order_.push_back(name);
}

Metrics::Family& Metrics::family(const std::string& name, MetricType expected) {
  const auto it = families_.find(name);
  if (it == families_.end()) throw Error(ErrorKind::kInternal, "undeclared metric " + name);
  const bool value_kind = expected != MetricType::kHistogram;
  if (value_kind != (it->second.type != MetricType::kHistogram)) {
    throw Error(ErrorKind::kInternal, "metric " + name + " used as the wrong type");
  }
  return it->second;
}

void Metrics::increment(const std::string& name, const Labels& labels, double by) {
  const std::lock_guard<std::mutex> lock(mutex_);
  family(name, MetricType::kCounter).samples[label_text(labels)].value += by;
}

void Metrics::set(const std::string& name, const Labels& labels, double value) {
  const std::lock_guard<std::mutex> lock(mutex_);
  family(name, MetricType::kGauge).samples[label_text(labels)].value = value;
}

void Metrics::observe(const std::string& name, const Labels& labels, double value) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Family& f = family(name, MetricType::kHistogram);
  Sample& s = f.samples[label_text(labels)];
  if (s.hits.empty()) s.hits.assign(f.buckets.size() + 1, 0);  // the last one is +Inf
  const auto bucket = std::lower_bound(f.buckets.begin(), f.buckets.end(), value);
  ++s.hits[static_cast<std::size_t>(bucket - f.buckets.begin())];
  ++s.count;
  s.sum += value;
}

double Metrics::value(const std::string& name, const Labels& labels) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = families_.find(name);
  if (it == families_.end()) return 0;
  const auto sample = it->second.samples.find(label_text(labels));
  return sample == it->second.samples.end() ? 0 : sample->second.value;
}

std::string Metrics::render() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::string out;
  for (const std::string& name : order_) {
    const Family& f = families_.at(name);
    out += "# HELP " + name + " " + f.help + "\n";
    out += "# TYPE " + name + " " + type_name(f.type) + "\n";
    for (const auto& [labels, s] : f.samples) {
      if (f.type != MetricType::kHistogram) {
        out += name + labels + " " + number(s.value) + "\n";
        continue;
      }
      std::uint64_t cumulative = 0;
      for (std::size_t b = 0; b <= f.buckets.size(); ++b) {
        cumulative += s.hits[b];
        const double le = b < f.buckets.size() ? f.buckets[b] : HUGE_VAL;
        out += name + "_bucket" + with_label(labels, "le", number(le)) + " " +
               std::to_string(cumulative) + "\n";
      }
      out += name + "_sum" + labels + " " + number(s.sum) + "\n";
      out += name + "_count" + labels + " " + std::to_string(s.count) + "\n";
    }
  }
  return out;
}

}  // namespace mpuface::service
