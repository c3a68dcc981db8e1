// The generated derivatives (generated_model.h) against closed forms of small
// kernels chosen so that every derivative is known exactly: the machinery
// itself (seeding, nested Jets, eye and parameter columns, R_F), independent
// of any photogrammetric model.

#include "models/generated_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::MatrixNear;
using testing::VectorNear;

// A parameter description (fields beyond name and unit at their defaults).
ParamInfo Param(const char* name, const char* unit) {
  ParamInfo p;
  p.name = name;
  p.unit = unit;
  return p;
}

// Each closed form below is evaluated in double, as are the Jets: they agree
// to a few ulps, hence 1e-15 relative (row-wise) throughout.
constexpr double kTight = 1e-15;

// x0 = p0·X0² + X1·e0,  x1 = p1·sin X2 + X0·X1,  x2 = X0·X1·X2 + p0·e2.
struct TestTransformKernel {
  static constexpr const char* kName = "test-transform";
  static constexpr const char* kDescription = "closed-form test transform";
  static constexpr int kNumParams = 2;
  static constexpr bool kUsesEye = true;
  static constexpr bool kIsAffine = false;
  static std::vector<ParamInfo> Params() { return {Param("p0", "1"), Param("p1", "m")}; }
  template <typename T>
  static bool Apply(const T* p, const T* e, const T* X, T* x) {
    using std::sin;
    if (X[0] < Constant<T>(-1e3)) return false;  // an undefined region
    x[0] = p[0] * X[0] * X[0] + X[1] * e[0];
    x[1] = p[1] * sin(X[2]) + X[0] * X[1];
    x[2] = X[0] * X[1] * X[2] + p[0] * e[2];
    return true;
  }
};

// x = (X1 + p0, 2·X0 − X2, p1·X2): affine, no eye.
struct TestAffineKernel {
  static constexpr const char* kName = "test-affine";
  static constexpr const char* kDescription = "closed-form affine transform";
  static constexpr int kNumParams = 2;
  static constexpr bool kUsesEye = false;
  static constexpr bool kIsAffine = true;
  static std::vector<ParamInfo> Params() { return {Param("p0", "m"), Param("p1", "1")}; }
  template <typename T>
  static bool Apply(const T* p, const T* /*e*/, const T* X, T* x) {
    x[0] = X[1] + p[0];
    x[1] = Constant<T>(2.0) * X[0] - X[2];
    x[2] = p[1] * X[2];
    return true;
  }
};

// A ratio F: x'0 = p2 + p0·x0·x1/ξ, x'1 = p2 + x2²/ξ, ξ = x2 − p1;
// projection centre (p0, p1, p2).
struct TestRatioKernel {
  static constexpr const char* kName = "test-ratio";
  static constexpr const char* kDescription = "closed-form ratio taking model";
  static constexpr int kNumParams = 3;
  static constexpr bool kHasRatio = true;
  static std::vector<ParamInfo> Params() {
    return {Param("p0", "1"), Param("p1", "m"), Param("p2", "iu")};
  }
  template <typename T>
  static bool Denominator(const T* p, const T* x, T* xi) {
    *xi = x[2] - p[1];
    return true;
  }
  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    T xi;
    Denominator(p, x, &xi);
    if (xi == Constant<T>(0.0)) return false;
    xp[0] = p[2] + p[0] * x[0] * x[1] / xi;
    xp[1] = p[2] + x[2] * x[2] / xi;
    return true;
  }
  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    for (int i = 0; i < 3; ++i) eye[i] = p[i];
    return true;
  }
};

// A polynomial F without a denominator: x'0 = p0·x0 + x1², x'1 = x0·x2.
struct TestPolynomialKernel {
  static constexpr const char* kName = "test-polynomial";
  static constexpr const char* kDescription = "closed-form polynomial taking model";
  static constexpr int kNumParams = 1;
  static constexpr bool kHasRatio = false;
  static std::vector<ParamInfo> Params() { return {Param("p0", "iu/m")}; }
  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    xp[0] = p[0] * x[0] + x[1] * x[1];
    xp[1] = x[0] * x[2];
    return true;
  }
  template <typename T>
  static bool ProjectionCentre(const T* /*p*/, T* /*eye*/) {
    return false;  // no viewpoint
  }
};

