// Pushbroom F (pushbroom_model.h): the analytic PushbroomModel and its Jet
// reference (EvaluateAutodiff) against the reference vectors
// (pushbroom.json), against each other (tight), against central differences
// (loose); the scan time against the vectors and the frame collinearity;
// ground -> image -> ground round trips over whole footprints; the failure
// paths (behind, never seen, bad parameters) and the bracketing fallback.

#include "models/taking/line_scanner/pushbroom_model.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "models/taking/frame_model.h"
#include "models/generated_model.h"
#include "models/model_checks.h"
#include "models/registry.h"
#include "models/rotation.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::ColumnsNear;
using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonParams;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;
using K = PushbroomKernel;

struct PushbroomCase {
  std::string id;
  std::vector<double> params;
  Eigen::Vector3d point;
  Json json;
};

std::vector<PushbroomCase> Cases() {
  const Json file = testing::LoadVectors("pushbroom.json");
  std::vector<PushbroomCase> out;
  for (const Json& c : file["cases"]) {
    out.push_back({c["id"], JsonParams(file, c), JsonVector(c["point"]), c});
  }
  return out;
}

// C(t) and R(t) of the model, computed here from the header's formulas with
// rotation.h (independent of the model's inline copy of the rotation).
void OrientationAt(const std::vector<double>& p, double t, Eigen::Vector3d* C,
                   Eigen::Matrix<double, 3, 3, Eigen::RowMajor>* R) {
  for (int m = 0; m < 3; ++m) {
    (*C)[m] = p[K::kC0x + m] + p[K::kC1x + m] * t + p[K::kC2x + m] * t * t +
              p[K::kC3x + m] * t * t * t;
  }
  const auto angle = [&](int i0) { return p[i0] + p[i0 + 1] * t + p[i0 + 2] * t * t; };
  RotationFromOmegaPhiKappa(angle(K::kOmega0), angle(K::kPhi0), angle(K::kKappa0), R->data());
}

// The frame collinearity (x', y') in m of x seen from the orientation at t.
Eigen::Vector2d FrameImageAt(const std::vector<double>& p, double t, const Eigen::Vector3d& x) {
  Eigen::Vector3d C;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  OrientationAt(p, t, &C, &R);
  double q[4];
  QuaternionFromRotation(R.data(), q);
  const std::vector<double> frame = {C[0], C[1], C[2], q[0], q[1], q[2], q[3], p[K::kC], 0, 0};
  Eigen::Vector2d xp;
  EXPECT_TRUE(FrameModel().Project(frame.data(), x, &xp));
  return xp;
}

// Ground points over (and beyond) the image: rays of (line, sample) on a
// grid from the line range [l_lo, l_hi] and sample range, to the height Z.
std::vector<Eigen::Vector3d> FootprintPoints(const std::vector<double>& p, double l_lo,
                                             double l_hi, double s_lo, double s_hi, double Z,
                                             int n) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double line = l_lo + (l_hi - l_lo) * i / n, sample = s_lo + (s_hi - s_lo) * j / n;
      Eigen::Vector3d x;
      EXPECT_TRUE(PushbroomModel::ImageToGround(p.data(), line, sample, Z, &x));
      out.push_back(x);
    }
  }
  return out;
}

void ExpectMatchesVectors(bool autodiff) {
  const Json file = testing::LoadVectors("pushbroom.json");
  const PushbroomModel F;
  std::vector<std::string> names;
  for (const ParamInfo& info : F.params_info()) names.push_back(info.name);
  ASSERT_EQ(file["param_order"], Json(names));
  ASSERT_EQ(file["cases"].size(), 28u);
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    TakingDerivatives d;
    ASSERT_TRUE(autodiff ? F.EvaluateAutodiff(c.params.data(), c.point, Order::kSecond, &d)
                         : F.Evaluate(c.params.data(), c.point, Order::kSecond, &d));
    const Eigen::VectorXd value = JsonVector(c.json["value"]);
    // README: value 1e-9 relative to its magnitude.
    EXPECT_TRUE(VectorNear(d.xp, value, 1e-9));
    // README: Jacobians 1e-7, Hessians 1e-6, relative row-wise; the
    // parameter Jacobian also column-wise (columns differ by 10 orders).
    EXPECT_TRUE(MatrixNear(d.F_x, JsonMatrix(c.json["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.F_xx, JsonHessian(c.json["hessian"]), 1e-6));
    const Eigen::MatrixXd J_p = JsonMatrix(c.json["jacobian_params"]);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.F_p), J_p, 1e-7));
    EXPECT_TRUE(ColumnsNear(Eigen::MatrixXd(d.F_p), J_p, 1e-7));
    EXPECT_FALSE(d.has_ratio);
    for (int k = 0; k < 2; ++k) EXPECT_TRUE(MatrixNear(d.R_F[k], d.F_xx[k], 0.0, 0.0));
    Eigen::Vector2d xp;
    ASSERT_TRUE(F.Project(c.params.data(), c.point, &xp));
    EXPECT_TRUE(VectorNear(xp, value, 1e-9));
  }
}

