// Circular-orbit pushbroom F (circular_orbit_pushbroom_model.h): the orbit
// and attitude against an independent construction with Eigen rotations;
// the scan time against the frame collinearity; ground -> image -> ground
// round trips over whole footprints (nadir and ±27° roll, attitude rates);
// generated derivatives against central differences; consistency with the
// polynomial pushbroom (pushbroom_model.h) fitted to the same orbit; the sign
// and size of the earth rotation; the failure paths and messages.

#include "models/taking/line_scanner/circular_orbit_pushbroom_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "models/taking/frame_model.h"
#include "models/model_checks.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/registry.h"
#include "models/rotation.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::MatrixNear;
using testing::VectorNear;
using K = CircularOrbitPushbroomKernel;
using PK = PushbroomKernel;

constexpr double kDeg = M_PI / 180.0;
constexpr double kGroundRadius = 6378137.0;  // the sphere the test's ground lies on

// A SPOT-like scene at ~45° N (u0 = 0.8 rad on a 98.7° orbit), roll in deg,
// with small attitude rates unless `still`.
std::vector<double> Scene(double roll_deg, bool still = false) {
  std::vector<double> p = CircularOrbitPushbroomModel().DefaultParams();
  p[K::kLonNode] = 0.3;
  p[K::kU0] = 0.8;
  p[K::kOmega0] = roll_deg * kDeg;
  p[K::kPhi0] = 0.002;
  p[K::kKappa0] = -0.003;
  if (!still) {
    p[K::kOmega1] = 2e-5;
    p[K::kPhi1] = -1.5e-5;
    p[K::kKappa1] = 1e-5;
  }
  return p;
}

// Ground points on the sphere of radius R under a grid of image points.
std::vector<Eigen::Vector3d> Footprint(const std::vector<double>& p, double l_lo, double l_hi,
                                       double s_lo, double s_hi, double R, int n) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      Eigen::Vector3d x;
      EXPECT_TRUE(CircularOrbitPushbroomModel::ImageToGround(
          p.data(), l_lo + (l_hi - l_lo) * i / n, s_lo + (s_hi - s_lo) * j / n, R, &x));
      out.push_back(x);
    }
  }
  return out;
}

