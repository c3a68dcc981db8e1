// Frame central perspective F (frame_model.h): the analytic FrameModel and
// the generated GeneratedTakingModel<FrameKernel> against the reference
// vectors (frame.json, ω φ κ), against each other (tight) and against
// central differences (loose).

#include "models/taking/frame_model.h"

#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "models/generated_model.h"
#include "models/model_checks.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::FrameParamsFromOpk;
using testing::FrameParamsJacobianOpk;
using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonParams;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;
using GeneratedFrame = GeneratedTakingModel<FrameKernel>;

struct FrameCase {
  std::string id;
  std::vector<double> opk_params;  // X0 Y0 Z0 ω φ κ c xH yH
  std::vector<double> params;      // the model's: X0 Y0 Z0 qw qx qy qz c xp_H yp_H
  Eigen::Vector3d point;
  double distance = 0.0;  // |x − X0| (m)
};

std::vector<FrameCase> FrameCases(const Json& file) {
  std::vector<FrameCase> out;
  for (const Json& c : file["cases"]) {
    FrameCase f;
    f.id = c["id"];
    f.opk_params = JsonParams(file, c);
    f.params = FrameParamsFromOpk(f.opk_params);
    f.point = JsonVector(c["point"]);
    f.distance = (f.point - Eigen::Vector3d(f.params[0], f.params[1], f.params[2])).norm();
    out.push_back(f);
  }
  return out;
}

// Points in the camera's field of view: image points within ±`half` camera
// units and distances 0.5..2× `distance` from the centre, through
// X = X0 + λ R (x' − x'_H, y' − y'_H, −c).
std::vector<Eigen::Vector3d> PointsInView(const std::vector<double>& p, double half,
                                          double distance, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.5, 2.0);
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  RotationFromQuaternion(p.data() + 3, R.data());
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d ray = R * Eigen::Vector3d(half * u(rng), half * u(rng), -p[7]);
    out.push_back(Eigen::Vector3d(p[0], p[1], p[2]) + s(rng) * distance * ray.normalized());
  }
  return out;
}

