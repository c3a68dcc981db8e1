// Precision from the normal equations (Schur complement on the points)
// against two independent references: the dense inverse of the full normal
// matrix JᵀJ, and ceres::Covariance. On a small pinhole block built here,
// and on the adjustment of a simulated frame block (adjustment_test has the
// σ's against the truth).

#include "adjust/precision.h"

#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

namespace uniat::adjust {
namespace {

// A pinhole residual: camera (angle-axis, translation: 6), intrinsics (f, 1,
// shared), point (3); r = (x_obs − f·(RX + t)_xy/(RX + t)_z)/σ.
struct Pinhole {
  template <typename T>
  bool operator()(const T* point, const T* camera, const T* f, T* r) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    for (int i = 0; i < 3; ++i) p[i] += camera[3 + i];
    r[0] = (T(x) - f[0] * p[0] / p[2]) / T(sigma);
    r[1] = (T(y) - f[0] * p[1] / p[2]) / T(sigma);
    return true;
  }
  double x, y, sigma;
};

// r = (p − p0)/σ on a whole block of size N.
template <int N>
struct Prior {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (p[i] - T(p0[i])) / T(sigma);
    return true;
  }
  double p0[N];
  double sigma;
};

// Cameras on a line looking down at points on a plane with relief, noisy
// observations, a datum by priors on every camera centre (a GNSS-like datum)
// and on the focal length.
struct PinholeBlock {
  std::vector<std::array<double, 6>> cameras;
  std::vector<Eigen::Vector3d> points;
  double f = 1000.0;
  ceres::Problem problem;

  PinholeBlock(int num_cameras, int num_points, bool priors, uint32_t seed) {
    std::mt19937 random(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (int j = 0; j < num_cameras; ++j) {
      // Looking down -z' from height 10 (the camera's z' is the world's -z).
      cameras.push_back({M_PI + 0.01 * noise(random), 0.01 * noise(random), 0.01 * noise(random),
                         -(j * 2.0), 0.0, 10.0});
    }
    for (int i = 0; i < num_points; ++i) {
      points.emplace_back(2.0 * (num_cameras - 1) * 0.5 * (1.0 + uniform(random)),
                          3.0 * uniform(random), 0.5 * uniform(random));
    }
    for (int i = 0; i < num_points; ++i) {
      for (int j = 0; j < num_cameras; ++j) {
        double p[3];
        ceres::AngleAxisRotatePoint(cameras[j].data(), points[i].data(), p);
        for (int a = 0; a < 3; ++a) p[a] += cameras[j][3 + a];
        const double x = f * p[0] / p[2], y = f * p[1] / p[2];
        if (p[2] <= 0.0 || std::abs(x) > 500.0 || std::abs(y) > 400.0) continue;
        auto* cost = new ceres::AutoDiffCostFunction<Pinhole, 2, 3, 6, 1>(
            new Pinhole{x + 0.5 * noise(random), y + 0.5 * noise(random), 0.5});
        problem.AddResidualBlock(cost, nullptr, points[i].data(), cameras[j].data(), &f);
      }
    }
    if (!priors) return;
    for (int j = 0; j < num_cameras; ++j) {
      Prior<6>* prior = new Prior<6>{{}, 0.05};
      std::copy(cameras[j].begin(), cameras[j].end(), prior->p0);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior<6>, 6, 6>(prior), nullptr,
                               cameras[j].data());
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior<1>, 1, 1>(new Prior<1>{{f}, 5.0}),
                             nullptr, &f);
  }

  std::vector<double*> PointBlocks() {
    std::vector<double*> out;
    for (Eigen::Vector3d& p : points) out.push_back(p.data());
    return out;
  }
  std::vector<double*> OtherBlocks() {
    std::vector<double*> out;
    for (auto& c : cameras) out.push_back(c.data());
    out.push_back(&f);
    return out;
  }
};

// (JᵀJ)⁻¹ over the parameter blocks in `order`, densely.
Eigen::MatrixXd DenseInverse(ceres::Problem* problem, const std::vector<double*>& order) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = order;
  ceres::CRSMatrix crs;
  problem->Evaluate(options, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  const Eigen::MatrixXd N = J.transpose() * J;
  return N.ldlt().solve(Eigen::MatrixXd::Identity(N.rows(), N.cols()));
}

