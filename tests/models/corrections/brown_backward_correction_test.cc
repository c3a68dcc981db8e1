// Backward Brown G (brown_backward_correction.h): its definition (DBAT's
// camera models 2 and 3: the affinity before the distortion, the
// distortion at the observed point), its inverse by Newton (round trips to
// 1e-10 camera units), its analytic derivatives against the generated
// (Jet) ones, and both directions against central differences.

#include "models/corrections/brown_backward_correction.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "models/corrections/observation_correction.h"
#include "models/model_checks.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::MatrixNear;
using testing::VectorNear;

// A 24 × 16 mm frame (half-diagonal ~14.4 mm) with a strong wide-angle
// distortion: |Δ| up to ~0.5 mm at the corners (DBAT camcal: 0.37 mm).
std::vector<double> MmParams() {
  return {0.12, -0.08, 1.6e-4, -2.0e-7, 1.0e-10, 6.0e-6, -4.0e-6, 3.9e-4, 2.0e-4};
}
// The same in px (5 µm pixels: 4800 × 3200 px): coefficients scaled.
std::vector<double> PxParams() {
  const double s = 0.005;  // mm per px
  const std::vector<double> mm = MmParams();
  return {mm[0] / s,  mm[1] / s,  mm[2] * s * s, mm[3] * std::pow(s, 4), mm[4] * std::pow(s, 6),
          mm[5] * s,  mm[6] * s,  mm[7],         mm[8]};
}

std::vector<Eigen::Vector2d> FormatPoints(double half_width, double half_height, int n,
                                          unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-half_width, half_width), uy(-half_height, half_height);
  std::vector<Eigen::Vector2d> points = {{half_width, half_height}, {-half_width, half_height},
                                         {0.0, 0.0}};
  for (int i = 0; i < n; ++i) points.push_back({ux(rng), uy(rng)});
  return points;
}

TEST(BrownBackwardCorrection, Description) {
  const auto G = MakeBrownBackwardCorrection();
  EXPECT_EQ(G->name(), "brown-backward");
  EXPECT_TRUE(G->corrects_observation());
  ASSERT_EQ(G->num_params(), 9);
  const char* names[] = {"xp_H", "yp_H", "k1", "k2", "k3", "p1", "p2", "aspect", "skew"};
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(G->params_info()[i].name, names[i]);
    EXPECT_EQ(G->params_info()[i].default_value, 0.0);
    EXPECT_FALSE(G->params_info()[i].adjustable);  // all fixed unless the project frees them
  }
  const std::vector<double> p = G->DefaultParams();
  Eigen::Vector2d xpk;
  ASSERT_TRUE(G->Apply(p.data(), Eigen::Vector2d(12.5, -3.25), &xpk));
  EXPECT_EQ(xpk, Eigen::Vector2d(12.5, -3.25));
}

// The definition, term by term, written out independently of the kernel:
// DBAT's model 3 corrects an observation u (from the principal point) as
// a = [1 + as, sk; 0, 1]·u, then a + radial(a) + tangential(a).
TEST(BrownBackwardCorrection, IsDbatsModelThreeDefinition) {
  const auto G = MakeBrownBackwardCorrection();
  const std::vector<double> p = MmParams();
  const Eigen::Vector2d H(p[0], p[1]);
  for (const Eigen::Vector2d& xk : FormatPoints(12.0, 8.0, 20, 3)) {
    const Eigen::Vector2d u = xk - H;
    Eigen::Matrix2d A;
    A << 1.0 + p[7], p[8], 0.0, 1.0;
    const Eigen::Vector2d a = A * u;
    const double r2 = a.squaredNorm();
    const Eigen::Vector2d radial = a * (p[2] * r2 + p[3] * r2 * r2 + p[4] * r2 * r2 * r2);
    const Eigen::Vector2d P(p[5], p[6]);
    const Eigen::Vector2d tangential = P * r2 + 2.0 * P.dot(a) * a;  // r²·P + 2(P·a)·a
    const Eigen::Vector2d expected = H + a + radial + tangential;
    CorrectionDerivatives d;
    ASSERT_TRUE(G->EvaluateObservation(p.data(), xk, Order::kValue, &d));
    EXPECT_TRUE(VectorNear(d.xpk, expected, 0.0, 1e-14 * expected.norm()));
  }
}

// Observed -> corrected -> observed and ideal -> observed -> ideal, over the
// whole format and beyond its corners, in mm and in px: 1e-10 camera units.
TEST(BrownBackwardCorrection, RoundTripWithInverse) {
  const auto G = MakeBrownBackwardCorrection();
  struct Case {
    std::vector<double> p;
    double half_width, half_height;
  };
  for (const Case& c : {Case{MmParams(), 13.0, 9.0}, Case{PxParams(), 2600.0, 1800.0}}) {
    for (const Eigen::Vector2d& x : FormatPoints(c.half_width, c.half_height, 200, 11)) {
      CorrectionDerivatives b;
      ASSERT_TRUE(G->EvaluateObservation(c.p.data(), x, Order::kValue, &b));
      Eigen::Vector2d back;
      ASSERT_TRUE(G->Apply(c.p.data(), b.xpk, &back)) << "at " << x.transpose();
      EXPECT_LE((back - x).norm(), 1e-10) << "observed " << x.transpose();
      // x as an ideal point: its observation, corrected again.
      Eigen::Vector2d observed;
      ASSERT_TRUE(G->Apply(c.p.data(), x, &observed));
      ASSERT_TRUE(G->EvaluateObservation(c.p.data(), observed, Order::kValue, &b));
      EXPECT_LE((b.xpk - x).norm(), ObservationCorrection::kInverseTolerance)
          << "ideal " << x.transpose();
    }
  }
}