TEST(PushbroomModel, ReferenceVectorsAnalytic) { ExpectMatchesVectors(/*autodiff=*/false); }

TEST(PushbroomModel, ReferenceVectorsAutodiff) { ExpectMatchesVectors(/*autodiff=*/true); }

TEST(PushbroomModel, ScanTimeMatchesVectors) {
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    TakingDerivatives d;
    ScanTimeDerivatives t;
    ASSERT_TRUE(PushbroomModel::EvaluateWithScanTime(c.params.data(), c.point, Order::kSecond,
                                                     &d, &t));
    const double t_ref = c.json["t_star"];
    // README: t* to 1e-12 relative (the solver converges to rounding).
    EXPECT_NEAR(t.t_star, t_ref, 1e-12 * std::abs(t_ref));
    EXPECT_NEAR(t.t_star, c.json["t_bisection"].get<double>(), 1e-12 * std::abs(t_ref));
    EXPECT_TRUE(MatrixNear(t.t_x, JsonVector(c.json["dt_star_dpoint"]).transpose(), 1e-7));
    // The line row is t*/Δt: its point derivatives are t*'s over Δt.
    EXPECT_TRUE(MatrixNear(d.F_x.row(0), t.t_x / c.params[K::kDt], 1e-15));
    EXPECT_TRUE(MatrixNear(d.F_xx[0], t.t_xx / c.params[K::kDt], 1e-15));
    double t_solved;
    ASSERT_EQ(PushbroomModel::SolveScanTime(c.params.data(), c.point, &t_solved),
              ScanTimeStatus::kOk);
    EXPECT_EQ(t_solved, t.t_star);
  }
}

TEST(PushbroomModel, ScanTimeIsWhereTheFrameCollinearityVanishes) {
  // At t* the frame camera C(t*), R(t*) (built with rotation.h and the frame
  // model, not the pushbroom code) images the point on the detector line,
  // x' = 0, at y' = (s − s_c)·p; the vectors' y'_at_t_star agrees.
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    double t;
    ASSERT_EQ(PushbroomModel::SolveScanTime(c.params.data(), c.point, &t), ScanTimeStatus::kOk);
    const Eigen::Vector2d xp = FrameImageAt(c.params, t, c.point);
    const double y_ref = c.json["y_prime_at_t_star"];
    // x' is c·tan(angle off the line): rounding of ~1e-16 rad gives ~1e-16 m.
    EXPECT_LE(std::abs(xp[0]), 1e-13 * c.params[K::kC]);
    EXPECT_NEAR(xp[1], y_ref, 1e-9 * std::abs(y_ref) + 1e-13 * c.params[K::kC]);
    Eigen::Vector2d ls;
    ASSERT_TRUE(PushbroomModel().Project(c.params.data(), c.point, &ls));
    EXPECT_NEAR(ls[1], c.params[K::kSampleC] + xp[1] / c.params[K::kP], 1e-9 * std::abs(ls[1]));
    EXPECT_NEAR(ls[0], c.params[K::kLineC] + t / c.params[K::kDt], 1e-12 * std::abs(ls[0]));
  }
}

// Analytic and Jet derivatives: the same functions, evaluated differently.
void ExpectAnalyticEqualsAutodiff(const std::vector<double>& p, const Eigen::Vector3d& x) {
  const PushbroomModel F;
  TakingDerivatives a, g;
  ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &a));
  ASSERT_TRUE(F.EvaluateAutodiff(p.data(), x, Order::kSecond, &g));
  // The Jet value uses the double t* bit for bit, but R(t) from sin and cos
  // directly rather than by the addition theorem: a few ulps of R, times
  // (c/p)·|Δ|/|d3| ~ 1e5 px, is ~2e-11 px.
  EXPECT_TRUE(VectorNear(a.xp, g.xp, 1e-15, 1e-10));
  EXPECT_TRUE(MatrixNear(a.F_x, g.F_x, 1e-11));
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-11));
  EXPECT_TRUE(ColumnsNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-10));
  // Analytic Hessian (t*'s second derivative included) vs nested Jets.
  EXPECT_TRUE(HessianNear(a.F_xx, g.F_xx, 1e-10));
}

