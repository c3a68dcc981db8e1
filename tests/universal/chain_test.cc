// The universal chain x'_k = G(F(U(X̄))) (chain.h): the composite reference
// vectors, the chain rule against central differences for U and G of every
// kind (helmert, curvature-refraction, both in either order; brown∘affine),
// the eye tie, bookkeeping, and ImageToObjectAtHeight.

#include "universal/chain.h"

#include <cmath>
#include <memory>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "models/corrections/affine_correction.h"
#include "models/corrections/brown_backward_correction.h"
#include "models/corrections/brown_correction.h"
#include "models/chain_vectors.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/taking/frame_model.h"
#include "models/transforms/helmert_transform.h"
#include "models/transforms/identity_transform.h"
#include "models/model_checks.h"
#include "models/pushbroom_chains.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;

// ---------------------------------------------------------------------------
// Reference vectors at the segment centre.

void CheckChainVectors(const std::string& file_name, bool with_U) {
  const Json file = testing::LoadVectors(file_name);
  testing::ExpectVectorParamOrder(file, with_U);
  ASSERT_GE(file["cases"].size(), 5u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const testing::VectorChain v = testing::MakeVectorChain(file, c);
    ASSERT_EQ(v.chain.num_params(), 10 + v.num_U);
    ASSERT_EQ(v.chain.F_offset(), v.num_U);  // U columns first
    const Eigen::Vector3d X = JsonVector(c["point"]);
    ChainDerivatives d;
    ASSERT_TRUE(v.chain.Evaluate(X, Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c["value"]);
    // README: value 1e-9 relative to |x'|, Jacobians 1e-7, Hessians 1e-6 row-wise.
    EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 1e-9 * value.norm()));
    EXPECT_TRUE(MatrixNear(d.J_X, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.H_X, JsonHessian(c["hessian"]), 1e-6));
    const Eigen::MatrixXd J_file = testing::FileOrderParamJacobian(v, d.J_p);
    EXPECT_TRUE(MatrixNear(J_file, JsonMatrix(c["jacobian_params"]), 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(J_file, JsonMatrix(c["jacobian_params"]), 1e-7));
    // Without G the ideal part is the whole chain.
    EXPECT_EQ(d.ideal.xp, d.xpk);
    EXPECT_EQ(d.ideal.K, d.J_X);
    EXPECT_EQ(d.G_xp, Eigen::Matrix2d::Identity());
    // U's value, as the file gives it for reference (segment.U0).
    const Json& s = c["segment"];
    EXPECT_TRUE(VectorNear(d.ideal.x, JsonVector(s["U0"]), 1e-9));
    Eigen::Vector2d xp;
    ASSERT_TRUE(v.chain.Project(X, &xp));
    EXPECT_TRUE(VectorNear(xp, value, 0.0, 1e-9 * value.norm()));
  }
}

TEST(ImageChain, ReferenceVectorsFrameIdentity) {
  CheckChainVectors("chain_frame_identity.json", false);
}

TEST(ImageChain, ReferenceVectorsFrameCurvatureRefraction) {
  CheckChainVectors("chain_frame_curvref.json", true);
}

// ---------------------------------------------------------------------------
// Test chains: a metric film camera (c = 120 mm, format ±115 mm) 1500 m above
// the ground, with G = brown∘affine (film deformation near the identity,
// then Brown distortion, both in mm) and U of several kinds.

constexpr double kC = 120.0;  // mm

std::shared_ptr<const ObjectTransform> Helmert() {
  return std::shared_ptr<const ObjectTransform>(MakeHelmertTransform());
}
std::shared_ptr<const ObjectTransform> CurvRef() {
  return std::shared_ptr<const ObjectTransform>(MakeCurvatureRefractionTransform());
}
std::shared_ptr<const ImageCorrection> Brown() {
  return std::shared_ptr<const ImageCorrection>(MakeBrownCorrection());
}

// A Helmert from a local system (±600 m, heights 0..200) into map-like coordinates.
const std::vector<double> kHelmertParams = {500000.0, 4200000.0, 50.0, 1.0001, 0.01, -0.02, 0.3};
// Curvature strongly exaggerated (R = 5e4 m) and refraction too (k = 5e-4),
// so that U_XX weighs in the chain's Hessian well above the differences' error.
const std::vector<double> kCurvRefParams = {500100.0, 4199900.0, 5e4, 5e-4};
const std::vector<double> kAffineParams = {0.01, 1.0002, 1e-4, -0.02, -2e-4, 0.9997};
const std::vector<double> kBrownParams = {0.01, -0.02, -3e-6, 2e-10, -1e-15, 4e-6, -3e-6};

// The frame looks down at `ground` (map-like coordinates) from 1500 m with a
// small tilt.
std::vector<double> FrameParams(const Eigen::Vector3d& ground) {
  double q[4];
  QuaternionFromOmegaPhiKappa(0.02, -0.03, 0.4, q);
  return {ground[0] + 30.0, ground[1] - 20.0, ground[2] + 1500.0, q[0], q[1], q[2], q[3], kC,
          0.005, -0.01};
}