// G: x'_k0 = p0 + x'0·x'1, x'_k1 = p1·x'1³.
struct TestCorrectionKernel {
  static constexpr const char* kName = "test-correction";
  static constexpr const char* kDescription = "closed-form correction";
  static constexpr int kNumParams = 2;
  static std::vector<ParamInfo> Params() { return {Param("p0", "iu"), Param("p1", "iu^-2")}; }
  template <typename T>
  static bool Apply(const T* p, const T* xp, T* xpk) {
    xpk[0] = p[0] + xp[0] * xp[1];
    xpk[1] = p[1] * xp[1] * xp[1] * xp[1];
    return true;
  }
};

TEST(GeneratedTransform, DescribesItsKernel) {
  const GeneratedTransform<TestTransformKernel> U;
  EXPECT_EQ(U.name(), "test-transform");
  EXPECT_EQ(U.description(), "closed-form test transform");
  EXPECT_EQ(U.num_params(), 2);
  EXPECT_EQ(U.params_info()[1].name, "p1");
  EXPECT_TRUE(U.uses_eye());
  EXPECT_FALSE(U.is_affine());
  EXPECT_TRUE(GeneratedTransform<TestAffineKernel>().is_affine());
  EXPECT_FALSE(GeneratedTransform<TestAffineKernel>().uses_eye());
}

TEST(GeneratedTransform, DerivativesMatchClosedForm) {
  const GeneratedTransform<TestTransformKernel> U;
  const double p[2] = {0.75, -2.5};
  const double e[3] = {3.0, -7.0, 11.0};
  const Eigen::Vector3d X(1.5, -0.5, 0.4);
  TransformDerivatives d;
  ASSERT_TRUE(U.Evaluate(p, e, X, Order::kSecond, &d));
  const double s = std::sin(X[2]), c = std::cos(X[2]);
  EXPECT_TRUE(VectorNear(d.x,
                         Eigen::Vector3d(p[0] * X[0] * X[0] + X[1] * e[0], p[1] * s + X[0] * X[1],
                                         X[0] * X[1] * X[2] + p[0] * e[2]),
                         kTight));
  Eigen::Matrix3d U_X;
  U_X << 2 * p[0] * X[0], e[0], 0,  //
      X[1], X[0], p[1] * c,         //
      X[1] * X[2], X[0] * X[2], X[0] * X[1];
  EXPECT_TRUE(MatrixNear(d.U_X, U_X, kTight));
  std::array<Eigen::Matrix3d, 3> H;
  H[0] << 2 * p[0], 0, 0, 0, 0, 0, 0, 0, 0;
  H[1] << 0, 1, 0, 1, 0, 0, 0, 0, -p[1] * s;
  H[2] << 0, X[2], X[1], X[2], 0, X[0], X[1], X[0], 0;
  EXPECT_TRUE(HessianNear(d.U_XX, H, kTight));
  Eigen::Matrix<double, 3, 2> U_p;
  U_p << X[0] * X[0], 0, 0, s, e[2], 0;
  ASSERT_EQ(d.U_p.cols(), 2);
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.U_p), U_p, kTight));
  Eigen::Matrix3d U_eye;
  U_eye << X[1], 0, 0, 0, 0, 0, 0, 0, p[0];
  EXPECT_TRUE(MatrixNear(d.U_eye, U_eye, kTight));

  // kFirst gives the same first derivatives; kValue the same value.
  TransformDerivatives d1, d0;
  ASSERT_TRUE(U.Evaluate(p, e, X, Order::kFirst, &d1));
  EXPECT_EQ(d1.U_X, d.U_X);
  EXPECT_EQ(Eigen::MatrixXd(d1.U_p), Eigen::MatrixXd(d.U_p));
  ASSERT_TRUE(U.Evaluate(p, e, X, Order::kValue, &d0));
  EXPECT_EQ(d0.x, d.x);
  Eigen::Vector3d x;
  ASSERT_TRUE(U.Apply(p, e, X, &x));
  EXPECT_EQ(x, d.x);
}

TEST(GeneratedTransform, FailureAtEveryOrder) {
  const GeneratedTransform<TestTransformKernel> U;
  const double p[2] = {0.75, -2.5};
  const double e[3] = {3.0, -7.0, 11.0};
  const Eigen::Vector3d X(-2e3, 0.0, 0.0);
  TransformDerivatives d;
  Eigen::Vector3d x;
  EXPECT_FALSE(U.Apply(p, e, X, &x));
  for (Order o : {Order::kValue, Order::kFirst, Order::kSecond}) {
    EXPECT_FALSE(U.Evaluate(p, e, X, o, &d));
  }
}

