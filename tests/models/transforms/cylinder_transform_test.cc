// Cylindrical (developed) coordinates U (cylinder_transform.h) against
// cylinder.json and chain_frame_cylinder.json (their axis frame E, 9
// entries, converted to Ω Φ Κ), central differences, Inverse round trips,
// the axis and the error paths.

#include "models/transforms/cylinder_transform.h"

#include <cmath>
#include <memory>
#include <random>

#include <Eigen/Dense>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "universal/chain.h"
#include "models/chain_vectors.h"
#include "models/taking/frame_model.h"
#include "models/model_checks.h"
#include "models/registry.h"
#include "universal/taylor_form.h"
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

// The files' cylinder parameters Cx Cy Cz rho e1x e1y e1z e2x ... e3z (13,
// starting at `first` of the file's parameters) as ours, Cx Cy Cz rho Omega
// Phi Kappa, and ∂(vec E, file order)/∂(Ω, Φ, Κ) to convert the files'
// parameter Jacobians.
struct Converted {
  std::vector<double> params;        // ours (7)
  Eigen::Matrix3d E_file;            // columns e1 e2 e3 as the file gives them
  Eigen::Matrix<double, 9, 3> dE;    // d(e1x e1y e1z e2x … e3z)/d(Ω Φ Κ)
};

Converted Convert(const std::vector<double>& all, int first) {
  Converted c;
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) c.E_file(i, k) = all[first + 4 + 3 * k + i];
  }
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> E = c.E_file;
  double omega, phi, kappa;
  OmegaPhiKappaFromRotation(E.data(), &omega, &phi, &kappa);
  c.params = {all[first], all[first + 1], all[first + 2], all[first + 3], omega, phi, kappa};
  using Jet3 = ceres::Jet<double, 3>;
  Jet3 R[9];
  RotationFromOmegaPhiKappa(Jet3(omega, 0), Jet3(phi, 1), Jet3(kappa, 2), R);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) c.dE.row(3 * k + i) = R[3 * i + k].v.transpose();
  }
  return c;
}

// A file's parameter Jacobian over (C, ρ, E entries) (rows × 13 from column
// `first`) in our parameters (rows × 7).
Eigen::MatrixXd OursFromFile(const Eigen::MatrixXd& J, int first, const Converted& c) {
  Eigen::MatrixXd out(J.rows(), 7);
  out.leftCols(4) = J.middleCols(first, 4);
  out.rightCols(3) = J.middleCols(first + 4, 9) * c.dE;
  return out;
}

TEST(CylinderTransform, Description) {
  const auto U = MakeCylinderTransform();
  EXPECT_EQ(U->name(), "cylinder");
  EXPECT_FALSE(U->uses_eye());
  EXPECT_FALSE(U->is_affine());
  ASSERT_EQ(U->num_params(), 7);
  const char* names[] = {"Cx", "Cy", "Cz", "rho", "Omega", "Phi", "Kappa"};
  const char* units[] = {"m", "m", "m", "m", "rad", "rad", "rad"};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(U->params_info()[i].name, names[i]);
    EXPECT_EQ(U->params_info()[i].unit, units[i]);
    EXPECT_FALSE(U->params_info()[i].adjustable);
  }
  EXPECT_EQ(U->DefaultParams(), (std::vector<double>{0, 0, 0, 1, 0, 0, 0}));
  // Defaults: the unit cylinder about z, s = 0 towards +x.
  const std::vector<double> p = U->DefaultParams();
  Eigen::Vector3d x;
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(M_PI / 2, 3.0, 1.0), &x));
  EXPECT_TRUE(VectorNear(x, Eigen::Vector3d(0.0, 2.0, 3.0), 0.0, 1e-15));
  const auto R = DefaultRegistry().MakeTransform("cylinder");
  ASSERT_NE(R, nullptr);
  EXPECT_EQ(R->name(), "cylinder");
}

