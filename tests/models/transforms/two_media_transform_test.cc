// Two-media refraction U (two_media_transform.h), all three variants: the
// rigorous interface point against twomedia.json (value, Jacobian, Hessian,
// parameter and viewpoint Jacobian, r to rounding), the one-step formula
// against the file's one_step block, the virtual point against the interface
// point through a frame camera, frame ∘ two-media against
// chain_frame_twomedia.json, central differences, the nadir, points above
// the interface and the error paths.

#include "models/transforms/two_media_transform.h"

#include <cmath>
#include <memory>
#include <iostream>
#include <random>

#include <Eigen/Geometry>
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

// twomedia.json's parameters are the viewpoint X0 Y0 Z0 followed by U's
// three (z_w n_a n_b).
struct TwoMediaCase {
  std::vector<double> params;  // z_w n_a n_b
  Eigen::Vector3d eye;         // X0 Y0 Z0
  Eigen::Vector3d X;
};

TwoMediaCase Split(const Json& file, const Json& c) {
  const std::vector<double> all = JsonParams(file, c);
  return {std::vector<double>(all.begin() + 3, all.end()), Eigen::Vector3d(all[0], all[1], all[2]),
          JsonVector(c["point"])};
}

std::unique_ptr<ObjectTransform> Make(TwoMediaOutput v) {
  switch (v) {
    case TwoMediaOutput::kVirtualPoint:
      return MakeTwoMediaTransform();
    case TwoMediaOutput::kInterfacePoint:
      return MakeTwoMediaInterfaceTransform();
    case TwoMediaOutput::kOneStep:
      return MakeTwoMediaOneStepTransform();
  }
  return nullptr;
}

const TwoMediaOutput kAllVariants[] = {TwoMediaOutput::kVirtualPoint,
                                       TwoMediaOutput::kInterfacePoint, TwoMediaOutput::kOneStep};

TEST(TwoMediaTransform, Description) {
  const char* names[] = {"two-media", "two-media-interface", "two-media-one-step"};
  for (int v = 0; v < 3; ++v) {
    const auto U = Make(kAllVariants[v]);
    EXPECT_EQ(U->name(), names[v]);
    EXPECT_TRUE(U->uses_eye());
    EXPECT_FALSE(U->is_affine());
    ASSERT_EQ(U->num_params(), 3);
    const char* params[] = {"z_w", "n_a", "n_b"};
    const char* units[] = {"m", "1", "1"};
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(U->params_info()[i].name, params[i]);
      EXPECT_EQ(U->params_info()[i].unit, units[i]);
      EXPECT_FALSE(U->params_info()[i].adjustable);
    }
    EXPECT_EQ(U->DefaultParams(), (std::vector<double>{0.0, 1.0, 1.34}));
    // Registered under the same name.
    const auto R = DefaultRegistry().MakeTransform(names[v]);
    ASSERT_NE(R, nullptr) << names[v];
    EXPECT_EQ(R->name(), names[v]);
  }
}

// ---------------------------------------------------------------------------
// The rigorous interface point P_G against twomedia.json.

