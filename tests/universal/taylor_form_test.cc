// The universal Taylor form (taylor_form.h): segment fields and form values
// against the composite vectors, the rigid solution (frame camera in a
// cartesian system: exact with one segment), the third-order remainder of a
// non-linear U, the horizon guard and the form's Jacobian.

#include "universal/taylor_form.h"

#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "models/chain_vectors.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/taking/frame_model.h"
#include "models/transforms/helmert_transform.h"
#include "models/transforms/identity_transform.h"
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
// Reference vectors: segment fields and the form at the taylor_points.

void CheckSegmentVectors(const std::string& file_name, bool with_U) {
  const Json file = testing::LoadVectors(file_name);
  testing::ExpectVectorParamOrder(file, with_U);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const testing::VectorChain v = testing::MakeVectorChain(file, c);
    const Json& s = c["segment"];
    const Eigen::Vector3d centre = JsonVector(s["centre"]);
    TaylorSegment seg;
    ASSERT_TRUE(TaylorSegment::Build(v.chain, centre, &seg));
    EXPECT_EQ(seg.Xbar0, centre);
    const Eigen::VectorXd x0 = JsonVector(s["x0"]);
    // README tolerances: x'0 and ξ0 are values (1e-9 relative), K and the
    // dξ linear coefficients first derivatives (1e-7), R and the dξ
    // quadratic coefficients second derivatives (1e-6), all row-wise.
    EXPECT_TRUE(VectorNear(seg.xp0, x0, 0.0, 1e-9 * x0.norm()));
    EXPECT_TRUE(MatrixNear(seg.K, JsonMatrix(s["K"]), 1e-7));
    // For U = identity R is exactly 0 in the file and must be here (floor 0).
    EXPECT_TRUE(HessianNear(seg.R, JsonHessian(s["R"]), 1e-6));
    const double xi0 = s["xi0"];
    EXPECT_NEAR(seg.xi0, xi0, 1e-9 * std::abs(xi0));
    EXPECT_TRUE(MatrixNear(seg.xi_lin, JsonVector(s["dxi_lin"]).transpose(), 1e-7));
    EXPECT_TRUE(MatrixNear(seg.xi_quad, JsonMatrix(s["dxi_quad"]), 1e-6));
    EXPECT_TRUE(seg.has_ratio);
    EXPECT_TRUE(seg.valid);
    EXPECT_EQ(seg.has_R, with_U);  // frame ∘ identity: R ≡ 0, skipped
    EXPECT_EQ(seg.has_xi_quad, with_U);
    EXPECT_EQ(seg.exact, !with_U);  // the rigid solution

    ASSERT_GE(c["taylor_points"].size(), 10u);
    for (const Json& t : c["taylor_points"]) {
      const Eigen::Vector3d X = JsonVector(t["point"]);
      const double distance = t["distance"];
      SCOPED_TRACE(::testing::Message() << "distance " << distance);
      Eigen::Vector2d form, rigorous;
      ASSERT_TRUE(v.chain.ProjectIdeal(X, &rigorous));
      // A point behind the camera or near its horizon, (ξ0 + dξ)/ξ0 <= 0.05,
      // is refused by design unless the segment is exact (taylor_form.h;
      // DESIGN.md "Refuse a segment where ξ0 + dξ nears zero"). One identity
      // point lies behind the camera (ratio −0.21): exact, so it must hold.
      const double ratio = (xi0 + t["dxi"].get<double>()) / xi0;
      if (!seg.exact && !(ratio > TaylorSegment::kMinDenominatorRatio)) {
        EXPECT_FALSE(seg.Evaluate(X, &form)) << "ratio " << ratio;
        continue;
      }
      ASSERT_TRUE(seg.Evaluate(X, &form)) << "ratio " << ratio;
      const Eigen::VectorXd taylor = JsonVector(t["taylor"]);
      const double scale = taylor.norm();  // |x'|
      // README: the form to 1e-9 relative to |x'|.
      EXPECT_TRUE(VectorNear(form, taylor, 0.0, 1e-9 * scale));
      // The remainder (form − rigorous) is a difference of nearly equal
      // numbers: an absolute floor of 1e-12 |x'| (README), and 1e-6 of itself
      // where it is large (third order, up to ~1e-7 |x'| at 2 km). For U =
      // identity it is zero: rounding at every distance, the floor alone.
      const Eigen::VectorXd remainder = JsonVector(t["remainder"]);
      EXPECT_TRUE(VectorNear(form - rigorous, remainder, 1e-6, 1e-12 * scale));
      // dξ of the form (DESIGN.md: carries U's second-order term).
      const Eigen::Vector3d dX = X - seg.Xbar0;
      const double dxi = seg.xi_lin.dot(dX) + 0.5 * dX.dot(seg.xi_quad * dX);
      EXPECT_NEAR(dxi, t["dxi"].get<double>(), 1e-9 * std::abs(xi0));
    }
  }
}