::testing::AssertionResult RelativelyNear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                          double rel_tol) {
  // Relative to the diagonal's scale: σ² of the unknowns involved.
  for (int i = 0; i < a.rows(); ++i) {
    for (int j = 0; j < a.cols(); ++j) {
      const double scale = std::sqrt(std::abs(b(i, i) * b(j, j)));
      if (!(std::abs(a(i, j) - b(i, j)) <= rel_tol * scale)) {
        return ::testing::AssertionFailure()
               << "(" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j) << "\n"
               << a << "\nvs\n" << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(Precision, EqualsTheDenseInverseOfTheNormalMatrix) {
  PinholeBlock block(/*num_cameras=*/6, /*num_points=*/60, /*priors=*/true, /*seed=*/3);
  std::vector<double*> points = block.PointBlocks(), others = block.OtherBlocks();
  Precision precision;
  PrecisionOptions options;
  options.num_threads = 2;
  std::string error;
  ASSERT_TRUE(precision.Compute(block.problem, points, others, options, &error)) << error;

  std::vector<double*> order = points;
  order.insert(order.end(), others.begin(), others.end());
  const Eigen::MatrixXd Q = DenseInverse(&block.problem, order);
  const int n_p = 3 * static_cast<int>(points.size());
  ASSERT_EQ(Q.rows(), n_p + precision.num_other_unknowns());
  // Rounding only: both are normal-equation inverses of a well-posed block.
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_TRUE(RelativelyNear(precision.Sigma_pp(i), Q.block(3 * i, 3 * i, 3, 3), 1e-8))
        << "point " << i;
    for (size_t b = 0; b < others.size(); ++b) {
      const Eigen::MatrixXd ref = Q.block(3 * i, n_p + precision.offset(b), 3, precision.size(b));
      const double scale = std::sqrt(Q.block(3 * i, 3 * i, 3, 3).diagonal().maxCoeff() *
                                     Q.diagonal().segment(n_p + precision.offset(b), precision.size(b)).maxCoeff());
      EXPECT_LE((precision.Sigma_pc(i, b) - ref).cwiseAbs().maxCoeff(), 1e-8 * scale)
          << "point " << i << ", block " << b;
    }
  }
  const int n_c = precision.num_other_unknowns();
  Eigen::MatrixXd Sigma_cc(n_c, n_c);
  for (size_t a = 0; a < others.size(); ++a) {
    for (size_t b = 0; b < others.size(); ++b) {
      Sigma_cc.block(precision.offset(a), precision.offset(b), precision.size(a), precision.size(b)) =
          precision.Sigma_cc(a, b);
    }
  }
  EXPECT_TRUE(RelativelyNear(Sigma_cc, Q.bottomRightCorner(n_c, n_c), 1e-8));
}

TEST(Precision, EqualsCeresCovariance) {
  PinholeBlock block(/*num_cameras=*/5, /*num_points=*/40, /*priors=*/true, /*seed=*/4);
  std::vector<double*> points = block.PointBlocks(), others = block.OtherBlocks();
  Precision precision;
  std::string error;
  ASSERT_TRUE(precision.Compute(block.problem, points, others, PrecisionOptions{}, &error)) << error;

  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (double* p : points) pairs.push_back({p, p});
  for (double* c : others) pairs.push_back({c, c});
  ASSERT_TRUE(covariance.Compute(pairs, &block.problem));
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> C;
    covariance.GetCovarianceBlock(points[i], points[i], C.data());
    EXPECT_TRUE(RelativelyNear(precision.Sigma_pp(i), C, 1e-8)) << "point " << i;
  }
  for (size_t b = 0; b < others.size(); ++b) {
    const int m = precision.size(b);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(m, m);
    covariance.GetCovarianceBlock(others[b], others[b], C.data());
    EXPECT_TRUE(RelativelyNear(precision.Sigma_cc(b, b), C, 1e-8)) << "block " << b;
  }
}

// The whitened Jacobian J (rows in `residuals` order, columns in `order`).
Eigen::MatrixXd DenseJacobian(ceres::Problem* problem, const std::vector<double*>& order,
                              const std::vector<ceres::ResidualBlockId>& residuals) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = order;
  options.residual_blocks = residuals;
  ceres::CRSMatrix crs;
  problem->Evaluate(options, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  return J;
}

// R = I − J (JᵀJ)⁻¹ Jᵀ densely: every residual block's R_k, its diagonal
// (the redundancy numbers) to 1e-8, and Σ r_i = n − u.
TEST(Precision, RedundancyNumbersEqualTheDenseProjection) {
  PinholeBlock block(/*num_cameras=*/5, /*num_points=*/40, /*priors=*/true, /*seed=*/8);
  std::vector<double*> points = block.PointBlocks(), others = block.OtherBlocks();
  Precision precision;
  PrecisionOptions options;
  options.num_threads = 2;
  std::string error;
  ASSERT_TRUE(precision.Compute(block.problem, points, others, options, &error)) << error;
  ASSERT_TRUE(precision.ComputeRedundancy());

  std::vector<double*> order = points;
  order.insert(order.end(), others.begin(), others.end());
  std::vector<ceres::ResidualBlockId> ids;
  block.problem.GetResidualBlocks(&ids);
  const Eigen::MatrixXd J = DenseJacobian(&block.problem, order, ids);
  const Eigen::MatrixXd N = J.transpose() * J;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(J.rows(), J.rows()) -
                            J * N.ldlt().solve(J.transpose());
  int row = 0;
  double sum = 0.0;
  for (ceres::ResidualBlockId id : ids) {
    const int k = precision.residual_index(id);
    ASSERT_GE(k, 0);
    const Eigen::MatrixXd& Rk = precision.Redundancy(k);
    ASSERT_EQ(Rk.rows(), block.problem.GetCostFunctionForResidualBlock(id)->num_residuals());
    for (int a = 0; a < Rk.rows(); ++a) {
      EXPECT_NEAR(Rk(a, a), R(row + a, row + a), 1e-8 * std::max(1e-3, R(row + a, row + a)))
          << "residual block " << k;
      for (int b = 0; b < Rk.cols(); ++b) EXPECT_NEAR(Rk(a, b), R(row + a, row + b), 1e-8);
      sum += Rk(a, a);
    }
    row += static_cast<int>(Rk.rows());
  }
  EXPECT_EQ(row, J.rows());
  EXPECT_NEAR(sum, static_cast<double>(J.rows() - J.cols()), 1e-7);
}

// A free block (no priors) with minimal constraints: camera `a` fixed, and
// the x translation (along the strip: the scale) of camera `b`.
Precision MinimalConstraintPrecision(uint32_t seed, int a, int b) {
  PinholeBlock block(/*num_cameras=*/5, /*num_points=*/40, /*priors=*/false, seed);
  block.problem.SetParameterBlockConstant(block.cameras[a].data());
  block.problem.SetManifold(block.cameras[b].data(), new ceres::SubsetManifold(6, {3}));
  std::vector<double*> others;
  for (size_t j = 0; j < block.cameras.size(); ++j) {
    if (static_cast<int>(j) != a) others.push_back(block.cameras[j].data());
  }
  others.push_back(&block.f);
  Precision precision;
  std::string error;
  EXPECT_TRUE(precision.Compute(block.problem, block.PointBlocks(), others, PrecisionOptions{}, &error))
      << error;
  return precision;
}

// Inner constraints: the S-transform of two different minimal-constraint
// results is one covariance (to rounding), and its trace over the datum
// points is below that of either.
TEST(Precision, InnerConstraintsAreTheSameFromAnyMinimalConstraintsAndOfLeastTrace) {
  for (const std::vector<int>& datum : {std::vector<int>{}, std::vector<int>{0, 3, 5, 8, 13, 21, 34}}) {
    Precision a = MinimalConstraintPrecision(9, 0, 4);
    Precision b = MinimalConstraintPrecision(9, 2, 1);
    const int n = 40;
    std::vector<int> d = datum;
    if (d.empty()) {
      for (int i = 0; i < n; ++i) d.push_back(i);
    }
    double trace_a = 0.0, trace_b = 0.0, trace_inner = 0.0;
    for (int i : d) {
      trace_a += a.Sigma_pp(i).trace();
      trace_b += b.Sigma_pp(i).trace();
    }
    std::string error;
    ASSERT_TRUE(a.TransformToInnerConstraints(d, true, &error)) << error;
    ASSERT_TRUE(b.TransformToInnerConstraints(d, true, &error)) << error;
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(RelativelyNear(a.Sigma_pp(i), b.Sigma_pp(i), 1e-8)) << "point " << i;
    }
    for (int i : d) trace_inner += a.Sigma_pp(i).trace();
    EXPECT_LT(trace_inner, trace_a);
    EXPECT_LT(trace_inner, trace_b);
    // A small S-transform away from it (any other datum) raises the trace:
    // the inner datum is the minimum.
    Precision c = MinimalConstraintPrecision(9, 0, 4);
    std::vector<int> other(d.begin(), d.begin() + std::min<size_t>(d.size(), 5));
    ASSERT_TRUE(c.TransformToInnerConstraints(other, true, &error)) << error;
    double trace_other = 0.0;
    for (int i : d) trace_other += c.Sigma_pp(i).trace();
    EXPECT_LT(trace_inner, trace_other);
  }
}