// C(t), R(t) built here from the header's definitions with Eigen rotations
// (independent of the model's expanded formulas).
void IndependentOrientation(const std::vector<double>& p, double t, Eigen::Vector3d* C,
                            Eigen::Matrix3d* R) {
  const Eigen::Matrix3d earth =
      Eigen::AngleAxisd(-p[K::kOmegaE] * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Inertial orbit: node by Ω about z, inclination about the node, u in the plane.
  const Eigen::Matrix3d plane =
      (Eigen::AngleAxisd(p[K::kLonNode], Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(p[K::kIncl], Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(p[K::kU0] + p[K::kURate] * t, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  const Eigen::Vector3d r_hat = plane.col(0), t_hat = plane.col(1), h_hat = plane.col(2);
  *C = earth * (p[K::kRadius] * r_hat);
  Eigen::Matrix3d O;
  O << t_hat, h_hat, r_hat;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> A;
  RotationFromOmegaPhiKappa(p[K::kOmega0] + p[K::kOmega1] * t, p[K::kPhi0] + p[K::kPhi1] * t,
                            p[K::kKappa0] + p[K::kKappa1] * t, A.data());
  *R = earth * O * A;
}

TEST(CircularOrbitPushbroomModel, RegisteredWithNamedParameters) {
  const auto F = DefaultRegistry().MakeTakingModel("circular-orbit-pushbroom");
  ASSERT_NE(F, nullptr);
  EXPECT_EQ(F->name(), "circular-orbit-pushbroom");
  ASSERT_EQ(F->num_params(), 17);
  const std::vector<std::string> names = {"r",      "incl",   "lon_node", "u0",     "u_rate",
                                          "omega_e", "omega0", "omega1",   "phi0",   "phi1",
                                          "kappa0", "kappa1", "c",        "p",      "dt",
                                          "l_c",    "s_c"};
  for (int q = 0; q < 17; ++q) {
    const ParamInfo& info = F->params_info()[q];
    EXPECT_EQ(info.name, names[q]);
    EXPECT_EQ(info.scope, q >= K::kC ? ParamScope::kCamera : ParamScope::kImage) << info.name;
    EXPECT_EQ(info.adjustable, q < K::kC && q != K::kOmegaE) << info.name;
  }
  const std::vector<double> p = F->DefaultParams();
  EXPECT_EQ(p[K::kOmegaE], kEarthRotationRate);
  // Kepler: u_rate² r³ = GM.
  EXPECT_NEAR(p[K::kURate] * p[K::kURate] * std::pow(p[K::kRadius], 3), 3.986004418e14, 1e3);
  std::string error;
  EXPECT_TRUE(F->CheckParams(p.data(), &error)) << error;
  // The defaults image the nadir point at the image centre.
  Eigen::Vector3d C;
  Eigen::Matrix3d R;
  ASSERT_TRUE(CircularOrbitPushbroomModel::OrientationAt(p.data(), 0.0, &C, &R));
  Eigen::Vector2d ls;
  ASSERT_TRUE(F->Project(p.data(), C.normalized() * kGroundRadius, &ls));
  EXPECT_TRUE(VectorNear(ls, Eigen::Vector2d(2999.5, 2999.5), 0.0, 1e-6));
}

TEST(CircularOrbitPushbroomModel, OrientationMatchesAnIndependentConstruction) {
  for (const double roll : {0.0, 27.0, -27.0}) {
    const std::vector<double> p = Scene(roll);
    for (const double t : {-300.0, -4.5, 0.0, 1.25, 4.5, 600.0}) {
      Eigen::Vector3d C, C_ref;
      Eigen::Matrix3d R, R_ref;
      ASSERT_TRUE(CircularOrbitPushbroomModel::OrientationAt(p.data(), t, &C, &R));
      IndependentOrientation(p, t, &C_ref, &R_ref);
      EXPECT_TRUE(VectorNear(C, C_ref, 0.0, 1e-8)) << t;  // m
      EXPECT_TRUE(MatrixNear(R, R_ref, 0.0, 1e-15)) << t;
      EXPECT_NEAR(C.norm(), p[K::kRadius], 1e-8);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    }
  }
  // The earth-fixed ground speed: the inertial r·u̇ minus the earth's
  // rotation under it, ω_E ẑ × C (central difference of C(t)).
  const std::vector<double> p = Scene(0.0);
  Eigen::Vector3d Cp, Cm, C0;
  Eigen::Matrix3d R;
  const double h = 1e-3;
  CircularOrbitPushbroomModel::OrientationAt(p.data(), h, &Cp, &R);
  CircularOrbitPushbroomModel::OrientationAt(p.data(), -h, &Cm, &R);
  CircularOrbitPushbroomModel::OrientationAt(p.data(), 0.0, &C0, &R);
  const Eigen::Vector3d v = (Cp - Cm) / (2 * h);
  const Eigen::Vector3d v_inertial = v + p[K::kOmegaE] * Eigen::Vector3d::UnitZ().cross(C0);
  EXPECT_NEAR(v_inertial.norm(), p[K::kRadius] * p[K::kURate], 1e-4);
  // With zero attitude the image x' axis is along the inertial velocity.
  std::vector<double> level = Scene(0.0, /*still=*/true);
  level[K::kPhi0] = level[K::kKappa0] = 0.0;
  CircularOrbitPushbroomModel::OrientationAt(level.data(), 0.0, &C0, &R);
  EXPECT_NEAR(R.col(0).dot(v_inertial.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(R.col(2).dot(C0.normalized()), 1.0, 1e-15);  // z' up
}

TEST(CircularOrbitPushbroomModel, ScanTimeIsWhereTheFrameCollinearityVanishes) {
  for (const double roll : {0.0, 27.0, -27.0}) {
    SCOPED_TRACE(roll);
    const std::vector<double> p = Scene(roll);
    for (const Eigen::Vector3d& x : Footprint(p, 0.0, 6000.0, 0.0, 6000.0, kGroundRadius, 3)) {
      double t;
      ASSERT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), x, &t), ScanTimeStatus::kOk);
      Eigen::Vector3d C;
      Eigen::Matrix3d R;
      IndependentOrientation(p, t, &C, &R);
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
      double q[4];
      QuaternionFromRotation(Rr.data(), q);
      const std::vector<double> frame = {C[0], C[1], C[2], q[0], q[1], q[2], q[3], p[K::kC], 0, 0};
      Eigen::Vector2d xp;
      ASSERT_TRUE(FrameModel().Project(frame.data(), x, &xp));
      EXPECT_LE(std::abs(xp[0]), 1e-12 * p[K::kC]);
      Eigen::Vector2d ls;
      ASSERT_TRUE(CircularOrbitPushbroomModel().Project(p.data(), x, &ls));
      EXPECT_NEAR(ls[1], p[K::kSampleC] + xp[1] / p[K::kP], 1e-7);
      EXPECT_NEAR(ls[0], p[K::kLineC] + t / p[K::kDt], 1e-9);
    }
  }
}

TEST(CircularOrbitPushbroomModel, GroundToImageToGroundRoundTrips) {
  // Over the footprint and one image length beyond it on either side, at
  // two heights: Newton from t = 0 converges and the ray comes back.
  const CircularOrbitPushbroomModel F;
  for (const double roll : {0.0, 27.0, -27.0}) {
    SCOPED_TRACE(roll);
    const std::vector<double> p = Scene(roll);
    for (const double R : {kGroundRadius, kGroundRadius + 3000.0}) {
      for (const Eigen::Vector3d& x : Footprint(p, -6000.0, 12000.0, -1200.0, 7200.0, R, 8)) {
        Eigen::Vector2d ls;
        ASSERT_TRUE(F.Project(p.data(), x, &ls)) << x.transpose();
        Eigen::Vector3d back;
        ASSERT_TRUE(CircularOrbitPushbroomModel::ImageToGround(p.data(), ls[0], ls[1], R, &back));
        EXPECT_TRUE(VectorNear(back, x, 0.0, 1e-5)) << ls.transpose();  // m
      }
    }
    // A long strip: lines up to ±60 000 from the centre (±90 s, ±600 km).
    for (const double line : {-60000.0, -20000.0, 25000.0, 60000.0}) {
      Eigen::Vector3d x;
      ASSERT_TRUE(CircularOrbitPushbroomModel::ImageToGround(p.data(), line, 4321.0,
                                                             kGroundRadius, &x));
      Eigen::Vector2d ls;
      ASSERT_TRUE(F.Project(p.data(), x, &ls)) << line;
      EXPECT_TRUE(VectorNear(ls, Eigen::Vector2d(line, 4321.0), 0.0, 1e-6)) << line;
    }
  }
}

TEST(CircularOrbitPushbroomModel, AnalyticMatchesJets) {
  // The analytic Evaluate and the Jet reference: the same functions,
  // computed differently (rounding only), over the footprint and beyond.
  const CircularOrbitPushbroomModel F;
  for (const double roll : {0.0, 27.0, -27.0}) {
    SCOPED_TRACE(roll);
    std::vector<double> p = Scene(roll);
    p[K::kC] = 1.0821;  // c and p off their defaults, s_c off the centre
    p[K::kSampleC] = 3001.25;
    for (const Eigen::Vector3d& x :
         Footprint(p, -3000.0, 9000.0, -500.0, 6500.0, kGroundRadius + 700.0, 4)) {
      TakingDerivatives a, g;
      ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &a));
      ASSERT_TRUE(F.EvaluateAutodiff(p.data(), x, Order::kSecond, &g));
      EXPECT_TRUE(VectorNear(a.xp, g.xp, 1e-15, 1e-10));
      EXPECT_TRUE(MatrixNear(a.F_x, g.F_x, 1e-10));
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-10));
      EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-9,
                                       1e-300));
      EXPECT_TRUE(testing::HessianNear(a.F_xx, g.F_xx, 1e-9));
      EXPECT_FALSE(g.has_ratio);
      for (int k = 0; k < 2; ++k) EXPECT_TRUE(MatrixNear(g.R_F[k], g.F_xx[k], 0.0, 0.0));
    }
  }
}

