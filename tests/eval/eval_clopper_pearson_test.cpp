// The exact binomial (Clopper-Pearson) interval of the evaluation against closed forms (0 of n, n
// of n, 1 of 2) and R's binom.test, plus a normal-approximation sanity check at large n.
#include <cmath>

#include "eval/metrics.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

TEST(EvalMetrics, ClopperPearsonKnownValues) {
  // R: binom.test(55, 58)$conf.int = [0.8561954, 0.9892035].
  const Interval a = clopper_pearson(55, 58);
  EXPECT_NEAR(a.lo, 0.8561953727, 1e-9);
  EXPECT_NEAR(a.hi, 0.9892035219, 1e-9);
  // 0 of n: hi = 1 - (alpha/2)^(1/n), the textbook [0, 0.3085] for 0 of 10; n of n mirrors it.
  const Interval zero = clopper_pearson(0, 10);
  EXPECT_EQ(zero.lo, 0);
  EXPECT_NEAR(zero.hi, 1 - std::pow(0.025, 0.1), 1e-12);
  EXPECT_NEAR(zero.hi, 0.3085, 1e-4);
  const Interval all = clopper_pearson(10, 10);
  EXPECT_NEAR(all.lo, std::pow(0.025, 0.1), 1e-12);
  EXPECT_EQ(all.hi, 1);
  // 1 of 2: P(X >= 1) = 1 - (1 - p)^2 = 0.025 gives lo = 1 - sqrt(0.975); hi by symmetry.
  const Interval half = clopper_pearson(1, 2);
  EXPECT_NEAR(half.lo, 1 - std::sqrt(0.975), 1e-12);
  EXPECT_NEAR(half.hi, std::sqrt(0.975), 1e-12);
  // 5 of 10 at 99 %: symmetric, [0.1283106, 0.8716894].
  const Interval ninety_nine = clopper_pearson(5, 10, 0.99);
  EXPECT_NEAR(ninety_nine.lo, 0.1283105539, 1e-9);
  EXPECT_NEAR(ninety_nine.lo + ninety_nine.hi, 1, 1e-12);
  EXPECT_NEAR(clopper_pearson(300, 366).lo, 0.7763799018, 1e-9);
  // Large n: about the normal width 2 x 1.96 x sqrt(0.9 x 0.1 / 10000) = 0.01176.
  const Interval big = clopper_pearson(9000, 10000);
  EXPECT_LT(big.lo, 0.9);
  EXPECT_GT(big.hi, 0.9);
  EXPECT_NEAR(big.hi - big.lo, 0.01176, 0.0003);
}

TEST(EvalMetrics, ClopperPearsonEdgeCases) {
  // No trials: nothing is known, [0, 1].
  EXPECT_EQ(clopper_pearson(0, 0).lo, 0);
  EXPECT_EQ(clopper_pearson(0, 0).hi, 1);
  testing::expect_error([] { clopper_pearson(3, 2); }, ErrorKind::kUsage, "3 successes");
  testing::expect_error([] { clopper_pearson(1, 2, 1.0); }, ErrorKind::kUsage, "level");
}

}  // namespace
}  // namespace mpuface::eval