TEST(PushbroomModel, AnalyticMatchesAutodiffOverTheFootprint) {
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    ExpectAnalyticEqualsAutodiff(c.params, c.point);
    const bool airborne = c.params[K::kC] < 0.1;
    const double n_lines = airborne ? 20000.0 : 6000.0, n_samples = airborne ? 12000.0 : 6000.0;
    for (const Eigen::Vector3d& x :
         FootprintPoints(c.params, 0.0, n_lines, 0.0, n_samples, c.point[2], 3)) {
      ExpectAnalyticEqualsAutodiff(c.params, x);
    }
  }
}

TEST(PushbroomModel, AnalyticMatchesCentralDifferences) {
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    Eigen::Vector3d C0(c.params[0], c.params[1], c.params[2]);
    const double D = (c.point - C0).norm();
    // Parameter steps of like effect on the image (~1e-5 of the distance D,
    // over the scene time T ~ 5 s): truncation ~1e-10 (t* is ~1/C1, so C1
    // must not take steps of ~1e-3 of itself), cancellation ~ε·D/h ~ 1e-11.
    const double h = 1e-5 * D, T = 5.0, ha = 1e-6;
    testing::FiniteDifferenceSteps steps;
    steps.input = 10.0 * h;
    steps.params.resize(K::kNumParams);
    steps.params << h, h, h, h / T, h / T, h / T, h / (T * T), h / (T * T), h / (T * T),
        h / (T * T * T), h / (T * T * T), h / (T * T * T), ha, ha / T, ha / (T * T), ha, ha / T,
        ha / (T * T), ha, ha / T, ha / (T * T), 1e-4 * c.params[K::kC], 1e-4 * c.params[K::kP],
        1e-4 * c.params[K::kDt], 1.0, 1.0;
    testing::ExpectTakingModelMatchesCentralDifferences(PushbroomModel(), c.params, c.point, steps,
                                                        {1e-6, 1e-5});
  }
}

TEST(PushbroomModel, RatioFormDenominator) {
  // ξ = d3(t*(x), x): its total derivatives analytic vs Jets (tight), vs
  // central differences with R_F's definition (shared checks, loose); the
  // rest of the evaluation is the plain model's.
  const PushbroomModel ratio(/*ratio_form=*/true), plain;
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    TakingDerivatives a, g, f;
    ASSERT_TRUE(ratio.Evaluate(c.params.data(), c.point, Order::kSecond, &a));
    ASSERT_TRUE(ratio.EvaluateAutodiff(c.params.data(), c.point, Order::kSecond, &g));
    ASSERT_TRUE(plain.Evaluate(c.params.data(), c.point, Order::kSecond, &f));
    EXPECT_TRUE(a.has_ratio);
    EXPECT_TRUE(g.has_ratio);
    EXPECT_FALSE(f.has_ratio);
    EXPECT_LT(a.xi, 0.0);  // in front: the sensor looks along −z'
    EXPECT_NEAR(a.xi, g.xi, 1e-12 * std::abs(g.xi));
    EXPECT_TRUE(MatrixNear(a.xi_x, g.xi_x, 1e-11));
    EXPECT_TRUE(MatrixNear(a.xi_xx, g.xi_xx, 1e-9));
    EXPECT_TRUE(HessianNear(a.R_F, g.R_F, 1e-9));
    EXPECT_TRUE(VectorNear(a.xp, f.xp, 0.0, 0.0));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(f.F_p), 0.0, 0.0));
    EXPECT_TRUE(HessianNear(a.F_xx, f.F_xx, 0.0, 0.0));
    const double D = (c.point - Eigen::Vector3d(c.params[0], c.params[1], c.params[2])).norm();
    testing::FiniteDifferenceSteps steps;
    steps.input = 1e-4 * D;
    steps.params = Eigen::VectorXd::Constant(K::kNumParams, 1e-7);
    steps.params.head<3>().setConstant(1e-5 * D);
    steps.params[K::kC] = 1e-4 * c.params[K::kC];
    steps.params[K::kP] = 1e-4 * c.params[K::kP];
    steps.params[K::kDt] = 1e-4 * c.params[K::kDt];
    steps.params[K::kLineC] = steps.params[K::kSampleC] = 1.0;
    testing::ExpectTakingModelMatchesCentralDifferences(ratio, c.params, c.point, steps,
                                                        {1e-6, 1e-5});
  }
}