TEST(TwoMediaTransform, InterfacePointReferenceVectors) {
  const auto U = MakeTwoMediaInterfaceTransform();
  const Json file = testing::LoadVectors("twomedia.json");
  ASSERT_EQ(file["param_order"], Json({"X0", "Y0", "Z0", "z_w", "n_a", "n_b"}));
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const TwoMediaCase t = Split(file, c);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(t.params.data(), t.eye.data(), t.X, Order::kSecond, &d));
    // README: values 1e-9 relative, Jacobians 1e-7 and Hessians 1e-6
    // row-wise; the z row is exactly z_w (derivatives exactly 0 but ∂/∂z_w = 1).
    EXPECT_TRUE(VectorNear(d.x, JsonVector(c["value"]), 1e-9));
    EXPECT_TRUE(MatrixNear(d.U_X, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.U_XX, JsonHessian(c["hessian"]), 1e-6));
    // File order: the viewpoint, then z_w n_a n_b.
    Eigen::MatrixXd ours(3, 6);
    ours << d.U_eye, Eigen::MatrixXd(d.U_p);
    const Eigen::MatrixXd J_p = JsonMatrix(c["jacobian_params"]);
    EXPECT_TRUE(MatrixNear(ours, J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(ours, J_p, 1e-7));
    Eigen::Vector3d x;
    ASSERT_TRUE(U->Apply(t.params.data(), t.eye.data(), t.X, &x));
    EXPECT_EQ(x, d.x);

    // r to rounding (README: iterative solvers 1e-12 relative), and the
    // case's geometry as the file states it.
    double r;
    ASSERT_TRUE(TwoMediaRefractionRadius(t.params.data(), t.eye, t.X, &r));
    EXPECT_NEAR(r, c["r"].get<double>(), 1e-12 * c["r"].get<double>());
    EXPECT_NEAR((t.X - t.eye).head<2>().norm(), c["F"].get<double>(), 1e-12 * c["F"].get<double>());
    EXPECT_NEAR(t.eye[2] - t.params[0], c["h"].get<double>(), 1e-12 * c["h"].get<double>());
    EXPECT_NEAR(t.params[0] - t.X[2], c["d"].get<double>(), 1e-12 * c["d"].get<double>());
    // Snell's law at our r: n_a sin θ_a = n_b sin θ_b with tan θ_b = (F − r)/d.
    const double h = c["h"], depth = c["d"], F = c["F"];
    const double sin_a = r / std::hypot(r, h), sin_b = (F - r) / std::hypot(F - r, depth);
    EXPECT_NEAR(t.params[1] * sin_a, t.params[2] * sin_b, 1e-13);
    EXPECT_NEAR(std::asin(sin_a), c["theta_a"].get<double>(), 1e-12);
    EXPECT_NEAR(std::asin(sin_b), c["theta_b"].get<double>(), 1e-12);
  }
}

// The paper's one-step formula (eq. 17) against the file's one_step block:
// r0 and r, the value, its error against the rigorous solution and its
// Jacobian. The largest error in the file is what DESIGN/docs quote.
TEST(TwoMediaTransform, OneStepReferenceVectors) {
  const auto U = MakeTwoMediaOneStepTransform();
  const auto rigorous = MakeTwoMediaInterfaceTransform();
  const Json file = testing::LoadVectors("twomedia.json");
  double max_error = 0.0;
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const TwoMediaCase t = Split(file, c);
    const Json& o = c["one_step"];
    // q0 and the one-step q from the kernel, as r = q·F.
    const double N = t.params[2] / t.params[1];
    const double h = t.eye[2] - t.params[0], depth = t.params[0] - t.X[2];
    const double F2 = (t.X - t.eye).head<2>().squaredNorm();
    const double cc = depth / (h * N), a = (N * N - 1.0) / (N * N * h * h);
    EXPECT_NEAR(std::sqrt(F2) / (1.0 + cc), o["r0"].get<double>(), 1e-12 * o["r0"].get<double>());
    double q;
    ASSERT_TRUE(TwoMediaKernel<TwoMediaOutput::kOneStep>::Ratio(cc, a, F2, &q));
    const double r = q * std::sqrt(F2);
    EXPECT_NEAR(r, o["r"].get<double>(), 1e-12 * o["r"].get<double>());
    // r_error = r − r_rigorous is a difference of nearly equal numbers: to
    // rounding of r (1e-15·r) plus 1e-6 of itself.
    const double r_error = o["r_error"];
    EXPECT_NEAR(r - c["r"].get<double>(), r_error, 1e-6 * std::abs(r_error) + 4e-15 * r);

    TransformDerivatives d, dr;
    ASSERT_TRUE(U->Evaluate(t.params.data(), t.eye.data(), t.X, Order::kSecond, &d));
    ASSERT_TRUE(rigorous->Evaluate(t.params.data(), t.eye.data(), t.X, Order::kFirst, &dr));
    const Eigen::VectorXd value = JsonVector(o["value"]);
    EXPECT_TRUE(VectorNear(d.x, value, 1e-9));
    EXPECT_TRUE(MatrixNear(d.U_X, JsonMatrix(o["jacobian"]), 1e-7));
    // The error against the rigorous P_G: rounding of coordinates of ~1e3 m
    // (~1e-13 m) beside errors of 1e-17..1e-7 m.
    const Eigen::VectorXd error = JsonVector(o["error_vs_rigorous"]);
    EXPECT_TRUE(VectorNear(d.x - dr.x, error, 1e-6, 4e-15 * value.norm()));
    max_error = std::max(max_error, error.norm());
  }
  // For the docs: the one-step formula's largest error in the file (87 m
  // above the water, 18 m deep, ~29° incidence) is 1.03e-7 m (r_error alike).
  EXPECT_GT(max_error, 1e-7);
  EXPECT_LT(max_error, 1.1e-7);
  std::cout << "largest one-step error in twomedia.json: " << max_error << " m\n";
}