TEST(CylinderTransform, ReferenceVectors) {
  const auto U = MakeCylinderTransform();
  const Json file = testing::LoadVectors("cylinder.json");
  ASSERT_EQ(file["param_order"], Json({"Cx", "Cy", "Cz", "rho", "e1x", "e1y", "e1z", "e2x", "e2y",
                                       "e2z", "e3x", "e3y", "e3z"}));
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const Converted cv = Convert(JsonParams(file, c), 0);
    // The file's E is a rotation to rounding (orthonormal, right-handed), so
    // Ω Φ Κ represent it: R(Ω, Φ, Κ) rebuilds it to rounding.
    EXPECT_TRUE(MatrixNear(cv.E_file.transpose() * cv.E_file, Eigen::Matrix3d::Identity(), 0.0,
                           1e-15));
    EXPECT_NEAR(cv.E_file.determinant(), 1.0, 1e-15);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> E;
    RotationFromOmegaPhiKappa(cv.params[4], cv.params[5], cv.params[6], E.data());
    EXPECT_TRUE(MatrixNear(E, cv.E_file, 0.0, 1e-15));

    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(cv.params.data(), nullptr, X, Order::kSecond, &d));
    // README: values 1e-9 relative, Jacobians 1e-7 and Hessians 1e-6
    // row-wise (h enters linearly: its Hessian rows are exactly 0, as here).
    EXPECT_TRUE(VectorNear(d.x, JsonVector(c["value"]), 1e-9));
    EXPECT_TRUE(MatrixNear(d.U_X, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.U_XX, JsonHessian(c["hessian"]), 1e-6));
    const Eigen::MatrixXd J_p = OursFromFile(JsonMatrix(c["jacobian_params"]), 0, cv);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.U_p), J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d.U_p), J_p, 1e-7));
    Eigen::Vector3d x;
    ASSERT_TRUE(U->Apply(cv.params.data(), nullptr, X, &x));
    EXPECT_EQ(x, d.x);
  }
}

TEST(CylinderTransform, GeneratedMatchesCentralDifferences) {
  const auto U = MakeCylinderTransform();
  const Json file = testing::LoadVectors("cylinder.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const Converted cv = Convert(JsonParams(file, c), 0);
    // Trigonometric in s/ρ (ρ >= 2 m): h = 1e-3 m and 1e-6 rad keep the
    // truncation ~1e-7 relative or below.
    testing::FiniteDifferenceSteps h;
    h.input = 1e-3;
    h.params.resize(7);
    h.params << 1e-3, 1e-3, 1e-3, 1e-4, 1e-6, 1e-6, 1e-6;
    testing::ExpectTransformMatchesCentralDifferences(*U, cv.params, Eigen::Vector3d::Zero(),
                                                      JsonVector(c["point"]), h, {1e-6, 1e-5});
  }
}

// Κ is the zero azimuth of s, a shift of C along the axis one of h (the
// datum of the developed system, header).
TEST(CylinderTransform, KappaShiftsArcLengthAndAxisPointShiftsHeight) {
  const auto U = MakeCylinderTransform();
  const std::vector<double> p = {1.0, 2.0, 3.0, 5.0, 0.2, -0.4, 0.7};
  std::vector<double> turned = p;
  turned[6] += 0.1;
  const Eigen::Vector3d X(3.0, 4.0, 0.25);
  Eigen::Vector3d a, b;
  ASSERT_TRUE(U->Apply(turned.data(), nullptr, X, &a));
  ASSERT_TRUE(U->Apply(p.data(), nullptr, X + Eigen::Vector3d(0.1 * 5.0, 0.0, 0.0), &b));
  EXPECT_TRUE(VectorNear(a, b, 0.0, 1e-14));
  // The axis: e3 = (sin Φ, −sin Ω cos Φ, cos Ω cos Φ).
  const Eigen::Vector3d e3(std::sin(-0.4), -std::sin(0.2) * std::cos(-0.4),
                           std::cos(0.2) * std::cos(-0.4));
  std::vector<double> moved = p;
  for (int i = 0; i < 3; ++i) moved[i] += 2.0 * e3[i];
  ASSERT_TRUE(U->Apply(moved.data(), nullptr, X, &a));
  ASSERT_TRUE(U->Apply(p.data(), nullptr, X + Eigen::Vector3d(0.0, 2.0, 0.0), &b));
  EXPECT_TRUE(VectorNear(a, b, 0.0, 1e-14));
}

// ---------------------------------------------------------------------------
// Inverse.

TEST(CylinderTransform, InverseOfTheReferenceVectors) {
  const auto U = MakeCylinderTransform();
  const Json file = testing::LoadVectors("cylinder.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const Converted cv = Convert(JsonParams(file, c), 0);
    const Eigen::Vector3d X = JsonVector(c["point"]);  // s/ρ within (−π, π]
    Eigen::Vector3d back;
    ASSERT_TRUE(U->Inverse(cv.params.data(), nullptr, JsonVector(c["value"]), &back));
    // Rounding of x (~50 m, 1e-14 m) amplified by at most ρ/(ρ + d) in s.
    EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-12));
  }
}