TEST(PushbroomModel, ScanTimeSecondDerivativeMatchesCentralDifferences) {
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    const double h = 1e-4 * (c.point - Eigen::Vector3d(c.params[0], c.params[1], c.params[2])).norm();
    ScanTimeDerivatives t0;
    TakingDerivatives d;
    ASSERT_TRUE(PushbroomModel::EvaluateWithScanTime(c.params.data(), c.point, Order::kSecond, &d,
                                                     &t0));
    auto t_x_of = [&](const Eigen::VectorXd& x) {
      ScanTimeDerivatives t;
      TakingDerivatives dd;
      EXPECT_TRUE(PushbroomModel::EvaluateWithScanTime(c.params.data(), Eigen::Vector3d(x),
                                                       Order::kFirst, &dd, &t));
      return Eigen::VectorXd(t.t_x.transpose());
    };
    const Eigen::MatrixXd t_xx_fd =
        testing::CentralDifference(t_x_of, c.point, Eigen::VectorXd::Constant(3, h));
    EXPECT_TRUE(MatrixNear(t0.t_xx, t_xx_fd, 1e-5, 1e-13 * t0.t_x.norm() / h));
    // and t_p against differences of the solved t*.
    for (int q : {K::kC0x, K::kC1y, K::kOmega0, K::kPhi1, K::kKappa2, K::kC, K::kDt}) {
      const double hq = q == K::kC0x ? h : std::abs(c.params[q]) * 1e-5 + 1e-9;
      std::vector<double> pp = c.params, pm = c.params;
      pp[q] += hq;
      pm[q] -= hq;
      double tp, tm;
      ASSERT_EQ(PushbroomModel::SolveScanTime(pp.data(), c.point, &tp), ScanTimeStatus::kOk);
      ASSERT_EQ(PushbroomModel::SolveScanTime(pm.data(), c.point, &tm), ScanTimeStatus::kOk);
      const double fd = (tp - tm) / (pp[q] - pm[q]);
      EXPECT_NEAR(t0.t_p[q] * hq, fd * hq, 1e-6 * std::abs(t0.t_star) + 1e-13) << "param " << q;
    }
  }
}

TEST(PushbroomModel, GroundToImageToGroundRoundTrips) {
  // Over the whole footprint and beyond it (one image length either side
  // for the satellite, half for the airborne strip whose attitude
  // polynomials run wild further out; samples off the array), Newton from
  // t = 0 converges and the ray of the image point meets the plane of the
  // point at the point.
  for (const PushbroomCase& c : Cases()) {
    SCOPED_TRACE(c.id);
    const bool airborne = c.params[K::kC] < 0.1;
    const double n_lines = airborne ? 20000.0 : 6000.0, n_samples = airborne ? 12000.0 : 6000.0;
    const double D = (c.point - Eigen::Vector3d(c.params[0], c.params[1], c.params[2])).norm();
    for (const double Z : {c.point[2], c.point[2] + (airborne ? 150.0 : 2500.0)}) {
      const double beyond = airborne ? 0.5 : 1.0;
      for (const Eigen::Vector3d& x :
           FootprintPoints(c.params, -beyond * n_lines, (1.0 + beyond) * n_lines,
                           -0.2 * n_samples, 1.2 * n_samples, Z, 8)) {
        Eigen::Vector2d ls;
        ASSERT_TRUE(PushbroomModel().Project(c.params.data(), x, &ls)) << x.transpose();
        Eigen::Vector3d back;
        ASSERT_TRUE(PushbroomModel::ImageToGround(c.params.data(), ls[0], ls[1], Z, &back));
        // Rounding of t* and of the ray: ~1e-15·D.
        EXPECT_TRUE(VectorNear(back, x, 0.0, 1e-11 * D)) << ls.transpose();
      }
    }
    // Image -> ground -> image at the vector's own image point.
    const Eigen::VectorXd value = JsonVector(c.json["value"]);
    Eigen::Vector3d x;
    ASSERT_TRUE(PushbroomModel::ImageToGround(c.params.data(), value[0], value[1], c.point[2], &x));
    EXPECT_TRUE(VectorNear(x, c.point, 0.0, 1e-9 * D));
    Eigen::Vector2d ls;
    ASSERT_TRUE(PushbroomModel().Project(c.params.data(), x, &ls));
    EXPECT_TRUE(VectorNear(ls, value, 0.0, 1e-8));  // px
  }
}