// ---------------------------------------------------------------------------
// The three variants through a frame camera at the viewpoint.

// A frame camera at `eye` (c = 10000 px) looking at `target` (its axis
// through it), κ = 0.3.
std::vector<double> CameraLookingAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d w = (eye - target).normalized();  // image z' (camera looks along −z')
  Eigen::Vector3d u = Eigen::Vector3d::UnitY().cross(w).normalized();
  Eigen::Vector3d v = w.cross(u);
  Eigen::Matrix3d R;
  R << u, v, w;  // columns: image axes in the object system
  const Eigen::Matrix3d Rk =
      (Eigen::Matrix3d() << std::cos(0.3), -std::sin(0.3), 0, std::sin(0.3), std::cos(0.3), 0, 0,
       0, 1)
          .finished();
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R * Rk;
  double q[4];
  QuaternionFromRotation(Rr.data(), q);
  return {eye[0], eye[1], eye[2], q[0], q[1], q[2], q[3], 10000.0, 0.0, 0.0};
}

TEST(TwoMediaTransform, VirtualPointAndInterfacePointImageAlike) {
  const auto virtual_point = MakeTwoMediaTransform();
  const auto interface = MakeTwoMediaInterfaceTransform();
  const auto one_step = MakeTwoMediaOneStepTransform();
  const FrameModel frame;
  const Json file = testing::LoadVectors("twomedia.json");
  double max_image_error = 0.0;
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const TwoMediaCase t = Split(file, c);
    // Oblique: the camera looks 30 m beside the point, which is therefore
    // off the principal point.
    const std::vector<double> fp =
        CameraLookingAt(t.eye, t.X + Eigen::Vector3d(30.0, -20.0, 0.0));
    Eigen::Vector3d xv, xi, xo;
    ASSERT_TRUE(virtual_point->Apply(t.params.data(), t.eye.data(), t.X, &xv));
    ASSERT_TRUE(interface->Apply(t.params.data(), t.eye.data(), t.X, &xi));
    ASSERT_TRUE(one_step->Apply(t.params.data(), t.eye.data(), t.X, &xo));
    // The virtual point stands on the true point's vertical, below the interface.
    EXPECT_EQ(xv.head<2>(), t.X.head<2>());
    EXPECT_LT(xv[2], t.params[0]);
    EXPECT_GT(xv[2], t.X[2]);  // N > 1: the point looks shallower
    Eigen::Vector2d pv, pi, po;
    ASSERT_TRUE(frame.Project(fp.data(), xv, &pv));
    ASSERT_TRUE(frame.Project(fp.data(), xi, &pi));
    ASSERT_TRUE(frame.Project(fp.data(), xo, &po));
    // Same ray: identical x' to rounding (x' of ~1e3 px from points ~1e3 m
    // away: ~1e-12 relative).
    EXPECT_TRUE(VectorNear(pv, pi, 0.0, 1e-11 * std::max(1.0, pi.norm())));
    // The one-step error in the image is the file's object-space error
    // through F_x (the error is small enough to be linear).
    TakingDerivatives fd;
    ASSERT_TRUE(frame.Evaluate(fp.data(), xi, Order::kFirst, &fd));
    const Eigen::Vector3d error = JsonVector(c["one_step"]["error_vs_rigorous"]);
    const Eigen::Vector2d image_error = fd.F_x * error;
    EXPECT_TRUE(VectorNear(po - pi, image_error, 1e-4, 1e-11 * std::max(1.0, pi.norm())));
    max_image_error = std::max(max_image_error, image_error.norm());
  }
  std::cout << "largest one-step image error (c = 10000 px): " << max_image_error << " px\n";
}

// ---------------------------------------------------------------------------
// Frame ∘ two-media against chain_frame_twomedia.json. F∘U is the same
// function of X̄ and of all parameters for the interface and the virtual
// point, so the composite vectors hold for both; the segment fields (U0, R,
// ξ terms) are the interface point's.