TEST(TaylorSegment, ReferenceVectorsFrameIdentity) {
  CheckSegmentVectors("chain_frame_identity.json", false);
}

TEST(TaylorSegment, ReferenceVectorsFrameCurvatureRefraction) {
  CheckSegmentVectors("chain_frame_curvref.json", true);
}

// ---------------------------------------------------------------------------
// A digital aerial camera: c = 10000 px, image ±5000 × ±3500 px, 1500 m
// above ground at heights 0..300 m, slightly tilted.

constexpr double kCpx = 10000.0;
const Eigen::Vector3d kEye(1000.0, 2000.0, 1500.0);
constexpr double kOmega = 0.03, kPhi = -0.02, kKappa = 0.7;

std::vector<double> PixelFrameOpk() {
  return {kEye[0], kEye[1], kEye[2], kOmega, kPhi, kKappa, kCpx, 2.5, -1.5};
}

// A Helmert from a façade-like local system X̄ into the cartesian one.
const std::vector<double> kHelmert = {1050.0, 1950.0, 20.0, 0.9998, 0.02, 0.01, -0.4};

ImageChain PixelChain(std::vector<Stage<ObjectTransform>> U) {
  ImageChain chain(std::move(U),
                   {std::make_shared<FrameModel>(), testing::FrameParamsFromOpk(PixelFrameOpk())},
                   {});
  std::string error;
  EXPECT_TRUE(chain.Check(&error)) << error;
  return chain;
}

// x = x_T + m R(Ω, Φ, Κ) X̄, written out.
Eigen::Vector3d HelmertOf(const std::vector<double>& p, const Eigen::Vector3d& X) {
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  RotationFromOmegaPhiKappa(p[4], p[5], p[6], R.data());
  return Eigen::Vector3d(p[0], p[1], p[2]) + p[3] * (R * X);
}

// Object points seen at a grid of image points over the whole format, at
// heights 0, 150 and 300 m (by ImageToObjectAtHeight, tested in chain_test).
std::vector<Eigen::Vector3d> ImageGridPoints(const ImageChain& chain,
                                             const Eigen::Vector3d& start) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 6; ++j) {
      for (double h : {0.0, 150.0, 300.0}) {
        Eigen::Vector3d X;
        const Eigen::Vector2d xp(-5000.0 + 1250.0 * i + 2.5, -3500.0 + 3500.0 / 3 * j - 1.5);
        EXPECT_TRUE(ImageToObjectAtHeight(chain, xp, h, start, &X));
        out.push_back(X);
      }
    }
  }
  return out;
}

// Points `distance` from `centre` in random directions.
std::vector<Eigen::Vector3d> PointsAtDistance(const Eigen::Vector3d& centre, double distance,
                                              int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(centre + distance * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
  }
  return out;
}