// A simple orbit: constant velocity v along +X at height H, fixed attitude.
std::vector<double> StraightOrbit(double v, double H) {
  std::vector<double> p = PushbroomModel().DefaultParams();
  p[K::kC0z] = H;
  p[K::kC1x] = v;
  p[K::kC] = 1.0;
  p[K::kP] = 1e-5;
  p[K::kDt] = 1e-3;
  p[K::kLineC] = 500.0;
  p[K::kSampleC] = 1000.0;
  return p;
}

TEST(PushbroomModel, StraightOrbitInClosedForm) {
  // R = I: t* = (X − C0x)/v exactly, s = s_c − (c/p)·Y/(Z − H) (y' up, looking down).
  const std::vector<double> p = StraightOrbit(7000.0, 800e3);
  const Eigen::Vector3d x(14000.0, 2000.0, 100.0);
  Eigen::Vector2d ls;
  ASSERT_TRUE(PushbroomModel().Project(p.data(), x, &ls));
  EXPECT_NEAR(ls[0], 500.0 + 2.0 / 1e-3, 1e-9);
  EXPECT_NEAR(ls[1], 1000.0 - 1e5 * 2000.0 / (100.0 - 800e3), 1e-9);
  EXPECT_TRUE(PushbroomModel().InFront(p.data(), x));
  EXPECT_EQ(PushbroomModel::WhyNotProjected(p.data(), x), "");
}

TEST(PushbroomModel, PointsTheLineNeverSeesDoNotProject) {
  const PushbroomModel F;
  const std::vector<double> p = StraightOrbit(7000.0, 800e3);
  Eigen::Vector2d ls;
  TakingDerivatives d;
  double t;
  // Behind the sensor: above the orbit.
  const Eigen::Vector3d above(7000.0, 0.0, 900e3);
  EXPECT_FALSE(F.Project(p.data(), above, &ls));
  EXPECT_FALSE(F.Evaluate(p.data(), above, Order::kFirst, &d));
  EXPECT_FALSE(F.EvaluateAutodiff(p.data(), above, Order::kFirst, &d));
  EXPECT_FALSE(F.InFront(p.data(), above));
  EXPECT_EQ(PushbroomModel::SolveScanTime(p.data(), above, &t), ScanTimeStatus::kBehind);
  EXPECT_NE(PushbroomModel::WhyNotProjected(p.data(), above).find("behind"), std::string::npos);
  // Beyond the time range: 2·10⁶ lines down-track (Newton jumps out of the
  // range, the bracket search finds no sign change within it).
  const Eigen::Vector3d far(7000.0 * 2e6 * 1e-3, 0.0, 0.0);
  EXPECT_FALSE(F.Project(p.data(), far, &ls));
  EXPECT_EQ(PushbroomModel::SolveScanTime(p.data(), far, &t), ScanTimeStatus::kNoRoot);
  EXPECT_NE(PushbroomModel::WhyNotProjected(p.data(), far).find("no image line"),
            std::string::npos);
  // A sensor that does not move never sweeps past an off-line point.
  const std::vector<double> still = StraightOrbit(0.0, 800e3);
  EXPECT_EQ(PushbroomModel::SolveScanTime(still.data(), Eigen::Vector3d(100.0, 0.0, 0.0), &t),
            ScanTimeStatus::kNoRoot);
  // The point just inside the range projects.
  const Eigen::Vector3d near_edge(7000.0 * 0.9e6 * 1e-3, 0.0, 0.0);
  ASSERT_EQ(PushbroomModel::SolveScanTime(p.data(), near_edge, &t), ScanTimeStatus::kOk);
  EXPECT_NEAR(t, 900.0, 1e-9);
  // Bad parameters.
  std::vector<double> bad = p;
  bad[K::kDt] = 0.0;
  EXPECT_EQ(PushbroomModel::SolveScanTime(bad.data(), near_edge, &t), ScanTimeStatus::kBadParams);
  EXPECT_FALSE(F.Project(bad.data(), near_edge, &ls));
  EXPECT_FALSE(ScanTimeMessage(ScanTimeStatus::kBadParams).empty());
}

