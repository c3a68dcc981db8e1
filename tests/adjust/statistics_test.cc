// Against published tables (values to the digits printed there) and the
// functions' own inverses.

#include "adjust/statistics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace uniat::adjust {
namespace {

TEST(Statistics, NormalQuantileMatchesTheTable) {
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(NormalQuantile(0.9995), 3.290526731491926, 1e-13);  // Baarda's α0 = 0.1 %
  EXPECT_NEAR(NormalQuantile(0.8), 0.841621233572914, 1e-14);
  EXPECT_NEAR(NormalQuantile(1e-10), -6.361340902404056, 1e-12);
  EXPECT_TRUE(std::isnan(NormalQuantile(0.0)));
  EXPECT_TRUE(std::isnan(NormalQuantile(1.0)));
}

TEST(Statistics, BaardasNoncentrality) {
  EXPECT_NEAR(NoncentralityForPower(0.001, 0.80), 4.132147965064840, 1e-12);
}

TEST(Statistics, ChiSquareMatchesTheTableAndItsInverse) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 10), 18.30703805327515, 1e-10);
  EXPECT_NEAR(ChiSquareQuantile(0.05, 10), 3.940299136119260, 1e-10);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 1), 5.023886187314888, 1e-10);
  EXPECT_NEAR(ChiSquareCdf(2.0, 2), 1.0 - std::exp(-1.0), 1e-14);  // f = 2: 1 − e^(−x/2)
  for (double dof : {1.0, 3.0, 50.0, 1e4, 1e6}) {
    for (double p : {0.001, 0.05, 0.5, 0.95, 0.999}) {
      const double x = ChiSquareQuantile(p, dof);
      // lgamma(f/2) ~ f ln f rounds to ~1e-16 of itself: ~1e-9 at f = 1e6.
      EXPECT_NEAR(ChiSquareCdf(x, dof), p, dof > 1e3 ? 1e-8 : 1e-11) << dof << " " << p;
    }
  }
}

}  // namespace
}  // namespace uniat::adjust