void CheckRigidSolution(const ImageChain& chain,
                        const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& U) {
  // One segment at the footprint centre (the image centre at 150 m).
  Eigen::Vector3d centre;
  ASSERT_TRUE(ImageToObjectAtHeight(chain, Eigen::Vector2d(2.5, -1.5), 150.0,
                                    Eigen::Vector3d(kEye[0], kEye[1], 0.0), &centre));
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, centre, &seg));
  EXPECT_FALSE(seg.has_R);        // R ≡ 0: skipped
  EXPECT_FALSE(seg.has_xi_quad);  // affine U: dξ is linear
  EXPECT_TRUE(seg.has_ratio);
  EXPECT_TRUE(seg.exact);

  std::vector<Eigen::Vector3d> points = ImageGridPoints(chain, centre);
  const std::vector<Eigen::Vector3d> far = PointsAtDistance(centre, 1000.0, 300, 41);
  points.insert(points.end(), far.begin(), far.end());
  double worst = 0.0;
  for (const Eigen::Vector3d& X : points) {
    Eigen::Vector2d form;
    ASSERT_TRUE(seg.Evaluate(X, &form)) << "X = " << X.transpose();
    const Eigen::Vector2d truth = testing::Collinearity(PixelFrameOpk(), U(X));
    worst = std::max(worst, (form - truth).norm());
    // 1e-9 px: the form is exact, so only rounding remains (~1e-12 px for
    // terms of ~1e4 px); a second-order error would be ~px here.
    EXPECT_LE((form - truth).norm(), 1e-9) << "X = " << X.transpose()
                                           << ", |dX| = " << (X - centre).norm();
    // Its Jacobian is the chain's, exactly too.
    Eigen::Vector2d xp;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(seg.EvaluateWithJacobian(X, &xp, &J));
    EXPECT_EQ(xp, form);
    ChainDerivatives d;
    ASSERT_TRUE(chain.Evaluate(X, Order::kFirst, &d));
    EXPECT_TRUE(MatrixNear(J, d.J_X, 1e-11));  // rounding of the ratio
  }
  // The 1 km points are far outside the image (some beyond 2× the format),
  // yet exact: the rigid solution holds for every dX.
  std::cout << "rigid solution: worst |form − collinearity| = " << worst << " px over "
            << points.size() << " points\n";
}

TEST(TaylorSegment, RigidSolutionFrameIdentity) {
  const ImageChain chain = PixelChain({});
  EXPECT_TRUE(chain.IsAffineU());
  CheckRigidSolution(chain, [](const Eigen::Vector3d& X) { return X; });
}

TEST(TaylorSegment, RigidSolutionFrameExplicitIdentity) {
  const ImageChain chain = PixelChain({{std::make_shared<IdentityTransform>(), {}}});
  CheckRigidSolution(chain, [](const Eigen::Vector3d& X) { return X; });
}

TEST(TaylorSegment, RigidSolutionFrameHelmert) {
  const ImageChain chain =
      PixelChain({{std::shared_ptr<const ObjectTransform>(MakeHelmertTransform()), kHelmert}});
  EXPECT_TRUE(chain.IsAffineU());
  CheckRigidSolution(chain, [](const Eigen::Vector3d& X) { return HelmertOf(kHelmert, X); });
}

// ---------------------------------------------------------------------------
// Non-linear U: frame ∘ curvature-refraction.

ImageChain CurvRefChain(double R, double k) {
  return PixelChain({{std::shared_ptr<const ObjectTransform>(MakeCurvatureRefractionTransform()),
                      {kEye[0] - 3000.0, kEye[1] + 2000.0, R, k}}});
}

double FormError(const TaylorSegment& seg, const ImageChain& chain, const Eigen::Vector3d& X) {
  Eigen::Vector2d form, rigorous;
  EXPECT_TRUE(seg.Evaluate(X, &form));
  EXPECT_TRUE(chain.ProjectIdeal(X, &rigorous));
  return (form - rigorous).norm();
}