TEST(PushbroomModel, BracketingFallbackWhereNewtonFails) {
  // A "staring" pitch sweep: φ(t) = φ1·t with φ1 = v/H keeps the nadir
  // point on the line to first order, so ∂d1/∂t = 0 at t = 0 and Newton
  // cannot start; the bracketing search must find the root (d1 ~ t³ near 0).
  std::vector<double> p = StraightOrbit(7000.0, 800e3);
  p[K::kPhi1] = 7000.0 / 800e3;
  const Eigen::Vector3d x(50.0, 30.0, 0.0);
  double t;
  ASSERT_EQ(PushbroomModel::SolveScanTime(p.data(), x, &t), ScanTimeStatus::kOk);
  const Eigen::Vector2d xp = FrameImageAt(p, t, x);
  EXPECT_LE(std::abs(xp[0]), 1e-13 * p[K::kC]);
  // The root is unique near t = 0 (a cubic): compare with a dense scan.
  double lo = -20.0, hi = 20.0;
  ASSERT_EQ(PushbroomModel::SolveScanTimeInBracket(p.data(), x, lo, hi, &t),
            ScanTimeStatus::kOk);
  double t_scan = std::nan("");
  const int n = 4000;
  for (int i = 0; i < n && std::isnan(t_scan); ++i) {
    const double a = lo + (hi - lo) * i / n, b = lo + (hi - lo) * (i + 1) / n;
    if ((FrameImageAt(p, a, x)[0] < 0.0) != (FrameImageAt(p, b, x)[0] < 0.0)) t_scan = 0.5 * (a + b);
  }
  EXPECT_NEAR(t, t_scan, (hi - lo) / n);
  // The full model projects it and its derivatives hold (analytic = Jets).
  ExpectAnalyticEqualsAutodiff(p, x);
  // A bracket without a sign change is refused.
  EXPECT_EQ(PushbroomModel::SolveScanTimeInBracket(p.data(), x, 5.0, 10.0, &t),
            ScanTimeStatus::kNoRoot);
  // The bracketed solver alone agrees with the vectors to rounding.
  for (const PushbroomCase& c : Cases()) {
    ASSERT_EQ(PushbroomModel::SolveScanTimeInBracket(c.params.data(), c.point, -30.0, 30.0, &t),
              ScanTimeStatus::kOk)
        << c.id;
    const double t_ref = c.json["t_star"];
    EXPECT_NEAR(t, t_ref, 1e-12 * std::abs(t_ref)) << c.id;
  }
}

TEST(PushbroomModel, EvaluateAtAGivenScanTime) {
  // At t*: Evaluate exactly. At a nearby t (a table's prediction): the value
  // of ProjectAtTime, derivatives within O(Δt) of those at t*.
  const PushbroomCase c = Cases()[9];
  ScanTimeDerivatives ts;
  TakingDerivatives at_root, evaluated;
  ASSERT_TRUE(PushbroomModel::EvaluateWithScanTime(c.params.data(), c.point, Order::kSecond,
                                                   &at_root, &ts));
  ASSERT_TRUE(PushbroomModel().Evaluate(c.params.data(), c.point, Order::kSecond, &evaluated));
  EXPECT_TRUE(VectorNear(at_root.xp, evaluated.xp, 0.0, 0.0));
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at_root.F_p), Eigen::MatrixXd(evaluated.F_p), 0.0, 0.0));
  const double t = ts.t_star + 1e-3 * c.params[K::kDt];  // 1e-3 px along the line
  TakingDerivatives near;
  ASSERT_TRUE(PushbroomModel::EvaluateAtScanTime(c.params.data(), c.point, t, Order::kSecond,
                                                 &near, nullptr));
  double ls[2];
  ASSERT_TRUE(PushbroomKernel::ProjectAtTime(c.params.data(), c.point.data(), t, ls));
  EXPECT_EQ(near.xp[0], ls[0]);
  EXPECT_EQ(near.xp[1], ls[1]);
  EXPECT_NEAR(near.xp[0], at_root.xp[0] + 1e-3, 1e-9);
  EXPECT_TRUE(MatrixNear(near.F_x, at_root.F_x, 1e-5));
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(near.F_p), Eigen::MatrixXd(at_root.F_p), 1e-5));
  EXPECT_TRUE(HessianNear(near.F_xx, at_root.F_xx, 1e-4));
}