testing::VectorChain MakeTwoMediaChain(const Json& file, const Json& c, TwoMediaOutput variant) {
  const std::vector<double> all = JsonParams(file, c);
  testing::VectorChain v;
  v.opk.assign(all.begin(), all.begin() + 9);
  v.T = testing::FrameParamsJacobianOpk(v.opk);
  v.num_U = 3;
  v.chain = ImageChain({{std::shared_ptr<const ObjectTransform>(Make(variant)),
                         std::vector<double>(all.begin() + 9, all.end())}},
                       {std::make_shared<FrameModel>(), testing::FrameParamsFromOpk(v.opk)}, {});
  std::string error;
  EXPECT_TRUE(v.chain.Check(&error)) << error;
  return v;
}

TEST(TwoMediaTransform, FrameChainReferenceVectors) {
  const Json file = testing::LoadVectors("chain_frame_twomedia.json");
  ASSERT_EQ(file["param_order"], Json({"X0", "Y0", "Z0", "omega", "phi", "kappa", "c", "xH", "yH",
                                       "z_w", "n_a", "n_b"}));
  ASSERT_GE(file["cases"].size(), 5u);
  for (TwoMediaOutput variant : {TwoMediaOutput::kInterfacePoint, TwoMediaOutput::kVirtualPoint}) {
    for (const Json& c : file["cases"]) {
      SCOPED_TRACE(c["id"].get<std::string>());
      const testing::VectorChain v = MakeTwoMediaChain(file, c, variant);
      SCOPED_TRACE(v.chain.U()[0].model->name());
      ASSERT_EQ(v.chain.num_params(), 13);
      const Eigen::Vector3d X = JsonVector(c["point"]);
      ChainDerivatives d;
      ASSERT_TRUE(v.chain.Evaluate(X, Order::kSecond, &d));
      const Eigen::VectorXd value = JsonVector(c["value"]);
      // README: value 1e-9 relative to |x'|, Jacobians 1e-7, Hessians 1e-6 row-wise.
      EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 1e-9 * value.norm()));
      EXPECT_TRUE(MatrixNear(d.J_X, JsonMatrix(c["jacobian"]), 1e-7));
      EXPECT_TRUE(HessianNear(d.H_X, JsonHessian(c["hessian"]), 1e-6));
      // X0 Y0 Z0 are total derivatives (frame + the viewpoint of U).
      const Eigen::MatrixXd J_file = testing::FileOrderParamJacobian(v, d.J_p);
      EXPECT_TRUE(MatrixNear(J_file, JsonMatrix(c["jacobian_params"]), 1e-7));
      EXPECT_TRUE(testing::ColumnsNear(J_file, JsonMatrix(c["jacobian_params"]), 1e-7));
      if (variant != TwoMediaOutput::kInterfacePoint) continue;

      // The segment at the centre, as the file gives it.
      const Json& s = c["segment"];
      EXPECT_TRUE(VectorNear(d.ideal.x, JsonVector(s["U0"]), 1e-9));
      TransformDerivatives ud;
      const auto& U = v.chain.U()[0];
      ASSERT_TRUE(
          U.model->Evaluate(U.params.data(), v.chain.eye().data(), X, Order::kSecond, &ud));
      EXPECT_TRUE(MatrixNear(ud.U_X, JsonMatrix(s["U_jacobian"]), 1e-7));
      EXPECT_TRUE(HessianNear(ud.U_XX, JsonHessian(s["U_hessian"]), 1e-6));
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
      // The form at the taylor points (README: 1e-9 |x'|; the remainder with
      // a floor of 1e-12 |x'|).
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
}

// ---------------------------------------------------------------------------
// Central differences (model_checks.h) for all variants.

testing::FiniteDifferenceSteps Steps() {
  // U is smooth below the interface with curvature ~1/h, 1/d (metres to
  // hundreds of metres; the vectors' depths are >= 1.3 m): h = 1e-3 m in X̄
  // and the eye keeps truncation ~1e-9 relative; n_a, n_b ~1.3 with 1e-6.
  testing::FiniteDifferenceSteps h;
  h.input = 1e-3;
  h.eye = 1e-3;
  h.params.resize(3);
  h.params << 1e-3, 1e-6, 1e-6;
  return h;
}