TEST(TaylorSegment, RemainderIsThirdOrder) {
  // The form is second order: its error is O(|dX̄|³), so halving dX̄ divides
  // it by ~8. In frame ∘ curvature-refraction the curvature term is exactly
  // quadratic and captured exactly (next test); the remainder comes from the
  // refraction term's dependence on Z − Z0, whose expansion parameter is
  // d/|Z − Z0| (~1400 m here). Up to d = 50 m the fourth-order term moves the
  // ratio by < 20% (measured: 8.0..9.7), beyond it the ratio climbs (14 at
  // 200 m), so [6, 10] is checked from 50 m down, as long as the error stays
  // 100× above the rounding of x' (~1e-12 px for |x'| ~ 5000 px): the real
  // earth with k = 1e-4 for 3 halvings, and k = 1e-3 (10× the error, the
  // same ratios) for 4.
  struct Variant {
    double R, k;
    int halvings;
  };
  for (const Variant& v : {Variant{6.371e6, 1e-4, 3}, Variant{2e5, 1e-3, 4}}) {
    const ImageChain chain = CurvRefChain(v.R, v.k);
    const Eigen::Vector3d centre(kEye[0] + 100.0, kEye[1] - 50.0, 100.0);
    TaylorSegment seg;
    ASSERT_TRUE(TaylorSegment::Build(chain, centre, &seg));
    ASSERT_TRUE(seg.has_R);
    ASSERT_TRUE(seg.has_xi_quad);
    for (const Eigen::Vector3d& u :
         {Eigen::Vector3d(0.6, -0.7, 0.2), Eigen::Vector3d(-0.3, -0.2, 0.9),
          Eigen::Vector3d(1.0, 0.4, -0.5), Eigen::Vector3d(0.1, 1.0, 0.3)}) {
      SCOPED_TRACE(::testing::Message() << "R = " << v.R << ", k = " << v.k << ", direction "
                                        << u.transpose());
      const Eigen::Vector3d dir = u.normalized();
      double d = 50.0;
      double previous = FormError(seg, chain, centre + d * dir);
      for (int halving = 0; halving < v.halvings; ++halving) {
        d /= 2;
        const double e = FormError(seg, chain, centre + d * dir);
        ASSERT_GT(e, 1e-10) << "at d = " << d << ": too close to rounding to measure";
        const double ratio = previous / e;
        EXPECT_GE(ratio, 6.0) << "d = " << d;
        EXPECT_LE(ratio, 10.0) << "d = " << d;
        previous = e;
      }
    }
  }
}

TEST(TaylorSegment, QuadraticUIsCapturedExactly) {
  // Curvature alone (k = 0) makes U exactly quadratic in X̄; F∘U is then a
  // ratio of quadratics, which the form reproduces exactly because dξ carries
  // U's second-order term (DESIGN.md). Without the ξ_quad term the error at
  // 1 km would be ~(1000²/2R)·(c/H)·tan ≈ px on this exaggerated sphere.
  const ImageChain chain = CurvRefChain(2e5, 0.0);
  const Eigen::Vector3d centre(kEye[0] + 100.0, kEye[1] - 50.0, 100.0);
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, centre, &seg));
  ASSERT_TRUE(seg.has_xi_quad);
  for (const Eigen::Vector3d& X : PointsAtDistance(centre, 1000.0, 200, 42)) {
    // Rounding only: terms of ~1e4 px, the quadratic terms ~10 px.
    EXPECT_LE(FormError(seg, chain, X), 1e-9) << "X = " << X.transpose();
  }
  // The same points through a form without ξ_quad are off by far more.
  TaylorSegment no_quad = seg;
  no_quad.has_xi_quad = false;
  double worst = 0.0;
  for (const Eigen::Vector3d& X : PointsAtDistance(centre, 1000.0, 50, 43)) {
    worst = std::max(worst, FormError(no_quad, chain, X));
  }
  EXPECT_GT(worst, 1e-2);
}

// ---------------------------------------------------------------------------
// Guards and the Jacobian.

