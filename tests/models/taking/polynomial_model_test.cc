// 3-D polynomial F (polynomial_model.h): the term table, the closed form
// against an independent evaluation, against the Jet reference (tight) and
// central differences (loose) for orders 1, 2, 3; an exact fit that recovers
// a known polynomial by Gauss-Newton through the model's parameter Jacobian;
// the registry names, parameter counts, defaults, and the failure paths.

#include "models/taking/polynomial_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "models/model_checks.h"
#include "models/registry.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::MatrixNear;
using testing::VectorNear;
using P = PolynomialModel;

// A 10 km × 10 km × 1 km scene in UTM-like coordinates; the image ~6000 px.
std::vector<double> SceneParams(const PolynomialModel& F, unsigned seed) {
  std::vector<double> p = F.DefaultParams();
  p[P::kXOff] = 500000.0;
  p[P::kYOff] = 5400000.0;
  p[P::kZOff] = 300.0;
  p[P::kXScale] = 5000.0;
  p[P::kYScale] = 5000.0;
  p[P::kZScale] = 500.0;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> small(-20.0, 20.0);
  for (int t = 0; t < F.num_terms(); ++t) {
    p[F.a_index(t)] = small(rng);
    p[F.b_index(t)] = small(rng);
  }
  // x' mostly along X, y' along −Y (a pixel frame), both ~3000 px from the centre.
  p[F.a_index(0)] = 3000.0;
  p[F.a_index(1)] = 2990.0;
  p[F.b_index(0)] = 3000.0;
  p[F.b_index(2)] = -3010.0;
  return p;
}

std::vector<Eigen::Vector3d> ScenePoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-5500.0, 5500.0), z(-200.0, 900.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    out.emplace_back(500000.0 + xy(rng), 5400000.0 + xy(rng), z(rng));
  }
  return out;
}

// The polynomial written out independently of the model's loops.
Eigen::Vector2d Reference(const PolynomialModel& F, const std::vector<double>& p,
                          const Eigen::Vector3d& x) {
  const double u = (x[0] - p[0]) / p[3], v = (x[1] - p[1]) / p[4], w = (x[2] - p[2]) / p[5];
  const double all[20] = {1,         u,         v,         w,         u * u,
                          u * v,     u * w,     v * v,     v * w,     w * w,
                          u * u * u, u * u * v, u * u * w, u * v * v, u * v * w,
                          u * w * w, v * v * v, v * v * w, v * w * w, w * w * w};
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (int t = 0; t < F.num_terms(); ++t) {
    out[0] += p[F.a_index(t)] * all[t];
    out[1] += p[F.b_index(t)] * all[t];
  }
  return out;
}

TEST(PolynomialModel, TermTable) {
  EXPECT_EQ(PolynomialNumTerms(1), 4);
  EXPECT_EQ(PolynomialNumTerms(2), 10);
  EXPECT_EQ(PolynomialNumTerms(3), 20);
  EXPECT_EQ(PolynomialNumTerms(0), 0);
  EXPECT_EQ(PolynomialNumTerms(4), 0);
  const auto& e = PolynomialExponents();
  for (int order = 1; order <= 3; ++order) {
    // The first n terms are exactly the monomials of degree <= order, once each,
    // in non-decreasing degree.
    std::set<std::array<int, 3>> seen;
    const int n = PolynomialNumTerms(order);
    for (int t = 0; t < n; ++t) {
      const int degree = e[t][0] + e[t][1] + e[t][2];
      EXPECT_LE(degree, order);
      if (t > 0) {
        EXPECT_GE(degree, e[t - 1][0] + e[t - 1][1] + e[t - 1][2]);
      }
      EXPECT_TRUE(seen.insert(e[t]).second);
    }
    int count = 0;
    for (int i = 0; i <= order; ++i) {
      for (int j = 0; i + j <= order; ++j) {
        for (int k = 0; i + j + k <= order; ++k) {
          ++count;
          EXPECT_EQ(seen.count({i, j, k}), 1u);
        }
      }
    }
    EXPECT_EQ(count, n);
  }
}