TEST(TwoMediaTransform, GeneratedMatchesCentralDifferences) {
  const Json file = testing::LoadVectors("twomedia.json");
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    SCOPED_TRACE(U->name());
    for (const Json& c : file["cases"]) {
      SCOPED_TRACE(c["id"].get<std::string>());
      const TwoMediaCase t = Split(file, c);
      testing::ExpectTransformMatchesCentralDifferences(*U, t.params, t.eye, t.X, Steps(),
                                                        {1e-6, 1e-5});
    }
  }
}

// Harder geometry than the file's: grazing incidence (~80°), deep water,
// and N < 1 (the point in the optically thinner medium).
TEST(TwoMediaTransform, HardGeometrySatisfiesSnell) {
  struct Geometry {
    double n_a, n_b, h, depth, F;
  };
  const Geometry cases[] = {
      {1.0003, 1.34, 100.0, 5.0, 600.0},    // ~80° incidence
      {1.0003, 1.34, 50.0, 200.0, 150.0},   // deep water
      {1.0, 1.34, 500.0, 0.001, 2000.0},    // just below the surface, far out
      {1.5, 1.0, 30.0, 10.0, 20.0},         // N < 1
      {1.0, 1.34, 1e-3, 3.0, 1e3},          // camera just above the water
  };
  const auto U = MakeTwoMediaInterfaceTransform();
  for (const Geometry& g : cases) {
    SCOPED_TRACE(::testing::Message() << "n_a " << g.n_a << " n_b " << g.n_b << " h " << g.h
                                      << " d " << g.depth << " F " << g.F);
    const std::vector<double> p = {10.0, g.n_a, g.n_b};
    const Eigen::Vector3d eye(100.0, 200.0, 10.0 + g.h);
    const Eigen::Vector3d X = eye + Eigen::Vector3d(0.6 * g.F, -0.8 * g.F, -g.h - g.depth);
    double r;
    ASSERT_TRUE(TwoMediaRefractionRadius(p.data(), eye, X, &r));
    EXPECT_GT(r, 0.0);
    EXPECT_LT(r, g.F);
    const double sin_a = r / std::hypot(r, g.h), sin_b = (g.F - r) / std::hypot(g.F - r, g.depth);
    // sin θ_b from F − r, which cancels for a shallow point far out: the
    // rounding of r (~ε·F) relative to F − r bounds what can be checked.
    EXPECT_NEAR(g.n_a * sin_a, g.n_b * sin_b,
                1e-13 + 4e-16 * g.F / std::hypot(g.F - r, g.depth));
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), eye.data(), X, Order::kSecond, &d));
    EXPECT_TRUE(d.U_X.allFinite());
    for (const auto& H : d.U_XX) EXPECT_TRUE(H.allFinite());
    testing::FiniteDifferenceSteps h = Steps();
    h.input = h.eye = std::min(1e-3, 1e-2 * std::min(g.h, g.depth));
    h.params[0] = h.input;
    testing::ExpectTransformMatchesCentralDifferences(*U, p, eye, X, h, {1e-6, 1e-5});
  }
}

// ---------------------------------------------------------------------------
// The nadir, the interface, error paths.

TEST(TwoMediaTransform, PointBelowTheCameraIsRegular) {
  const std::vector<double> p = {10.0, 1.0003, 1.34};
  const Eigen::Vector3d eye(100.0, 200.0, 310.0);  // h = 300 m
  const Eigen::Vector3d X(100.0, 200.0, 4.0);      // d = 6 m, F = 0 exactly
  const double N = 1.34 / 1.0003, c = 6.0 / (300.0 * N), q = 1.0 / (1.0 + c);
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    SCOPED_TRACE(U->name());
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), eye.data(), X, Order::kSecond, &d));
    EXPECT_TRUE(d.x.allFinite());
    EXPECT_TRUE(d.U_X.allFinite());
    EXPECT_TRUE(Eigen::MatrixXd(d.U_p).allFinite());
    EXPECT_TRUE(d.U_eye.allFinite());
    for (const auto& H : d.U_XX) EXPECT_TRUE(H.allFinite());
    if (variant == TwoMediaOutput::kVirtualPoint) {
      // The classical apparent depth d/N.
      EXPECT_EQ(d.x.head<2>(), X.head<2>());
      EXPECT_NEAR(d.x[2], 10.0 - 6.0 / N, 1e-14);
    } else {
      // P_G is the nadir; dx/dX = q = r/F = 1/(1 + c) there (the paraxial ratio).
      EXPECT_EQ(d.x, Eigen::Vector3d(100.0, 200.0, 10.0));
      EXPECT_NEAR(d.U_X(0, 0), q, 1e-15);
      EXPECT_NEAR(d.U_X(1, 1), q, 1e-15);
      EXPECT_EQ(d.U_X(0, 2), 0.0);
    }
    // And smooth through it: central differences straddling F = 0.
    testing::ExpectTransformMatchesCentralDifferences(*U, p, eye, X, Steps(), {1e-6, 1e-5});
  }
  double r;
  ASSERT_TRUE(TwoMediaRefractionRadius(p.data(), eye, X, &r));
  EXPECT_EQ(r, 0.0);
}