TEST(TaylorSegment, NonExactFormRefusesPointsNearTheHorizon) {
  // A non-exact form (curvature-refraction) refuses (ξ0 + dξ)/ξ0 <= 0.05:
  // near the horizon its ratio factor amplifies the truncation without
  // bound. Vertical camera at (0, 0, 1000), centre (0, 0, 0): ξ0 ≈ −1000
  // and dξ ≈ ΔZ (+ the tiny curvature term), so ΔZ = 940 m gives ≈ 0.06
  // and 960 m ≈ 0.04.
  const ImageChain chain({{std::shared_ptr<const ObjectTransform>(
                               MakeCurvatureRefractionTransform()),
                           {0.0, 0.0, 6.371e6, 1e-4}}},
                         {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}},
                         {});
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, Eigen::Vector3d(0, 0, 0), &seg));
  EXPECT_FALSE(seg.exact);
  Eigen::Vector2d xp;
  Eigen::Matrix<double, 2, 3> J;
  const Eigen::Vector3d ok(1, 1, 940), near(1, 1, 960), behind(1, 1, 1100);
  auto ratio = [&](const Eigen::Vector3d& X) {
    const Eigen::Vector3d dX = X - seg.Xbar0;
    return (seg.xi0 + seg.xi_lin.dot(dX) + 0.5 * dX.dot(seg.xi_quad * dX)) / seg.xi0;
  };
  ASSERT_GT(ratio(ok), 0.055);
  ASSERT_LT(ratio(near), 0.045);
  EXPECT_TRUE(seg.Evaluate(ok, &xp));
  EXPECT_TRUE(seg.EvaluateWithJacobian(ok, &xp, &J));
  EXPECT_FALSE(seg.Evaluate(near, &xp));
  EXPECT_FALSE(seg.EvaluateWithJacobian(near, &xp, &J));
  EXPECT_FALSE(seg.Evaluate(behind, &xp));
  EXPECT_FALSE(seg.EvaluateWithJacobian(behind, &xp, &J));
}

TEST(TaylorSegment, ExactFormHoldsBehindTheCamera) {
  // The rigid solution is exact for every X̄, behind the camera too (where
  // collinearity is still defined); only ξ0 + dξ = 0, the principal plane,
  // is refused. Vertical camera at (0, 0, 1000): ξ = Z − 1000.
  const ImageChain chain({}, {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}},
                         {});
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, Eigen::Vector3d(0, 0, 0), &seg));
  EXPECT_TRUE(seg.exact);
  EXPECT_DOUBLE_EQ(seg.xi0, -1000.0);
  const Eigen::Vector3d points[] = {{10, -20, 960}, {10, -20, 999.9}, {10, -20, 1100},
                                    {-300, 40, 5000}};
  for (const Eigen::Vector3d& X : points) {
    Eigen::Vector2d form, rigorous;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(seg.Evaluate(X, &form)) << X.transpose();
    ASSERT_TRUE(seg.EvaluateWithJacobian(X, &form, &J)) << X.transpose();
    ASSERT_TRUE(chain.ProjectIdeal(X, &rigorous));
    // Exact: rounding of terms up to ~2e5 (at 0.1 m from the plane).
    EXPECT_TRUE(VectorNear(form, rigorous, 0.0, 1e-12 * rigorous.norm())) << X.transpose();
    ChainDerivatives d;
    ASSERT_TRUE(chain.Evaluate(X, Order::kFirst, &d));
    EXPECT_TRUE(MatrixNear(J, d.J_X, 1e-10)) << X.transpose();
  }
  Eigen::Vector2d xp;
  EXPECT_FALSE(seg.Evaluate(Eigen::Vector3d(10, -20, 1000), &xp));  // ξ = 0
}

TEST(TaylorSegment, InvalidSegmentRefusesEverything) {
  const ImageChain chain = CurvRefChain(6.371e6, 1e-4);
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, Eigen::Vector3d(kEye[0], kEye[1], 100.0), &seg));
  seg.valid = false;
  Eigen::Vector2d xp;
  Eigen::Matrix<double, 2, 3> J;
  EXPECT_FALSE(seg.Evaluate(seg.Xbar0, &xp));
  EXPECT_FALSE(seg.EvaluateWithJacobian(seg.Xbar0, &xp, &J));
}