enum class UKind { kIdentity, kHelmert, kCurvRef, kHelmertThenCurvRef, kCurvRefThenHelmert };

struct TestChain {
  ImageChain chain;
  Eigen::Vector3d centre;  // X̄ of the footprint centre (user's system)
  std::string name;
};

TestChain MakeTestChain(UKind kind, bool with_G = true) {
  std::vector<Stage<ObjectTransform>> U;
  Eigen::Vector3d ground;   // the footprint centre in the cartesian system
  Eigen::Vector3d centre;   // ... in the user's system X̄
  std::string name;
  switch (kind) {
    case UKind::kIdentity:
      centre = ground = Eigen::Vector3d(500000.0, 4200000.0, 100.0);
      name = "identity";
      break;
    case UKind::kHelmert:
      U.push_back({Helmert(), kHelmertParams});
      centre = Eigen::Vector3d(0.0, 0.0, 100.0);
      ground = Eigen::Vector3d(500000.0, 4200000.0, 150.0);
      name = "helmert";
      break;
    case UKind::kCurvRef:
      U.push_back({CurvRef(), kCurvRefParams});
      centre = ground = Eigen::Vector3d(500000.0, 4200000.0, 100.0);
      name = "curvature-refraction";
      break;
    case UKind::kHelmertThenCurvRef:
      U.push_back({Helmert(), kHelmertParams});
      U.push_back({CurvRef(), kCurvRefParams});
      centre = Eigen::Vector3d(0.0, 0.0, 100.0);
      ground = Eigen::Vector3d(500000.0, 4200000.0, 150.0);
      name = "helmert then curvature-refraction";
      break;
    case UKind::kCurvRefThenHelmert: {
      // Curvature-refraction in a local system, then Helmert into the map.
      U.push_back({CurvRef(), {100.0, -100.0, 5e4, 5e-4}});
      U.push_back({Helmert(), kHelmertParams});
      centre = Eigen::Vector3d(0.0, 0.0, 100.0);
      ground = Eigen::Vector3d(500000.0, 4200000.0, 150.0);
      name = "curvature-refraction then helmert";
      break;
    }
  }
  std::vector<Stage<ImageCorrection>> G;
  if (with_G) {
    G.push_back({std::make_shared<AffineCorrection>(), kAffineParams});
    G.push_back({Brown(), kBrownParams});
  }
  TestChain t{ImageChain(std::move(U), {std::make_shared<FrameModel>(), FrameParams(ground)},
                         std::move(G)),
              centre, name};
  std::string error;
  EXPECT_TRUE(t.chain.Check(&error)) << error;
  return t;
}

const UKind kAllKinds[] = {UKind::kIdentity, UKind::kHelmert, UKind::kCurvRef,
                           UKind::kHelmertThenCurvRef, UKind::kCurvRefThenHelmert};

// Object points around the footprint centre (±500 m, heights −100..+150 m).
std::vector<Eigen::Vector3d> ObjectPoints(const Eigen::Vector3d& centre, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-500.0, 500.0), h(-100.0, 150.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(centre + Eigen::Vector3d(u(rng), u(rng), h(rng)));
  return out;
}

// Steps for the chain's parameters, by what each parameter is (its name).
Eigen::VectorXd ParamSteps(const ImageChain& chain) {
  const std::vector<std::string> names = chain.ParamNames();
  Eigen::VectorXd h(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string n = names[i].substr(names[i].find('.') + 1);
    const std::string model = names[i].substr(0, names[i].find('.'));
    double step = 1e-6;  // angles, quaternion, scales: rad or 1
    if (n == "X0" || n == "Y0" || n == "Z0" || n == "xT" || n == "yT" || n == "zT") step = 0.05;
    if (n == "xA" || n == "yA") step = 1.0;
    if (n == "R") step = 5.0;   // R = 5e4: truncation (1e-4)²
    if (n == "k") step = 1e-6;  // linear
    if (n == "c") step = 1e-3;
    if (n == "xp_H" || n == "yp_H" || n == "a0" || n == "b0") step = 1e-3;
    if (model == "brown") {
      // Linear in the coefficients; steps moving x'_k by ~1e-3 mm at r ~ 100 mm.
      if (n == "k1") step = 1e-7;
      if (n == "k2") step = 1e-11;
      if (n == "k3") step = 1e-15;
      if (n == "p1" || n == "p2") step = 1e-5;
    }
    h[i] = step;
  }
  return h;
}