TEST(CircularOrbitPushbroomModel, ValuePathsAgreeBitForBit) {
  // Project, Evaluate (every order), the kernel in double and ProjectAtTime
  // at the solved time are one computation.
  const CircularOrbitPushbroomModel F;
  const std::vector<double> p = Scene(-27.0);
  for (const Eigen::Vector3d& x : Footprint(p, -500.0, 6500.0, 0.0, 6000.0, kGroundRadius, 3)) {
    Eigen::Vector2d a, b, c;
    ASSERT_TRUE(F.Project(p.data(), x, &a));
    ASSERT_TRUE(K::Project<double>(p.data(), x.data(), b.data()));
    double t;
    ASSERT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), x, &t), ScanTimeStatus::kOk);
    ASSERT_TRUE(K::ProjectAtTime<double>(p.data(), x.data(), t, c.data()));
    EXPECT_EQ(a, b);
    EXPECT_EQ(a, c);
    for (const Order order : {Order::kValue, Order::kFirst, Order::kSecond}) {
      TakingDerivatives d;
      ASSERT_TRUE(F.Evaluate(p.data(), x, order, &d));
      EXPECT_EQ(d.xp, a);
    }
  }
}

TEST(CircularOrbitPushbroomModel, EvaluateAtAGivenScanTime) {
  // At t*: Evaluate exactly. At a nearby t (a table's prediction, 0.1 line
  // off): the value of ProjectAtTime, derivatives within O(Δt) of those at t*.
  const CircularOrbitPushbroomModel F;
  const std::vector<double> p = Scene(27.0);
  for (const Eigen::Vector3d& x : Footprint(p, 500.0, 5500.0, 500.0, 5500.0, kGroundRadius, 2)) {
    double t;
    ASSERT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), x, &t), ScanTimeStatus::kOk);
    TakingDerivatives at, ev, near;
    ASSERT_TRUE(CircularOrbitPushbroomModel::EvaluateAtScanTime(p.data(), x, t, Order::kSecond,
                                                                &at));
    ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &ev));
    EXPECT_EQ(at.xp, ev.xp);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at.F_p), Eigen::MatrixXd(ev.F_p), 0.0, 0.0));
    EXPECT_TRUE(testing::HessianNear(at.F_xx, ev.F_xx, 0.0, 0.0));
    const double t_near = t + 0.1 * p[K::kDt];
    ASSERT_TRUE(CircularOrbitPushbroomModel::EvaluateAtScanTime(p.data(), x, t_near,
                                                                Order::kFirst, &near));
    Eigen::Vector2d ls;
    ASSERT_TRUE(K::ProjectAtTime<double>(p.data(), x.data(), t_near, ls.data()));
    EXPECT_EQ(near.xp, ls);
    EXPECT_NEAR(near.xp[0] - ev.xp[0], 0.1, 1e-9);
    EXPECT_TRUE(MatrixNear(near.F_x, ev.F_x, 1e-3));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(near.F_p), Eigen::MatrixXd(ev.F_p), 1e-3));
    EXPECT_FALSE(CircularOrbitPushbroomModel::EvaluateAtScanTime(p.data(), x, std::nan(""),
                                                                 Order::kFirst, &near));
    // The same through the interface (τ = t, model.h): Evaluate reports t*
    // and its gradient (F_x's line row is t_x/Δt); EvaluateAtTau is
    // EvaluateAtScanTime, Hessians refused.
    EXPECT_TRUE(ev.has_tau);
    EXPECT_EQ(ev.tau, t);
    EXPECT_TRUE(MatrixNear(ev.tau_x / p[K::kDt], ev.F_x.row(0), 1e-14));
    EXPECT_TRUE(MatrixNear(ev.tau_xx / p[K::kDt], ev.F_xx[0], 1e-14));
    TakingDerivatives via_tau;
    ASSERT_TRUE(F.EvaluateAtTau(p.data(), x, t_near, Order::kFirst, &via_tau));
    EXPECT_EQ(via_tau.xp, near.xp);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(via_tau.F_p), Eigen::MatrixXd(near.F_p), 0.0, 0.0));
    EXPECT_FALSE(F.EvaluateAtTau(p.data(), x, t, Order::kSecond, &via_tau));
  }
}