TEST(PushbroomModel, DescriptionScopesAndDefaults) {
  const PushbroomModel F;
  EXPECT_EQ(F.name(), "pushbroom");
  ASSERT_EQ(F.num_params(), 26);
  EXPECT_EQ(F.ParamIndex("omega1"), K::kOmega1);
  EXPECT_EQ(F.ParamIndex("s_c"), K::kSampleC);
  EXPECT_TRUE(F.quaternion_offsets().empty());
  const std::vector<std::string> adjustable = {"C0x", "C0y", "C0z", "C1x", "C1y", "C1z",
                                               "omega0", "omega1", "phi0", "phi1", "kappa0",
                                               "kappa1"};
  for (const ParamInfo& info : F.params_info()) {
    const bool expect_adjustable =
        std::find(adjustable.begin(), adjustable.end(), info.name) != adjustable.end();
    EXPECT_EQ(info.adjustable, expect_adjustable) << info.name;
    const bool camera = F.ParamIndex(info.name) >= K::kC;
    EXPECT_EQ(info.scope, camera ? ParamScope::kCamera : ParamScope::kImage) << info.name;
    EXPECT_FALSE(info.unit.empty()) << info.name;
  }
  std::string error;
  EXPECT_TRUE(F.CheckParams(F.DefaultParams().data(), &error)) << error;
  const auto made = DefaultRegistry().MakeTakingModel("pushbroom");
  ASSERT_NE(made, nullptr);
  EXPECT_EQ(made->name(), "pushbroom");
  EXPECT_EQ(made->num_params(), 26);
}

TEST(PushbroomModel, CheckParamsNamesTheProblem) {
  const PushbroomModel F;
  const std::vector<double> good = StraightOrbit(7000.0, 800e3);
  std::string error;
  EXPECT_TRUE(F.CheckParams(good.data(), &error));
  const std::vector<std::pair<int, double>> bad = {
      {K::kC, 0.0}, {K::kC, -1.0}, {K::kP, 0.0}, {K::kDt, 0.0}, {K::kPhi2, std::nan("")}};
  const std::vector<std::string> word = {"focal length", "focal length", "pitch", "line period",
                                         "phi2"};
  for (size_t i = 0; i < bad.size(); ++i) {
    std::vector<double> p = good;
    p[bad[i].first] = bad[i].second;
    error.clear();
    EXPECT_FALSE(F.CheckParams(p.data(), &error));
    EXPECT_NE(error.find(word[i]), std::string::npos) << error;
  }
  // A negative line period (lines counted against the flight) is valid.
  std::vector<double> reversed = good;
  reversed[K::kDt] = -1e-3;
  EXPECT_TRUE(F.CheckParams(reversed.data(), &error));
  Eigen::Vector2d ls;
  ASSERT_TRUE(F.Project(reversed.data(), Eigen::Vector3d(14000.0, 0.0, 0.0), &ls));
  EXPECT_NEAR(ls[0], 500.0 - 2000.0, 1e-9);
}

TEST(PushbroomModel, ProjectionCentreIsC0) {
  const PushbroomModel F;
  const PushbroomCase c = Cases()[3];
  Eigen::Vector3d eye;
  ParamJacobian<3> eye_p;
  ASSERT_TRUE(F.ProjectionCentre(c.params.data(), &eye, &eye_p));
  EXPECT_EQ(eye, Eigen::Vector3d(c.params[0], c.params[1], c.params[2]));
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(3, 26);
  expected.leftCols<3>().setIdentity();
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(eye_p), expected, 0.0, 0.0));
  // The generated kernel agrees.
  Eigen::Vector3d eye_g;
  ParamJacobian<3> eye_p_g;
  ASSERT_TRUE(GeneratedTakingModel<PushbroomKernel>().ProjectionCentre(c.params.data(), &eye_g,
                                                                       &eye_p_g));
  EXPECT_EQ(eye_g, eye);
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(eye_p_g), expected, 0.0, 0.0));
  // SetProjectionCentre moves C0 only.
  std::vector<double> p = c.params;
  ASSERT_TRUE(F.SetProjectionCentre(p.data(), Eigen::Vector3d(1.0, 2.0, 3.0)));
  EXPECT_EQ(p[0], 1.0);
  EXPECT_EQ(p[1], 2.0);
  EXPECT_EQ(p[2], 3.0);
  for (int q = 3; q < 26; ++q) EXPECT_EQ(p[q], c.params[q]) << q;
}

TEST(PushbroomModel, InFrontOnTheLookingSide) {
  const PushbroomModel F;
  for (const PushbroomCase& c : Cases()) {
    EXPECT_TRUE(F.InFront(c.params.data(), c.point)) << c.id;
    // Mirror the point through the orbit: behind.
    const Eigen::Vector3d C0(c.params[0], c.params[1], c.params[2]);
    EXPECT_FALSE(F.InFront(c.params.data(), 2.0 * C0 - c.point)) << c.id;
  }
}