// The chain's derivatives against central differences of its value path.
// Loose: central differences with these steps (0.05 m at ~1500 m distance,
// relative steps ~1e-6..1e-3 in the parameters) carry truncation ~1e-9 and
// cancellation ~1e-10 relative; 1e-6 (first) and 1e-5 (second derivatives)
// leave room, yet a missing chain-rule term (U_XX through F_x, G's Hessian
// through K, the eye tie) changes them by far more (checked for the eye tie
// below).
void ExpectChainMatchesCentralDifferences(const ImageChain& chain, const Eigen::Vector3d& X) {
  ChainDerivatives d;
  ASSERT_TRUE(chain.Evaluate(X, Order::kSecond, &d));
  const double hX = 0.05;
  auto value_of_X = [&](const Eigen::VectorXd& Xv) {
    Eigen::Vector2d xpk;
    EXPECT_TRUE(chain.Project(Eigen::Vector3d(Xv), &xpk));
    return Eigen::VectorXd(xpk);
  };
  const Eigen::VectorXd h3 = Eigen::VectorXd::Constant(3, hX);
  EXPECT_TRUE(testing::MatrixNearRows(d.J_X, testing::CentralDifference(value_of_X, X, h3), 1e-6,
                                      testing::NoiseFloor(d.xpk, hX)))
      << "J_X";
  auto jacobian_of_X = [&](const Eigen::VectorXd& Xv) {
    ChainDerivatives dd;
    EXPECT_TRUE(chain.Evaluate(Eigen::Vector3d(Xv), Order::kFirst, &dd));
    Eigen::VectorXd v(6);
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 3; ++i) v[3 * k + i] = dd.J_X(k, i);
    }
    return v;
  };
  const Eigen::MatrixXd dJ = testing::CentralDifference(jacobian_of_X, X, h3);
  std::array<Eigen::Matrix3d, 2> H_fd;
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) H_fd[k](i, j) = dJ(3 * k + i, j);
    }
  }
  EXPECT_TRUE(testing::HessianNearRows(d.H_X, H_fd, 1e-5, testing::NoiseFloor(d.J_X, hX)))
      << "H_X";

  // Parameters: perturb a copy of the chain, Refresh (the eye follows F).
  const Eigen::VectorXd hp = ParamSteps(chain);
  const int nU = static_cast<int>(chain.U().size()), nG = static_cast<int>(chain.G().size());
  auto value_of_p = [&](const Eigen::VectorXd& p) {
    ImageChain c = chain;
    int col = 0;
    for (int s = 0; s < nU; ++s) {
      for (double& v : c.mutable_U_params(s)) v = p[col++];
    }
    for (double& v : c.mutable_F_params()) v = p[col++];
    for (int s = 0; s < nG; ++s) {
      for (double& v : c.mutable_G_params(s)) v = p[col++];
    }
    c.Refresh();
    Eigen::Vector2d xpk;
    EXPECT_TRUE(c.Project(X, &xpk));
    return Eigen::VectorXd(xpk);
  };
  Eigen::VectorXd p0(chain.num_params());
  {
    int col = 0;
    for (const auto& s : chain.U()) {
      for (double v : s.params) p0[col++] = v;
    }
    for (double v : chain.F().params) p0[col++] = v;
    for (const auto& s : chain.G()) {
      for (double v : s.params) p0[col++] = v;
    }
  }
  ASSERT_EQ(d.J_p.cols(), chain.num_params());
  EXPECT_TRUE(testing::ParamJacobianNear(d.J_p, testing::CentralDifference(value_of_p, p0, hp), hp,
                                         d.xpk.cwiseAbs(), 1e-6))
      << "J_p";

  // G alone: its Jacobian and parameter columns.
  Eigen::Vector2d xpk;
  Eigen::Matrix2d G_xp;
  ChainParamJacobian<2> G_p;
  ASSERT_TRUE(chain.EvaluateCorrection(d.ideal.xp, &xpk, &G_xp, &G_p));
  EXPECT_EQ(xpk, d.xpk);
  EXPECT_TRUE(MatrixNear(G_xp, d.G_xp, 1e-15));
  const int g0 = nG > 0 ? chain.G_offset(0) : chain.num_params();
  ASSERT_EQ(G_p.cols(), chain.num_params() - g0);
  EXPECT_TRUE(
      MatrixNear(Eigen::MatrixXd(G_p), Eigen::MatrixXd(d.J_p.rightCols(G_p.cols())), 1e-15));
  // J_X = G_xp · K.
  EXPECT_TRUE(MatrixNear(d.J_X, d.G_xp * d.ideal.K, 1e-14));
}

TEST(ImageChain, DerivativesMatchCentralDifferences) {
  for (UKind kind : kAllKinds) {
    const TestChain t = MakeTestChain(kind);
    SCOPED_TRACE(t.name);
    for (const Eigen::Vector3d& X : ObjectPoints(t.centre, 6, 31)) {
      SCOPED_TRACE(::testing::Message() << "X = " << X.transpose());
      ExpectChainMatchesCentralDifferences(t.chain, X);
    }
  }
}

