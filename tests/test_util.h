// Header-only helpers shared by the uniat tests.
//
// - MatrixNear / VectorNear / HessianNear: comparisons with the row-wise rule
//   of ../shared/vectors/README.md,
//     |a − b| <= rel_tol · max(|b| over that row of the block) + abs_tol,
//   returned as ::testing::AssertionResult (GoogleTest 1.12 has no gmock here).
// - LoadVectors and Json* converters: the reference vector files in tests/data
//   (copies of ../shared/vectors, unmodified).
// - Frame parameters: the vector files give the frame's rotation as ω φ κ
//   (rad), the frame model takes a quaternion (qw qx qy qz); FrameParamsFromOpk
//   converts, and FrameParamsJacobianOpk gives ∂(model params)/∂(file params)
//   by Jets through the templated QuaternionFromOmegaPhiKappa, so that
//   F_(ω φ κ) = F_q · ∂q/∂(ω, φ, κ) by the chain rule.

#ifndef UNIAT_TESTS_TEST_UTIL_H_
#define UNIAT_TESTS_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/rotation.h"

namespace uniat::testing {

using Json = nlohmann::json;

// ---------------------------------------------------------------------------
// Comparisons.

// Row-wise: entry (i, j) passes if |a − b| <= rel_tol · max_j |b(i, j)| + abs_tol[i].
// A row of exact zeros in `expected` therefore demands |a| <= abs_tol[i].
template <class A, class B>
::testing::AssertionResult MatrixNearRows(const Eigen::MatrixBase<A>& actual,
                                          const Eigen::MatrixBase<B>& expected, double rel_tol,
                                          const Eigen::VectorXd& abs_tol) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols() ||
      abs_tol.size() != expected.rows()) {
    return ::testing::AssertionFailure()
           << "size " << actual.rows() << "x" << actual.cols() << " vs expected "
           << expected.rows() << "x" << expected.cols() << " (" << abs_tol.size()
           << " row floors)";
  }
  for (Eigen::Index i = 0; i < expected.rows(); ++i) {
    const double scale = expected.row(i).cwiseAbs().maxCoeff();
    const double tol = rel_tol * scale + abs_tol[i];
    for (Eigen::Index j = 0; j < expected.cols(); ++j) {
      const double a = actual(i, j), b = expected(i, j);
      if (!(std::abs(a - b) <= tol)) {
        std::ostringstream s;
        s.precision(17);
        s << "entry (" << i << ", " << j << "): " << a << " vs expected " << b << ", |diff| "
          << std::abs(a - b) << " > tol " << tol << " (rel " << rel_tol << " x row max " << scale
          << " + abs " << abs_tol[i] << ")\nactual:\n"
          << actual << "\nexpected:\n"
          << expected;
        return ::testing::AssertionFailure() << s.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The same with one absolute floor for every row.
template <class A, class B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& actual,
                                      const Eigen::MatrixBase<B>& expected, double rel_tol,
                                      double abs_tol = 0.0) {
  return MatrixNearRows(actual, expected, rel_tol,
                        Eigen::VectorXd::Constant(expected.rows(), abs_tol));
}

// Column-wise: entry (i, j) passes if |a − b| <= rel_tol · max_i |b(i, j)| + abs_tol.
// For parameter Jacobians, in addition to the row-wise rule: parameters of
// different units and sizes (m, rad, px⁻⁶) give columns that differ by
// orders of magnitude, and a row-wise tolerance set by the largest column
// cannot see an error in a small one (the eye tie in the X0 Y0 Z0 columns of
// frame ∘ curvature-refraction, Brown's k1 beside k3).
template <class A, class B>
::testing::AssertionResult ColumnsNear(const Eigen::MatrixBase<A>& actual,
                                       const Eigen::MatrixBase<B>& expected, double rel_tol,
                                       double abs_tol = 0.0) {
  return MatrixNear(actual.transpose(), expected.transpose(), rel_tol, abs_tol);
}

// Element-wise: |a_i − b_i| <= rel_tol · |b_i| + abs_tol (values, whose
// components may differ in magnitude by orders: z vs UTM northing).
template <class A, class B>
::testing::AssertionResult VectorNear(const Eigen::MatrixBase<A>& actual,
                                      const Eigen::MatrixBase<B>& expected, double rel_tol,
                                      double abs_tol = 0.0) {
  if (actual.size() != expected.size()) {
    return ::testing::AssertionFailure()
           << "size " << actual.size() << " vs expected " << expected.size();
  }
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    const double a = actual(i), b = expected(i);
    const double tol = rel_tol * std::abs(b) + abs_tol;
    if (!(std::abs(a - b) <= tol)) {
      std::ostringstream s;
      s.precision(17);
      s << "component " << i << ": " << a << " vs expected " << b << ", |diff| "
        << std::abs(a - b) << " > tol " << tol << "\nactual:   " << actual.transpose()
        << "\nexpected: " << expected.transpose();
      return ::testing::AssertionFailure() << s.str();
    }
  }
  return ::testing::AssertionSuccess();
}

// Hessians, one matrix per output: output k's block is its whole matrix, so
// entry (i, j) passes if |a − b| <= rel_tol · max |H_k| + abs_tol[k].
template <class HA, class HB>
::testing::AssertionResult HessianNearRows(const HA& actual, const HB& expected, double rel_tol,
                                           const Eigen::VectorXd& abs_tol) {
  if (actual.size() != expected.size() ||
      abs_tol.size() != static_cast<Eigen::Index>(expected.size())) {
    return ::testing::AssertionFailure()
           << actual.size() << " outputs vs expected " << expected.size();
  }
  for (size_t k = 0; k < expected.size(); ++k) {
    const auto& a = actual[k];
    const auto& b = expected[k];
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      return ::testing::AssertionFailure() << "output " << k << ": size mismatch";
    }
    const double tol = rel_tol * b.cwiseAbs().maxCoeff() + abs_tol[k];
    for (Eigen::Index i = 0; i < b.rows(); ++i) {
      for (Eigen::Index j = 0; j < b.cols(); ++j) {
        if (!(std::abs(a(i, j) - b(i, j)) <= tol)) {
          std::ostringstream s;
          s.precision(17);
          s << "output " << k << " entry (" << i << ", " << j << "): " << a(i, j)
            << " vs expected " << b(i, j) << ", |diff| " << std::abs(a(i, j) - b(i, j))
            << " > tol " << tol << "\nactual:\n"
            << a << "\nexpected:\n"
            << b;
          return ::testing::AssertionFailure() << s.str();
        }
      }
    }
  }
  return ::testing::AssertionSuccess();
}