TEST(GeneratedTransform, AffineKernelHasZeroHessianAndNoEye) {
  const GeneratedTransform<TestAffineKernel> U;
  const double p[2] = {5.0, 3.0};
  const double e[3] = {1.0, 2.0, 3.0};
  TransformDerivatives d;
  for (auto& h : d.U_XX) h.setConstant(9.0);  // must be overwritten
  d.U_eye.setConstant(9.0);
  // With and without a viewpoint: it is not used.
  for (const double* eye : {static_cast<const double*>(e), static_cast<const double*>(nullptr)}) {
    ASSERT_TRUE(U.Evaluate(p, eye, Eigen::Vector3d(1, 2, 4), Order::kSecond, &d));
    EXPECT_EQ(d.x, Eigen::Vector3d(7, -2, 12));
    Eigen::Matrix3d U_X;
    U_X << 0, 1, 0, 2, 0, -1, 0, 0, 3;
    EXPECT_EQ(d.U_X, U_X);
    for (const auto& h : d.U_XX) EXPECT_TRUE(h.isZero(0.0));
    EXPECT_TRUE(d.U_eye.isZero(0.0));
    Eigen::Matrix<double, 3, 2> U_p;
    U_p << 1, 0, 0, 0, 0, 4;
    EXPECT_EQ(Eigen::MatrixXd(d.U_p), Eigen::MatrixXd(U_p));
  }
}

TEST(GeneratedTakingModel, RatioDerivativesMatchClosedForm) {
  const GeneratedTakingModel<TestRatioKernel> F;
  EXPECT_EQ(F.name(), "test-ratio");
  EXPECT_EQ(F.num_params(), 3);
  const double p[3] = {1.25, 40.0, -0.5};
  const Eigen::Vector3d x(3.0, -2.0, 15.0);
  TakingDerivatives d;
  ASSERT_TRUE(F.Evaluate(p, x, Order::kSecond, &d));
  const double xi = x[2] - p[1];  // −25
  const double N0 = p[0] * x[0] * x[1], N1 = x[2] * x[2];
  EXPECT_TRUE(VectorNear(d.xp, Eigen::Vector2d(p[2] + N0 / xi, p[2] + N1 / xi), kTight));
  Eigen::Matrix<double, 2, 3> F_x;
  F_x << p[0] * x[1] / xi, p[0] * x[0] / xi, -N0 / (xi * xi),  //
      0, 0, 2 * x[2] / xi - N1 / (xi * xi);
  EXPECT_TRUE(MatrixNear(d.F_x, F_x, kTight));
  std::array<Eigen::Matrix3d, 2> F_xx;
  const double a = p[0] / xi, b0 = -p[0] * x[1] / (xi * xi), b1 = -p[0] * x[0] / (xi * xi);
  F_xx[0] << 0, a, b0, a, 0, b1, b0, b1, 2 * N0 / (xi * xi * xi);
  F_xx[1].setZero();
  F_xx[1](2, 2) = 2 / xi - 4 * x[2] / (xi * xi) + 2 * N1 / (xi * xi * xi);
  EXPECT_TRUE(HessianNear(d.F_xx, F_xx, kTight));
  Eigen::Matrix<double, 2, 3> F_p;
  F_p << x[0] * x[1] / xi, N0 / (xi * xi), 1,  //
      0, N1 / (xi * xi), 1;
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.F_p), F_p, kTight));
  EXPECT_TRUE(d.has_ratio);
  EXPECT_EQ(d.xi, xi);
  EXPECT_EQ(d.xi_x, Eigen::RowVector3d(0, 0, 1));
  EXPECT_TRUE(d.xi_xx.isZero(0.0));
  // With N quadratic and ξ linear, R_F = F_xx + (F_xᵀξ_x + ξ_xᵀF_x)/ξ = N_xx/ξ.
  std::array<Eigen::Matrix3d, 2> R_F;
  R_F[0] << 0, p[0] / xi, 0, p[0] / xi, 0, 0, 0, 0, 0;
  R_F[1] = Eigen::Vector3d(0, 0, 2 / xi).asDiagonal();
  // R_F is a difference of F_xx-sized terms: rounding on F_xx's scale.
  EXPECT_TRUE(HessianNear(d.R_F, R_F, 0.0, 1e-15));

  Eigen::Vector3d eye;
  ParamJacobian<3> eye_p;
  ASSERT_TRUE(F.ProjectionCentre(p, &eye, &eye_p));
  EXPECT_EQ(eye, Eigen::Vector3d(p[0], p[1], p[2]));
  EXPECT_EQ(Eigen::MatrixXd(eye_p), Eigen::MatrixXd(Eigen::Matrix3d::Identity()));
  ASSERT_TRUE(F.ProjectionCentre(p, &eye, nullptr));
}