TEST(ImageChain, EyeDependenceIsInTheFrameColumns) {
  // The refraction term depends on the projection centre: the X0 Y0 Z0
  // columns of J_p are a total derivative. Without the tie they would be F_p
  // alone; the difference is large enough for the central-difference check
  // above to see it, which this test makes sure of.
  const TestChain t = MakeTestChain(UKind::kCurvRef, /*with_G=*/false);
  const Eigen::Vector3d X = t.centre + Eigen::Vector3d(400.0, -300.0, 50.0);
  ChainDerivatives d;
  ASSERT_TRUE(t.chain.Evaluate(X, Order::kFirst, &d));
  TakingDerivatives fd;
  ASSERT_TRUE(
      t.chain.F().model->Evaluate(t.chain.F().params.data(), d.ideal.x, Order::kFirst, &fd));
  const Eigen::Matrix<double, 2, 3> F_X0 = fd.F_p.leftCols<3>();
  const Eigen::Matrix<double, 2, 3> J_X0 = d.J_p.middleCols<3>(t.chain.F_offset());
  const double tie = (J_X0 - F_X0).cwiseAbs().maxCoeff();
  EXPECT_GT(tie, 1e-4 * F_X0.cwiseAbs().maxCoeff());  // well above the 1e-6 check
  // And it is F_x · U_eye exactly.
  TransformDerivatives ud;
  ASSERT_TRUE(t.chain.U()[0].model->Evaluate(t.chain.U()[0].params.data(), t.chain.eye().data(),
                                             X, Order::kFirst, &ud));
  EXPECT_TRUE(MatrixNear(J_X0, F_X0 + fd.F_x * ud.U_eye, 1e-14));
}

TEST(ImageChain, RefreshMovesTheEye) {
  TestChain t = MakeTestChain(UKind::kCurvRef);
  EXPECT_TRUE(t.chain.uses_eye());
  const Eigen::Vector3d X = t.centre + Eigen::Vector3d(200.0, 100.0, 0.0);
  EXPECT_EQ(t.chain.eye(), Eigen::Vector3d(t.chain.F().params[0], t.chain.F().params[1],
                                           t.chain.F().params[2]));
  Eigen::Vector2d before, stale, after;
  ASSERT_TRUE(t.chain.Project(X, &before));
  t.chain.mutable_F_params()[2] += 100.0;
  ASSERT_TRUE(t.chain.Project(X, &stale));
  t.chain.Refresh();
  EXPECT_EQ(t.chain.eye()[2], t.chain.F().params[2]);
  ASSERT_TRUE(t.chain.Project(X, &after));
  // The eye enters U only through refraction: the stale and refreshed images
  // differ, by the refraction's change with Z0 (k·ΔZ0-sized in z).
  EXPECT_GT((after - stale).norm(), 1e-6);
  EXPECT_FALSE(MakeTestChain(UKind::kHelmert).chain.uses_eye());
}

TEST(ImageChain, OrdersAgree) {
  for (UKind kind : kAllKinds) {
    const TestChain t = MakeTestChain(kind);
    SCOPED_TRACE(t.name);
    for (const Eigen::Vector3d& X : ObjectPoints(t.centre, 5, 32)) {
      ChainDerivatives d0, d1, d2;
      ASSERT_TRUE(t.chain.Evaluate(X, Order::kValue, &d0));
      ASSERT_TRUE(t.chain.Evaluate(X, Order::kFirst, &d1));
      ASSERT_TRUE(t.chain.Evaluate(X, Order::kSecond, &d2));
      // The orders may take different code paths for the same quantities
      // (FrameKernel::Project vs ProjectWithJacobians; analytic first
      // derivatives vs generated ones with the Hessian; F alone vs the
      // composition with an empty U), which order the arithmetic
      // differently: they agree to rounding.
      const double ulps = 1e-14 * d2.xpk.norm();
      EXPECT_TRUE(VectorNear(d0.xpk, d2.xpk, 0.0, ulps));
      EXPECT_TRUE(VectorNear(d1.xpk, d2.xpk, 0.0, ulps));
      EXPECT_TRUE(MatrixNear(d1.J_X, d2.J_X, 1e-13));
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d1.J_p), Eigen::MatrixXd(d2.J_p), 1e-13));
      // Per column looser: Brown's analytic ∂/∂x'_H = 1 − G_xp cancels ~4 digits.
      EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d1.J_p), Eigen::MatrixXd(d2.J_p), 1e-10));
      Eigen::Vector2d xpk, xp;
      Eigen::Vector3d x;
      ASSERT_TRUE(t.chain.Project(X, &xpk));
      ASSERT_TRUE(t.chain.ProjectIdeal(X, &xp));
      ASSERT_TRUE(t.chain.ApplyU(X, &x));
      EXPECT_EQ(xpk, d0.xpk);
      EXPECT_TRUE(VectorNear(xp, d2.ideal.xp, 0.0, ulps));
      EXPECT_EQ(x, d2.ideal.x);
      Eigen::Vector2d corrected;
      ASSERT_TRUE(t.chain.Correct(xp, &corrected));
      EXPECT_EQ(corrected, xpk);
    }
  }
}

