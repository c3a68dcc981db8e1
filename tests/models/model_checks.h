// Shared checks every model runs through (../shared/STYLE.md "every model
// runs through the same shared checks"): a model's derivatives (analytic or
// generated) against central differences of its own value path.
//
// Central differences are an independent but loose reference: their error is
// truncation O(h²·f''') plus cancellation O(ε·|f|/h), so with the steps the
// callers choose they agree to ~1e-7..1e-6 relative at best. Jets (tight) pin
// analytic derivatives elsewhere; these checks catch derivatives that do not
// belong to the value path (an analytic slip, a wrong seed or column). A
// wrong kernel, value and derivatives consistently wrong, is what the
// reference vectors catch.
//
// Hessians are checked against central differences of the model's own
// Jacobian (verified by the first check), which is more accurate than second
// differences of the value.

#ifndef UNIAT_TESTS_MODELS_MODEL_CHECKS_H_
#define UNIAT_TESTS_MODELS_MODEL_CHECKS_H_

#include <array>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "models/model.h"
#include "test_util.h"

namespace uniat::testing {

struct FiniteDifferenceSteps {
  double input = 1e-3;      // step in each input coordinate (input units)
  Eigen::VectorXd params;   // step per parameter (its units)
  double eye = 1e-3;        // step in the viewpoint (m), eye-dependent U only
};

struct FiniteDifferenceTolerances {
  double jacobian = 1e-6;  // row-wise relative, first derivatives
  double hessian = 1e-5;   // per-output relative, second derivatives
};

// The cancellation noise of central differences of f with step h, per row:
// ~ε·|f_k|/h (1e-13 = ~500 ε of margin), where f is the value (for a
// Jacobian) or the Jacobian (for a Hessian). It is the floor for entries whose
// exact value is zero or tiny, where no relative tolerance can hold.
template <class M>
Eigen::VectorXd NoiseFloor(const Eigen::MatrixBase<M>& f, double h) {
  return 1e-13 * f.cwiseAbs().rowwise().maxCoeff() / h;
}

// Parameter Jacobians: parameters differ in units and size by orders (m,
// rad, px⁻⁶), so each column is compared as the change its step makes,
// J(:, q)·h_q (the callers pick steps of similar effect), row-wise, with a
// rounding floor of the differenced value, ~ε·|f_k| per row.
inline ::testing::AssertionResult ParamJacobianNear(const Eigen::MatrixXd& actual,
                                                    const Eigen::MatrixXd& central_difference,
                                                    const Eigen::VectorXd& h,
                                                    const Eigen::VectorXd& value_scale,
                                                    double rel_tol) {
  return MatrixNearRows(actual * h.asDiagonal(), central_difference * h.asDiagonal(), rel_tol,
                        1e-13 * value_scale);
}

// ---------------------------------------------------------------------------
// U: U_X, U_XX, U_p, U_eye.
inline void ExpectTransformMatchesCentralDifferences(const models::ObjectTransform& U,
                                                     const std::vector<double>& params,
                                                     const Eigen::Vector3d& eye,
                                                     const Eigen::Vector3d& Xbar,
                                                     const FiniteDifferenceSteps& h,
                                                     const FiniteDifferenceTolerances& tol) {
  models::TransformDerivatives d;
  ASSERT_TRUE(U.Evaluate(params.data(), eye.data(), Xbar, models::Order::kSecond, &d));
  Eigen::Vector3d x_value;
  ASSERT_TRUE(U.Apply(params.data(), eye.data(), Xbar, &x_value));
  EXPECT_TRUE(VectorNear(d.x, x_value, 0.0, 0.0)) << "Evaluate and Apply disagree";

  auto value_of_X = [&](const Eigen::VectorXd& X) {
    Eigen::Vector3d x;
    EXPECT_TRUE(U.Apply(params.data(), eye.data(), Eigen::Vector3d(X), &x));
    return Eigen::VectorXd(x);
  };
  const Eigen::VectorXd hX = Eigen::VectorXd::Constant(3, h.input);
  EXPECT_TRUE(MatrixNearRows(d.U_X, CentralDifference(value_of_X, Xbar, hX), tol.jacobian,
                             NoiseFloor(d.x, h.input)))
      << "U_X vs central differences";

  auto jacobian_of_X = [&](const Eigen::VectorXd& X) {
    models::TransformDerivatives dd;
    EXPECT_TRUE(U.Evaluate(params.data(), eye.data(), Eigen::Vector3d(X), models::Order::kFirst,
                           &dd));
    // Row m of U_X, stacked: entry 3m + i = ∂x_m/∂X̄_i.
    Eigen::VectorXd v(9);
    for (int m = 0; m < 3; ++m) {
      for (int i = 0; i < 3; ++i) v[3 * m + i] = dd.U_X(m, i);
    }
    return v;
  };
  const Eigen::MatrixXd dJ = CentralDifference(jacobian_of_X, Xbar, hX);
  std::array<Eigen::Matrix3d, 3> H_fd;
  for (int m = 0; m < 3; ++m) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) H_fd[m](i, j) = dJ(3 * m + i, j);
    }
  }
  EXPECT_TRUE(HessianNearRows(d.U_XX, H_fd, tol.hessian, NoiseFloor(d.U_X, h.input)))
      << "U_XX vs central differences";

  const int np = U.num_params();
  ASSERT_EQ(d.U_p.cols(), np);
  if (np > 0) {
    ASSERT_EQ(h.params.size(), np);
    auto value_of_p = [&](const Eigen::VectorXd& p) {
      std::vector<double> pv(p.data(), p.data() + p.size());
      Eigen::Vector3d x;
      EXPECT_TRUE(U.Apply(pv.data(), eye.data(), Xbar, &x));
      return Eigen::VectorXd(x);
    };
    const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(params.data(), np);
    EXPECT_TRUE(ParamJacobianNear(Eigen::MatrixXd(d.U_p),
                                  CentralDifference(value_of_p, p0, h.params), h.params,
                                  d.x.cwiseAbs(), tol.jacobian))
        << "U_p vs central differences";
  }
  if (U.uses_eye()) {
    auto value_of_eye = [&](const Eigen::VectorXd& e) {
      Eigen::Vector3d x;
      EXPECT_TRUE(U.Apply(params.data(), e.data(), Xbar, &x));
      return Eigen::VectorXd(x);
    };
    const Eigen::VectorXd he = Eigen::VectorXd::Constant(3, h.eye);
    EXPECT_TRUE(MatrixNearRows(d.U_eye, CentralDifference(value_of_eye, eye, he), tol.jacobian,
                               NoiseFloor(d.x, h.eye)))
        << "U_eye vs central differences";
  } else {
    EXPECT_TRUE(d.U_eye.isZero(0.0)) << "U_eye of a transform that does not use the eye";
  }
}