TEST(TaylorSegment, BuildFailsWhereTheChainIsUndefined) {
  // The centre in the camera's principal plane (ξ = 0).
  const ImageChain chain({}, {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}},
                         {});
  TaylorSegment seg;
  EXPECT_FALSE(TaylorSegment::Build(chain, Eigen::Vector3d(50, 0, 1000), &seg));
  // And at the camera height of a curvature-refraction chain (U undefined).
  const ImageChain cr = CurvRefChain(6.371e6, 1e-4);
  EXPECT_FALSE(TaylorSegment::Build(cr, Eigen::Vector3d(0, 0, kEye[2]), &seg));
}

TEST(TaylorSegment, JacobianMatchesCentralDifferences) {
  // Curvature and refraction exaggerated so that the R and ξ_quad terms of
  // the Jacobian matter. Central differences of the form with h = 0.01 m
  // (truncation ~(h/D)² ≈ 1e-10, cancellation ~ε·|x'|/h ≈ 1e-10 px per
  // px/m): 1e-7 row-wise.
  const ImageChain chain = CurvRefChain(2e4, 1e-3);
  const Eigen::Vector3d centre(kEye[0] - 200.0, kEye[1] + 100.0, 150.0);
  TaylorSegment seg;
  ASSERT_TRUE(TaylorSegment::Build(chain, centre, &seg));
  Eigen::Vector2d xp;
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(seg.EvaluateWithJacobian(centre, &xp, &J));
  EXPECT_EQ(xp, seg.xp0);  // dX̄ = 0: x'0 and K exactly
  EXPECT_EQ(J, seg.K);
  for (const Eigen::Vector3d& X : PointsAtDistance(centre, 600.0, 20, 44)) {
    ASSERT_TRUE(seg.EvaluateWithJacobian(X, &xp, &J));
    Eigen::Vector2d value;
    ASSERT_TRUE(seg.Evaluate(X, &value));
    EXPECT_TRUE(VectorNear(xp, value, 0.0, 1e-12 * value.norm()));  // the same arithmetic
    auto f = [&](const Eigen::VectorXd& Xv) {
      Eigen::Vector2d out;
      EXPECT_TRUE(seg.Evaluate(Eigen::Vector3d(Xv), &out));
      return Eigen::VectorXd(out);
    };
    EXPECT_TRUE(MatrixNear(J, testing::CentralDifference(f, X, Eigen::VectorXd::Constant(3, 0.01)),
                           1e-7));
  }
}

