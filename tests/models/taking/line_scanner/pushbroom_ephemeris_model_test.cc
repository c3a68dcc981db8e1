// Sampled-ephemeris pushbroom F (pushbroom_ephemeris_model.h) on a synthetic
// satellite: a circular orbit seen in ECEF (Earth rotation), sampled every
// 0.02 s with velocities, a forward-looking body attitude with a slow wobble
// sampled as quaternions, a WorldView-like camera (f 7949 mm, 8 µm pitch,
// 35180 detectors, 24000 lines/s). The real DigitalGlobe file is tested in
// tests/io/dg_metadata_test.cc.
//
// Checked here: the interpolants reproduce the samples; ground -> image ->
// ground round trips over the footprint (both ways); the collinearity of the
// projected point with the interpolated pose (independent of the model's
// kernel); analytic first derivatives against the Jet reference (tight) and
// against central differences (loose), the Hessian against differences of
// the Jacobian; the parameter offsets acting as documented; Create's refusals
// and the failure paths (behind, never seen, bad parameters).

#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Dense>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include "models/model_checks.h"
#include "models/rotation.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using M = PushbroomEphemerisModel;
using testing::MatrixNear;

constexpr double kOmegaE = M::kEarthRotation;

// The synthetic orbit: inertial circle of radius 7.0e6 m, inclination 97.5°,
// the node placed so that the satellite passes lat ≈ 27°, lon ≈ 81° at t = 0.
struct Orbit {
  double radius = 7.0e6, inclination = 97.5 * M_PI / 180.0, node = 0.0, phase0 = 0.0;
  double rate = 0.0;  // rad/s
  Orbit() {
    rate = std::sqrt(3.986004418e14 / (radius * radius * radius));
    // Argument of latitude for sin(lat) = sin(i) sin(u): lat 27°.
    phase0 = std::asin(std::sin(27.0 * M_PI / 180.0) / std::sin(inclination));
    const double lon_in_plane = std::atan2(std::cos(inclination) * std::sin(phase0), std::cos(phase0));
    node = 81.0 * M_PI / 180.0 - lon_in_plane;
  }
  // Inertial (= ECEF at t = 0) position and velocity.
  void Inertial(double t, Eigen::Vector3d* P, Eigen::Vector3d* V) const {
    const double u = phase0 + rate * t;
    const Eigen::Vector3d p_orb(radius * std::cos(u), radius * std::sin(u), 0.0);
    const Eigen::Vector3d v_orb(-radius * rate * std::sin(u), radius * rate * std::cos(u), 0.0);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(node, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(inclination, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    *P = R * p_orb;
    *V = R * v_orb;
  }
  void Ecef(double t, Eigen::Vector3d* P, Eigen::Vector3d* V) const {
    Eigen::Vector3d PI, VI;
    Inertial(t, &PI, &VI);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(-kOmegaE * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    *P = Rz * PI;
    *V = Rz * (VI - Eigen::Vector3d(0, 0, kOmegaE).cross(PI));
  }
  // Body → ECEF: x_b along the velocity, z_b to the nadir tilted forward by
  // `look` (rad), plus a slow wobble.
  Eigen::Matrix3d Body(double t, double look) const {
    Eigen::Vector3d P, V;
    Ecef(t, &P, &V);
    const Eigen::Vector3d down = -P.normalized();
    const Eigen::Vector3d along = (V - V.dot(down) * down).normalized();
    const Eigen::Vector3d right = down.cross(along);
    Eigen::Matrix3d B;
    B.col(0) = along;
    B.col(1) = right;
    B.col(2) = down;
    const Eigen::Matrix3d wobble =
        (Eigen::AngleAxisd(2e-4 * std::sin(0.7 * t), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(-look + 1e-4 * std::cos(0.5 * t), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(3e-4 * t, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    return B * wobble;
  }
};

SampledEphemeris Synthetic(double look = 0.35) {
  const Orbit orbit;
  SampledEphemeris e;
  // Sample times off the test points' scan times (0.02, 0.5, 0.97 s): at a
  // sample the interpolants' second derivatives jump, and central
  // differences of F_x straddling one would not measure F_xx.
  e.position_start_s = -7.7123;
  e.position_interval_s = 0.02;
  e.attitude_start_s = -7.7123;
  e.attitude_interval_s = 0.02;
  for (int k = 0; k < 761; ++k) {
    const double t = e.position_start_s + k * e.position_interval_s;
    Eigen::Vector3d P, V;
    orbit.Ecef(t, &P, &V);
    e.positions_m.push_back(P);
    e.velocities_m_s.push_back(V);
    Eigen::Quaterniond q(orbit.Body(t, look));
    if (k % 2 == 1) q.coeffs() = -q.coeffs();  // the model aligns signs
    e.body_to_ecef.push_back(q);
  }
  e.num_rows = 24000;
  e.num_columns = 35180;
  e.line_times = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(31728.0, 1.322)};
  e.principal_distance_mm = 7949.165;
  e.detector_origin_x_mm = 0.05372;
  e.detector_origin_y_mm = 140.71193;
  e.detector_pitch_mm = 0.008;
  e.detector_rotation_rad = 0.0;
  e.perspective_centre_body_m = Eigen::Vector3d(0.3, -0.2, 0.5);
  e.camera_to_body = Eigen::Quaterniond(Eigen::AngleAxisd(1e-3, Eigen::Vector3d(1, 2, 3).normalized()));
  return e;
}

std::unique_ptr<M> Make(const SampledEphemeris& e) {
  std::string error;
  std::unique_ptr<M> m = M::Create(e, &error);
  EXPECT_NE(m, nullptr) << error;
  return m;
}

std::vector<double> SomeParams() {
  return {1.5, -2.0, 0.7, 2e-6, -1e-6, 3e-6, 1e-7, -2e-7, 5e-8};
}

Eigen::Vector3d Ecef(double lat, double lon, double h) {
  Eigen::Vector3d x;
  GeographicLib::Geocentric::WGS84().Forward(lat, lon, h, x[0], x[1], x[2]);
  return x;
}

// Ground points seen by the image: image -> ground at pixels over the footprint.
std::vector<Eigen::Vector3d> FootprintPoints(const M& m, const std::vector<double>& p) {
  std::vector<Eigen::Vector3d> out;
  for (double fl : {0.02, 0.5, 0.97}) {
    for (double fs : {0.01, 0.45, 0.99}) {
      Eigen::Vector3d x;
      EXPECT_TRUE(m.ImageToGround(p.data(), fl * m.data().num_rows, fs * m.data().num_columns,
                                  150.0 * fl - 40.0, &x));
      out.push_back(x);
    }
  }
  return out;
}

TEST(PushbroomEphemerisModel, InterpolantsReproduceTheSamples) {
  const SampledEphemeris e = Synthetic();
  auto m = Make(e);
  const std::vector<double> zero(M::kNumParams, 0.0);
  // Perspective centre at the centre line = sample position + R_b c_b there.
  const double tau = m->reference_time();
  Eigen::Vector3d eye;
  ASSERT_TRUE(m->ProjectionCentre(zero.data(), &eye, nullptr));
  const Orbit orbit;
  Eigen::Vector3d P, V;
  orbit.Ecef(tau, &P, &V);
  const Eigen::Vector3d expected = P + orbit.Body(tau, 0.35) * e.perspective_centre_body_m;
  // Hermite on 0.02 s samples of a circular orbit: ~1e-6 m.
  EXPECT_LT((eye - expected).norm(), 1e-5);
  // SetProjectionCentre moves ΔP only, ProjectionCentre then returns it.
  std::vector<double> p = SomeParams();
  const Eigen::Vector3d target = eye + Eigen::Vector3d(10.0, -5.0, 3.0);
  ASSERT_TRUE(m->SetProjectionCentre(p.data(), target));
  Eigen::Vector3d back;
  ParamJacobian<3> J;
  ASSERT_TRUE(m->ProjectionCentre(p.data(), &back, &J));
  EXPECT_LT((back - target).norm(), 1e-8);
  EXPECT_NEAR(p[M::kDX], 10.0, 1e-6);
  EXPECT_EQ(J(0, M::kDX), 1.0);
  EXPECT_EQ(J(2, M::kRoll), 0.0);
  // Line <-> time: the TLC knots (24000 lines/s).
  EXPECT_NEAR(m->TimeOfLine(24000.0), 1.0, 1e-12);
  EXPECT_NEAR(m->LineOfTime(m->TimeOfLine(1234.5)), 1234.5, 1e-9);
}

TEST(PushbroomEphemerisModel, RoundTripsAndCollinearity) {
  auto m = Make(Synthetic());
  const std::vector<double> p = SomeParams();
  const SampledEphemeris& e = m->data();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ul(0.0, e.num_rows - 1.0), us(0.0, e.num_columns - 1.0),
      uh(-300.0, 2000.0);
  double worst_px = 0.0, worst_h = 0.0;
  for (int k = 0; k < 50; ++k) {
    const double line = ul(rng), sample = us(rng), h = uh(rng);
    Eigen::Vector3d x;
    ASSERT_TRUE(m->ImageToGround(p.data(), line, sample, h, &x));
    double lat, lon, hh;
    GeographicLib::Geocentric::WGS84().Reverse(x[0], x[1], x[2], lat, lon, hh);
    worst_h = std::max(worst_h, std::abs(hh - h));
    Eigen::Vector2d ls;
    ASSERT_TRUE(m->Project(p.data(), x, &ls));
    worst_px = std::max(worst_px, (ls - Eigen::Vector2d(line, sample)).norm());
  }
  EXPECT_LT(worst_px, 1e-6);
  EXPECT_LT(worst_h, 1e-6);
  // Without aberration and refraction the projected point lies on the ray
  // of its detector: x − C(τ*) ∥ M(τ*)·(ξ_x, ξ_y, f), with the pose from the
  // orbit itself (not the model's interpolation) and R_c(φ) from rotation.h.
  SampledEphemeris plain = Synthetic();
  plain.velocity_aberration = false;
  plain.atmospheric_refraction = false;
  auto mp = Make(plain);
  const Orbit orbit;
  for (const Eigen::Vector3d& x : FootprintPoints(*mp, p)) {
    Eigen::Vector2d ls;
    ASSERT_TRUE(mp->Project(p.data(), x, &ls));
    const double tau = mp->TimeOfLine(ls[0]);
    Eigen::Vector3d P, V;
    orbit.Ecef(tau, &P, &V);
    const Eigen::Matrix3d Rb = orbit.Body(tau, 0.35);
    double Rc[9];
    const double dt = tau - mp->reference_time();
    RotationFromOmegaPhiKappa(p[3] + p[6] * dt, p[4] + p[7] * dt, p[5] + p[8] * dt, Rc);
    const Eigen::Matrix3d Rcm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(Rc);
    const Eigen::Matrix3d Mc = Rb * Rcm * plain.camera_to_body.toRotationMatrix();
    const Eigen::Vector3d C = P + Rb * plain.perspective_centre_body_m +
                              Eigen::Vector3d(p[0], p[1], p[2]);
    const Eigen::Vector3d ray =
        Mc * Eigen::Vector3d(plain.detector_origin_x_mm,
                             plain.detector_origin_y_mm - ls[1] * plain.detector_pitch_mm,
                             plain.principal_distance_mm);
    const Eigen::Vector3d r = x - C;
    // Angle between them: < 1e-11 rad (≈ 1e-5 px); interpolation ~1e-12.
    EXPECT_LT(r.normalized().cross(ray.normalized()).norm(), 1e-11);
    EXPECT_GT(r.dot(ray), 0.0);
  }
}

TEST(PushbroomEphemerisModel, AberrationAndRefractionSizes) {
  // What the two corrections move (documented figures, WorldView-like
  // geometry at 20° forward look): aberration ~25 µrad (~25 IFOV; in lines
  // twice that here, the synthetic line rate oversamples the track 2×),
  // refraction ~1-3 px.
  auto m = Make(Synthetic());
  SampledEphemeris e = Synthetic();
  e.velocity_aberration = false;
  auto no_ab = Make(e);
  e = Synthetic();
  e.atmospheric_refraction = false;
  auto no_ref = Make(e);
  const std::vector<double> zero(M::kNumParams, 0.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(m->ImageToGround(zero.data(), 12000.0, 17590.0, 0.0, &x));
  Eigen::Vector2d a, b, c;
  ASSERT_TRUE(m->Project(zero.data(), x, &a));
  ASSERT_TRUE(no_ab->Project(zero.data(), x, &b));
  ASSERT_TRUE(no_ref->Project(zero.data(), x, &c));
  EXPECT_GT((a - b).norm(), 10.0);
  EXPECT_LT((a - b).norm(), 80.0);
  EXPECT_GT((a - c).norm(), 0.5);
  EXPECT_LT((a - c).norm(), 5.0);
  // Refraction shrinks with the height (pressure): less at 3000 m.
  Eigen::Vector3d xh;
  ASSERT_TRUE(m->ImageToGround(zero.data(), 12000.0, 17590.0, 3000.0, &xh));
  ASSERT_TRUE(m->Project(zero.data(), xh, &a));
  ASSERT_TRUE(no_ref->Project(zero.data(), xh, &b));
  EXPECT_LT((a - b).norm(), (a - c).norm() * 0.8);
}

TEST(PushbroomEphemerisModel, AnalyticDerivativesMatchJets) {
  auto m = Make(Synthetic());
  const std::vector<double> p = SomeParams();
  for (const Eigen::Vector3d& x : FootprintPoints(*m, p)) {
    TakingDerivatives a, j;
    ASSERT_TRUE(m->Evaluate(p.data(), x, Order::kSecond, &a));
    ASSERT_TRUE(m->EvaluateAutodiff(p.data(), x, Order::kSecond, &j));
    EXPECT_TRUE(MatrixNear(a.xp, j.xp, 0.0, 1e-8));
    // Row-wise relative 1e-9 (the Jet path differs only by rounding and the
    // chord step's O(Δτ²) residue).
    const Eigen::Vector2d row_scale_x = j.F_x.cwiseAbs().rowwise().maxCoeff();
    for (int k = 0; k < 2; ++k) {
      EXPECT_TRUE(MatrixNear(a.F_x.row(k), j.F_x.row(k), 0.0, 1e-9 * row_scale_x[k])) << k;
      // Columns of F_p differ in units; compare the change of a typical step.
      Eigen::VectorXd step(M::kNumParams);
      step << 1, 1, 1, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6;
      const Eigen::RowVectorXd ea = a.F_p.row(k).cwiseProduct(step.transpose());
      const Eigen::RowVectorXd ej = j.F_p.row(k).cwiseProduct(step.transpose());
      EXPECT_TRUE(MatrixNear(ea, ej, 0.0, 1e-9 * ej.cwiseAbs().maxCoeff())) << k;
      EXPECT_TRUE(MatrixNear(a.F_xx[k], j.F_xx[k], 0.0, 1e-12 * row_scale_x[k])) << k;
    }
    EXPECT_FALSE(a.has_ratio);
  }
}

// The scan time as the implicit variable τ (model.h): Evaluate reports τ*
// with τ_x and τ_xx (against central differences of the solved scan time
// and of τ_x); EvaluateAtTau at τ* is Evaluate; at a time one line later the
// line moves by one; Hessians at a given τ are refused.
TEST(PushbroomEphemerisModel, ReportsTheScanTimeAsItsImplicitVariable) {
  auto m = Make(Synthetic());
  const std::vector<double> p = SomeParams();
  for (const Eigen::Vector3d& x : FootprintPoints(*m, p)) {
    TakingDerivatives d, first, at;
    ASSERT_TRUE(m->Evaluate(p.data(), x, Order::kSecond, &d));
    ASSERT_TRUE(d.has_tau);
    double tau;
    ASSERT_EQ(m->SolveScanTime(p.data(), x, &tau), ScanTimeStatus::kOk);
    EXPECT_EQ(d.tau, tau);
    const auto tau_x_at = [&](const Eigen::Vector3d& y) {
      TakingDerivatives e;
      EXPECT_TRUE(m->Evaluate(p.data(), y, Order::kFirst, &e));
      return Eigen::RowVector3d(e.tau_x);
    };
    Eigen::RowVector3d tau_x_fd;
    Eigen::Matrix3d tau_xx_fd;
    const double h = 2.0;  // m
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d plus = x, minus = x;
      plus[a] += h;
      minus[a] -= h;
      double tp, tm;
      ASSERT_EQ(m->SolveScanTime(p.data(), plus, &tp), ScanTimeStatus::kOk);
      ASSERT_EQ(m->SolveScanTime(p.data(), minus, &tm), ScanTimeStatus::kOk);
      tau_x_fd[a] = (tp - tm) / (2.0 * h);
      tau_xx_fd.row(a) = (tau_x_at(plus) - tau_x_at(minus)) / (2.0 * h);
    }
    EXPECT_TRUE(MatrixNear(d.tau_x, tau_x_fd, 0.0, 1e-6 * d.tau_x.norm()));
    EXPECT_TRUE(MatrixNear(d.tau_xx, tau_xx_fd, 0.0, 1e-4 * d.tau_xx.norm() + 1e-18));
    ASSERT_TRUE(m->Evaluate(p.data(), x, Order::kFirst, &first));
    ASSERT_TRUE(m->EvaluateAtTau(p.data(), x, tau, Order::kFirst, &at));
    EXPECT_EQ(at.xp, first.xp);
    EXPECT_TRUE(MatrixNear(at.F_x, first.F_x, 0.0, 0.0));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(at.F_p), Eigen::MatrixXd(first.F_p), 0.0, 0.0));
    const double line_later = first.xp[0] + 1.0;
    ASSERT_TRUE(m->EvaluateAtTau(p.data(), x, m->TimeOfLine(line_later), Order::kFirst, &at));
    EXPECT_NEAR(at.xp[0], line_later, 1e-6);
    EXPECT_FALSE(m->EvaluateAtTau(p.data(), x, tau, Order::kSecond, &at));
    EXPECT_FALSE(m->EvaluateAtTau(p.data(), x, std::nan(""), Order::kFirst, &at));
  }
}

TEST(PushbroomEphemerisModel, DerivativesMatchCentralDifferences) {
  auto m = Make(Synthetic());
  const std::vector<double> p = SomeParams();
  testing::FiniteDifferenceSteps steps;
  steps.input = 0.5;  // m (F_x carries ~1e-12 relative noise: larger steps)
  steps.params.resize(M::kNumParams);
  steps.params << 0.05, 0.05, 0.05, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7;
  testing::FiniteDifferenceTolerances tol;
  tol.jacobian = 1e-6;
  tol.hessian = 1e-4;
  for (const Eigen::Vector3d& x : FootprintPoints(*m, p)) {
    testing::ExpectTakingModelMatchesCentralDifferences(*m, p, x, steps, tol);
  }
}

TEST(PushbroomEphemerisModel, ParametersActAsDocumented) {
  auto m = Make(Synthetic());
  const std::vector<double> zero(M::kNumParams, 0.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(m->ImageToGround(zero.data(), 5000.0, 20000.0, 100.0, &x));
  Eigen::Vector2d base, moved;
  ASSERT_TRUE(m->Project(zero.data(), x, &base));
  // Moving the sensor with the point leaves the image point (nearly: the
  // refraction/aberration terms depend on x alone a little).
  std::vector<double> p = zero;
  p[M::kDX] = 3.0;
  p[M::kDY] = -2.0;
  p[M::kDZ] = 1.0;
  ASSERT_TRUE(m->Project(p.data(), x + Eigen::Vector3d(3.0, -2.0, 1.0), &moved));
  EXPECT_LT((moved - base).norm(), 1e-3);
  // A roll of one IFOV (p/f) about the body x axis (the flight direction of
  // the synthetic attitude) moves the sample by about one pixel.
  const double ifov = 0.008 / 7949.165;
  p = zero;
  p[M::kRoll] = ifov;
  ASSERT_TRUE(m->Project(p.data(), x, &moved));
  EXPECT_NEAR(std::abs(moved[1] - base[1]), 1.0, 0.05);
  EXPECT_LT(std::abs(moved[0] - base[0]), 0.05);
  // A rate acts as the offset rate·(τ* − τ_ref).
  double tau;
  ASSERT_EQ(m->SolveScanTime(zero.data(), x, &tau), ScanTimeStatus::kOk);
  p = zero;
  p[M::kPitchRate] = 1e-6;
  Eigen::Vector2d by_rate, by_offset;
  ASSERT_TRUE(m->Project(p.data(), x, &by_rate));
  p = zero;
  p[M::kPitch] = 1e-6 * (tau - m->reference_time());
  ASSERT_TRUE(m->Project(p.data(), x, &by_offset));
  EXPECT_LT((by_rate - by_offset).norm(), 2e-3);
  EXPECT_GT((by_rate - base).norm(), 0.05);
}

TEST(PushbroomEphemerisModel, PointsThatDoNotProject) {
  auto m = Make(Synthetic());
  const std::vector<double> zero(M::kNumParams, 0.0);
  double tau;
  // The antipode of the scene is behind the sensor (or never on the line).
  const Eigen::Vector3d antipode = -Ecef(27.0, 81.0, 0.0);
  const ScanTimeStatus behind = m->SolveScanTime(zero.data(), antipode, &tau);
  EXPECT_NE(behind, ScanTimeStatus::kOk);
  Eigen::Vector2d ls;
  EXPECT_FALSE(m->Project(zero.data(), antipode, &ls));
  EXPECT_FALSE(m->InFront(zero.data(), antipode));
  // 2000 km along the track: no line within the ephemeris span sees it.
  EXPECT_EQ(m->SolveScanTime(zero.data(), Ecef(45.0, 75.0, 0.0), &tau), ScanTimeStatus::kNoRoot);
  std::vector<double> bad = zero;
  bad[M::kYaw] = std::nan("");
  EXPECT_EQ(m->SolveScanTime(bad.data(), Ecef(27.0, 81.0, 0.0), &tau), ScanTimeStatus::kBadParams);
  std::string error;
  EXPECT_FALSE(m->CheckParams(bad.data(), &error));
  EXPECT_NE(error.find("yaw"), std::string::npos) << error;
  bad = zero;
  bad[M::kRoll] = 0.5;
  EXPECT_FALSE(m->CheckParams(bad.data(), &error));
  EXPECT_TRUE(m->CheckParams(zero.data(), &error));
  // Image -> ground of a line outside the ephemeris span.
  Eigen::Vector3d x;
  EXPECT_FALSE(m->ImageToGround(zero.data(), 1e7, 100.0, 0.0, &x));
  // A start far from the root: Newton from the centre line still finds a
  // point near the first line (the bracketing fallback covers failures).
  ASSERT_TRUE(m->ImageToGround(zero.data(), -50000.0, 100.0, 0.0, &x));
  ASSERT_TRUE(m->Project(zero.data(), x, &ls));
  EXPECT_NEAR(ls[0], -50000.0, 1e-6);
}

TEST(PushbroomEphemerisModel, CreateRefusesUnusableData) {
  std::string error;
  SampledEphemeris e = Synthetic();
  e.velocities_m_s.pop_back();
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("velocities"), std::string::npos) << error;
  e = Synthetic();
  e.body_to_ecef.resize(3);
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("attitude"), std::string::npos) << error;
  e = Synthetic();
  e.line_times = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-1.0, 1.0)};
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("increase"), std::string::npos) << error;
  e = Synthetic();
  e.detector_pitch_mm = 0.0;
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("pitch"), std::string::npos) << error;
  e = Synthetic();
  e.position_start_s = 100.0;
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("overlap"), std::string::npos) << error;
  e = Synthetic();
  e.line_times = {Eigen::Vector2d(0.0, 20.0), Eigen::Vector2d(1.0, 20.1)};
  EXPECT_EQ(M::Create(e, &error), nullptr);
  EXPECT_NE(error.find("centre line"), std::string::npos) << error;
}