TEST(CircularOrbitPushbroomModel, DerivativesMatchCentralDifferences) {
  const CircularOrbitPushbroomModel F;
  for (const double roll : {0.0, 27.0, -27.0}) {
    SCOPED_TRACE(roll);
    const std::vector<double> p = Scene(roll);
    Eigen::Vector3d C0;
    Eigen::Matrix3d R0;
    CircularOrbitPushbroomModel::OrientationAt(p.data(), 0.0, &C0, &R0);
    for (const Eigen::Vector3d& x : Footprint(p, 100.0, 5900.0, 100.0, 5900.0, kGroundRadius, 2)) {
      const double D = (x - C0).norm();
      // Steps of like effect on the image (~1e-5 of the distance D over a
      // scene time T ~ 5 s), as in the pushbroom's test.
      const double h = 1e-5 * D, T = 5.0, ha = 1e-6, r = p[K::kRadius];
      testing::FiniteDifferenceSteps steps;
      steps.input = 10.0 * h;
      steps.params.resize(K::kNumParams);
      steps.params << h, h / r, h / r, h / r, h / (r * T), h / (r * T), ha, ha / T, ha, ha / T,
          ha, ha / T, 1e-4 * p[K::kC], 1e-4 * p[K::kP], 1e-4 * p[K::kDt], 1.0, 1.0;
      testing::ExpectTakingModelMatchesCentralDifferences(F, p, x, steps, {1e-6, 1e-5});
      TakingDerivatives d;
      ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &d));
      EXPECT_FALSE(d.has_ratio);
      for (int k = 0; k < 2; ++k) EXPECT_TRUE(MatrixNear(d.R_F[k], d.F_xx[k], 0.0, 0.0));
    }
  }
}