TEST(ImageChain, RatioTermsOfTheIdealPart) {
  // For a frame camera R = Σ F_x U_XX (R_F = 0), and ξ through U as the
  // header states: ξ_X = ξ_x U_X, ξ_XX = Σ ξ_x U_XX.
  const TestChain t = MakeTestChain(UKind::kCurvRef);
  const Eigen::Vector3d X = t.centre + Eigen::Vector3d(-300.0, 250.0, 80.0);
  IdealDerivatives d;
  ASSERT_TRUE(t.chain.EvaluateIdeal(X, Order::kSecond, &d));
  TransformDerivatives ud;
  const auto& U = t.chain.U()[0];
  ASSERT_TRUE(U.model->Evaluate(U.params.data(), t.chain.eye().data(), X, Order::kSecond, &ud));
  TakingDerivatives fd;
  ASSERT_TRUE(t.chain.F().model->Evaluate(t.chain.F().params.data(), ud.x, Order::kSecond, &fd));
  EXPECT_TRUE(d.has_ratio);
  EXPECT_EQ(d.xi, fd.xi);
  EXPECT_TRUE(MatrixNear(d.K, fd.F_x * ud.U_X, 1e-15));
  EXPECT_TRUE(MatrixNear(d.xi_X, fd.xi_x * ud.U_X, 1e-15));
  Eigen::Matrix3d xi_XX = Eigen::Matrix3d::Zero();
  for (int m = 0; m < 3; ++m) xi_XX += fd.xi_x[m] * ud.U_XX[m];
  EXPECT_TRUE(MatrixNear(d.xi_XX, xi_XX, 1e-14));
  for (int k = 0; k < 2; ++k) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    for (int m = 0; m < 3; ++m) R += fd.F_x(k, m) * ud.U_XX[m];
    EXPECT_TRUE(MatrixNear(d.R[k], R, 1e-14));
    EXPECT_TRUE(MatrixNear(d.H[k], ud.U_X.transpose() * fd.F_xx[k] * ud.U_X + R, 1e-14));
  }
}

// ---------------------------------------------------------------------------
// Bookkeeping.

TEST(ImageChain, ParameterColumns) {
  const TestChain t = MakeTestChain(UKind::kCurvRefThenHelmert);
  EXPECT_EQ(t.chain.num_params(), 4 + 7 + 10 + 6 + 7);
  EXPECT_EQ(t.chain.U_offset(0), 0);
  EXPECT_EQ(t.chain.U_offset(1), 4);
  EXPECT_EQ(t.chain.F_offset(), 11);
  EXPECT_EQ(t.chain.G_offset(0), 21);
  EXPECT_EQ(t.chain.G_offset(1), 27);
  const std::vector<std::string> names = t.chain.ParamNames();
  ASSERT_EQ(names.size(), 34u);
  EXPECT_EQ(names[0], "curvature-refraction.xA");
  EXPECT_EQ(names[4], "helmert.xT");
  EXPECT_EQ(names[11], "frame.X0");
  EXPECT_EQ(names[14], "frame.qw");
  EXPECT_EQ(names[21], "affine.a0");
  EXPECT_EQ(names[27], "brown.xp_H");
  EXPECT_EQ(names[33], "brown.p2");
}

TEST(ImageChain, IsAffineU) {
  EXPECT_TRUE(MakeTestChain(UKind::kIdentity).chain.IsAffineU());  // no U at all
  EXPECT_TRUE(MakeTestChain(UKind::kHelmert).chain.IsAffineU());
  EXPECT_FALSE(MakeTestChain(UKind::kCurvRef).chain.IsAffineU());
  EXPECT_FALSE(MakeTestChain(UKind::kHelmertThenCurvRef).chain.IsAffineU());
  const ImageChain with_identity({{std::make_shared<IdentityTransform>(), {}}},
                                 {std::make_shared<FrameModel>(), FrameParams({0, 0, 0})}, {});
  EXPECT_TRUE(with_identity.IsAffineU());
}