// A quadratic F without a denominator: x'0 = a·x0 + x1², x'1 = x0·x2
// (camera units per m), analytic.
class QuadraticProjection final : public TakingModel {
 public:
  QuadraticProjection() : info_(1) {
    info_[0].name = "a";
    info_[0].unit = "iu/m";
  }
  std::string name() const override { return "quadratic"; }
  std::string description() const override { return "test: quadratic projection"; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool Project(const double* p, const Eigen::Vector3d& x, Eigen::Vector2d* xp) const override {
    *xp = Eigen::Vector2d(p[0] * x[0] + x[1] * x[1], x[0] * x[2]);
    return true;
  }
  bool Evaluate(const double* p, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override {
    Project(p, x, &d->xp);
    d->F_x << p[0], 2 * x[1], 0, x[2], 0, x[0];
    d->F_p.resize(2, 1);
    d->F_p << x[0], 0;
    d->has_ratio = false;
    d->F_xx[0] << 0, 0, 0, 0, 2, 0, 0, 0, 0;
    d->F_xx[1] << 0, 0, 1, 0, 0, 0, 1, 0, 0;
    d->R_F = d->F_xx;
    d->xi = 1.0;
    return true;
  }
  bool ProjectionCentre(const double*, Eigen::Vector3d*, ParamJacobian<3>*) const override {
    return false;
  }

 private:
  std::vector<ParamInfo> info_;
};

TEST(TaylorSegment, PlainSecondOrderFormWithoutRatio) {
  // No denominator: ξ0/(ξ0 + dξ) ≡ 1 and R is the full Hessian, so a
  // quadratic F through an affine U is reproduced exactly.
  for (bool helmert : {false, true}) {
    std::vector<Stage<ObjectTransform>> U;
    if (helmert) {
      U.push_back({std::shared_ptr<const ObjectTransform>(MakeHelmertTransform()), kHelmert});
    }
    const ImageChain chain(std::move(U), {std::make_shared<QuadraticProjection>(), {0.7}}, {});
    const Eigen::Vector3d centre(3.0, -2.0, 5.0);
    TaylorSegment seg;
    ASSERT_TRUE(TaylorSegment::Build(chain, centre, &seg));
    EXPECT_FALSE(seg.has_ratio);
    EXPECT_TRUE(seg.has_R);
    EXPECT_EQ(seg.xi0, 1.0);
    for (const Eigen::Vector3d& X : PointsAtDistance(centre, 50.0, 20, 45)) {
      Eigen::Vector2d form, rigorous;
      ASSERT_TRUE(seg.Evaluate(X, &form));
      ASSERT_TRUE(chain.ProjectIdeal(X, &rigorous));
      // Exact but for rounding of terms of ~|x'| (~4e6 with Helmert's
      // offsets of ~2000 m): 1e-12 relative; a wrong second-order term would
      // be off by ~|dX̄|² = 2500.
      EXPECT_TRUE(VectorNear(form, rigorous, 0.0, 1e-12 * (1.0 + rigorous.norm())));
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(seg.EvaluateWithJacobian(X, &form, &J));
      ChainDerivatives d;
      ASSERT_TRUE(chain.Evaluate(X, Order::kFirst, &d));
      EXPECT_TRUE(MatrixNear(J, d.J_X, 1e-10));
    }
  }
}


// The scan-time form of a pushbroom segment (paper eq. 12): its error
// against the solved t* is of third order (halving dX̄ divides it by ~8), and
// the parameter Jacobian at the predicted τ (IdealParamJacobian) is the
// chain's at the point to the size of that error; with u_fixed it is F alone
// at the segment's x ≈ U(X̄) with U's columns zero.
TEST(TaylorSegment, PushbroomScanTimeFormIsOfSecondOrder) {
  const ImageChain chain = testing::PushbroomUtmChain();
  const Eigen::Vector3d X0(testing::kPushbroomUtmEasting + 3000.0,
                           testing::kPushbroomUtmNorthing - 5000.0, 1000.0);
  TaylorSegment segment;
  ASSERT_TRUE(TaylorSegment::Build(chain, X0, &segment));
  ASSERT_TRUE(segment.has_tau);
  const double dt = chain.F().params[PushbroomKernel::kDt];
  const auto tau_error = [&](const Eigen::Vector3d& dX) {
    IdealDerivatives d;
    EXPECT_TRUE(chain.EvaluateIdeal(X0 + dX, Order::kFirst, &d));
    return std::abs(segment.PredictTau(X0 + dX) - d.tau);
  };
  EXPECT_EQ(segment.PredictTau(X0), segment.tau0);
  const Eigen::Vector3d dX(4000.0, -3000.0, 800.0);
  const double e_full = tau_error(dX), e_half = tau_error(0.5 * dX);
  EXPECT_GT(e_full, 0.0);
  EXPECT_LT(e_full, 1e-3 * dt);  // within 1e-3 lines 5 km away, as the line
  EXPECT_NEAR(e_full / e_half, 8.0, 1.5);

  const int nU = chain.F_offset(), nF = chain.F().model->num_params();
  for (const Eigen::Vector3d& step :
       std::vector<Eigen::Vector3d>{Eigen::Vector3d(0.0, 0.0, 0.0), dX, -0.7 * dX}) {
    const Eigen::Vector3d X = X0 + step;
    // u_fixed: F alone at x ≈ U(X̄), the same to U's third-order remainder.
    IdealDerivatives at_tau;
    ASSERT_TRUE(chain.EvaluateIdealAtTau(X, segment.PredictTau(X), &at_tau));
    ChainParamJacobian<2> J_p, J_fixed;
    ASSERT_TRUE(segment.IdealParamJacobian(chain, X, /*u_fixed=*/false, &J_p));
    ASSERT_TRUE(segment.IdealParamJacobian(chain, X, /*u_fixed=*/true, &J_fixed));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(J_fixed.middleCols(nU, nF)),
                                     Eigen::MatrixXd(at_tau.J_p.middleCols(nU, nF)), 1e-6, 1e-12));
    EXPECT_EQ(J_fixed.leftCols(nU).norm(), 0.0);
    // Against the chain at t*: the Jacobian a fraction of a line away. A
    // column that nearly vanishes at t* (∂s/∂κ0 ∝ d1 = 0, ∂ℓ/∂C3 ∝ t³ near
    // t = 0) changes relatively more, hence the floor of 1e-6 of the largest.
    IdealDerivatives d;
    ASSERT_TRUE(chain.EvaluateIdeal(X, Order::kFirst, &d));
    const double floor = 1e-6 * d.J_p.middleCols(nU, nF).cwiseAbs().maxCoeff();
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(J_p.middleCols(nU, nF)),
                                     Eigen::MatrixXd(d.J_p.middleCols(nU, nF)), 1e-4, floor));
  }
  // A wrong scan time gives a wrong Jacobian: the τ form is what is used.
  TaylorSegment shifted = segment;
  shifted.tau0 += 300.0 * dt;
  ChainParamJacobian<2> J_right, J_wrong;
  ASSERT_TRUE(segment.IdealParamJacobian(chain, X0 + dX, false, &J_right));
  ASSERT_TRUE(shifted.IdealParamJacobian(chain, X0 + dX, false, &J_wrong));
  EXPECT_FALSE(testing::ColumnsNear(Eigen::MatrixXd(J_wrong), Eigen::MatrixXd(J_right), 1e-4));
}

