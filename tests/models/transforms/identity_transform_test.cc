// Identity U (identity_transform.h): x = X̄.

#include "models/transforms/identity_transform.h"

#include <gtest/gtest.h>

#include "models/model_checks.h"

namespace uniat::models {
namespace {

TEST(IdentityTransform, Description) {
  const IdentityTransform U;
  EXPECT_EQ(U.name(), "identity");
  EXPECT_EQ(U.num_params(), 0);
  EXPECT_TRUE(U.is_affine());
  EXPECT_FALSE(U.uses_eye());
}

TEST(IdentityTransform, ValueAndDerivativesAreExact) {
  const IdentityTransform U;
  const Eigen::Vector3d X(402966.5, 5195586.25, -12.75);
  Eigen::Vector3d x;
  ASSERT_TRUE(U.Apply(nullptr, nullptr, X, &x));
  EXPECT_EQ(x, X);
  TransformDerivatives d;
  // Start from garbage: Evaluate must set every field of its order.
  d.U_X.setConstant(7.0);
  for (auto& h : d.U_XX) h.setConstant(7.0);
  d.U_eye.setConstant(7.0);
  ASSERT_TRUE(U.Evaluate(nullptr, nullptr, X, Order::kSecond, &d));
  EXPECT_EQ(d.x, X);
  EXPECT_EQ(d.U_X, Eigen::Matrix3d::Identity());
  for (const auto& h : d.U_XX) EXPECT_TRUE(h.isZero(0.0));
  EXPECT_TRUE(d.U_eye.isZero(0.0));
  EXPECT_EQ(d.U_p.cols(), 0);
  EXPECT_EQ(d.U_p.rows(), 3);
}

TEST(IdentityTransform, SharedChecks) {
  testing::FiniteDifferenceSteps h;
  h.input = 0.5;  // linear: any step; differences are exact up to rounding
  testing::ExpectTransformMatchesCentralDifferences(IdentityTransform(), {},
                                                    Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d(100.0, -250.0, 30.0), h,
                                                    {1e-12, 1e-12});
}

}  // namespace
}  // namespace uniat::models