TEST(GeneratedTakingModel, FailsWhereTheDenominatorVanishes) {
  const GeneratedTakingModel<TestRatioKernel> F;
  const double p[3] = {1.25, 40.0, -0.5};
  Eigen::Vector2d xp;
  TakingDerivatives d;
  EXPECT_FALSE(F.Project(p, Eigen::Vector3d(1, 2, 40), &xp));
  for (Order o : {Order::kValue, Order::kFirst, Order::kSecond}) {
    EXPECT_FALSE(F.Evaluate(p, Eigen::Vector3d(1, 2, 40), o, &d));
  }
}

TEST(GeneratedTakingModel, PolynomialHasNoRatioAndRFIsTheHessian) {
  const GeneratedTakingModel<TestPolynomialKernel> F;
  const double p[1] = {2.5};
  const Eigen::Vector3d x(3.0, -2.0, 5.0);
  TakingDerivatives d;
  d.xi = 7.0;  // must be reset
  ASSERT_TRUE(F.Evaluate(p, x, Order::kSecond, &d));
  EXPECT_EQ(d.xp, Eigen::Vector2d(2.5 * 3 + 4, 15));
  Eigen::Matrix<double, 2, 3> F_x;
  F_x << 2.5, -4, 0, 5, 0, 3;
  EXPECT_EQ(d.F_x, F_x);
  std::array<Eigen::Matrix3d, 2> F_xx;
  F_xx[0] << 0, 0, 0, 0, 2, 0, 0, 0, 0;
  F_xx[1] << 0, 0, 1, 0, 0, 0, 1, 0, 0;
  EXPECT_TRUE(HessianNear(d.F_xx, F_xx, 0.0, 0.0));
  EXPECT_FALSE(d.has_ratio);
  EXPECT_EQ(d.xi, 1.0);
  EXPECT_TRUE(d.xi_x.isZero(0.0));
  EXPECT_TRUE(HessianNear(d.R_F, F_xx, 0.0, 0.0));
  EXPECT_EQ(Eigen::MatrixXd(d.F_p), Eigen::MatrixXd(Eigen::Vector2d(3, 0)));
  Eigen::Vector3d eye;
  EXPECT_FALSE(F.ProjectionCentre(p, &eye, nullptr));
}

TEST(GeneratedCorrection, DerivativesMatchClosedForm) {
  const GeneratedCorrection<TestCorrectionKernel> G;
  EXPECT_EQ(G.name(), "test-correction");
  const double p[2] = {0.5, -3e-4};
  const Eigen::Vector2d xp(12.0, -7.0);
  CorrectionDerivatives d;
  ASSERT_TRUE(G.Evaluate(p, xp, Order::kSecond, &d));
  EXPECT_TRUE(VectorNear(d.xpk, Eigen::Vector2d(0.5 - 84.0, p[1] * -343.0), kTight));
  Eigen::Matrix2d G_xp;
  G_xp << xp[1], xp[0], 0, 3 * p[1] * xp[1] * xp[1];
  EXPECT_TRUE(MatrixNear(d.G_xp, G_xp, kTight));
  std::array<Eigen::Matrix2d, 2> H;
  H[0] << 0, 1, 1, 0;
  H[1] << 0, 0, 0, 6 * p[1] * xp[1];
  EXPECT_TRUE(HessianNear(d.G_xpxp, H, kTight));
  Eigen::Matrix2d G_p;
  G_p << 1, 0, 0, xp[1] * xp[1] * xp[1];
  EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.G_p), G_p, kTight));
}

}  // namespace
}  // namespace uniat::models
