// Rotation conventions (rotation.h, ../shared/DESIGN.md "Rotation").

#include "models/rotation.h"

#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "test_util.h"

namespace uniat::models {
namespace {

using testing::MatrixNear;
using Matrix3r = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

constexpr double kPi = 3.14159265358979323846;

Matrix3r FromOpk(double omega, double phi, double kappa) {
  Matrix3r R;
  RotationFromOmegaPhiKappa(omega, phi, kappa, R.data());
  return R;
}

Matrix3r FromQuaternion(const Eigen::Vector4d& q) {
  Matrix3r R;
  RotationFromQuaternion(q.data(), R.data());
  return R;
}

// The DESIGN.md product R_ω · R_φ · R_κ, written out independently.
Eigen::Matrix3d TextbookOpk(double omega, double phi, double kappa) {
  Eigen::Matrix3d Ro, Rp, Rk;
  Ro << 1, 0, 0, 0, std::cos(omega), -std::sin(omega), 0, std::sin(omega), std::cos(omega);
  Rp << std::cos(phi), 0, std::sin(phi), 0, 1, 0, -std::sin(phi), 0, std::cos(phi);
  Rk << std::cos(kappa), -std::sin(kappa), 0, std::sin(kappa), std::cos(kappa), 0, 0, 0, 1;
  return Ro * Rp * Rk;
}

// The rotation by `angle` about unit `axis` (Rodrigues), independent of the
// code under test.
Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double angle) {
  Eigen::Matrix3d K;
  K << 0, -axis[2], axis[1], axis[2], 0, -axis[0], -axis[1], axis[0], 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1 - std::cos(angle)) * K * K;
}

// Rotations of every kind: random, and near 180° about each axis so that
// every branch of Shepperd's method (trace, r11, r22, r33 largest) is taken.
std::vector<Eigen::Matrix3d> TestRotations(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Matrix3d> out;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    out.push_back(AxisAngle(axis, kPi * u(rng)));
  }
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
        Eigen::Vector3d(1, 1, 0).normalized(), Eigen::Vector3d(0, 1, -1).normalized(),
        Eigen::Vector3d(1, -1, 1).normalized()}) {
    for (double angle : {kPi, kPi - 1e-6, -kPi + 0.3, 2.5}) out.push_back(AxisAngle(axis, angle));
  }
  return out;
}

TEST(Rotation, OmegaPhiKappaIsTheDesignProduct) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int n = 0; n < 100; ++n) {
    const double omega = u(rng), phi = 0.5 * u(rng), kappa = u(rng);
    // Two evaluations of the same products of sines and cosines: rounding only.
    EXPECT_TRUE(MatrixNear(FromOpk(omega, phi, kappa), TextbookOpk(omega, phi, kappa), 0.0, 1e-15));
  }
}

TEST(Rotation, OmegaPhiKappaIsOrthonormal) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int n = 0; n < 100; ++n) {
    const Matrix3r R = FromOpk(u(rng), u(rng), u(rng));
    // Products of |entries| <= 1: a few ulps.
    EXPECT_TRUE(MatrixNear(R * R.transpose(), Eigen::Matrix3d::Identity(), 0.0, 1e-15));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  }
}

TEST(Rotation, OmegaPhiKappaSense) {
  // A small ω turns the image's y' axis (0, 1, 0) towards +Z (R_ω as in DESIGN.md).
  const Matrix3r R = FromOpk(0.1, 0.0, 0.0);
  EXPECT_NEAR(R(2, 1), std::sin(0.1), 1e-16);
  EXPECT_NEAR(R(1, 2), -std::sin(0.1), 1e-16);
  // φ: the image x' axis towards −Z; κ: x' towards +Y.
  EXPECT_NEAR(FromOpk(0.0, 0.1, 0.0)(2, 0), -std::sin(0.1), 1e-16);
  EXPECT_NEAR(FromOpk(0.0, 0.0, 0.1)(1, 0), std::sin(0.1), 1e-16);
}