TEST(TwoMediaTransform, PointsAtOrAboveTheInterfacePassUnchanged) {
  const std::vector<double> p = {10.0, 1.0003, 1.34};
  const Eigen::Vector3d eye(100.0, 200.0, 310.0);
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    SCOPED_TRACE(U->name());
    for (double Z : {10.0, 10.5, 250.0}) {  // on the interface, above it
      const Eigen::Vector3d X(150.0, 170.0, Z);
      TransformDerivatives d;
      ASSERT_TRUE(U->Evaluate(p.data(), eye.data(), X, Order::kSecond, &d));
      EXPECT_EQ(d.x, X);
      EXPECT_EQ(d.U_X, Eigen::Matrix3d::Identity());
      for (const auto& H : d.U_XX) EXPECT_TRUE(H.isZero(0.0));
      EXPECT_TRUE(Eigen::MatrixXd(d.U_p).isZero(0.0));
      EXPECT_TRUE(d.U_eye.isZero(0.0));
    }
    // Continuous across z_w, with a kink: just below, the derivatives are
    // those of refraction (interface point: z = z_w, so ∂z/∂Z = 0; virtual
    // point: ∂z/∂Z = 1/(N·K) with r = F as d → 0, not 1).
    const Eigen::Vector3d below(150.0, 170.0, 10.0 - 1e-9);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), eye.data(), below, Order::kFirst, &d));
    EXPECT_LT((d.x - below).norm(), 1e-8);
    const double N = 1.34 / 1.0003, h = 300.0;
    const double F2 = (below - eye).head<2>().squaredNorm();
    const double K = std::sqrt(1.0 + (N * N - 1.0) / (N * N * h * h) * F2);
    const double expected_dz = variant == TwoMediaOutput::kVirtualPoint ? 1.0 / (N * K) : 0.0;
    EXPECT_NEAR(d.U_X(2, 2), expected_dz, 1e-9);
  }
}

TEST(TwoMediaTransform, Inverse) {
  const auto virtual_point = MakeTwoMediaTransform();
  const Json file = testing::LoadVectors("twomedia.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const TwoMediaCase t = Split(file, c);
    Eigen::Vector3d x, back;
    ASSERT_TRUE(virtual_point->Apply(t.params.data(), t.eye.data(), t.X, &x));
    ASSERT_TRUE(virtual_point->Inverse(t.params.data(), t.eye.data(), x, &back));
    // Rounding of coordinates of ~1e3 m.
    EXPECT_TRUE(VectorNear(back, t.X, 0.0, 1e-12 * t.X.norm()));
    // The interface variants have no inverse on the interface.
    for (TwoMediaOutput variant : {TwoMediaOutput::kInterfacePoint, TwoMediaOutput::kOneStep}) {
      const auto U = Make(variant);
      ASSERT_TRUE(U->Apply(t.params.data(), t.eye.data(), t.X, &x));
      EXPECT_FALSE(U->Inverse(t.params.data(), t.eye.data(), x, &back));
    }
  }
  // The nadir, and N < 1.
  for (const std::vector<double>& p :
       {std::vector<double>{10.0, 1.0003, 1.34}, std::vector<double>{10.0, 1.5, 1.0}}) {
    const Eigen::Vector3d eye(100.0, 200.0, 40.0);
    for (const Eigen::Vector3d& X : {Eigen::Vector3d(100.0, 200.0, 4.0),
                                     Eigen::Vector3d(120.0, 180.0, -6.0)}) {
      Eigen::Vector3d x, back;
      ASSERT_TRUE(virtual_point->Apply(p.data(), eye.data(), X, &x));
      ASSERT_TRUE(virtual_point->Inverse(p.data(), eye.data(), x, &back));
      EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-13 * X.norm())) << "n_b " << p[2];
    }
  }
  // At and above the interface the identity, for every variant; no eye, or
  // a camera below the water: none.
  const std::vector<double> p = {10.0, 1.0, 1.34};
  const Eigen::Vector3d eye(0.0, 0.0, 100.0);
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    Eigen::Vector3d back;
    ASSERT_TRUE(U->Inverse(p.data(), eye.data(), Eigen::Vector3d(5.0, 6.0, 10.5), &back));
    EXPECT_EQ(back, Eigen::Vector3d(5.0, 6.0, 10.5));
    EXPECT_EQ(U->Inverse(p.data(), eye.data(), Eigen::Vector3d(5.0, 6.0, 10.0), &back),
              variant == TwoMediaOutput::kVirtualPoint);
    EXPECT_FALSE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(5.0, 6.0, 10.5), &back));
    const Eigen::Vector3d low_eye(0.0, 0.0, 5.0);
    EXPECT_FALSE(U->Inverse(p.data(), low_eye.data(), Eigen::Vector3d(5.0, 6.0, 10.5), &back));
  }
}