// A parallel projection without a viewpoint: x' = (x, y) (camera units = m).
class ParallelProjection final : public TakingModel {
 public:
  std::string name() const override { return "parallel"; }
  std::string description() const override { return "test: orthographic projection"; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool Project(const double*, const Eigen::Vector3d& x, Eigen::Vector2d* xp) const override {
    *xp = x.head<2>();
    return true;
  }
  bool Evaluate(const double*, const Eigen::Vector3d& x, Order,
                TakingDerivatives* d) const override {
    d->xp = x.head<2>();
    d->F_x << 1, 0, 0, 0, 1, 0;
    d->F_p.resize(2, 0);
    d->has_ratio = false;
    return true;
  }
  bool ProjectionCentre(const double*, Eigen::Vector3d*, ParamJacobian<3>*) const override {
    return false;
  }

 private:
  std::vector<ParamInfo> info_;
};

TEST(ImageChain, CheckRejectsBadStages) {
  std::string error;
  const auto frame = std::make_shared<FrameModel>();
  const std::vector<double> fp = FrameParams({0, 0, 0});
  EXPECT_TRUE(ImageChain({}, {frame, fp}, {}).Check(&error)) << error;

  EXPECT_FALSE(ImageChain({}, {nullptr, fp}, {}).Check(&error));
  EXPECT_NE(error.find("taking model"), std::string::npos) << error;

  EXPECT_FALSE(ImageChain({}, {frame, {1.0, 2.0}}, {}).Check(&error));
  EXPECT_NE(error.find("expected 10 parameters, got 2"), std::string::npos) << error;

  std::vector<double> nan_params = fp;
  nan_params[7] = std::nan("");
  EXPECT_FALSE(ImageChain({}, {frame, nan_params}, {}).Check(&error));
  EXPECT_NE(error.find("parameter c is not finite"), std::string::npos) << error;

  EXPECT_FALSE(ImageChain({{Helmert(), {1.0}}}, {frame, fp}, {}).Check(&error));
  EXPECT_NE(error.find("object transform 'helmert'"), std::string::npos) << error;

  EXPECT_FALSE(ImageChain({}, {frame, fp}, {{std::make_shared<AffineCorrection>(), {}}})
                   .Check(&error));
  EXPECT_NE(error.find("image correction 'affine'"), std::string::npos) << error;

  EXPECT_FALSE(ImageChain({}, {frame, fp}, {{nullptr, {}}}).Check(&error));
  EXPECT_NE(error.find("image correction"), std::string::npos) << error;

  // The models' own domains (CheckParams): a frame needs c > 0 and q ≠ 0.
  for (double c : {0.0, -120.0}) {
    std::vector<double> p = fp;
    p[7] = c;
    EXPECT_FALSE(ImageChain({}, {frame, p}, {}).Check(&error)) << c;
    EXPECT_NE(error.find("principal distance c must be > 0"), std::string::npos) << error;
  }
  std::vector<double> zero_q = fp;
  for (int i = 3; i < 7; ++i) zero_q[i] = 0.0;
  EXPECT_FALSE(ImageChain({}, {frame, zero_q}, {}).Check(&error));
  EXPECT_NE(error.find("quaternion must not be zero"), std::string::npos) << error;
  std::vector<double> scaled_q = fp;
  for (int i = 3; i < 7; ++i) scaled_q[i] *= 3.0;  // any non-zero norm is a rotation
  EXPECT_TRUE(ImageChain({}, {frame, scaled_q}, {}).Check(&error)) << error;

  // An eye-dependent U needs a taking model with a projection centre.
  const auto parallel = std::make_shared<ParallelProjection>();
  EXPECT_TRUE(ImageChain({{Helmert(), kHelmertParams}}, {parallel, {}}, {}).Check(&error)) << error;
  EXPECT_FALSE(ImageChain({{CurvRef(), kCurvRefParams}}, {parallel, {}}, {}).Check(&error));
  EXPECT_NE(error.find("projection centre"), std::string::npos) << error;
}

TEST(ImageChain, InFront) {
  // Vertical camera 1500 m above the footprint centre (small tilt): points
  // below it are in front (ξ < 0), points above behind, through any U.
  for (UKind kind : kAllKinds) {
    const TestChain t = MakeTestChain(kind);
    SCOPED_TRACE(t.name);
    EXPECT_TRUE(t.chain.InFront(t.centre));
    EXPECT_TRUE(t.chain.InFront(t.centre + Eigen::Vector3d(400.0, -300.0, 1000.0)));
    EXPECT_FALSE(t.chain.InFront(t.centre + Eigen::Vector3d(0.0, 0.0, 3000.0)));
  }
  // Exactly in the principal plane: neither in front nor projectable.
  const ImageChain vertical(
      {}, {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}}, {});
  EXPECT_FALSE(vertical.InFront(Eigen::Vector3d(5.0, 5.0, 1000.0)));
  EXPECT_TRUE(vertical.InFront(Eigen::Vector3d(5.0, 5.0, 999.0)));
  EXPECT_FALSE(vertical.InFront(Eigen::Vector3d(5.0, 5.0, 1001.0)));
}

// ---------------------------------------------------------------------------
// Image to object at a given height.