TEST(CylinderTransform, InverseRoundTrips) {
  const auto U = MakeCylinderTransform();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double rho = 1.0 + 20.0 * (u(rng) + 1.0);
    const std::vector<double> p = {10 * u(rng), 10 * u(rng), 10 * u(rng), rho,
                                   3.0 * u(rng), 1.5 * u(rng), 3.0 * u(rng)};
    // s anywhere in (−πρ, πρ], d down to −0.9ρ (inside, off the axis).
    const Eigen::Vector3d X(M_PI * rho * u(rng), 30.0 * u(rng), rho * (0.05 + 0.95 * u(rng)));
    Eigen::Vector3d x, back, again;
    ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
    ASSERT_TRUE(U->Inverse(p.data(), nullptr, x, &back));
    EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-12 * (rho + X.norm()))) << "trial " << trial;
    ASSERT_TRUE(U->Apply(p.data(), nullptr, back, &again));
    EXPECT_TRUE(VectorNear(again, x, 0.0, 1e-12 * (rho + x.norm())));
  }
}

TEST(CylinderTransform, InverseWrapsArcLength) {
  const auto U = MakeCylinderTransform();
  const std::vector<double> p = {0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0};  // about z, s = 0 at +x
  Eigen::Vector3d x, back;
  // 1.5 turns of a half circle: s = 1.5πρ is the same point as −0.5πρ.
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(1.5 * M_PI * 2.0, 1.0, 0.5), &x));
  ASSERT_TRUE(U->Inverse(p.data(), nullptr, x, &back));
  EXPECT_TRUE(VectorNear(back, Eigen::Vector3d(-0.5 * M_PI * 2.0, 1.0, 0.5), 0.0, 1e-14));
  // Exactly opposite e1: s = +πρ, also for y = −0.
  for (double y : {0.0, -0.0}) {
    ASSERT_TRUE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(-3.0, y, 4.0), &back));
    EXPECT_EQ(back, Eigen::Vector3d(M_PI * 2.0, 4.0, 1.0)) << "y = " << y;
  }
}

TEST(CylinderTransform, InverseRefusesThePointOnTheAxis) {
  const auto U = MakeCylinderTransform();
  const std::vector<double> p = {1.0, 2.0, 3.0, 5.0, 0.2, -0.4, 0.7};
  Eigen::Vector3d e3, x, back;
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(0.0, 1.0, 0.0), &x));
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(0.0, 0.0, 0.0), &e3));
  e3 = x - e3;  // h = 1 moves along the axis
  const Eigen::Vector3d C(1.0, 2.0, 3.0);
  for (double t : {0.0, 7.5, -2.0}) {
    EXPECT_FALSE(U->Inverse(p.data(), nullptr, C + t * e3, &back)) << t;
    std::string error;
    EXPECT_FALSE(CylinderInverse(p.data(), C + t * e3, &back, &error));
    EXPECT_EQ(error, "cylinder: point is on the axis; its developed coordinates are undefined");
  }
  // Close to the axis but off it (1 µm): defined.
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(0.3, 2.0, 1e-6 - 5.0), &x));
  std::string error;
  ASSERT_TRUE(CylinderInverse(p.data(), x, &back, &error)) << error;
  EXPECT_NEAR(back[1], 2.0, 1e-12);
  EXPECT_NEAR(back[2], 1e-6 - 5.0, 1e-12);
}

TEST(CylinderTransform, RadiusMustBePositive) {
  const auto U = MakeCylinderTransform();
  std::string error;
  EXPECT_TRUE(U->CheckParams(U->DefaultParams().data(), &error)) << error;
  for (double rho : {0.0, -2.5}) {
    const std::vector<double> p = {0.0, 0.0, 0.0, rho, 0.0, 0.0, 0.0};
    EXPECT_FALSE(U->CheckParams(p.data(), &error));
    const std::string got = rho == 0 ? "0" : "-2.5";
    EXPECT_EQ(error, "cylinder: radius rho must be > 0 (got " + got + ")");
    Eigen::Vector3d x;
    EXPECT_FALSE(U->Apply(p.data(), nullptr, Eigen::Vector3d(1.0, 1.0, 0.0), &x));
    EXPECT_FALSE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(1.0, 1.0, 0.0), &x));
  }
}

// ---------------------------------------------------------------------------
// Frame ∘ cylinder against chain_frame_cylinder.json.