template <class HA, class HB>
::testing::AssertionResult HessianNear(const HA& actual, const HB& expected, double rel_tol,
                                       double abs_tol = 0.0) {
  return HessianNearRows(actual, expected, rel_tol,
                         Eigen::VectorXd::Constant(expected.size(), abs_tol));
}

// ---------------------------------------------------------------------------
// Reference vector files.

inline std::string DataPath(const std::string& file) {
  return std::string(UNIAT_TEST_DATA_DIR) + "/" + file;
}

// The parsed file; fails the calling test (and returns null) if unreadable.
inline Json LoadVectors(const std::string& file) {
  std::ifstream in(DataPath(file));
  if (!in) {
    ADD_FAILURE() << "cannot open " << DataPath(file);
    return Json();
  }
  return Json::parse(in);
}

inline Eigen::VectorXd JsonVector(const Json& j) {
  Eigen::VectorXd v(j.size());
  for (size_t i = 0; i < j.size(); ++i) v[i] = j[i].get<double>();
  return v;
}

inline Eigen::MatrixXd JsonMatrix(const Json& j) {
  const size_t rows = j.size(), cols = rows > 0 ? j[0].size() : 0;
  Eigen::MatrixXd m(rows, cols);
  for (size_t i = 0; i < rows; ++i) {
    for (size_t c = 0; c < cols; ++c) m(i, c) = j[i][c].get<double>();
  }
  return m;
}