TEST(BrownBackwardCorrection, InverseFailsWhereTheDistortionFolds) {
  // k1 < 0 strong enough that B folds inside the point's radius.
  const auto G = MakeBrownBackwardCorrection();
  std::vector<double> p(9, 0.0);
  p[2] = -1e-2;  // r(1 + k1 r²) turns back at r = 1/sqrt(3|k1|) ≈ 5.8
  Eigen::Vector2d xpk;
  EXPECT_FALSE(G->Apply(p.data(), Eigen::Vector2d(8.0, 0.0), &xpk));
}

TEST(BrownBackwardCorrection, AnalyticMatchesGenerated) {
  const auto analytic = MakeBrownBackwardCorrection();
  const auto generated = MakeGeneratedBrownBackwardCorrection();
  for (const auto& p : {MmParams(), PxParams()}) {
    const double s = p == MmParams() ? 13.0 : 2600.0;
    for (const Eigen::Vector2d& x : FormatPoints(s, 0.7 * s, 30, 5)) {
      for (Order order : {Order::kValue, Order::kFirst}) {
        CorrectionDerivatives a, g;
        ASSERT_TRUE(analytic->EvaluateObservation(p.data(), x, order, &a));
        ASSERT_TRUE(generated->EvaluateObservation(p.data(), x, order, &g));
        // The same polynomial, another order of operations: rounding.
        EXPECT_TRUE(VectorNear(a.xpk, g.xpk, 0.0, 1e-14 * g.xpk.norm()));
        if (order == Order::kValue) continue;
        EXPECT_TRUE(MatrixNear(a.G_xp, g.G_xp, 1e-13));
        EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.G_p), Eigen::MatrixXd(g.G_p), 1e-13));
        EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(a.G_p), Eigen::MatrixXd(g.G_p), 1e-12));
      }
      // The inverse's derivatives, from either.
      CorrectionDerivatives ia, ig;
      ASSERT_TRUE(analytic->Evaluate(p.data(), x, Order::kSecond, &ia));
      ASSERT_TRUE(generated->Evaluate(p.data(), x, Order::kSecond, &ig));
      EXPECT_TRUE(MatrixNear(ia.G_xp, ig.G_xp, 1e-12));
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(ia.G_p), Eigen::MatrixXd(ig.G_p), 1e-12));
      EXPECT_TRUE(HessianNear(ia.G_xpxp, ig.G_xpxp, 1e-12));
    }
  }
}

// B itself as a forward correction, so that the shared checks apply to it.
class ObservationSide final : public ImageCorrection {
 public:
  explicit ObservationSide(const ImageCorrection& G) : G_(G) {}
  std::string name() const override { return G_.name(); }
  std::string description() const override { return G_.description(); }
  const std::vector<ParamInfo>& params_info() const override { return G_.params_info(); }
  bool Apply(const double* p, const Eigen::Vector2d& x, Eigen::Vector2d* out) const override {
    CorrectionDerivatives d;
    if (!G_.EvaluateObservation(p, x, Order::kValue, &d)) return false;
    *out = d.xpk;
    return true;
  }
  bool Evaluate(const double* p, const Eigen::Vector2d& x, Order order,
                CorrectionDerivatives* d) const override {
    return G_.EvaluateObservation(p, x, order, d);
  }

 private:
  const ImageCorrection& G_;
};

// Steps for a format of half-size s: the input by 1e-4·s; each coefficient
// so that it moves x' by ~e·s (B is linear in them, so only cancellation
// matters there; the inverse is not, and takes e = 1e-4 to keep truncation,
// ~(e·|∂Δ/∂x'|)², below 1e-7).
testing::FiniteDifferenceSteps Steps(double s, double e) {
  testing::FiniteDifferenceSteps h;
  h.input = 1e-4 * s;
  h.params.resize(9);
  h.params << h.input, h.input, e / (s * s), e / std::pow(s, 4), e / std::pow(s, 6), e / s, e / s,
      e, e;
  return h;
}

TEST(BrownBackwardCorrection, ObservationSideMatchesCentralDifferences) {
  const auto G = MakeBrownBackwardCorrection();
  const ObservationSide B(*G);
  for (const auto& [p, s] : {std::pair{MmParams(), 13.0}, std::pair{PxParams(), 2600.0}}) {
    for (const Eigen::Vector2d& x : FormatPoints(s, 0.7 * s, 10, 7)) {
      SCOPED_TRACE(::testing::Message() << "at " << x.transpose());
      testing::ExpectCorrectionMatchesCentralDifferences(B, p, x, Steps(s, 1e-3), {1e-6, 1e-5});
    }
  }
}

TEST(BrownBackwardCorrection, InverseMatchesCentralDifferences) {
  // The Newton inverse is exact to 1e-10 camera units; with steps of
  // 1e-4·s that adds ~1e-10/(1e-4·s) to the differences. The inverse is
  // not linear in the coefficients: at the format corners (|Δ| ~ 0.5 mm)
  // the truncation of the k2, k3 columns reaches ~5e-6, hence 1e-5.
  const auto G = MakeBrownBackwardCorrection();
  for (const auto& [p, s] : {std::pair{MmParams(), 13.0}, std::pair{PxParams(), 2600.0}}) {
    for (const Eigen::Vector2d& x : FormatPoints(s, 0.7 * s, 10, 9)) {
      SCOPED_TRACE(::testing::Message() << "at " << x.transpose());
      testing::ExpectCorrectionMatchesCentralDifferences(*G, p, x, Steps(s, 1e-4), {1e-5, 1e-4});
    }
  }
}

}  // namespace
}  // namespace uniat::models