TEST(PolynomialModel, RegisteredNamesCountsDefaultsAndScopes) {
  const int counts[3] = {14, 26, 46};
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE(order);
    const std::string name = "polynomial-" + std::to_string(order);
    const auto F = DefaultRegistry().MakeTakingModel(name);
    ASSERT_NE(F, nullptr);
    EXPECT_EQ(F->name(), name);
    EXPECT_EQ(F->num_params(), counts[order - 1]);
    EXPECT_LE(F->num_params(), kMaxModelParams);
    const auto& info = F->params_info();
    EXPECT_EQ(info[0].name, "x_off");
    EXPECT_EQ(info[5].name, "z_scale");
    EXPECT_EQ(info[6].name, "a_000");
    EXPECT_EQ(info[7].name, "a_100");
    EXPECT_EQ(info[6 + PolynomialNumTerms(order)].name, "b_000");
    EXPECT_EQ(info.back().name, order == 1 ? "b_001" : (order == 2 ? "b_002" : "b_003"));
    for (int q = 0; q < F->num_params(); ++q) {
      EXPECT_EQ(info[q].scope, ParamScope::kImage) << info[q].name;
      EXPECT_EQ(info[q].adjustable, q >= 6) << info[q].name;
      EXPECT_EQ(info[q].unit, q < 6 ? "m" : "iu") << info[q].name;
    }
    EXPECT_EQ(F->ParamIndex("b_010"), 6 + PolynomialNumTerms(order) + 2);
    // Defaults: x' = X, y' = Y.
    const std::vector<double> p = F->DefaultParams();
    Eigen::Vector2d xp;
    ASSERT_TRUE(F->Project(p.data(), Eigen::Vector3d(12.5, -7.25, 3.0), &xp));
    EXPECT_TRUE(VectorNear(xp, Eigen::Vector2d(12.5, -7.25), 0.0, 0.0));
    std::string error;
    EXPECT_TRUE(F->CheckParams(p.data(), &error)) << error;
    Eigen::Vector3d eye;
    EXPECT_FALSE(F->ProjectionCentre(p.data(), &eye, nullptr));
    EXPECT_TRUE(F->InFront(p.data(), Eigen::Vector3d::Zero()));  // defined everywhere
  }
  // Orders outside 1..3 are clamped.
  EXPECT_EQ(PolynomialModel(0).name(), "polynomial-1");
  EXPECT_EQ(PolynomialModel(7).name(), "polynomial-3");
}

TEST(PolynomialModel, ValueMatchesAnIndependentEvaluation) {
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE(order);
    const PolynomialModel F(order);
    const std::vector<double> p = SceneParams(F, 7u + order);
    for (const Eigen::Vector3d& x : ScenePoints(50, 3u)) {
      Eigen::Vector2d xp;
      ASSERT_TRUE(F.Project(p.data(), x, &xp));
      EXPECT_TRUE(VectorNear(xp, Reference(F, p, x), 1e-14, 1e-10));
    }
  }
}