TEST(Rotation, QuaternionIsTheStandardRotation) {
  // q = (cos θ/2, sin θ/2 · axis) is the rotation by θ about axis.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double angle = kPi * u(rng);
    const Eigen::Vector4d q(std::cos(angle / 2), std::sin(angle / 2) * axis[0],
                            std::sin(angle / 2) * axis[1], std::sin(angle / 2) * axis[2]);
    EXPECT_TRUE(MatrixNear(FromQuaternion(q), AxisAngle(axis, angle), 0.0, 1e-15));
  }
}

TEST(Rotation, QuaternionOfAnyNormGivesTheSameRotation) {
  // R(q) divides by |q|²: scaling q leaves R unchanged (the manifold's premise).
  const Eigen::Vector4d q = Eigen::Vector4d(0.3, -0.5, 0.2, 0.7).normalized();
  for (double s : {1e-3, 0.5, 2.0, 1e3, -1.0}) {
    // Rounding of the division: a few ulps.
    EXPECT_TRUE(MatrixNear(FromQuaternion(s * q), FromQuaternion(q), 0.0, 4e-16)) << "scale " << s;
  }
}

TEST(Rotation, QuaternionFromRotationRoundTrip) {
  for (const Eigen::Matrix3d& R0 : TestRotations(14)) {
    const Matrix3r R = R0;
    Eigen::Vector4d q;
    QuaternionFromRotation(R.data(), q.data());
    // Shepperd's method keeps the largest component well conditioned: the
    // round trip is good to a few ulps for every rotation, 180° included.
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_GE(q[0], 0.0);
    EXPECT_TRUE(MatrixNear(FromQuaternion(q), R, 0.0, 1e-15)) << "R =\n" << R;
  }
}

TEST(Rotation, QuaternionRoundTripReturnsTheSameQuaternion) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    Eigen::Vector4d q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    Matrix3r R = FromQuaternion(q);
    Eigen::Vector4d back;
    QuaternionFromRotation(R.data(), back.data());
    // q and −q are the same rotation; the code returns the one with qw >= 0.
    const Eigen::Vector4d expected = q[0] >= 0 ? q : Eigen::Vector4d(-q);
    EXPECT_TRUE(MatrixNear(back, expected, 0.0, 1e-15)) << "q = " << q.transpose();
  }
}

TEST(Rotation, QuaternionFromOmegaPhiKappaMatchesTheMatrix) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int n = 0; n < 100; ++n) {
    const double omega = u(rng), phi = 0.5 * u(rng), kappa = u(rng);
    Eigen::Vector4d q;
    QuaternionFromOmegaPhiKappa(omega, phi, kappa, q.data());
    EXPECT_TRUE(MatrixNear(FromQuaternion(q), FromOpk(omega, phi, kappa), 0.0, 1e-15));
  }
}

TEST(Rotation, OmegaPhiKappaRoundTripGeneral) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 500; ++n) {
    // Away from gimbal lock (|φ| <= 89°) the angles themselves come back.
    const double omega = kPi * u(rng), phi = 89.0 / 180.0 * kPi * u(rng), kappa = kPi * u(rng);
    double o, p, k;
    const Matrix3r R = FromOpk(omega, phi, kappa);
    OmegaPhiKappaFromRotation(R.data(), &o, &p, &k);
    // Condition ~1/cos φ <= 57 at 89°: 1e-13 rad is rounding.
    EXPECT_NEAR(o, omega, 1e-13);
    EXPECT_NEAR(p, phi, 1e-13);
    EXPECT_NEAR(k, kappa, 1e-13);
  }
}