TEST(CylinderTransform, FrameChainReferenceVectors) {
  const Json file = testing::LoadVectors("chain_frame_cylinder.json");
  ASSERT_EQ(file["param_order"],
            Json({"X0", "Y0", "Z0", "omega", "phi", "kappa", "c", "xH", "yH", "Cx", "Cy", "Cz",
                  "rho", "e1x", "e1y", "e1z", "e2x", "e2y", "e2z", "e3x", "e3y", "e3z"}));
  ASSERT_GE(file["cases"].size(), 5u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> all = JsonParams(file, c);
    const Converted cv = Convert(all, 9);
    testing::VectorChain v;
    v.opk.assign(all.begin(), all.begin() + 9);
    v.T = testing::FrameParamsJacobianOpk(v.opk);
    v.num_U = 7;
    v.chain = ImageChain({{std::shared_ptr<const ObjectTransform>(MakeCylinderTransform()),
                           cv.params}},
                         {std::make_shared<FrameModel>(), testing::FrameParamsFromOpk(v.opk)}, {});
    std::string error;
    ASSERT_TRUE(v.chain.Check(&error)) << error;
    const Eigen::Vector3d X = JsonVector(c["point"]);
    ChainDerivatives d;
    ASSERT_TRUE(v.chain.Evaluate(X, Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c["value"]);
    EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 1e-9 * value.norm()));
    EXPECT_TRUE(MatrixNear(d.J_X, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.H_X, JsonHessian(c["hessian"]), 1e-6));
    // Parameters: F's 9 (ω φ κ) as the file, then ours for U.
    const Eigen::MatrixXd J_file = JsonMatrix(c["jacobian_params"]);
    Eigen::MatrixXd expected(2, 16), ours = testing::FileOrderParamJacobian(v, d.J_p);
    expected << J_file.leftCols(9), OursFromFile(J_file, 9, cv);
    EXPECT_TRUE(MatrixNear(ours, expected, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(ours, expected, 1e-7));

    const Json& s = c["segment"];
    EXPECT_TRUE(VectorNear(d.ideal.x, JsonVector(s["U0"]), 1e-9));
    TaylorSegment seg;
    ASSERT_TRUE(TaylorSegment::Build(v.chain, JsonVector(s["centre"]), &seg));
    const Eigen::VectorXd x0 = JsonVector(s["x0"]);
    EXPECT_TRUE(VectorNear(seg.xp0, x0, 0.0, 1e-9 * x0.norm()));
    EXPECT_TRUE(MatrixNear(seg.K, JsonMatrix(s["K"]), 1e-7));
    EXPECT_TRUE(HessianNear(seg.R, JsonHessian(s["R"]), 1e-6));
    const double xi0 = s["xi0"];
    EXPECT_NEAR(seg.xi0, xi0, 1e-9 * std::abs(xi0));
    EXPECT_TRUE(MatrixNear(seg.xi_lin, JsonVector(s["dxi_lin"]).transpose(), 1e-7));
    EXPECT_TRUE(MatrixNear(seg.xi_quad, JsonMatrix(s["dxi_quad"]), 1e-6));
    ASSERT_GE(c["taylor_points"].size(), 10u);
    for (const Json& tp : c["taylor_points"]) {
      const Eigen::Vector3d Xt = JsonVector(tp["point"]);
      SCOPED_TRACE(::testing::Message() << "distance " << tp["distance"].get<double>());
      Eigen::Vector2d rigorous, form;
      ASSERT_TRUE(v.chain.ProjectIdeal(Xt, &rigorous));
      const Eigen::VectorXd expected_rigorous = JsonVector(tp["rigorous"]);
      EXPECT_TRUE(VectorNear(rigorous, expected_rigorous, 0.0, 1e-9 * expected_rigorous.norm()));
      const double ratio = (xi0 + tp["dxi"].get<double>()) / xi0;
      if (!(ratio > TaylorSegment::kMinDenominatorRatio)) {
        EXPECT_FALSE(seg.Evaluate(Xt, &form));
        continue;
      }
      ASSERT_TRUE(seg.Evaluate(Xt, &form));
      const Eigen::VectorXd taylor = JsonVector(tp["taylor"]);
      EXPECT_TRUE(VectorNear(form, taylor, 0.0, 1e-9 * taylor.norm()));
      EXPECT_TRUE(VectorNear(form - rigorous, JsonVector(tp["remainder"]), 1e-6,
                             1e-12 * taylor.norm()));
    }
  }
}

}  // namespace
}  // namespace uniat::models