void CheckAgainstVectors(const TakingModel& F) {
  const Json file = testing::LoadVectors("frame.json");
  ASSERT_EQ(file["param_order"],
            Json({"X0", "Y0", "Z0", "omega", "phi", "kappa", "c", "xH", "yH"}));
  ASSERT_EQ(file["cases"].size(), 32u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> opk = JsonParams(file, c);
    const std::vector<double> params = FrameParamsFromOpk(opk);
    TakingDerivatives d;
    ASSERT_TRUE(F.Evaluate(params.data(), JsonVector(c["point"]), Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c["value"]);
    // README: value 1e-9 relative to the magnitude of x'.
    EXPECT_TRUE(VectorNear(d.xp, value, 0.0, 1e-9 * value.norm()));
    // README: first derivatives 1e-7, second 1e-6, relative row-wise.
    EXPECT_TRUE(MatrixNear(d.F_x, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.F_xx, JsonHessian(c["hessian"]), 1e-6));
    // ω φ κ columns by the chain rule F_q · ∂q/∂(ω φ κ).
    const Eigen::MatrixXd F_opk = Eigen::MatrixXd(d.F_p) * FrameParamsJacobianOpk(opk);
    EXPECT_TRUE(MatrixNear(F_opk, JsonMatrix(c["jacobian_params"]), 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(F_opk, JsonMatrix(c["jacobian_params"]), 1e-7));
    Eigen::Vector2d xp;
    ASSERT_TRUE(F.Project(params.data(), JsonVector(c["point"]), &xp));
    EXPECT_TRUE(VectorNear(xp, value, 0.0, 1e-9 * value.norm()));
  }
}

TEST(FrameModel, ReferenceVectorsAnalytic) { CheckAgainstVectors(FrameModel()); }

TEST(FrameModel, ReferenceVectorsGenerated) { CheckAgainstVectors(GeneratedFrame()); }

TEST(FrameModel, Description) {
  const FrameModel F;
  EXPECT_EQ(F.name(), "frame");
  ASSERT_EQ(F.num_params(), 10);
  const char* names[] = {"X0", "Y0", "Z0", "qw", "qx", "qy", "qz", "c", "xp_H", "yp_H"};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(F.params_info()[i].name, names[i]);
  EXPECT_EQ(F.ParamIndex("c"), 7);
  EXPECT_EQ(F.ParamIndex("omega"), -1);
  // The defaults are a valid camera: identity rotation, c = 1.
  const std::vector<double> p = F.DefaultParams();
  EXPECT_EQ(p[3], 1.0);
  EXPECT_EQ(p[7], 1.0);
  EXPECT_EQ(GeneratedFrame().params_info().size(), 10u);
}

TEST(FrameModel, ProjectIsTextbookCollinearity) {
  const FrameModel F;
  for (const FrameCase& f : FrameCases(testing::LoadVectors("frame.json"))) {
    for (const Eigen::Vector3d& X : PointsInView(f.params, 0.6 * f.params[7], f.distance, 20, 3)) {
      Eigen::Vector2d xp;
      ASSERT_TRUE(F.Project(f.params.data(), X, &xp));
      const Eigen::Vector2d expected = testing::Collinearity(f.opk_params, X);
      // The quaternion path and the ω φ κ matrix differ by rounding (the
      // quaternion is rounded once): ~1e-15 relative to c·tan(angle), 1e-12 is safe.
      EXPECT_TRUE(VectorNear(xp, expected, 0.0, 1e-12 * f.params[7])) << f.id;
    }
  }
}

// Analytic and generated derivatives are the same functions evaluated in a
// different order: they agree to rounding, amplified only by the condition of
// collinearity at these points (image points up to 1.2·c off axis).
void ExpectAnalyticEqualsGenerated(const std::vector<double>& params, const Eigen::Vector3d& X) {
  TakingDerivatives a, g;
  ASSERT_TRUE(FrameModel().Evaluate(params.data(), X, Order::kSecond, &a));
  ASSERT_TRUE(GeneratedFrame().Evaluate(params.data(), X, Order::kSecond, &g));
  EXPECT_TRUE(VectorNear(a.xp, g.xp, 0.0, 1e-14 * params[7]));  // same formula: ulps of c
  EXPECT_TRUE(MatrixNear(a.F_x, g.F_x, 1e-12));
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-12));
  EXPECT_TRUE(HessianNear(a.F_xx, g.F_xx, 1e-11));  // products of two Jacobians: a bit more
  EXPECT_TRUE(a.has_ratio);
  EXPECT_TRUE(g.has_ratio);
  EXPECT_NEAR(a.xi, g.xi, 1e-13 * std::abs(g.xi));
  EXPECT_TRUE(MatrixNear(a.xi_x, g.xi_x, 1e-14));
  EXPECT_TRUE(a.xi_xx.isZero(0.0));  // ξ is linear in x: exactly zero analytically
  EXPECT_TRUE(MatrixNear(a.xi_xx, g.xi_xx, 0.0, 1e-15 * g.xi_x.norm() / std::abs(g.xi)));
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(a.R_F[k].isZero(0.0)) << "the analytic R_F of a frame camera is exactly 0";
    // The generated R_F is F_xx + (F_xᵀξ_x + ξ_xᵀF_x)/ξ, two terms that cancel:
    // zero to rounding on F_xx's scale.
    EXPECT_LE(g.R_F[k].cwiseAbs().maxCoeff(), 1e-12 * g.F_xx[k].cwiseAbs().maxCoeff());
  }
}

TEST(FrameModel, AnalyticMatchesGenerated) {
  for (const FrameCase& f : FrameCases(testing::LoadVectors("frame.json"))) {
    SCOPED_TRACE(f.id);
    ExpectAnalyticEqualsGenerated(f.params, f.point);
    for (const Eigen::Vector3d& X : PointsInView(f.params, 0.6 * f.params[7], f.distance, 10, 5)) {
      ExpectAnalyticEqualsGenerated(f.params, X);
    }
  }
}

TEST(FrameModel, AnalyticMatchesGeneratedForANonUnitQuaternion) {
  // Between manifold retractions q need not be unit: R(q) divides by |q|²,
  // and the analytic ∂/∂q must carry that division.
  for (const FrameCase& f : FrameCases(testing::LoadVectors("frame.json"))) {
    SCOPED_TRACE(f.id);
    for (double s : {0.7, 1.3}) {
      std::vector<double> p = f.params;
      for (int i = 3; i < 7; ++i) p[i] *= s;
      ExpectAnalyticEqualsGenerated(p, f.point);
    }
  }
}