TEST(TwoMediaTransform, RefractiveIndicesMustBePositive) {
  const Eigen::Vector3d eye(0.0, 0.0, 100.0), X(10.0, 0.0, -5.0);
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    std::string error;
    EXPECT_TRUE(U->CheckParams(U->DefaultParams().data(), &error)) << error;
    const std::vector<double> bad_b = {0.0, 1.0, 0.0}, bad_a = {0.0, -1.0, 1.34};
    EXPECT_FALSE(U->CheckParams(bad_b.data(), &error));
    EXPECT_EQ(error, "two-media: refractive index n_b must be > 0 (got 0)");
    EXPECT_FALSE(U->CheckParams(bad_a.data(), &error));
    EXPECT_EQ(error, "two-media: refractive index n_a must be > 0 (got -1)");
    Eigen::Vector3d x;
    TransformDerivatives d;
    EXPECT_FALSE(U->Apply(bad_b.data(), eye.data(), X, &x));
    EXPECT_FALSE(U->Evaluate(bad_a.data(), eye.data(), X, Order::kSecond, &d));
  }
}

TEST(TwoMediaTransform, CameraMustBeAboveTheWater) {
  const std::vector<double> p = {12.5, 1.0, 1.34};
  const Eigen::Vector3d X(10.0, 0.0, 5.0);
  for (TwoMediaOutput variant : kAllVariants) {
    const auto U = Make(variant);
    std::string error;
    EXPECT_TRUE(U->CheckEye(p.data(), Eigen::Vector3d(0.0, 0.0, 12.6), &error)) << error;
    for (double Z0 : {12.5, 3.0}) {
      const Eigen::Vector3d eye(0.0, 0.0, Z0);
      EXPECT_FALSE(U->CheckEye(p.data(), eye, &error));
      EXPECT_EQ(error, "two-media: the camera (Z0 = " + std::string(Z0 == 3.0 ? "3" : "12.5") +
                           ") is at or below the water surface z_w = 12.5");
      Eigen::Vector3d x;
      TransformDerivatives d;
      EXPECT_FALSE(U->Apply(p.data(), eye.data(), X, &x));
      EXPECT_FALSE(U->Evaluate(p.data(), eye.data(), X, Order::kFirst, &d));
    }
  }
}

TEST(TwoMediaTransform, SolverGuards) {
  double q;
  EXPECT_FALSE(SolveTwoMediaRatio(-1.0, 0.1, 1.0, &q));
  EXPECT_FALSE(SolveTwoMediaRatio(0.1, std::nan(""), 1.0, &q));
  EXPECT_FALSE(SolveTwoMediaRatio(0.1, 0.1, -1.0, &q));
  ASSERT_TRUE(SolveTwoMediaRatio(0.0, 0.1, 1.0, &q));  // no water: r = F
  EXPECT_EQ(q, 1.0);
  ASSERT_TRUE(SolveTwoMediaRatio(0.25, 0.3, 0.0, &q));  // the nadir: 1/(1 + c)
  EXPECT_DOUBLE_EQ(q, 1.0 / 1.25);
}

}  // namespace
}  // namespace uniat::models