TEST(PushbroomModel, ImageToGroundRefusesRaysAwayFromThePlane) {
  const std::vector<double> p = StraightOrbit(7000.0, 800e3);
  Eigen::Vector3d x;
  EXPECT_FALSE(PushbroomModel::ImageToGround(p.data(), 500.0, 1000.0, 900e3, &x));  // above
  ASSERT_TRUE(PushbroomModel::ImageToGround(p.data(), 500.0, 1000.0, 0.0, &x));
  EXPECT_TRUE(VectorNear(x, Eigen::Vector3d(0.0, 0.0, 0.0), 0.0, 1e-9));
  // Line 1500 is 1 s later: 7 km down-track; sample 1100 is 100 px up in y'
  // (y' = 1e-3 m at c = 1 m), which with R = I looks towards +Y: Y = 800 km·1e-3.
  ASSERT_TRUE(PushbroomModel::ImageToGround(p.data(), 1500.0, 1100.0, 0.0, &x));
  EXPECT_TRUE(VectorNear(x, Eigen::Vector3d(7000.0, 800.0, 0.0), 0.0, 1e-9));
}

// The scan time as the model's implicit variable τ (model.h): Evaluate
// reports t* with its derivatives, the ones EvaluateWithScanTime gives and
// central differences of the solved scan time; EvaluateAtTau at t* is
// Evaluate exactly (both forms); a Hessian at a given τ is refused.
TEST(PushbroomModel, ReportsTheScanTimeAsItsImplicitVariable) {
  const PushbroomCase c = Cases()[9];
  for (bool ratio : {false, true}) {
    const PushbroomModel F(ratio);
    ScanTimeDerivatives ts;
    TakingDerivatives with_t, d;
    ASSERT_TRUE(PushbroomModel::EvaluateWithScanTime(c.params.data(), c.point, Order::kSecond,
                                                     &with_t, &ts, ratio));
    ASSERT_TRUE(F.Evaluate(c.params.data(), c.point, Order::kSecond, &d));
    EXPECT_TRUE(d.has_tau);
    EXPECT_EQ(d.tau, ts.t_star);
    EXPECT_TRUE(MatrixNear(d.tau_x, ts.t_x, 0.0, 0.0));
    EXPECT_TRUE(MatrixNear(d.tau_xx, ts.t_xx, 0.0, 0.0));
    for (int a = 0; a < 3; ++a) {
      const double h = 1.0;  // m
      Eigen::Vector3d plus = c.point, minus = c.point;
      plus[a] += h;
      minus[a] -= h;
      double t_plus, t_minus;
      ASSERT_EQ(PushbroomModel::SolveScanTime(c.params.data(), plus, &t_plus), ScanTimeStatus::kOk);
      ASSERT_EQ(PushbroomModel::SolveScanTime(c.params.data(), minus, &t_minus),
                ScanTimeStatus::kOk);
      EXPECT_NEAR(d.tau_x[a], (t_plus - t_minus) / (2.0 * h), 1e-7 * d.tau_x.norm()) << a;
    }
    TakingDerivatives first, at;
    ASSERT_TRUE(F.Evaluate(c.params.data(), c.point, Order::kFirst, &first));
    ASSERT_TRUE(F.EvaluateAtTau(c.params.data(), c.point, d.tau, Order::kFirst, &at));
    EXPECT_TRUE(VectorNear(at.xp, first.xp, 0.0, 0.0));
    EXPECT_TRUE(MatrixNear(at.F_x, first.F_x, 0.0, 0.0));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at.F_p), Eigen::MatrixXd(first.F_p), 0.0, 0.0));
    EXPECT_TRUE(at.has_tau);
    EXPECT_FALSE(F.EvaluateAtTau(c.params.data(), c.point, d.tau, Order::kSecond, &at));
  }
  // A frame camera has no implicit variable.
  const FrameModel frame;
  const std::vector<double> p = frame.DefaultParams();
  TakingDerivatives fd;
  ASSERT_TRUE(frame.Evaluate(p.data(), Eigen::Vector3d(10.0, 20.0, -1000.0), Order::kSecond, &fd));
  EXPECT_FALSE(fd.has_tau);
  EXPECT_FALSE(frame.EvaluateAtTau(p.data(), Eigen::Vector3d(10.0, 20.0, -1000.0), 0.0,
                                   Order::kFirst, &fd));
}

}  // namespace
}  // namespace uniat::models