TEST(CircularOrbitPushbroomModel, ProjectionCentreAndItsJacobian) {
  const CircularOrbitPushbroomModel F;
  std::vector<double> p = Scene(10.0);
  Eigen::Vector3d eye, C;
  Eigen::Matrix3d R;
  ParamJacobian<3> eye_p;
  ASSERT_TRUE(F.ProjectionCentre(p.data(), &eye, &eye_p));
  CircularOrbitPushbroomModel::OrientationAt(p.data(), 0.0, &C, &R);
  EXPECT_TRUE(VectorNear(eye, C, 0.0, 0.0));
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
  auto centre = [&](const Eigen::VectorXd& q) {
    Eigen::Vector3d e;
    EXPECT_TRUE(F.ProjectionCentre(q.data(), &e, nullptr));
    return Eigen::VectorXd(e);
  };
  Eigen::VectorXd h = Eigen::VectorXd::Constant(K::kNumParams, 1e-6);
  h[K::kRadius] = 1.0;
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(eye_p), testing::CentralDifference(centre, p0, h), 1e-7));
  EXPECT_EQ(eye_p.col(K::kOmega0).norm(), 0.0);
  // Moving the centre: C(0) lands on the new eye, inclination, rate and
  // attitude unchanged.
  const Eigen::Vector3d target = eye + Eigen::Vector3d(1500.0, -2500.0, 800.0);
  std::vector<double> moved = p;
  ASSERT_TRUE(F.SetProjectionCentre(moved.data(), target));
  ASSERT_TRUE(F.ProjectionCentre(moved.data(), &eye, nullptr));
  EXPECT_TRUE(VectorNear(eye, target, 0.0, 1e-6));
  for (int q : {K::kIncl, K::kURate, K::kOmega0, K::kPhi0, K::kKappa0}) EXPECT_EQ(moved[q], p[q]);
  EXPECT_NEAR(moved[K::kU0], p[K::kU0], 1e-3);  // the nearby solution
  // An orbit of 10° inclination never reaches 45° N.
  std::vector<double> low = p;
  low[K::kIncl] = 10.0 * kDeg;
  EXPECT_FALSE(F.SetProjectionCentre(low.data(), target));
}

// The polynomial pushbroom with C(t) (cubic) and ω φ κ (quadratic) fitted by
// least squares to the circular orbit over [−T, T], same detector.
std::vector<double> FittedPolynomialPushbroom(const std::vector<double>& p, double T) {
  const int n = 81;
  Eigen::MatrixXd A(n, 4);
  Eigen::MatrixXd Y(n, 6);
  double previous[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const double t = -T + 2.0 * T * i / (n - 1);
    Eigen::Vector3d C;
    Eigen::Matrix3d R;
    CircularOrbitPushbroomModel::OrientationAt(p.data(), t, &C, &R);
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
    double angles[3];
    OmegaPhiKappaFromRotation(Rr.data(), &angles[0], &angles[1], &angles[2]);
    for (int k = 0; k < 3; ++k) {  // keep the angles continuous
      if (i > 0) angles[k] += 2.0 * M_PI * std::round((previous[k] - angles[k]) / (2.0 * M_PI));
      previous[k] = angles[k];
    }
    A.row(i) << 1.0, t, t * t, t * t * t;
    Y.row(i) << C[0], C[1], C[2], angles[0], angles[1], angles[2];
  }
  const Eigen::MatrixXd cubic = A.colPivHouseholderQr().solve(Y.leftCols(3));      // 4 × 3
  const Eigen::MatrixXd quad = A.leftCols(3).colPivHouseholderQr().solve(Y.rightCols(3));  // 3 × 3
  std::vector<double> q = PushbroomModel().DefaultParams();
  for (int k = 0; k < 4; ++k) {
    for (int m = 0; m < 3; ++m) q[PK::kC0x + 3 * k + m] = cubic(k, m);
  }
  for (int axis = 0; axis < 3; ++axis) {
    for (int j = 0; j < 3; ++j) q[PK::kOmega0 + 3 * axis + j] = quad(j, axis);
  }
  q[PK::kC] = p[K::kC];
  q[PK::kP] = p[K::kP];
  q[PK::kDt] = p[K::kDt];
  q[PK::kLineC] = p[K::kLineC];
  q[PK::kSampleC] = p[K::kSampleC];
  return q;
}

