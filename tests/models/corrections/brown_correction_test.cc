// Brown radial + decentering G (brown_correction.h) against brown.json and
// central differences.

#include "models/corrections/brown_correction.h"

#include <cmath>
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

TEST(BrownCorrection, Description) {
  const auto G = MakeBrownCorrection();
  EXPECT_EQ(G->name(), "brown");
  ASSERT_EQ(G->num_params(), 7);
  const char* names[] = {"xp_H", "yp_H", "k1", "k2", "k3", "p1", "p2"};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(G->params_info()[i].name, names[i]);
  // The defaults are no distortion.
  const std::vector<double> p = G->DefaultParams();
  Eigen::Vector2d xpk;
  ASSERT_TRUE(G->Apply(p.data(), Eigen::Vector2d(12.5, -3.25), &xpk));
  EXPECT_EQ(xpk, Eigen::Vector2d(12.5, -3.25));
}

void CheckAgainstVectors(const ImageCorrection& G) {
  const Json file = testing::LoadVectors("brown.json");
  // The file's names for the distortion centre are xH yH; ours xp_H yp_H.
  // The order is the same, position by position.
  ASSERT_EQ(file["param_order"], Json({"xH", "yH", "k1", "k2", "k3", "p1", "p2"}));
  ASSERT_EQ(G.ParamIndex("xp_H"), 0);
  ASSERT_EQ(G.ParamIndex("yp_H"), 1);
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = JsonParams(file, c);
    const Eigen::Vector2d xp = JsonVector(c["point"]);
    CorrectionDerivatives d;
    ASSERT_TRUE(G.Evaluate(p.data(), xp, Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c["value"]);
    // README: value 1e-9 relative to |x'_k|, Jacobians 1e-7, Hessians 1e-6.
    EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 1e-9 * value.norm()));
    EXPECT_TRUE(MatrixNear(d.G_xp, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.G_xpxp, JsonHessian(c["hessian"]), 1e-6));
    const Eigen::MatrixXd J_p = JsonMatrix(c["jacobian_params"]);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.G_p), J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d.G_p), J_p, 1e-7));  // small columns too
    // kFirst may take another path (analytic first derivatives).
    CorrectionDerivatives d1;
    ASSERT_TRUE(G.Evaluate(p.data(), xp, Order::kFirst, &d1));
    EXPECT_TRUE(VectorNear(d1.xpk, value, 0.0, 1e-9 * value.norm()));
    EXPECT_TRUE(MatrixNear(d1.G_xp, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d1.G_p), J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d1.G_p), J_p, 1e-7));
    Eigen::Vector2d xpk;
    ASSERT_TRUE(G.Apply(p.data(), xp, &xpk));
    EXPECT_TRUE(VectorNear(xpk, value, 0.0, 1e-9 * value.norm()));
  }
}

TEST(BrownCorrection, ReferenceVectorsAnalytic) { CheckAgainstVectors(*MakeBrownCorrection()); }

TEST(BrownCorrection, ReferenceVectorsGenerated) {
  CheckAgainstVectors(GeneratedCorrection<BrownKernel>());
}

TEST(BrownCorrection, AnalyticMatchesGenerated) {
  // MakeBrownCorrection's first derivatives are analytic, its Hessian
  // generated; GeneratedCorrection<BrownKernel> is the Jet reference.
  const auto analytic = MakeBrownCorrection();
  const GeneratedCorrection<BrownKernel> generated;
  const Json file = testing::LoadVectors("brown.json");
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = JsonParams(file, c);
    const Eigen::Vector2d xp0 = JsonVector(c["point"]);
    const double s = std::max(1.0, 1.5 * xp0.cwiseAbs().maxCoeff());  // the format's scale
    std::vector<Eigen::Vector2d> points = {xp0};
    for (int n = 0; n < 10; ++n) points.push_back(Eigen::Vector2d(s * u(rng), s * u(rng)));
    for (const Eigen::Vector2d& xp : points) {
      for (Order order : {Order::kValue, Order::kFirst, Order::kSecond}) {
        CorrectionDerivatives a, g;
        ASSERT_TRUE(analytic->Evaluate(p.data(), xp, order, &a));
        ASSERT_TRUE(generated.Evaluate(p.data(), xp, order, &g));
        // The same polynomial in another order of operations: ulps of |x'_k|.
        EXPECT_TRUE(VectorNear(a.xpk, g.xpk, 0.0, 1e-14 * g.xpk.norm()));
        if (order == Order::kValue) continue;
        // Rounding, row-wise; ∂/∂x'_H = 1 − G_xp in the analytic form cancels
        // where the distortion is small, which the row scale (~1) absorbs.
        EXPECT_TRUE(MatrixNear(a.G_xp, g.G_xp, 1e-13));
        EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.G_p), Eigen::MatrixXd(g.G_p), 1e-13));
        if (order == Order::kSecond) {
          EXPECT_TRUE(HessianNear(a.G_xpxp, g.G_xpxp, 1e-13));
        }
      }
    }
  }
}

TEST(BrownCorrection, MatchesCentralDifferences) {
  const auto G = MakeBrownCorrection();
  const Json file = testing::LoadVectors("brown.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const Eigen::Vector2d xp = JsonVector(c["point"]);
    const std::vector<double> p = JsonParams(file, c);
    // A polynomial of degree 7 in x': a step of 1e-4 of the format s (|x'|
    // up to ~5000 px or ~25 mm) keeps truncation below 1e-8 relative. The
    // coefficients enter linearly: steps that move x'_k by ~1e-3·s
    // (k_n: 1e-3/s^(2n), p: 1e-3/s) keep cancellation small.
    const double s = std::max(1.0, 1.5 * xp.cwiseAbs().maxCoeff());
    testing::FiniteDifferenceSteps h;
    h.input = 1e-4 * s;
    h.params.resize(7);
    h.params << h.input, h.input, 1e-3 / (s * s), 1e-3 / std::pow(s, 4), 1e-3 / std::pow(s, 6),
        1e-3 / s, 1e-3 / s;
    testing::ExpectCorrectionMatchesCentralDifferences(*G, p, xp, h, {1e-6, 1e-5});
  }
}

}  // namespace
}  // namespace uniat::models