TEST(ImageToObjectAtHeight, RoundTrip) {
  for (UKind kind : kAllKinds) {
    const TestChain t = MakeTestChain(kind);
    SCOPED_TRACE(t.name);
    for (const Eigen::Vector3d& X : ObjectPoints(t.centre, 30, 33)) {
      Eigen::Vector2d xpk;
      ASSERT_TRUE(t.chain.Project(X, &xpk));
      Eigen::Vector3d back;
      // Start at the footprint centre, up to ~700 m from the point.
      ASSERT_TRUE(ImageToObjectAtHeight(t.chain, xpk, X[2], t.centre, &back))
          << "X = " << X.transpose();
      EXPECT_EQ(back[2], X[2]);
      // 1e-6 m: the image residual the Newton stops at (1e-9 mm relative)
      // maps to ~1e-8 m at 1500 m / 120 mm; the step test is tighter still.
      EXPECT_LE((back - X).head<2>().norm(), 1e-6) << "X = " << X.transpose();
    }
  }
}

TEST(ImageToObjectAtHeight, PixelCameraRoundTripOverTheImage) {
  // A digital camera (c = 10000 px, ±5000 × ±3500 px), affine to pixel
  // frame, back-projected at heights 0..300 m from a start at the nadir.
  double q[4];
  QuaternionFromOmegaPhiKappa(0.01, 0.015, -0.2, q);
  const ImageChain chain({}, {std::make_shared<FrameModel>(),
                              {1000.0, 2000.0, 1500.0, q[0], q[1], q[2], q[3], 10000.0, 3.0, -2.0}},
                         {{std::make_shared<AffineCorrection>(),
                           {5000.0, 1.0, 0.0, 3500.0, 0.0, -1.0}}});  // row down
  for (double col : {0.0, 1300.0, 5000.0, 9999.0}) {
    for (double row : {0.0, 2100.0, 6999.0}) {
      for (double height : {0.0, 150.0, 300.0}) {
        Eigen::Vector3d X;
        ASSERT_TRUE(ImageToObjectAtHeight(chain, Eigen::Vector2d(col, row), height,
                                          Eigen::Vector3d(1000.0, 2000.0, 0.0), &X));
        Eigen::Vector2d xpk;
        ASSERT_TRUE(chain.Project(X, &xpk));
        // The residual the iteration converges to: 1e-9 relative to |x'_k|.
        EXPECT_LE((xpk - Eigen::Vector2d(col, row)).norm(), 1e-8) << col << " " << row;
        EXPECT_EQ(X[2], height);
      }
    }
  }
}

TEST(ImageToObjectAtHeight, FailsWhereThePlaneContainsTheCentre) {
  // A vertical camera and the plane through its centre: ξ = 0 on the whole
  // plane, the chain is undefined there.
  const ImageChain chain({}, {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}},
                         {});
  Eigen::Vector3d X;
  EXPECT_FALSE(ImageToObjectAtHeight(chain, Eigen::Vector2d(1.0, 2.0), 1000.0,
                                     Eigen::Vector3d(10, 10, 0), &X));
}