// ---------------------------------------------------------------------------
// F: F_x, F_xx, F_p; with a ratio also ξ_x and the definition of R_F.
inline void ExpectTakingModelMatchesCentralDifferences(const models::TakingModel& F,
                                                       const std::vector<double>& params,
                                                       const Eigen::Vector3d& x,
                                                       const FiniteDifferenceSteps& h,
                                                       const FiniteDifferenceTolerances& tol) {
  models::TakingDerivatives d;
  ASSERT_TRUE(F.Evaluate(params.data(), x, models::Order::kSecond, &d));
  Eigen::Vector2d xp_value;
  ASSERT_TRUE(F.Project(params.data(), x, &xp_value));
  EXPECT_TRUE(VectorNear(d.xp, xp_value, 1e-15, 0.0)) << "Evaluate and Project disagree";

  auto value_of_x = [&](const Eigen::VectorXd& xv) {
    Eigen::Vector2d xp;
    EXPECT_TRUE(F.Project(params.data(), Eigen::Vector3d(xv), &xp));
    return Eigen::VectorXd(xp);
  };
  const Eigen::VectorXd hx = Eigen::VectorXd::Constant(3, h.input);
  EXPECT_TRUE(MatrixNearRows(d.F_x, CentralDifference(value_of_x, x, hx), tol.jacobian,
                             NoiseFloor(d.xp, h.input)))
      << "F_x vs central differences";

  auto jacobian_of_x = [&](const Eigen::VectorXd& xv) {
    models::TakingDerivatives dd;
    EXPECT_TRUE(F.Evaluate(params.data(), Eigen::Vector3d(xv), models::Order::kFirst, &dd));
    Eigen::VectorXd v(6);
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 3; ++i) v[3 * k + i] = dd.F_x(k, i);
    }
    return v;
  };
  const Eigen::MatrixXd dJ = CentralDifference(jacobian_of_x, x, hx);
  std::array<Eigen::Matrix3d, 2> H_fd;
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) H_fd[k](i, j) = dJ(3 * k + i, j);
    }
  }
  EXPECT_TRUE(HessianNearRows(d.F_xx, H_fd, tol.hessian, NoiseFloor(d.F_x, h.input)))
      << "F_xx vs central differences";

  const int np = F.num_params();
  ASSERT_EQ(d.F_p.cols(), np);
  ASSERT_EQ(h.params.size(), np);
  auto value_of_p = [&](const Eigen::VectorXd& p) {
    Eigen::Vector2d xp;
    EXPECT_TRUE(F.Project(p.data(), x, &xp));
    return Eigen::VectorXd(xp);
  };
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(params.data(), np);
  EXPECT_TRUE(ParamJacobianNear(Eigen::MatrixXd(d.F_p),
                                CentralDifference(value_of_p, p0, h.params), h.params,
                                d.xp.cwiseAbs(), tol.jacobian))
      << "F_p vs central differences";

  if (d.has_ratio) {
    // ξ_x against differences of ξ itself, and R_F as model.h defines it.
    auto xi_of_x = [&](const Eigen::VectorXd& xv) {
      models::TakingDerivatives dd;
      EXPECT_TRUE(F.Evaluate(params.data(), Eigen::Vector3d(xv), models::Order::kSecond, &dd));
      return Eigen::VectorXd::Constant(1, dd.xi);
    };
    EXPECT_TRUE(MatrixNearRows(d.xi_x, CentralDifference(xi_of_x, x, hx), tol.jacobian,
                               NoiseFloor(Eigen::Matrix<double, 1, 1>(d.xi), h.input)))
        << "xi_x vs central differences";
    for (int k = 0; k < 2; ++k) {
      const Eigen::Matrix3d sym = d.F_x.row(k).transpose() * d.xi_x;
      const Eigen::Matrix3d R_F = d.F_xx[k] + (sym + sym.transpose()) / d.xi;
      // R_F is a sum of terms of F_xx's size that may cancel (frame: to zero),
      // so compare on F_xx's scale; the terms themselves are accurate to
      // rounding, hence the tight 1e-12.
      const double scale = d.F_xx[k].cwiseAbs().maxCoeff();
      EXPECT_TRUE(MatrixNear(d.R_F[k], R_F, 0.0, 1e-12 * scale)) << "R_F[" << k << "]";
    }
  }
}