TEST(PushbroomEphemerisModel, LocalObjectFrame) {
  // x in the east-north-up frame of a tangent point (what the geocentric,
  // UTM and geodetic U deliver): the same image points, derivatives rotated.
  auto ecef = Make(Synthetic());
  auto local = Make(Synthetic());
  const double lat0 = 27.1 * M_PI / 180.0, lon0 = 80.9 * M_PI / 180.0, h0 = 50.0;
  local->SetObjectFrame(lat0, lon0, h0);
  ASSERT_TRUE(local->has_object_frame());
  const GeographicLib::LocalCartesian enu(27.1, 80.9, 50.0, GeographicLib::Geocentric::WGS84());
  const std::vector<double> p = SomeParams();
  for (const Eigen::Vector3d& X : FootprintPoints(*ecef, p)) {
    Eigen::Vector3d x;
    double lat, lon, h;
    GeographicLib::Geocentric::WGS84().Reverse(X[0], X[1], X[2], lat, lon, h);
    enu.Forward(lat, lon, h, x[0], x[1], x[2]);
    EXPECT_LT((local->FromEcef(X) - x).norm(), 1e-6);
    EXPECT_LT((local->ToEcef(x) - X).norm(), 1e-6);
    TakingDerivatives de, dl;
    ASSERT_TRUE(ecef->Evaluate(p.data(), X, Order::kSecond, &de));
    ASSERT_TRUE(local->Evaluate(p.data(), x, Order::kSecond, &dl));
    EXPECT_LT((de.xp - dl.xp).norm(), 1e-5);  // x is rounded to ~1e-9 m
    Eigen::Matrix3d R0 = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 3; ++k) R0.col(k) = local->ToEcef(Eigen::Vector3d::Unit(k)) - local->ToEcef(Eigen::Vector3d::Zero());
    EXPECT_LT((dl.F_x - de.F_x * R0).norm(), 1e-6 * de.F_x.norm());
    EXPECT_LT((dl.F_p - de.F_p).norm(), 1e-6 * de.F_p.norm());
    EXPECT_LT((dl.tau_x - de.tau_x * R0).norm(), 1e-6 * de.tau_x.norm());
    EXPECT_LT((dl.tau_xx - R0.transpose() * de.tau_xx * R0).norm(), 1e-6 * de.tau_xx.norm());
    Eigen::Vector3d back;
    ASSERT_TRUE(local->ImageToGround(p.data(), dl.xp[0], dl.xp[1], h, &back));
    EXPECT_LT((back - x).norm(), 1e-4);
  }
  // Central differences in the local frame.
  testing::FiniteDifferenceSteps steps;
  steps.input = 0.5;
  steps.params.resize(M::kNumParams);
  steps.params << 0.05, 0.05, 0.05, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7;
  testing::FiniteDifferenceTolerances tol;
  tol.hessian = 1e-4;
  const Eigen::Vector3d x = local->FromEcef(FootprintPoints(*ecef, p)[4]);
  testing::ExpectTakingModelMatchesCentralDifferences(*local, p, x, steps, tol);
  // The projection centre in the frame, and back.
  Eigen::Vector3d eye_local, eye_ecef;
  ParamJacobian<3> J;
  ASSERT_TRUE(local->ProjectionCentre(p.data(), &eye_local, &J));
  ASSERT_TRUE(ecef->ProjectionCentre(p.data(), &eye_ecef, nullptr));
  EXPECT_LT((local->ToEcef(eye_local) - eye_ecef).norm(), 1e-6);
  EXPECT_NEAR(eye_local[2], 6.2e5, 5e4);  // up: the orbit's height
  std::vector<double> q = p;
  ASSERT_TRUE(local->SetProjectionCentre(q.data(), eye_local + Eigen::Vector3d(0, 0, 10)));
  Eigen::Vector3d moved;
  ASSERT_TRUE(local->ProjectionCentre(q.data(), &moved, nullptr));
  EXPECT_LT((moved - eye_local - Eigen::Vector3d(0, 0, 10)).norm(), 1e-6);
  // ∂eye/∂ΔP = R0ᵀ.
  EXPECT_NEAR(J(2, M::kDX), std::cos(lat0) * std::cos(lon0), 1e-12);
}

TEST(PushbroomEphemerisModel, ParameterDescription) {
  auto m = Make(Synthetic());
  ASSERT_EQ(m->num_params(), 9);
  EXPECT_EQ(m->ParamIndex("dX"), M::kDX);
  EXPECT_EQ(m->ParamIndex("yaw"), M::kYaw);
  EXPECT_EQ(m->ParamIndex("roll_rate"), M::kRollRate);
  EXPECT_TRUE(m->params_info()[M::kRoll].adjustable);
  EXPECT_FALSE(m->params_info()[M::kYawRate].adjustable);
  EXPECT_EQ(m->params_info()[M::kDZ].unit, "m");
  EXPECT_EQ(m->params_info()[M::kPitchRate].unit, "rad/s");
  EXPECT_EQ(m->name(), "pushbroom-ephemeris");
}

}  // namespace
}  // namespace uniat::models