// F's implicit variable through U (chain.h): τ(X̄) = t*(U(X̄)) with τ_X and
// τ_XX against central differences of the solved scan time and of τ_X;
// EvaluateIdealAtTau at t* is EvaluateIdeal (kFirst); EvaluateIdealThroughU
// from U's value and derivatives is EvaluateIdeal (kSecond).
TEST(ImageChain, ImplicitScanTimeThroughAMapProjection) {
  const ImageChain chain = testing::PushbroomUtmChain();
  const Eigen::Vector3d Xbar(testing::kPushbroomUtmEasting - 12000.0,
                             testing::kPushbroomUtmNorthing + 8000.0, 700.0);
  IdealDerivatives d;
  ASSERT_TRUE(chain.EvaluateIdeal(Xbar, Order::kSecond, &d));
  ASSERT_TRUE(d.has_tau);
  const auto tau_at = [&](const Eigen::Vector3d& X) {
    Eigen::Vector3d x;
    EXPECT_TRUE(chain.ApplyU(X, &x));
    double t = 0.0;
    EXPECT_EQ(PushbroomModel::SolveScanTime(chain.F().params.data(), x, &t), ScanTimeStatus::kOk);
    return t;
  };
  EXPECT_EQ(d.tau, tau_at(Xbar));
  const auto tau_X_at = [&](const Eigen::Vector3d& X) {
    IdealDerivatives e;
    EXPECT_TRUE(chain.EvaluateIdeal(X, Order::kFirst, &e));
    return Eigen::RowVector3d(e.tau_X);
  };
  Eigen::RowVector3d tau_X_fd;
  Eigen::Matrix3d tau_XX_fd;
  const double h = 2.0;  // m
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d plus = Xbar, minus = Xbar;
    plus[a] += h;
    minus[a] -= h;
    tau_X_fd[a] = (tau_at(plus) - tau_at(minus)) / (2.0 * h);
    tau_XX_fd.row(a) = (tau_X_at(plus) - tau_X_at(minus)) / (2.0 * h);
  }
  EXPECT_TRUE(MatrixNear(d.tau_X, tau_X_fd, 1e-7));
  EXPECT_TRUE(MatrixNear(d.tau_XX, tau_XX_fd, 1e-5));
  EXPECT_GT(d.tau_XX.norm(), 0.0);

  IdealDerivatives first, at;
  ASSERT_TRUE(chain.EvaluateIdeal(Xbar, Order::kFirst, &first));
  ASSERT_TRUE(chain.EvaluateIdealAtTau(Xbar, d.tau, &at));
  EXPECT_TRUE(VectorNear(at.xp, first.xp, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(at.K, first.K, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at.J_p), Eigen::MatrixXd(first.J_p), 0.0, 0.0));
  // One line later: the line moves by one, the sample hardly.
  ASSERT_TRUE(chain.EvaluateIdealAtTau(Xbar, d.tau + chain.F().params[PushbroomKernel::kDt], &at));
  EXPECT_NEAR(at.xp[0], first.xp[0] + 1.0, 1e-9);
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at.J_p), Eigen::MatrixXd(first.J_p), 1e-3));

  IdealDerivatives through;
  ASSERT_TRUE(chain.EvaluateIdealThroughU(d.x, d.U_X, d.U_XX, &through));
  EXPECT_TRUE(VectorNear(through.xp, d.xp, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(through.K, d.K, 0.0, 0.0));
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(MatrixNear(through.R[k], d.R[k], 0.0, 0.0)) << k;
    EXPECT_TRUE(MatrixNear(through.H[k], d.H[k], 0.0, 0.0)) << k;
  }
  EXPECT_EQ(through.xi, d.xi);
  EXPECT_TRUE(MatrixNear(through.xi_XX, d.xi_XX, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(through.tau_XX, d.tau_XX, 0.0, 0.0));
  // F's columns as EvaluateIdeal's; U's (utm has no free parameter here,
  // but its columns exist) are zero.
  const int nF = chain.F().model->num_params();
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(through.J_p.middleCols(chain.F_offset(), nF)),
                         Eigen::MatrixXd(d.J_p.middleCols(chain.F_offset(), nF)), 0.0, 0.0));
  EXPECT_EQ(through.J_p.leftCols(chain.F_offset()).norm(), 0.0);

  // A frame chain has no implicit variable.
  ImageChain frame({}, {std::make_shared<FrameModel>(), FrameModel().DefaultParams()}, {});
  IdealDerivatives fd;
  ASSERT_TRUE(frame.EvaluateIdeal(Eigen::Vector3d(1.0, 2.0, -100.0), Order::kSecond, &fd));
  EXPECT_FALSE(fd.has_tau);
  EXPECT_FALSE(frame.EvaluateIdealAtTau(Eigen::Vector3d(1.0, 2.0, -100.0), 0.0, &fd));
}

// The residual space: forward corrections first, then observation-side
// ones; B(x'_k,obs) minus the forward prediction is x'_k,obs minus the
// whole chain's projection mapped through B (zero at the projection itself).
TEST(ImageChain, ObservationSideCorrectionsComeLastAndDefineTheResidualSpace) {
  std::string error;
  const auto frame = std::make_shared<FrameModel>();
  const std::vector<double> fp = FrameParams({0, 0, 0});
  std::shared_ptr<const ImageCorrection> B = MakeBrownBackwardCorrection();
  const std::vector<double> bp = {0.01, -0.02, 1e-4, 0, 0, 1e-5, -1e-5, 2e-4, 0};
  const std::vector<double> affine = {0.1, 1.0, 0.0, -0.2, 0.0, 1.0};
  std::shared_ptr<const ImageCorrection> A = std::make_shared<AffineCorrection>();
  EXPECT_FALSE(ImageChain({}, {frame, fp}, {{B, bp}, {A, affine}}).Check(&error));
  EXPECT_NE(error.find("corrects the ideal point but follows 'brown-backward'"), std::string::npos)
      << error;
  const ImageChain chain({}, {frame, fp}, {{A, affine}, {B, bp}});
  ASSERT_TRUE(chain.Check(&error)) << error;
  EXPECT_TRUE(chain.corrects_observation());
  const Eigen::Vector3d X(12.0, -7.0, 40.0);
  Eigen::Vector2d xpk, xp, predicted, corrected;
  ASSERT_TRUE(chain.Project(X, &xpk));  // A then B⁻¹ (Newton)
  ASSERT_TRUE(chain.ProjectIdeal(X, &xp));
  ASSERT_TRUE(chain.CorrectToResidualSpace(xp, &predicted));
  ChainParamJacobian<2> B_p;
  ASSERT_TRUE(chain.ObservationToResidualSpace(xpk, &corrected, &B_p));
  EXPECT_LT((corrected - predicted).norm(), 1e-10);
  EXPECT_EQ(B_p.cols(), 6 + 9);
  EXPECT_EQ(B_p.leftCols(6).norm(), 0.0);  // the affine's columns: not B's
}

}  // namespace
}  // namespace uniat::models