TEST(FrameModel, QuaternionScaleDoesNotChangeTheImage) {
  const FrameCase f = FrameCases(testing::LoadVectors("frame.json"))[12];
  std::vector<double> p = f.params;
  for (int i = 3; i < 7; ++i) p[i] *= 2.5;
  Eigen::Vector2d a, b;
  ASSERT_TRUE(FrameModel().Project(f.params.data(), f.point, &a));
  ASSERT_TRUE(FrameModel().Project(p.data(), f.point, &b));
  EXPECT_TRUE(VectorNear(b, a, 0.0, 1e-13 * p[7]));  // rounding of |q|² only
  // Hence the Jacobian along q vanishes: F_q · q = 0 (the manifold's premise).
  TakingDerivatives d;
  ASSERT_TRUE(FrameModel().Evaluate(p.data(), f.point, Order::kFirst, &d));
  const Eigen::Vector4d q(p[3], p[4], p[5], p[6]);
  const Eigen::Matrix<double, 2, 4> F_q = d.F_p.block<2, 4>(0, 3);
  EXPECT_LE((F_q * q).norm(), 1e-12 * F_q.norm() * q.norm());  // cancellation of ~4 terms
}

TEST(FrameModel, GeneratedMatchesCentralDifferences) {
  const GeneratedFrame F;
  for (const FrameCase& f : FrameCases(testing::LoadVectors("frame.json"))) {
    SCOPED_TRACE(f.id);
    // Steps scaled to the distance D: truncation (h/D)² ≈ 1e-8 and
    // cancellation ε·D/h ≈ 1e-12; quaternion and c steps alike in relative
    // terms. 1e-6 row-wise (Jacobians) and 1e-5 (Hessians) then hold with room.
    testing::FiniteDifferenceSteps h;
    h.input = 1e-4 * f.distance;
    h.params.resize(10);
    h.params << h.input, h.input, h.input, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4 * f.params[7], 1e-3, 1e-3;
    testing::ExpectTakingModelMatchesCentralDifferences(F, f.params, f.point, h, {1e-6, 1e-5});
    // The analytic model through the same checks (it equals the generated one
    // tightly, but a shared check for every model is the convention).
    testing::ExpectTakingModelMatchesCentralDifferences(FrameModel(), f.params, f.point, h,
                                                        {1e-6, 1e-5});
  }
}

TEST(FrameModel, ProjectWithJacobiansPartialOutputs) {
  const FrameCase f = FrameCases(testing::LoadVectors("frame.json"))[3];
  double xp_full[2], F_x_full[6], F_p_full[20];
  ASSERT_TRUE(FrameModel::ProjectWithJacobians(f.params.data(), f.point.data(), xp_full, F_x_full,
                                               F_p_full));
  double xp[2], F_x[6], F_p[20];
  ASSERT_TRUE(FrameModel::ProjectWithJacobians(f.params.data(), f.point.data(), xp, nullptr,
                                               nullptr));
  EXPECT_EQ(xp[0], xp_full[0]);
  EXPECT_EQ(xp[1], xp_full[1]);
  ASSERT_TRUE(FrameModel::ProjectWithJacobians(f.params.data(), f.point.data(), xp, F_x, nullptr));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(F_x[i], F_x_full[i]);
  ASSERT_TRUE(FrameModel::ProjectWithJacobians(f.params.data(), f.point.data(), xp, nullptr, F_p));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(F_p[i], F_p_full[i]) << i;
  // Row-major 2×10, as Evaluate's F_p.
  TakingDerivatives d;
  ASSERT_TRUE(FrameModel().Evaluate(f.params.data(), f.point, Order::kFirst, &d));
  for (int k = 0; k < 2; ++k) {
    for (int q = 0; q < 10; ++q) EXPECT_EQ(d.F_p(k, q), F_p_full[10 * k + q]);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(d.F_x(k, i), F_x_full[3 * k + i]);
  }
}