// The largest difference (px) between the two models over the footprint of
// lines [l_lo, l_hi] at two heights.
double MaxDifference(const std::vector<double>& p, const std::vector<double>& q, double l_lo,
                     double l_hi) {
  double worst = 0.0;
  for (const double R : {kGroundRadius, kGroundRadius + 2000.0}) {
    for (const Eigen::Vector3d& x : Footprint(p, l_lo, l_hi, 0.0, 6000.0, R, 10)) {
      Eigen::Vector2d a, b;
      EXPECT_TRUE(CircularOrbitPushbroomModel().Project(p.data(), x, &a));
      EXPECT_TRUE(PushbroomModel().Project(q.data(), x, &b));
      worst = std::max(worst, (a - b).cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

// How well the fitted polynomials reproduce the circle over [−T, T]: the
// largest rotation angle between the two attitudes (rad) and distance
// between the two centres (m).
void FitResiduals(const std::vector<double>& p, const std::vector<double>& q, double T,
                  double* angle, double* distance) {
  *angle = *distance = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double t = -T + 2.0 * T * i / 200;
    Eigen::Vector3d C, Cq;
    Eigen::Matrix3d R;
    CircularOrbitPushbroomModel::OrientationAt(p.data(), t, &C, &R);
    for (int m = 0; m < 3; ++m) {
      Cq[m] = q[PK::kC0x + m] + q[PK::kC1x + m] * t + q[PK::kC2x + m] * t * t +
              q[PK::kC3x + m] * t * t * t;
    }
    const auto angle_at = [&](int i0) { return q[i0] + q[i0 + 1] * t + q[i0 + 2] * t * t; };
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rq;
    RotationFromOmegaPhiKappa(angle_at(PK::kOmega0), angle_at(PK::kPhi0), angle_at(PK::kKappa0),
                              Rq.data());
    *angle = std::max(*angle, Eigen::AngleAxisd(Eigen::Matrix3d(Rq.transpose()) * R).angle());
    *distance = std::max(*distance, (C - Cq).norm());
  }
}

TEST(CircularOrbitPushbroomModel, AgreesWithTheFittedPolynomialPushbroom) {
  // A full SPOT scene (6000 lines × 1.5 ms = ±4.5 s) and a ±2 s part of it.
  // The cubic C(t) reproduces the circle to ~1e-4 m (its 4th-order term
  // r·u̇⁴t⁴/24); the quadratic ω(t) φ(t) κ(t) are the limit: the orbital
  // frame turns uniformly about ĥ, but its Euler angles in the geocentric
  // system (φ ~ 40° here) are not polynomials in t, and the fit's angular
  // residual (~1e-8 rad over ±4.5 s, ~1e-9 over ±2 s) times c/p (~83 000
  // px/rad) is the difference of the images. The test checks that the
  // difference stays within that explanation and below 1e-3 px over ±2 s.
  for (const double roll : {0.0, 27.0, -27.0}) {
    const std::vector<double> p = Scene(roll);
    const double px_per_rad = p[K::kC] / p[K::kP] / std::pow(std::cos(roll * kDeg), 2);
    const double gsd = p[K::kP] / p[K::kC] * (p[K::kRadius] - kGroundRadius);
    for (const double T : {4.5, 2.0}) {
      const std::vector<double> q = FittedPolynomialPushbroom(p, T);
      const double diff = MaxDifference(p, q, 2999.5 - T / p[K::kDt], 2999.5 + T / p[K::kDt]);
      double angle, distance;
      FitResiduals(p, q, T, &angle, &distance);
      const double explained = angle * px_per_rad + distance / gsd;
      std::printf("roll %+5.1f deg, +-%.1f s: circular vs fitted polynomial pushbroom max |diff| "
                  "%.2e px; fit residual %.2e rad, %.2e m -> %.2e px\n",
                  roll, T, diff, angle, distance, explained);
      EXPECT_LT(distance, 1e-3);  // m: the cubic orbit is not the limit
      EXPECT_LE(diff, 1.5 * explained + 1e-5) << roll << " " << T;
      EXPECT_LT(diff, T <= 2.0 ? 1e-3 : 3e-3) << roll << " " << T;
    }
  }
  // Without the fit's attitude terms the models differ by far more: the
  // comparison can fail.
  const std::vector<double> p = Scene(0.0);
  std::vector<double> q = FittedPolynomialPushbroom(p, 4.5);
  q[PK::kKappa1] += 1e-5;
  EXPECT_GT(MaxDifference(p, q, 0.0, 6000.0), 0.1);
}

TEST(CircularOrbitPushbroomModel, EarthRotation) {
  // With ω_E the earth-fixed point x is imaged as the non-rotating model
  // images the inertial position of x at its scan time, Rz(+ω_E t*)·x (the
  // earth turns east under the orbit). The wrong sign would miss by
  // ~2ω_E t*·|x_horizontal| (~10² px at the scene's ends).
  const CircularOrbitPushbroomModel F;
  for (const double roll : {0.0, 27.0}) {
    SCOPED_TRACE(roll);
    const std::vector<double> p = Scene(roll);
    std::vector<double> p0 = p;
    p0[K::kOmegaE] = 0.0;
    double largest_shift = 0.0;
    for (const Eigen::Vector3d& x : Footprint(p, 0.0, 6000.0, 0.0, 6000.0, kGroundRadius, 4)) {
      Eigen::Vector2d ls, ls0, ls_inertial;
      ASSERT_TRUE(F.Project(p.data(), x, &ls));
      ASSERT_TRUE(F.Project(p0.data(), x, &ls0));
      const double t = (ls[0] - p[K::kLineC]) * p[K::kDt];
      const Eigen::Vector3d x_inertial =
          Eigen::AngleAxisd(p[K::kOmegaE] * t, Eigen::Vector3d::UnitZ()) * x;
      ASSERT_TRUE(F.Project(p0.data(), x_inertial, &ls_inertial));
      EXPECT_TRUE(VectorNear(ls_inertial, ls, 0.0, 1e-6));
      // The shift itself: the ground moves ω_E·t·|x_h| east in time t,
      // that is ~ω_E t |x_h|/GSD px at the nadir (GSD = p/c·H ~ 10 m along
      // and across track; off-nadir the across-track GSD grows).
      const double gsd = p[K::kP] / p[K::kC] * (p[K::kRadius] - kGroundRadius);
      const double expected = p[K::kOmegaE] * std::abs(t) * x.head<2>().norm() / gsd;
      const double shift = (ls - ls0).norm();
      largest_shift = std::max(largest_shift, shift);
      if (roll == 0.0) {
        EXPECT_NEAR(shift, expected, 0.1 * expected + 0.05) << t;
      }
    }
    std::printf("roll %+5.1f deg: omega_e = 0 moves image points by up to %.1f px\n", roll,
                largest_shift);
    EXPECT_GT(largest_shift, 50.0);  // px at the scene's ends
  }
  // At t = 0 both frames coincide: the centre line's points do not move.
  const std::vector<double> p = Scene(0.0);
  std::vector<double> p0 = p;
  p0[K::kOmegaE] = 0.0;
  Eigen::Vector3d x;
  ASSERT_TRUE(CircularOrbitPushbroomModel::ImageToGround(p.data(), p[K::kLineC], 1000.0,
                                                         kGroundRadius, &x));
  Eigen::Vector2d a, b;
  ASSERT_TRUE(F.Project(p.data(), x, &a));
  ASSERT_TRUE(F.Project(p0.data(), x, &b));
  EXPECT_TRUE(VectorNear(a, b, 0.0, 1e-6));
}

TEST(CircularOrbitPushbroomModel, PointsItCannotSeeDoNotProject) {
  const CircularOrbitPushbroomModel F;
  const std::vector<double> p = Scene(0.0);
  Eigen::Vector3d C;
  Eigen::Matrix3d R;
  CircularOrbitPushbroomModel::OrientationAt(p.data(), 0.0, &C, &R);
  Eigen::Vector2d ls;
  TakingDerivatives d;
  double t;
  // Above the satellite: behind the sensor.
  const Eigen::Vector3d above = 1.1 * C;
  EXPECT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), above, &t),
            ScanTimeStatus::kBehind);
  EXPECT_FALSE(F.Project(p.data(), above, &ls));
  EXPECT_FALSE(F.Evaluate(p.data(), above, Order::kFirst, &d));
  EXPECT_FALSE(F.InFront(p.data(), above));
  EXPECT_NE(CircularOrbitPushbroomModel::WhyNotProjected(p.data(), above).find("behind the sensor"),
            std::string::npos);
  // The antipode and a point 100° ahead on the ground track: the line
  // plane reaches them within half a revolution, but through the earth.
  const Eigen::Vector3d antipode = -kGroundRadius * C.normalized();
  const Eigen::Vector3d ahead = kGroundRadius *
                                (Eigen::AngleAxisd(100.0 * kDeg, R.col(1)) * C.normalized());
  for (const Eigen::Vector3d& x : {antipode, ahead}) {
    EXPECT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), x, &t),
              ScanTimeStatus::kBehind);
    EXPECT_FALSE(F.Project(p.data(), x, &ls));
    EXPECT_FALSE(F.Evaluate(p.data(), x, Order::kSecond, &d));
    const std::string why = CircularOrbitPushbroomModel::WhyNotProjected(p.data(), x);
    EXPECT_NE(why.find("the earth hides the point"), std::string::npos) << why;
  }
  // A visible point 5° ahead on the track (~560 km, ~85 s away) projects.
  const Eigen::Vector3d visible = kGroundRadius *
                                  (Eigen::AngleAxisd(5.0 * kDeg, R.col(1)) * C.normalized());
  ASSERT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), visible, &t),
            ScanTimeStatus::kOk);
  EXPECT_NEAR(t, 5.0 * kDeg / p[K::kURate], 2.0);
  EXPECT_EQ(CircularOrbitPushbroomModel::WhyNotProjected(p.data(), visible), "");
  // Yawed by 90° with the earth still the line lies in the orbit plane and
  // never sweeps: an off-plane point has no scan time.
  std::vector<double> yawed = Scene(0.0, /*still=*/true);
  yawed[K::kKappa0] = 0.5 * M_PI;
  yawed[K::kOmegaE] = 0.0;
  yawed[K::kPhi0] = 0.0;
  const Eigen::Vector3d off_plane = kGroundRadius * (C.normalized() + 0.001 * R.col(1)).normalized();
  EXPECT_EQ(CircularOrbitPushbroomModel::SolveScanTime(yawed.data(), off_plane, &t),
            ScanTimeStatus::kNoRoot);
  EXPECT_NE(CircularOrbitPushbroomModel::WhyNotProjected(yawed.data(), off_plane)
                .find("no image line within"),
            std::string::npos);
  EXPECT_FALSE(F.Project(yawed.data(), off_plane, &ls));
}