// hessian[output][i][j] -> one matrix per output.
inline std::vector<Eigen::MatrixXd> JsonHessian(const Json& j) {
  std::vector<Eigen::MatrixXd> h;
  for (const Json& m : j) h.push_back(JsonMatrix(m));
  return h;
}

// A case's named parameters in the file's param_order.
inline std::vector<double> JsonParams(const Json& file, const Json& c) {
  std::vector<double> p;
  for (const Json& name : file["param_order"]) p.push_back(c["params"][name.get<std::string>()]);
  return p;
}

// ---------------------------------------------------------------------------
// Frame parameters: file order X0 Y0 Z0 ω φ κ c xH yH (9, rad) -> model order
// X0 Y0 Z0 qw qx qy qz c xp_H yp_H (10).

inline std::vector<double> FrameParamsFromOpk(const std::vector<double>& opk_params) {
  double q[4];
  models::QuaternionFromOmegaPhiKappa(opk_params[3], opk_params[4], opk_params[5], q);
  return {opk_params[0], opk_params[1], opk_params[2], q[0], q[1], q[2], q[3],
          opk_params[6], opk_params[7], opk_params[8]};
}

// ∂(qw, qx, qy, qz)/∂(ω, φ, κ), by Jets through the templated conversion.
inline Eigen::Matrix<double, 4, 3> QuaternionJacobianOpk(double omega, double phi, double kappa) {
  using Jet3 = ceres::Jet<double, 3>;
  Jet3 q[4];
  models::QuaternionFromOmegaPhiKappa(Jet3(omega, 0), Jet3(phi, 1), Jet3(kappa, 2), q);
  Eigen::Matrix<double, 4, 3> J;
  for (int i = 0; i < 4; ++i) J.row(i) = q[i].v.transpose();
  return J;
}

// T = ∂(model params, 10)/∂(file params, 9), so that J_file = J_model · T.
inline Eigen::Matrix<double, 10, 9> FrameParamsJacobianOpk(const std::vector<double>& opk_params) {
  Eigen::Matrix<double, 10, 9> T = Eigen::Matrix<double, 10, 9>::Zero();
  for (int i = 0; i < 3; ++i) T(i, i) = 1.0;                 // X0 Y0 Z0
  T.block<4, 3>(3, 3) = QuaternionJacobianOpk(opk_params[3], opk_params[4], opk_params[5]);
  for (int i = 0; i < 3; ++i) T(7 + i, 6 + i) = 1.0;         // c xH yH
  return T;
}

// Textbook collinearity (DESIGN.md "Frame collinearity") of a cartesian point
// x (m) for file-order parameters X0 Y0 Z0 ω φ κ c xH yH, from r_ij = R(ω φ κ)
// directly: independent of the quaternion path of the frame model.
inline Eigen::Vector2d Collinearity(const std::vector<double>& opk, const Eigen::Vector3d& x) {
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r;
  models::RotationFromOmegaPhiKappa(opk[3], opk[4], opk[5], r.data());
  const Eigen::Vector3d D = x - Eigen::Vector3d(opk[0], opk[1], opk[2]);
  const double den = r(0, 2) * D[0] + r(1, 2) * D[1] + r(2, 2) * D[2];
  const double num_x = r(0, 0) * D[0] + r(1, 0) * D[1] + r(2, 0) * D[2];
  const double num_y = r(0, 1) * D[0] + r(1, 1) * D[1] + r(2, 1) * D[2];
  return Eigen::Vector2d(opk[7] - opk[6] * num_x / den, opk[8] - opk[6] * num_y / den);
}

// ---------------------------------------------------------------------------
// Central differences (the loose, independent derivative check).

// ∂f/∂x (m × n) by central differences with per-coordinate steps h.
template <class F>
Eigen::MatrixXd CentralDifference(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& h) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h[i];
    xm[i] -= h[i];
    J.col(i) = (f(xp) - f(xm)) / (xp[i] - xm[i]);  // the steps actually taken
  }
  return J;
}

}  // namespace uniat::testing

#endif  // UNIAT_TESTS_TEST_UTIL_H_
