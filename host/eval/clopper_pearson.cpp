// Two-sided exact binomial confidence interval (Clopper & Pearson 1934), as bob.measure
// reports for recognition rates: with 61 subjects a rank-1 rate is only known to some points.
#include <cmath>
#include <string>

#include "eval/metrics.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {

namespace {

// The regularized incomplete beta I_x(a, b) by its continued fraction, evaluated with the
// modified Lentz method (Numerical Recipes 3rd ed., Sect. 6.4, betacf/betai); the fraction
// converges fast for x < (a + 1) / (a + b + 2), otherwise use I_x(a, b) = 1 - I_{1-x}(b, a).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-16;
  double c = 1, d = 0, f = 0;
  // One Lentz step with partial numerator num; returns the factor it multiplied f by.
  auto step = [&](double num) {
    d = 1 + num * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + num / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    f *= c * d;
    return c * d;
  };
  d = 1 - (a + b) * x / (a + 1);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  f = d;
  for (int k = 1; k < 100000; ++k) {
    const double m = k, m2 = 2 * m;
    step(m * (b - m) * x / ((a + m2 - 1) * (a + m2)));
    const double last = step(-(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1)));
    if (std::abs(last - 1) < kEps) break;
  }
  return f;
}

double regularized_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_fraction(a, b, x) / a;
  return 1 - front * beta_fraction(b, a, 1 - x) / b;
}

// The x with I_x(a, b) = q, by bisection (I is increasing in x): 200 halvings reach the
// spacing of doubles near any root in (0, 1).
double inverse_beta(double q, double a, double b) {
  double lo = 0, hi = 1;
  for (int it = 0; it < 200; ++it) {
    const double mid = (lo + hi) / 2;
    if (mid <= lo || mid >= hi) break;
    (regularized_beta(a, b, mid) < q ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

}  // namespace

Interval clopper_pearson(std::size_t k, std::size_t n, double level) {
  if (!(level > 0 && level < 1)) {
    throw Error(ErrorKind::kUsage,
                "Clopper-Pearson: confidence level " + std::to_string(level) + " is not in (0, 1)");
  }
  if (k > n) {
    throw Error(ErrorKind::kUsage, "Clopper-Pearson: " + std::to_string(k) + " successes in " +
                                       std::to_string(n) + " trials");
  }
  if (n == 0) return {};
  // Exact binomial bounds (Clopper & Pearson 1934): lo = B^-1(alpha/2; k, n-k+1) and
  // hi = B^-1(1-alpha/2; k+1, n-k) = 1 - B^-1(alpha/2; n-k, k+1), so both solve a lower tail.
  const double tail = (1 - level) / 2, kd = static_cast<double>(k), nd = static_cast<double>(n);
  Interval ci;
  ci.lo = k == 0 ? 0.0 : inverse_beta(tail, kd, nd - kd + 1);
  ci.hi = k == n ? 1.0 : 1 - inverse_beta(tail, nd - kd, kd + 1);
  return ci;
}

}  // namespace mpuface::eval