// ---------------------------------------------------------------------------
// G: G_xp, G_xpxp, G_p.
inline void ExpectCorrectionMatchesCentralDifferences(const models::ImageCorrection& G,
                                                      const std::vector<double>& params,
                                                      const Eigen::Vector2d& xp,
                                                      const FiniteDifferenceSteps& h,
                                                      const FiniteDifferenceTolerances& tol) {
  models::CorrectionDerivatives d;
  ASSERT_TRUE(G.Evaluate(params.data(), xp, models::Order::kSecond, &d));
  Eigen::Vector2d value;
  ASSERT_TRUE(G.Apply(params.data(), xp, &value));
  EXPECT_TRUE(VectorNear(d.xpk, value, 0.0, 0.0)) << "Evaluate and Apply disagree";

  auto value_of_xp = [&](const Eigen::VectorXd& v) {
    Eigen::Vector2d out;
    EXPECT_TRUE(G.Apply(params.data(), Eigen::Vector2d(v), &out));
    return Eigen::VectorXd(out);
  };
  const Eigen::VectorXd hx = Eigen::VectorXd::Constant(2, h.input);
  EXPECT_TRUE(MatrixNearRows(d.G_xp, CentralDifference(value_of_xp, xp, hx), tol.jacobian,
                             NoiseFloor(d.xpk, h.input)))
      << "G_xp vs central differences";

  auto jacobian_of_xp = [&](const Eigen::VectorXd& v) {
    models::CorrectionDerivatives dd;
    EXPECT_TRUE(G.Evaluate(params.data(), Eigen::Vector2d(v), models::Order::kFirst, &dd));
    Eigen::VectorXd out(4);
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 2; ++i) out[2 * k + i] = dd.G_xp(k, i);
    }
    return out;
  };
  const Eigen::MatrixXd dJ = CentralDifference(jacobian_of_xp, xp, hx);
  std::array<Eigen::Matrix2d, 2> H_fd;
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) H_fd[k](i, j) = dJ(2 * k + i, j);
    }
  }
  EXPECT_TRUE(HessianNearRows(d.G_xpxp, H_fd, tol.hessian, NoiseFloor(d.G_xp, h.input)))
      << "G_xpxp vs central differences";

  const int np = G.num_params();
  ASSERT_EQ(d.G_p.cols(), np);
  ASSERT_EQ(h.params.size(), np);
  auto value_of_p = [&](const Eigen::VectorXd& p) {
    Eigen::Vector2d out;
    EXPECT_TRUE(G.Apply(p.data(), xp, &out));
    return Eigen::VectorXd(out);
  };
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(params.data(), np);
  EXPECT_TRUE(ParamJacobianNear(Eigen::MatrixXd(d.G_p),
                                CentralDifference(value_of_p, p0, h.params), h.params,
                                d.xpk.cwiseAbs(), tol.jacobian))
      << "G_p vs central differences";
}

}  // namespace uniat::testing

#endif  // UNIAT_TESTS_MODELS_MODEL_CHECKS_H_