TEST(CircularOrbitPushbroomModel, BadParametersAreNamed) {
  const CircularOrbitPushbroomModel F;
  const std::vector<double> good = Scene(0.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(CircularOrbitPushbroomModel::ImageToGround(good.data(), 3000.0, 3000.0,
                                                         kGroundRadius, &x));
  struct Case {
    int index;
    double value;
    const char* message;
  };
  const Case cases[] = {{K::kRadius, -1.0, "orbit radius r must be > 0 m, got -1"},
                        {K::kC, 0.0, "focal length c must be > 0, got 0"},
                        {K::kP, -1e-5, "detector pitch p must be > 0, got -1e-05"},
                        {K::kDt, 0.0, "line period dt must not be 0"},
                        {K::kURate, std::nan(""), "parameter u_rate is not finite"}};
  for (const Case& c : cases) {
    std::vector<double> p = good;
    p[c.index] = c.value;
    std::string error;
    EXPECT_FALSE(F.CheckParams(p.data(), &error));
    EXPECT_NE(error.find(c.message), std::string::npos) << error;
    Eigen::Vector2d ls;
    EXPECT_FALSE(F.Project(p.data(), x, &ls));
    TakingDerivatives d;
    EXPECT_FALSE(F.Evaluate(p.data(), x, Order::kFirst, &d));
    double t;
    EXPECT_EQ(CircularOrbitPushbroomModel::SolveScanTime(p.data(), x, &t),
              ScanTimeStatus::kBadParams);
    EXPECT_NE(CircularOrbitPushbroomModel::WhyNotProjected(p.data(), x).find("invalid"),
              std::string::npos);
  }
}

TEST(CircularOrbitPushbroomModel, Timing) {
  // Not a benchmark: per-point costs for the report, and the polynomial
  // pushbroom's analytic evaluation for comparison.
  const CircularOrbitPushbroomModel F;
  const PushbroomModel G;
  const std::vector<double> p = Scene(27.0);
  const std::vector<double> q = FittedPolynomialPushbroom(p, 4.5);
  const std::vector<Eigen::Vector3d> points =
      Footprint(p, 0.0, 6000.0, 0.0, 6000.0, kGroundRadius, 19);
  const Order orders[3] = {Order::kValue, Order::kFirst, Order::kSecond};
  const char* labels[3] = {"value", "first", "second"};
  for (int o = 0; o < 3; ++o) {
    double ns[2];
    for (int m = 0; m < 2; ++m) {
      const TakingModel& model = m == 0 ? static_cast<const TakingModel&>(F) : G;
      const std::vector<double>& params = m == 0 ? p : q;
      // The fastest of several passes (the machine is shared).
      double sum = 0.0;
      ns[m] = 1e300;
      for (int rep = 0; rep < 10; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        for (const Eigen::Vector3d& x : points) {
          TakingDerivatives d;
          ASSERT_TRUE(model.Evaluate(params.data(), x, orders[o], &d));
          sum += d.xp[1];
        }
        ns[m] = std::min(ns[m], std::chrono::duration<double, std::nano>(
                                    std::chrono::steady_clock::now() - start)
                                        .count() /
                                    points.size());
      }
      EXPECT_TRUE(std::isfinite(sum));
    }
    std::printf("Evaluate(%s): circular-orbit-pushbroom %.0f ns, pushbroom (analytic) %.0f ns "
                "per point\n",
                labels[o], ns[0], ns[1]);
  }
  for (int o = 1; o < 3; ++o) {
    const auto start = std::chrono::steady_clock::now();
    for (const Eigen::Vector3d& x : points) {
      TakingDerivatives d;
      ASSERT_TRUE(F.EvaluateAutodiff(p.data(), x, orders[o], &d));
    }
    std::printf("EvaluateAutodiff(%s): circular-orbit-pushbroom %.0f ns per point\n", labels[o],
                std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
                        .count() /
                    points.size());
  }
}

}  // namespace
}  // namespace uniat::models