// Reform after F's parameters moved: the segment Build would give, without
// evaluating U again.
TEST(TaylorSegment, ReformThroughTheUExpansionEqualsBuild) {
  ImageChain chain = testing::PushbroomUtmChain();
  const Eigen::Vector3d X0(testing::kPushbroomUtmEasting - 8000.0,
                           testing::kPushbroomUtmNorthing + 2000.0, 300.0);
  TaylorSegment before;
  ASSERT_TRUE(TaylorSegment::Build(chain, X0, &before));
  chain.mutable_F_params()[PushbroomKernel::kC0x] += 15.0;
  chain.mutable_F_params()[PushbroomKernel::kOmega0] += 2e-5;
  chain.Refresh();
  TaylorSegment built, reformed;
  ASSERT_TRUE(TaylorSegment::Build(chain, X0, &built));
  ASSERT_TRUE(TaylorSegment::Reform(chain, before, &reformed));
  EXPECT_GT(std::abs(built.xp0[1] - before.xp0[1]), 0.1);
  EXPECT_TRUE(VectorNear(reformed.xp0, built.xp0, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(reformed.K, built.K, 0.0, 0.0));
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(MatrixNear(reformed.R[k], built.R[k], 0.0, 0.0));
  EXPECT_EQ(reformed.xi0, built.xi0);
  EXPECT_TRUE(MatrixNear(reformed.xi_quad, built.xi_quad, 0.0, 0.0));
  EXPECT_EQ(reformed.tau0, built.tau0);
  EXPECT_TRUE(MatrixNear(reformed.tau_R, built.tau_R, 0.0, 0.0));
  EXPECT_TRUE(VectorNear(reformed.x0, built.x0, 0.0, 0.0));
  EXPECT_EQ(reformed.has_U, built.has_U);
}

}  // namespace
}  // namespace uniat::models
