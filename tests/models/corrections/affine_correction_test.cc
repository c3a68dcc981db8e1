// Affine G (affine_correction.h): the analytic AffineCorrection against
// affine.json, against a generated version of its own kernel (tight) and
// against central differences (loose).

#include "models/corrections/affine_correction.h"

#include <random>

#include <gtest/gtest.h>

#include "models/generated_model.h"
#include "models/model_checks.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonParams;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;

// AffineCorrection::Kernel as a generated correction: the Jet reference.
struct AffineKernel {
  static constexpr const char* kName = "affine-generated";
  static constexpr const char* kDescription = "AffineCorrection::Kernel with Jet derivatives";
  static constexpr int kNumParams = 6;
  static std::vector<ParamInfo> Params() { return AffineCorrection().params_info(); }
  template <typename T>
  static bool Apply(const T* p, const T* xp, T* xpk) {
    return AffineCorrection::Kernel(p, xp, xpk);
  }
};
using GeneratedAffine = GeneratedCorrection<AffineKernel>;

TEST(AffineCorrection, Description) {
  const AffineCorrection G;
  EXPECT_EQ(G.name(), "affine");
  ASSERT_EQ(G.num_params(), 6);
  const char* names[] = {"a0", "a1", "a2", "b0", "b1", "b2"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(G.params_info()[i].name, names[i]);
  // The defaults are the identity.
  const std::vector<double> p = G.DefaultParams();
  Eigen::Vector2d xpk;
  ASSERT_TRUE(G.Apply(p.data(), Eigen::Vector2d(12.5, -3.25), &xpk));
  EXPECT_EQ(xpk, Eigen::Vector2d(12.5, -3.25));
}

void CheckAgainstVectors(const ImageCorrection& G) {
  const Json file = testing::LoadVectors("affine.json");
  ASSERT_EQ(file["param_order"], Json({"a0", "a1", "a2", "b0", "b1", "b2"}));
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = JsonParams(file, c);
    const Eigen::Vector2d xp = JsonVector(c["point"]);
    CorrectionDerivatives d;
    ASSERT_TRUE(G.Evaluate(p.data(), xp, Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c["value"]);
    // README: value 1e-9 relative to |x'_k|, Jacobians 1e-7 row-wise; the
    // Hessian is exactly zero in the file and must be here.
    EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 1e-9 * value.norm()));
    EXPECT_TRUE(MatrixNear(d.G_xp, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.G_xpxp, JsonHessian(c["hessian"]), 1e-6, 0.0));
    const Eigen::MatrixXd J_p = JsonMatrix(c["jacobian_params"]);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.G_p), J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d.G_p), J_p, 1e-7));  // small columns too
    Eigen::Vector2d xpk;
    ASSERT_TRUE(G.Apply(p.data(), xp, &xpk));
    EXPECT_TRUE(VectorNear(xpk, value, 0.0, 1e-9 * value.norm()));
  }
}

TEST(AffineCorrection, ReferenceVectorsAnalytic) { CheckAgainstVectors(AffineCorrection()); }

TEST(AffineCorrection, ReferenceVectorsGenerated) { CheckAgainstVectors(GeneratedAffine()); }

TEST(AffineCorrection, AnalyticMatchesGenerated) {
  const Json file = testing::LoadVectors("affine.json");
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-120.0, 120.0);
  for (const Json& c : file["cases"]) {
    const std::vector<double> p = JsonParams(file, c);
    for (int n = 0; n < 10; ++n) {
      const Eigen::Vector2d xp(u(rng), u(rng));
      CorrectionDerivatives a, g;
      ASSERT_TRUE(AffineCorrection().Evaluate(p.data(), xp, Order::kSecond, &a));
      ASSERT_TRUE(GeneratedAffine().Evaluate(p.data(), xp, Order::kSecond, &g));
      // Both compute the same products and sums: identical or an ulp apart.
      EXPECT_TRUE(VectorNear(a.xpk, g.xpk, 1e-15, 0.0));
      EXPECT_TRUE(MatrixNear(a.G_xp, g.G_xp, 0.0, 0.0));
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.G_p), Eigen::MatrixXd(g.G_p), 0.0, 0.0));
      EXPECT_TRUE(HessianNear(a.G_xpxp, g.G_xpxp, 0.0, 0.0));
    }
  }
}

TEST(AffineCorrection, ValueOrderFillsTheValue) {
  const std::vector<double> p = {1.0, 2.0, 0.5, -3.0, 0.25, -2.0};
  CorrectionDerivatives d;
  ASSERT_TRUE(AffineCorrection().Evaluate(p.data(), Eigen::Vector2d(4.0, 8.0), Order::kValue, &d));
  EXPECT_EQ(d.xpk, Eigen::Vector2d(1.0 + 8.0 + 4.0, -3.0 + 1.0 - 16.0));
}

TEST(AffineCorrection, MatchesCentralDifferences) {
  const Json file = testing::LoadVectors("affine.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    // Bilinear in (x', params): central differences are exact but for
    // rounding (~1e-13 relative with unit steps).
    testing::FiniteDifferenceSteps h;
    h.input = 1.0;
    h.params = Eigen::VectorXd::Constant(6, 1e-2);
    testing::ExpectCorrectionMatchesCentralDifferences(AffineCorrection(), JsonParams(file, c),
                                                       JsonVector(c["point"]), h, {1e-9, 1e-9});
    testing::ExpectCorrectionMatchesCentralDifferences(GeneratedAffine(), JsonParams(file, c),
                                                       JsonVector(c["point"]), h, {1e-9, 1e-9});
  }
}

}  // namespace
}  // namespace uniat::models
