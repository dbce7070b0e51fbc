// The service's Prometheus registry (host/service/metrics.hpp) on its own: the text exposition
// format 0.0.4 for counters, gauges and histograms, label escaping and misuse.
#include <gtest/gtest.h>

#include "mpuface/error.hpp"
#include "service/metrics.hpp"

namespace mpuface::service {
namespace {

TEST(ServiceMetrics, RendersCountersGaugesAndCumulativeHistograms) {
  Metrics m;
  m.declare("t_requests_total", MetricType::kCounter, "Requests.");
  m.declare("t_seconds", MetricType::kHistogram, "Durations.", {0.1, 1});
  m.declare("t_info", MetricType::kGauge, "Info.");
  m.increment("t_requests_total", {{"endpoint", "identify"}, {"code", "200"}});
  m.increment("t_requests_total", {{"endpoint", "identify"}, {"code", "200"}});
  m.increment("t_requests_total", {{"endpoint", "enroll"}, {"code", "413"}});
  m.observe("t_seconds", {{"endpoint", "identify"}}, 0.05);
  m.observe("t_seconds", {{"endpoint", "identify"}}, 0.1);  // le is inclusive
  m.observe("t_seconds", {{"endpoint", "identify"}}, 0.5);
  m.observe("t_seconds", {{"endpoint", "identify"}}, 7);
  m.set("t_info", {{"device", "a \"b\" c\\d\ne"}}, 1);
  EXPECT_EQ(m.value("t_requests_total", {{"endpoint", "identify"}, {"code", "200"}}), 2);
  EXPECT_EQ(m.value("t_requests_total", {{"endpoint", "verify"}, {"code", "200"}}), 0);
  EXPECT_EQ(m.render(),
            "# HELP t_requests_total Requests.\n"
            "# TYPE t_requests_total counter\n"
            "t_requests_total{endpoint=\"enroll\",code=\"413\"} 1\n"
            "t_requests_total{endpoint=\"identify\",code=\"200\"} 2\n"
            "# HELP t_seconds Durations.\n"
            "# TYPE t_seconds histogram\n"
            "t_seconds_bucket{endpoint=\"identify\",le=\"0.1\"} 2\n"
            "t_seconds_bucket{endpoint=\"identify\",le=\"1\"} 3\n"
            "t_seconds_bucket{endpoint=\"identify\",le=\"+Inf\"} 4\n"
            "t_seconds_sum{endpoint=\"identify\"} 7.65\n"
            "t_seconds_count{endpoint=\"identify\"} 4\n"
            "# HELP t_info Info.\n"
            "# TYPE t_info gauge\n"
            "t_info{device=\"a \\\"b\\\" c\\\\d\\ne\"} 1\n");
}

TEST(ServiceMetrics, MisuseIsAnInternalError) {
  Metrics m;
  m.declare("t_total", MetricType::kCounter, "T.");
  EXPECT_THROW(m.declare("t_total", MetricType::kGauge, "Again."), Error);
  EXPECT_THROW(m.increment("t_unknown"), Error);
  EXPECT_THROW(m.observe("t_total", {}, 1), Error);
  EXPECT_THROW(m.declare("t_h", MetricType::kHistogram, "No buckets."), Error);
  EXPECT_THROW(m.declare("t_g", MetricType::kGauge, "Buckets.", {1}), Error);
  EXPECT_THROW(m.declare("t_h2", MetricType::kHistogram, "Unsorted.", {2, 1}), Error);
}

}  // namespace
}  // namespace mpuface::service