TEST(Rotation, OmegaPhiKappaRebuildsAnyRotation) {
  // Every rotation, 180° ones included (TestRotations), has ω φ κ that
  // rebuild it to rounding; φ ∈ [−π/2, π/2].
  for (const Eigen::Matrix3d& R0 : TestRotations(18)) {
    const Matrix3r R = R0;
    double o, p, k;
    OmegaPhiKappaFromRotation(R.data(), &o, &p, &k);
    EXPECT_LE(std::abs(p), kPi / 2);
    EXPECT_TRUE(MatrixNear(FromOpk(o, p, k), R, 0.0, 1e-14)) << "R =\n" << R;
  }
}

TEST(Rotation, OmegaPhiKappaFromQuaternion) {
  const double omega = 0.2, phi = -0.4, kappa = 2.9;
  Eigen::Vector4d q;
  QuaternionFromOmegaPhiKappa(omega, phi, kappa, q.data());
  double o, p, k;
  OmegaPhiKappaFromQuaternion(q.data(), &o, &p, &k);
  EXPECT_NEAR(o, omega, 1e-14);  // well conditioned here: rounding
  EXPECT_NEAR(p, phi, 1e-14);
  EXPECT_NEAR(k, kappa, 1e-14);
  // Any norm: the conversion goes through R(q).
  const Eigen::Vector4d q3 = 3.0 * q;
  OmegaPhiKappaFromQuaternion(q3.data(), &o, &p, &k);
  EXPECT_NEAR(o, omega, 1e-14);
  EXPECT_NEAR(p, phi, 1e-14);
  EXPECT_NEAR(k, kappa, 1e-14);
}

TEST(Rotation, OmegaPhiKappaRoundTripNearGimbalLock) {
  // Close range: φ at and near ±90°. Only ω ± κ is defined at the lock, so
  // the check is on the rotation, which must come back to rounding: the
  // angles of a double rotation matrix determine it to ~1e-16, and the
  // vectors have cases within 0.006° of ±90°. (φ = asin(r13) loses half the
  // digits here: up to 1e-8 at δ ≈ 1e-8.)
  for (double sign : {1.0, -1.0}) {
    for (double delta : {1e-2, 1e-4, 1e-6, 1e-7, 1e-8, 3e-8, 1e-9, 1e-10, 1e-12, 1e-15, 0.0}) {
      for (double omega : {-2.5, 0.27, 1.3}) {
        for (double kappa : {-1.1, 0.0, 2.9}) {
          const double phi = sign * (kPi / 2 - delta);
          const Matrix3r R = FromOpk(omega, phi, kappa);
          double o, p, k;
          OmegaPhiKappaFromRotation(R.data(), &o, &p, &k);
          ASSERT_TRUE(std::isfinite(o) && std::isfinite(p) && std::isfinite(k));
          EXPECT_LE(std::abs(p), kPi / 2);
          // 1e-14: ~50 ulps of entries <= 1, rounding (at δ = 1e-15 the lock
          // branch drops ~cos φ = 1e-15 from R).
          EXPECT_TRUE(MatrixNear(FromOpk(o, p, k), R, 0.0, 1e-14))
              << "phi = " << sign << "(pi/2 - " << delta << "), omega " << omega << ", kappa "
              << kappa << " -> " << o << " " << p << " " << k;
        }
      }
    }
  }
}

TEST(Rotation, GimbalLockPutsTheRotationIntoOmega) {
  // Exactly at φ = ±90° the header promises κ = 0 and ω carrying ω ± κ.
  for (double sign : {1.0, -1.0}) {
    const Matrix3r R = FromOpk(0.4, sign * kPi / 2, 0.3);
    double o, p, k;
    OmegaPhiKappaFromRotation(R.data(), &o, &p, &k);
    EXPECT_EQ(k, 0.0);
    EXPECT_NEAR(p, sign * kPi / 2, 1e-15);
    EXPECT_NEAR(o, sign > 0 ? 0.7 : 0.1, 1e-15);  // ω + κ at +90°, ω − κ at −90°
  }
}

}  // namespace
}  // namespace uniat::models