TEST(Precision, DatumPointsOnALineCannotFixTheDatum) {
  Precision a = MinimalConstraintPrecision(10, 0, 4);
  std::string error;
  EXPECT_FALSE(a.TransformToInnerConstraints({3, 7}, true, &error));
  EXPECT_NE(error.find("cannot fix the datum"), std::string::npos) << error;
  EXPECT_FALSE(a.TransformToInnerConstraints({}, true, &error));
}

// Without priors the block has a 7-parameter similarity freedom: the first
// zero pivot of S is named, and nothing else is returned.
TEST(Precision, NamesTheFirstUndeterminedUnknownOfAFreeBlock) {
  PinholeBlock block(/*num_cameras=*/4, /*num_points=*/30, /*priors=*/false, /*seed=*/5);
  Precision precision;
  std::string error;
  EXPECT_FALSE(precision.Compute(block.problem, block.PointBlocks(), block.OtherBlocks(),
                                 PrecisionOptions{}, &error));
  EXPECT_NE(error.find("not determined"), std::string::npos) << error;
  EXPECT_GE(precision.undetermined().block, 0);
  EXPECT_GE(precision.undetermined().index, 0);
  EXPECT_EQ(precision.undetermined().point, -1);
}

// A point on one ray (one observation, no other residual) is named.
TEST(Precision, NamesAPointOnOneRay) {
  PinholeBlock block(/*num_cameras=*/4, /*num_points=*/30, /*priors=*/true, /*seed=*/6);
  Eigen::Vector3d lonely(3.0, 0.5, 0.1);
  block.problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<Pinhole, 2, 3, 6, 1>(new Pinhole{10.0, 20.0, 0.5}), nullptr,
      lonely.data(), block.cameras[1].data(), &block.f);
  std::vector<double*> points = block.PointBlocks();
  points.push_back(lonely.data());
  Precision precision;
  std::string error;
  EXPECT_FALSE(precision.Compute(block.problem, points, block.OtherBlocks(), PrecisionOptions{}, &error));
  EXPECT_EQ(precision.undetermined().point, static_cast<int>(points.size()) - 1) << error;
}

TEST(Precision, RefusesALayoutItCannotHandle) {
  PinholeBlock block(/*num_cameras=*/3, /*num_points=*/10, /*priors=*/true, /*seed=*/7);
  Precision precision;
  std::string error;
  std::vector<double*> others = block.OtherBlocks();
  others.pop_back();  // the focal length, free, in no list
  EXPECT_FALSE(precision.Compute(block.problem, block.PointBlocks(), others, PrecisionOptions{}, &error));
  EXPECT_NE(error.find("outside the lists"), std::string::npos) << error;
  PrecisionOptions bad;
  bad.rank_tolerance = 2.0;
  EXPECT_FALSE(precision.Compute(block.problem, block.PointBlocks(), block.OtherBlocks(), bad, &error));
}

}  // namespace
}  // namespace uniat::adjust