TEST(FrameModel, UndefinedOnlyInThePrincipalPlane) {
  // Vertical camera at (0, 0, 1000): ξ = Z − 1000.
  const std::vector<double> p = {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0};
  Eigen::Vector2d xp;
  TakingDerivatives d;
  const Eigen::Vector3d in_plane(30.0, -20.0, 1000.0);
  EXPECT_FALSE(FrameModel().Project(p.data(), in_plane, &xp));
  EXPECT_FALSE(FrameModel().Evaluate(p.data(), in_plane, Order::kSecond, &d));
  EXPECT_FALSE(GeneratedFrame().Project(p.data(), in_plane, &xp));
  EXPECT_FALSE(GeneratedFrame().Evaluate(p.data(), in_plane, Order::kSecond, &d));
  // Behind the camera (ξ > 0) the model is defined (policy is the adjustment's):
  // the point (10, 0, 1100) images at x' = −c·10/100 = −10.
  ASSERT_TRUE(FrameModel().Project(p.data(), Eigen::Vector3d(10, 0, 1100), &xp));
  EXPECT_NEAR(xp[0], -10.0, 1e-12);
  // In front: (10, 0, 0) images at x' = −c·10/(−1000) = +1 (x' right, y' up).
  ASSERT_TRUE(FrameModel().Project(p.data(), Eigen::Vector3d(10, 20, 0), &xp));
  EXPECT_NEAR(xp[0], 1.0, 1e-14);
  EXPECT_NEAR(xp[1], 2.0, 1e-14);
  ASSERT_TRUE(FrameModel().Evaluate(p.data(), Eigen::Vector3d(10, 20, 0), Order::kSecond, &d));
  EXPECT_NEAR(d.xi, -1000.0, 1e-12);
}

TEST(FrameModel, InFrontAndCheckParams) {
  // ξ < 0 in front (the camera looks along −z'); an oblique camera too.
  const FrameModel F;
  const std::vector<double> vertical = {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0};
  EXPECT_TRUE(F.InFront(vertical.data(), Eigen::Vector3d(300, -200, 0)));
  EXPECT_FALSE(F.InFront(vertical.data(), Eigen::Vector3d(300, -200, 1000)));  // ξ = 0
  EXPECT_FALSE(F.InFront(vertical.data(), Eigen::Vector3d(300, -200, 1200)));
  // φ = 60°: the optical axis (−z' in the object system: −(r13, r23, r33)).
  const std::vector<double> oblique = FrameParamsFromOpk({0, 0, 1000, 0.0, 1.047, 0.0, 100, 0, 0});
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  RotationFromQuaternion(oblique.data() + 3, R.data());
  const Eigen::Vector3d axis = -R.col(2);
  EXPECT_TRUE(F.InFront(oblique.data(), Eigen::Vector3d(0, 0, 1000) + 500.0 * axis));
  EXPECT_FALSE(F.InFront(oblique.data(), Eigen::Vector3d(0, 0, 1000) - 500.0 * axis));
  std::string error;
  EXPECT_TRUE(F.CheckParams(vertical.data(), &error)) << error;
  std::vector<double> p = vertical;
  p[7] = -100.0;
  EXPECT_FALSE(F.CheckParams(p.data(), &error));
  EXPECT_FALSE(error.empty());
  p = vertical;
  p[3] = 0.0;
  EXPECT_FALSE(F.CheckParams(p.data(), &error));
}

TEST(FrameModel, ProjectionCentre) {
  const FrameCase f = FrameCases(testing::LoadVectors("frame.json"))[5];
  const FrameModel analytic;
  const GeneratedFrame generated;
  for (const TakingModel* F : {static_cast<const TakingModel*>(&analytic),
                               static_cast<const TakingModel*>(&generated)}) {
    Eigen::Vector3d eye;
    ParamJacobian<3> eye_p;
    ASSERT_TRUE(F->ProjectionCentre(f.params.data(), &eye, &eye_p));
    EXPECT_EQ(eye, Eigen::Vector3d(f.params[0], f.params[1], f.params[2]));
    ASSERT_EQ(eye_p.cols(), 10);
    Eigen::Matrix<double, 3, 10> expected = Eigen::Matrix<double, 3, 10>::Zero();
    expected.leftCols<3>().setIdentity();
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(eye_p), expected, 0.0, 0.0));
    ASSERT_TRUE(F->ProjectionCentre(f.params.data(), &eye, nullptr));
  }
}

}  // namespace
}  // namespace uniat::models
