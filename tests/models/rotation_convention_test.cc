// The rotation conventions (rotation_convention.h) against independent
// references: the Chinese textbooks' closed-form φ-ω-κ matrix (a1 … c3),
// Eigen's axis-angle products for κ-φ-ω, DESIGN.md's ω-φ-κ; and round trips.

#include "models/rotation_convention.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "models/rotation.h"

namespace uniat::models {
namespace {

using Matrix = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Matrix FromAngles(RotationConvention c, double a1, double a2, double a3) {
  Matrix R;
  const double a[3] = {a1, a2, a3};
  RotationFromAngles(c, a, R.data());
  return R;
}

TEST(RotationConvention, Names) {
  for (const char* name : {"omega-phi-kappa", "phi-omega-kappa", "kappa-phi-omega"}) {
    RotationConvention c;
    ASSERT_TRUE(ParseRotationConvention(name, &c)) << name;
    EXPECT_EQ(ToString(c), name);
  }
  RotationConvention c;
  EXPECT_FALSE(ParseRotationConvention("opk", &c));
  EXPECT_EQ(AngleNames(RotationConvention::kKappaPhiOmega),
            (std::array<std::string, 3>{"kappa", "phi", "omega"}));
}

TEST(RotationConvention, PhiOmegaKappaIsTheTextbooksMatrix) {
  // a1 = cosφcosκ − sinφsinωsinκ, a2 = −cosφsinκ − sinφsinωcosκ, a3 = −sinφcosω,
  // b1 = cosωsinκ, b2 = cosωcosκ, b3 = −sinω,
  // c1 = sinφcosκ + cosφsinωsinκ, c2 = −sinφsinκ + cosφsinωcosκ, c3 = cosφcosω.
  const double p = 0.3, w = -0.2, k = 2.5;
  Matrix T;
  T << std::cos(p) * std::cos(k) - std::sin(p) * std::sin(w) * std::sin(k),
      -std::cos(p) * std::sin(k) - std::sin(p) * std::sin(w) * std::cos(k),
      -std::sin(p) * std::cos(w),  //
      std::cos(w) * std::sin(k), std::cos(w) * std::cos(k), -std::sin(w),  //
      std::sin(p) * std::cos(k) + std::cos(p) * std::sin(w) * std::sin(k),
      -std::sin(p) * std::sin(k) + std::cos(p) * std::sin(w) * std::cos(k), std::cos(p) * std::cos(w);
  EXPECT_LT((FromAngles(RotationConvention::kPhiOmegaKappa, p, w, k) - T).cwiseAbs().maxCoeff(),
            1e-15);
}

TEST(RotationConvention, KappaPhiOmegaAndOmegaPhiKappaAreTheirProducts) {
  using Eigen::AngleAxisd;
  const double w = 0.4, p = -0.7, k = -2.0;
  const Matrix kpo = (AngleAxisd(k, Eigen::Vector3d::UnitZ()) *
                      AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                      AngleAxisd(w, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  EXPECT_LT((FromAngles(RotationConvention::kKappaPhiOmega, k, p, w) - kpo).cwiseAbs().maxCoeff(),
            1e-15);
  const Matrix opk = (AngleAxisd(w, Eigen::Vector3d::UnitX()) *
                      AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                      AngleAxisd(k, Eigen::Vector3d::UnitZ()))
                         .toRotationMatrix();
  EXPECT_LT((FromAngles(RotationConvention::kOmegaPhiKappa, w, p, k) - opk).cwiseAbs().maxCoeff(),
            1e-15);
}

// Any rotation in every convention: its angles rebuild it, and the
// quaternion route agrees.
TEST(RotationConvention, RoundTripsThroughEveryConvention) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.1, 3.1), m(-1.5, 1.5);
  for (int n = 0; n < 200; ++n) {
    const Matrix R = FromAngles(RotationConvention::kOmegaPhiKappa, u(rng), m(rng), u(rng));
    for (RotationConvention c : {RotationConvention::kOmegaPhiKappa,
                                 RotationConvention::kPhiOmegaKappa,
                                 RotationConvention::kKappaPhiOmega}) {
      double a[3];
      AnglesFromRotation(c, R.data(), a);
      EXPECT_LE(std::abs(a[1]), M_PI / 2 + 1e-15);
      EXPECT_LT((FromAngles(c, a[0], a[1], a[2]) - R).cwiseAbs().maxCoeff(), 1e-13) << ToString(c);
      double q[4], b[3];
      QuaternionFromAngles(c, a, q);
      AnglesFromQuaternion(c, q, b);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::remainder(b[i] - a[i], 2 * M_PI), 0.0, 1e-12);
    }
  }
}

}  // namespace
}  // namespace uniat::models