TEST(PolynomialModel, ClosedFormMatchesJets) {
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE(order);
    const PolynomialModel F(order);
    const std::vector<double> p = SceneParams(F, 11u + order);
    for (const Eigen::Vector3d& x : ScenePoints(20, 5u)) {
      TakingDerivatives a, g;
      ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &a));
      ASSERT_TRUE(F.EvaluateAutodiff(p.data(), x, Order::kSecond, &g));
      EXPECT_TRUE(VectorNear(a.xp, g.xp, 1e-14, 1e-10));
      EXPECT_TRUE(MatrixNear(a.F_x, g.F_x, 1e-13));
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-13));
      EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-12,
                                       1e-300));
      EXPECT_TRUE(HessianNear(a.F_xx, g.F_xx, 1e-12));
      EXPECT_FALSE(a.has_ratio);
      for (int k = 0; k < 2; ++k) EXPECT_TRUE(MatrixNear(a.R_F[k], a.F_xx[k], 0.0, 0.0));
      if (order == 1) {
        for (int k = 0; k < 2; ++k) EXPECT_TRUE(a.F_xx[k].isZero(0.0));
      } else {
        EXPECT_GT(a.F_xx[0].cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

TEST(PolynomialModel, MatchesCentralDifferences) {
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE(order);
    const PolynomialModel F(order);
    const std::vector<double> p = SceneParams(F, 17u + order);
    testing::FiniteDifferenceSteps steps;
    // Truncation h²·f'''/6: f''' along Z ~ 6·20 px/(500 m)³ ~ 1e-6 px/m³, so
    // h = 0.1 m gives ~2e-9 px; cancellation ~ε·3000 px/h ~ 1e-11.
    steps.input = 0.1;
    steps.params = Eigen::VectorXd::Constant(F.num_params(), 1.0);  // coefficients: linear
    steps.params.head<3>().setConstant(0.1);                        // offsets, m
    steps.params.segment<3>(3).setConstant(0.1);                    // scales, m
    for (const Eigen::Vector3d& x : ScenePoints(5, 9u)) {
      testing::ExpectTakingModelMatchesCentralDifferences(F, p, x, steps, {1e-7, 1e-6});
    }
  }
}

// Points generated by a known order-3 polynomial are fitted from the default
// start (x' = X, y' = Y in normalised coordinates) by Gauss-Newton over the
// adjustable columns of F_p: the coefficients come back to rounding, and a
// lower order cannot fit them.
TEST(PolynomialModel, ExactFitRecoversAKnownPolynomial) {
  const PolynomialModel F(3);
  const std::vector<double> truth = SceneParams(F, 23u);
  const std::vector<Eigen::Vector3d> points = ScenePoints(60, 29u);
  std::vector<Eigen::Vector2d> observed;
  for (const Eigen::Vector3d& x : points) {
    Eigen::Vector2d xp;
    ASSERT_TRUE(F.Project(truth.data(), x, &xp));
    observed.push_back(xp);
  }
  std::vector<double> p = F.DefaultParams();
  for (int q = 0; q < 6; ++q) p[q] = truth[q];  // the normalisation is fixed and known
  std::vector<int> free;
  for (int q = 0; q < F.num_params(); ++q) {
    if (F.params_info()[q].adjustable) free.push_back(q);
  }
  ASSERT_EQ(free.size(), 40u);
  double rms = 0.0;
  for (int iter = 0; iter < 3; ++iter) {
    Eigen::MatrixXd A(2 * points.size(), free.size());
    Eigen::VectorXd r(2 * points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      TakingDerivatives d;
      ASSERT_TRUE(F.Evaluate(p.data(), points[i], Order::kFirst, &d));
      for (int k = 0; k < 2; ++k) {
        r[2 * i + k] = observed[i][k] - d.xp[k];
        for (size_t c = 0; c < free.size(); ++c) A(2 * i + k, c) = d.F_p(k, free[c]);
      }
    }
    rms = std::sqrt(r.squaredNorm() / r.size());
    const Eigen::VectorXd delta = A.colPivHouseholderQr().solve(r);
    for (size_t c = 0; c < free.size(); ++c) p[free[c]] += delta[c];
  }
  EXPECT_LT(rms, 1e-8);  // the last iteration started at the solution
  for (int q : free) {
    EXPECT_NEAR(p[q], truth[q], 1e-9 * std::max(1.0, std::abs(truth[q])))
        << F.params_info()[q].name;
  }
  // An order-2 fit of the same points leaves the cubic terms' effect (>> 1e-3 px).
  const PolynomialModel F2(2);
  std::vector<double> p2 = F2.DefaultParams();
  for (int q = 0; q < 6; ++q) p2[q] = truth[q];
  Eigen::MatrixXd A(2 * points.size(), 20);
  Eigen::VectorXd r(2 * points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    TakingDerivatives d;
    ASSERT_TRUE(F2.Evaluate(p2.data(), points[i], Order::kFirst, &d));
    for (int k = 0; k < 2; ++k) {
      r[2 * i + k] = observed[i][k] - d.xp[k];
      for (int c = 0; c < 20; ++c) A(2 * i + k, c) = d.F_p(k, 6 + c);
    }
  }
  const Eigen::VectorXd residual = r - A * A.colPivHouseholderQr().solve(r);
  EXPECT_GT(std::sqrt(residual.squaredNorm() / residual.size()), 1.0);
}

TEST(PolynomialModel, BadParametersAreNamed) {
  const PolynomialModel F(2);
  std::vector<double> p = SceneParams(F, 31u);
  const Eigen::Vector3d x(500100.0, 5400200.0, 350.0);
  std::string error;
  p[P::kYScale] = 0.0;
  EXPECT_FALSE(F.CheckParams(p.data(), &error));
  EXPECT_NE(error.find("y_scale must not be zero"), std::string::npos) << error;
  EXPECT_NE(error.find("polynomial-2"), std::string::npos) << error;
  Eigen::Vector2d xp;
  EXPECT_FALSE(F.Project(p.data(), x, &xp));
  TakingDerivatives d;
  EXPECT_FALSE(F.Evaluate(p.data(), x, Order::kSecond, &d));
  EXPECT_FALSE(F.EvaluateAutodiff(p.data(), x, Order::kFirst, &d));
  p[P::kYScale] = 5000.0;
  p[F.b_index(4)] = std::nan("");
  error.clear();
  EXPECT_FALSE(F.CheckParams(p.data(), &error));
  EXPECT_NE(error.find("b_200 is not finite"), std::string::npos) << error;
  EXPECT_FALSE(F.Project(p.data(), x, &xp));
}

TEST(PolynomialModel, Timing) {
  // Not a benchmark: the per-call cost for the report (order 3).
  const PolynomialModel F(3);
  const std::vector<double> p = SceneParams(F, 37u);
  const std::vector<Eigen::Vector3d> points = ScenePoints(1000, 41u);
  const Order orders[3] = {Order::kValue, Order::kFirst, Order::kSecond};
  const char* labels[3] = {"value", "first", "second"};
  for (int o = 0; o < 3; ++o) {
    // The fastest of several passes (the machine is shared).
    double sum = 0.0, ns = 1e300;
    for (int rep = 0; rep < 20; ++rep) {
      const auto start = std::chrono::steady_clock::now();
      for (const Eigen::Vector3d& x : points) {
        TakingDerivatives d;
        ASSERT_TRUE(F.Evaluate(p.data(), x, orders[o], &d));
        sum += d.xp[0];
      }
      ns = std::min(ns, std::chrono::duration<double, std::nano>(
                            std::chrono::steady_clock::now() - start)
                                .count() /
                            points.size());
    }
    std::printf("polynomial-3 Evaluate(%s): %.0f ns per point (checksum %.3f)\n", labels[o], ns,
                sum);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

}  // namespace
}  // namespace uniat::models
