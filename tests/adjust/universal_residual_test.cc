// adjust/universal_residual.h: the one Ceres residual of every image type,
// r = S·(x'_obs − G(T(X̄))), and its rigorous reference (the chain directly).
//
// - Jacobians of both against central differences: ∂r/∂X̄ of the universal
//   residual against differences of itself (inside one segment); the
//   parameter blocks against differences of the rigorous chain, since the
//   universal residual takes them from the model at the point.
// - Both residuals agree in value within the table tolerance.
// - For frame ∘ identity the universal residual equals the textbook autodiff
//   collinearity residual (CreateRigorousFrameResidual) to rounding.
// - A point in the principal plane (ξ = 0) makes Evaluate return false.
// - A real Ceres solve recovers a perturbed object point.
//
// Parameter blocks after X̄ are the chain's own parameter vectors
// (ChainParameterBlocks): finite differences perturb the chain itself and
// call Refresh() (the eye of curvature + refraction follows F's X0 Y0 Z0).

#include "adjust/universal_residual.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "adjust/block.h"
#include "adjust/rigorous_frame_residual.h"
#include "io/project.h"
#include "io/text_table.h"
#include "io_test_util.h"
#include "models/transforms/map_projection_transform.h"
#include "models/pushbroom_chains.h"
#include "models/registry.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Image 101 of the demo block: X0 Y0 Z0 (m), ω φ κ (deg), c xp_H yp_H (px).
std::vector<double> Frame101() {
  std::vector<double> p = {499999.463, 5400004.224, 1625.074, 1, 0, 0, 0, 16666.6667, 12.5, -8.0};
  models::QuaternionFromOmegaPhiKappa(0.97488 * kDeg, -0.72604 * kDeg, -2.23720 * kDeg, &p[3]);
  return p;
}

// ...BrownBackward: the backward lens model (an observation-side G): the
// residual is formed in corrected coordinates.
enum class Kind {
  kIdentity, kIdentityBrown, kCurvRef, kCurvRefBrown, kVertical,
  kIdentityBrownBackward, kCurvRefBrownBackward
};

bool Backward(Kind k) { return k == Kind::kIdentityBrownBackward || k == Kind::kCurvRefBrownBackward; }

// A one-image block over the demo's points with the chain `kind`.
Block MakeBlock(Kind kind) {
  const auto& registry = models::DefaultRegistry();
  std::vector<models::Stage<models::ObjectTransform>> U;
  models::Stage<models::TakingModel> F;
  std::vector<models::Stage<models::ImageCorrection>> G;
  F.model = registry.MakeTakingModel("frame");
  F.params = Frame101();
  if (kind == Kind::kVertical) {
    F.params = {500000.0, 5400000.0, 1500.0, 1, 0, 0, 0, 16666.6667, 0.0, 0.0};
  }
  if (kind == Kind::kIdentity || kind == Kind::kIdentityBrown || kind == Kind::kVertical ||
      kind == Kind::kIdentityBrownBackward) {
    models::Stage<models::ObjectTransform> s;
    s.model = registry.MakeTransform("identity");
    U.push_back(s);
  } else {
    models::Stage<models::ObjectTransform> s;
    s.model = registry.MakeTransform("curvature-refraction");
    s.params = {500991.784, 5400475.012, 6371000.0, 1.6e-5};
    U.push_back(s);
  }
  if (kind == Kind::kIdentityBrown || kind == Kind::kCurvRefBrown) {
    models::Stage<models::ImageCorrection> s;
    s.model = registry.MakeCorrection("brown");
    s.params = {12.5, -8.0, -3e-11, 1.5e-19, 0.0, 2e-8, -1e-8};
    G.push_back(s);
  }
  if (Backward(kind)) {
    models::Stage<models::ImageCorrection> s;
    s.model = registry.MakeCorrection("brown-backward");
    s.params = {12.5, -8.0, 3e-11, -1.5e-19, 0.0, -2e-8, 1e-8, 2e-4, 1e-5};
    G.push_back(s);
  }
  Block b;
  Camera cam;
  cam.id = "dmc";
  cam.unit = "px";
  cam.extent = Eigen::Vector4d(-5500, -3750, 5500, 3750);
  b.cameras.push_back(cam);
  Image im;
  im.id = "101";
  im.camera = 0;
  im.chain = models::ImageChain(U, F, G);
  std::string error;
  EXPECT_TRUE(im.chain.Check(&error)) << error;
  b.images.push_back(std::move(im));
  b.points = io::ReadPointTable(testing::DemoDir() + "/points.txt");
  if (kind == Kind::kVertical) {
    for (ObjectPoint& p : b.points) {  // shift the points under the vertical camera
      p.Xbar[0] += 500000.0 - 500400.0;
      p.Xbar[1] += 5400000.0 - 5400500.0;
    }
  }
  b.height_min = 0.0;
  b.height_max = 250.0;
  return b;
}

// The block points image 0 sees (inside its format).
std::vector<Eigen::Vector3d> SeenPoints(const Block& b) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector4d& e = b.cameras[0].extent;
  for (const ObjectPoint& p : b.points) {
    Eigen::Vector2d xp;
    if (b.images[0].chain.Project(p.Xbar, &xp) && xp[0] >= e[0] && xp[0] <= e[2] &&
        xp[1] >= e[1] && xp[1] <= e[3]) {
      out.push_back(p.Xbar);
    }
  }
  return out;
}

// Evaluates a cost function; jacobians[b] is 2 × size_b row-major.
struct Evaluation {
  bool ok = false;
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  std::vector<RowMatrix> J;
};
Evaluation Evaluate(const ceres::CostFunction& f, const std::vector<const double*>& blocks,
                    bool with_jacobians = true) {
  Evaluation e;
  const std::vector<int32_t>& sizes = f.parameter_block_sizes();
  std::vector<double*> jac(sizes.size(), nullptr);
  e.J.resize(sizes.size());
  for (size_t b = 0; b < sizes.size(); ++b) {
    e.J[b].setConstant(2, sizes[b], std::nan(""));
    jac[b] = e.J[b].data();
  }
  e.ok = f.Evaluate(blocks.data(), e.r.data(), with_jacobians ? jac.data() : nullptr);
  return e;
}

// Column-wise: |a(:, j) − b(:, j)| <= rel·max|b(:, j)| + abs (parameters of
// very different scales share a block: k3 r⁶ next to X0).
::testing::AssertionResult ColumnsNear(const RowMatrix& a, const RowMatrix& b, double rel,
                                       double abs_tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ";
  }
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    const double tol = rel * b.col(j).cwiseAbs().maxCoeff() + abs_tol;
    for (Eigen::Index i = 0; i < b.rows(); ++i) {
      if (!(std::abs(a(i, j) - b(i, j)) <= tol)) {
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j)
               << " (tol " << tol << ")\n"
               << a << "\nvs\n"
               << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Row-wise: |a(i, j) − b(i, j)| <= rel·max_j |b(i, j)| (the rule of
// test_util.h's MatrixNear; the rows of ∂r/∂X̄ share one scale, px per m).
::testing::AssertionResult RowsNear(const RowMatrix& a, const RowMatrix& b, double rel) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ";
  }
  for (Eigen::Index i = 0; i < b.rows(); ++i) {
    const double tol = rel * b.row(i).cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      if (!(std::abs(a(i, j) - b(i, j)) <= tol)) {
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j)
               << " (tol " << tol << ")\n"
               << a << "\nvs\n"
               << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Central differences with one Richardson step, (4·D(h/2) − D(h))/3, so that
// truncation is O(h⁴): `g(v)` is the residual with the parameter set to v.
// The steps are the representable ones, (v0 ± s) − v0: at X̄ ~ 5e6 m a
// nominal 1e-4 m step is off by an ulp (1e-9 m), 1e-5 relative.
template <class G>
Eigen::Vector2d Derivative(double v0, const G& g, double h) {
  auto central = [&](double s) {
    const double up = v0 + s, down = v0 - s;
    return Eigen::Vector2d((g(up) - g(down)) / (up - down));
  };
  return (4.0 * central(0.5 * h) - central(h)) / 3.0;
}

// Differences of the residual of `f` w.r.t. X̄ (blocks[0]). The step moves
// the residual by about 1e-3 px (h = 1e-3/|∂r/∂X̄_k|): the residual's
// rounding (~1e-12 px at |x'| ~ 5000 px) is then 1e-9 of the derivative, and
// the step is small against the scale of the model's non-linearity (with the
// Richardson step, truncation ~(h/L)⁴).
RowMatrix PointDifferences(const ceres::CostFunction& f, std::vector<const double*> blocks,
                           const RowMatrix& analytic) {
  RowMatrix J(2, 3);
  const Eigen::Vector3d X = Eigen::Map<const Eigen::Vector3d>(blocks[0]);
  for (int k = 0; k < 3; ++k) {
    const double scale = analytic.col(k).cwiseAbs().maxCoeff();
    const double h = scale > 0 ? 1e-3 / scale : 1e-3;
    J.col(k) = Derivative(
        X[k],
        [&](double v) {
          Eigen::Vector3d Y = X;
          Y[k] = v;
          blocks[0] = Y.data();
          const Evaluation e = Evaluate(f, blocks, false);
          EXPECT_TRUE(e.ok);
          return e.r;
        },
        h);
  }
  return J;
}

// Central differences of `f` w.r.t. every parameter of the chain's stage
// blocks, perturbing the chain's own vectors (and refreshing it).
std::vector<RowMatrix> ParameterDifferences(const ceres::CostFunction& f, models::ImageChain* chain,
                                            const Eigen::Vector3d& X,
                                            const std::vector<RowMatrix>& analytic) {
  std::vector<double*> stage = ChainParameterBlocks(chain);
  std::vector<const double*> blocks = {X.data()};
  for (double* s : stage) blocks.push_back(s);
  std::vector<RowMatrix> out;
  for (size_t b = 0; b < stage.size(); ++b) {
    const int n = f.parameter_block_sizes()[b + 1];
    RowMatrix J(2, n);
    for (int k = 0; k < n; ++k) {
      // As for X̄: a step that moves the residual by 1e-3 px.
      const double scale = analytic[b + 1].col(k).cwiseAbs().maxCoeff();
      const double saved = stage[b][k];
      const double h = scale > 0 ? 1e-3 / scale : 1e-6;
      J.col(k) = Derivative(
          saved,
          [&](double v) {
            stage[b][k] = v;
            chain->Refresh();
            const Evaluation e = Evaluate(f, blocks, false);
            EXPECT_TRUE(e.ok);
            return e.r;
          },
          h);
      stage[b][k] = saved;
      chain->Refresh();
    }
    out.push_back(J);
  }
  return out;
}

std::vector<const double*> Blocks(models::ImageChain* chain, const Eigen::Vector3d& X) {
  std::vector<const double*> blocks = {X.data()};
  for (double* s : ChainParameterBlocks(chain)) blocks.push_back(s);
  return blocks;
}

class Residuals : public ::testing::TestWithParam<Kind> {};

TEST_P(Residuals, BlockLayoutFollowsTheChain) {
  Block b = MakeBlock(GetParam());
  models::ImageChain& chain = b.images[0].chain;
  std::vector<int> expected;
  const bool curvref = GetParam() == Kind::kCurvRef || GetParam() == Kind::kCurvRefBrown ||
                       GetParam() == Kind::kCurvRefBrownBackward;
  if (curvref) expected.push_back(4);
  expected.push_back(10);  // frame
  if (GetParam() == Kind::kIdentityBrown || GetParam() == Kind::kCurvRefBrown) {
    expected.push_back(7);  // brown
  }
  if (Backward(GetParam())) expected.push_back(9);  // brown-backward
  EXPECT_EQ(ChainParameterBlockSizes(chain), expected);
  const std::vector<double*> blocks = ChainParameterBlocks(&chain);
  ASSERT_EQ(blocks.size(), expected.size());
  const bool has_U_block = curvref;
  // The blocks ARE the chain's vectors (so Ceres' values reach the chain).
  EXPECT_EQ(blocks[has_U_block ? 1 : 0], chain.mutable_F_params().data());
  if (has_U_block) {
    EXPECT_EQ(blocks[0], chain.mutable_U_params(0).data());
  }
  models::SegmentTable table;
  UniversalResidual u(&chain, &table, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  RigorousChainResidual r(&chain, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  std::vector<int32_t> sizes = {3};
  sizes.insert(sizes.end(), expected.begin(), expected.end());
  EXPECT_EQ(u.parameter_block_sizes(), sizes);
  EXPECT_EQ(r.parameter_block_sizes(), sizes);
  EXPECT_EQ(u.num_residuals(), 2);
  EXPECT_EQ(r.num_residuals(), 2);
}

TEST_P(Residuals, JacobiansMatchCentralDifferences) {
  Block b = MakeBlock(GetParam());
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  const std::vector<Eigen::Vector3d> points = SeenPoints(b);
  ASSERT_GT(points.size(), 10u);
  // A non-trivial whitening, so that S is applied to every block.
  Eigen::Matrix2d S;
  S << 2.0, 0.3, -0.1, 0.5;
  int checked_point_jacobians = 0;
  for (size_t n = 0; n < points.size(); n += 3) {
    const Eigen::Vector3d& X = points[n];
    Eigen::Vector2d xpk;
    ASSERT_TRUE(chain.Project(X, &xpk));
    const Eigen::Vector2d obs = xpk + Eigen::Vector2d(0.7, -1.3);
    UniversalResidual universal(&chain, &table, obs, S);
    RigorousChainResidual rigorous(&chain, obs, S);
    const std::vector<const double*> blocks = Blocks(&chain, X);
    const Evaluation eu = Evaluate(universal, blocks);
    const Evaluation er = Evaluate(rigorous, blocks);
    ASSERT_TRUE(eu.ok && er.ok) << "at " << X.transpose();

    // Rigorous: every block against its own central differences (1e-6: the
    // differences' truncation and rounding, see PointDifferences).
    EXPECT_TRUE(RowsNear(er.J[0], PointDifferences(rigorous, blocks, er.J[0]), 1e-6))
        << "rigorous dr/dX at " << X.transpose();
    const std::vector<RowMatrix> fd_rigorous = ParameterDifferences(rigorous, &chain, X, er.J);
    for (size_t k = 0; k < fd_rigorous.size(); ++k) {
      EXPECT_TRUE(ColumnsNear(er.J[k + 1], fd_rigorous[k], 1e-6, 1e-12))
          << "rigorous block " << k + 1 << " at " << X.transpose();
      // Universal parameter blocks come from the model at the point: the
      // rigorous derivative up to G evaluated at the form's x' instead of the
      // chain's; a shift of <= 1e-3 px changes Brown's x̄·r² by ~3·1e-3/r
      // relative (1e-5 down to r = 300 px).
      EXPECT_TRUE(ColumnsNear(eu.J[k + 1], fd_rigorous[k], 1e-5, 1e-12))
          << "universal block " << k + 1 << " at " << X.transpose();
    }

    // Universal ∂r/∂X̄: the Taylor form's own derivative, checked where the
    // differences stay in the point's segment.
    bool same_segment = true;
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-3 / eu.J[0].col(k).cwiseAbs().maxCoeff();
      for (double s : {-h, h}) {
        Eigen::Vector3d Y = X;
        Y[k] += s;
        same_segment = same_segment && table.FindIndex(Y) == table.FindIndex(X);
      }
    }
    if (same_segment) {
      EXPECT_TRUE(
          RowsNear(eu.J[0], PointDifferences(universal, blocks, eu.J[0]), 1e-6))
          << "universal dr/dX at " << X.transpose();
      ++checked_point_jacobians;
    }
    // The form's derivative approximates the chain's: 1e-3 px over the
    // segment (hundreds of m) is a relative change far below 1e-4.
    EXPECT_TRUE(RowsNear(eu.J[0], er.J[0], 1e-4)) << "at " << X.transpose();
  }
  EXPECT_GT(checked_point_jacobians, 3);
}

TEST_P(Residuals, UniversalAndRigorousAgreeWithinTheTableTolerance) {
  Block b = MakeBlock(GetParam());
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  const double tolerance = b.ToleranceFor(b.images[0]);
  const Eigen::Vector2d obs(100.0, -200.0);
  UniversalResidual universal(&chain, &table, obs, Eigen::Matrix2d::Identity());
  RigorousChainResidual rigorous(&chain, obs, Eigen::Matrix2d::Identity());
  for (const Eigen::Vector3d& X : SeenPoints(b)) {
    const std::vector<const double*> blocks = Blocks(&chain, X);
    for (bool jacobians : {false, true}) {
      const Evaluation eu = Evaluate(universal, blocks, jacobians);
      const Evaluation er = Evaluate(rigorous, blocks, jacobians);
      ASSERT_TRUE(eu.ok && er.ok);
      EXPECT_LE((eu.r - er.r).norm(), tolerance) << "at " << X.transpose();
      Eigen::Vector2d xpk;
      ASSERT_TRUE(chain.Project(X, &xpk));
      // Value and derivative paths of the rigorous residual: rounding only;
      // in corrected coordinates under a backward lens model (block.h
      // ObservationResiduals), where observed space differs.
      Eigen::Vector2d v, v_observed;
      ASSERT_TRUE(ObservationResiduals(chain, X, obs, &v, &v_observed));
      EXPECT_LT((er.r - v).norm(), 1e-9);
      EXPECT_LT((v_observed - (obs - xpk)).norm(), 1e-12);
      if (!Backward(GetParam())) {
        EXPECT_EQ(v, v_observed);
      } else {
        EXPECT_GT((v - v_observed).norm(), 1e-3);  // B's Jacobian is not the identity
      }
    }
  }
}

// Where U is fixed and viewpoint-free (a map projection), the universal
// residual takes the parameter Jacobian from F alone at the segment's
// second-order x ≈ U(X̄): it must equal the rigorous chain's, with U's
// columns left out of the layout as the solver leaves fixed ones out, and a
// Brown centre tied to the frame's principal point.
TEST(UniversalResidual, FixedMapProjectionParameterJacobianFromTheSegment) {
  Block b = MakeBlock(Kind::kIdentityBrown);
  const auto& registry = models::DefaultRegistry();
  models::Stage<models::ObjectTransform> utm;
  utm.model = registry.MakeTransform("utm");
  double lat0, lon0;
  ASSERT_TRUE(models::UtmToGeodetic(32, true, 500400.0, 5400500.0, &lat0, &lon0));
  utm.params = {32.0, 1.0, lat0, lon0, 0.0};
  models::Stage<models::TakingModel> F = b.images[0].chain.F();
  Eigen::Vector3d centre;
  ASSERT_TRUE(models::CentreToCartesian({utm}, Eigen::Vector3d(F.params[0], F.params[1], F.params[2]),
                                        &centre));
  ASSERT_TRUE(F.model->SetProjectionCentre(F.params.data(), centre));
  b.images[0].chain = models::ImageChain({utm}, F, b.images[0].chain.G());
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  ASSERT_GE(table.num_segments(), 1);
  ASSERT_TRUE(table.segment(0).has_U);
  // Blocks after X̄: F (10) and Brown's five distortion terms; Brown's
  // xp_H yp_H share the frame's columns; U's columns are not unknowns.
  ResidualLayout layout;
  const int nU = chain.F_offset(), nF = chain.F().model->num_params();
  layout.block_sizes = {nF, 5};
  layout.column_block.assign(chain.num_params(), -1);
  layout.column_index.assign(chain.num_params(), -1);
  for (int i = 0; i < nF; ++i) {
    layout.column_block[nU + i] = 0;
    layout.column_index[nU + i] = i;
  }
  const int g = chain.G_offset(0);
  layout.column_block[g] = 0;      // xp_H of Brown -> frame's xp_H
  layout.column_index[g] = 8;
  layout.column_block[g + 1] = 0;  // yp_H -> frame's yp_H
  layout.column_index[g + 1] = 9;
  for (int i = 2; i < 7; ++i) {
    layout.column_block[g + i] = 1;
    layout.column_index[g + i] = i - 2;
  }
  layout.Finalise();
  ASSERT_TRUE(UniversalResidual::UFixedFor(chain, layout));
  const Eigen::Vector2d obs(100.0, -200.0);
  UniversalResidual universal(&chain, &table, &layout, obs, Eigen::Matrix2d::Identity());
  RigorousChainResidual rigorous(&chain, &layout, obs, Eigen::Matrix2d::Identity());
  std::vector<double> brown(chain.G()[0].params.begin() + 2, chain.G()[0].params.end());
  int n = 0;
  for (const ObjectPoint& p : b.points) {
    Eigen::Vector2d xp;
    if (!chain.Project(p.Xbar, &xp) || std::abs(xp[0]) > 5500 || std::abs(xp[1]) > 3750) continue;
    const std::vector<const double*> blocks = {p.Xbar.data(), chain.F().params.data(), brown.data()};
    const Evaluation eu = Evaluate(universal, blocks);
    const Evaluation er = Evaluate(rigorous, blocks);
    ASSERT_TRUE(eu.ok && er.ok);
    EXPECT_TRUE(ColumnsNear(eu.J[1], er.J[1], 1e-6, 1e-12)) << p.id;
    EXPECT_TRUE(ColumnsNear(eu.J[2], er.J[2], 1e-6, 1e-12)) << p.id;
    EXPECT_TRUE(RowsNear(eu.J[0], er.J[0], 1e-5)) << p.id;
    ++n;
  }
  EXPECT_GT(n, 10);
  // With a U column free the shortcut is off.
  ResidualLayout free_U = layout;
  free_U.column_block[0] = 1;
  free_U.column_index[0] = 0;
  EXPECT_FALSE(UniversalResidual::UFixedFor(chain, free_U));
}

// A pushbroom behind a fixed map projection through its table: the value
// from the form, ∂r/∂X̄ from the form, the parameter Jacobian from F alone at
// the scan time the segment predicts (no Newton per observation) — all as
// the rigorous residual (Jets through Newton and GeographicLib) gives them,
// to the table's tolerance.
TEST(UniversalResidual, PushbroomTableMatchesTheRigorousResidual) {
  models::ImageChain chain = uniat::testing::PushbroomUtmChain();
  const models::Box box = uniat::testing::PushbroomFootprint(chain);
  models::SegmentTableOptions options;
  options.tolerance = 1e-3;  // px
  models::SegmentTable table;
  std::string error;
  ASSERT_TRUE(models::SegmentTable::Build(chain, box, options, &table, &error)) << error;
  ASSERT_TRUE(table.stats().met_tolerance);
  ResidualLayout layout;
  const int nU = chain.F_offset(), nF = chain.F().model->num_params();
  layout.block_sizes = {nF};
  layout.column_block.assign(chain.num_params(), -1);
  layout.column_index.assign(chain.num_params(), -1);
  for (int i = 0; i < nF; ++i) {
    layout.column_block[nU + i] = 0;
    layout.column_index[nU + i] = i;
  }
  layout.Finalise();
  ASSERT_TRUE(UniversalResidual::UFixedFor(chain, layout));
  int n = 0;
  std::vector<RowMatrix> universal_J, rigorous_J;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Eigen::Vector3d Xbar =
          box.lo + box.size().cwiseProduct(Eigen::Vector3d(0.1 + 0.2 * i, 0.1 + 0.2 * j,
                                                           0.1 + 0.15 * ((i + j) % 5)));
      Eigen::Vector2d xp;
      if (!chain.Project(Xbar, &xp)) continue;
      const Eigen::Vector2d obs = xp + Eigen::Vector2d(0.4, -0.3);
      UniversalResidual universal(&chain, &table, &layout, obs, Eigen::Matrix2d::Identity());
      RigorousChainResidual rigorous(&chain, &layout, obs, Eigen::Matrix2d::Identity());
      const std::vector<const double*> blocks = {Xbar.data(), chain.F().params.data()};
      const Evaluation eu = Evaluate(universal, blocks);
      const Evaluation er = Evaluate(rigorous, blocks);
      ASSERT_TRUE(eu.ok && er.ok);
      EXPECT_LT((eu.r - er.r).norm(), options.tolerance);
      EXPECT_TRUE(RowsNear(eu.J[0], er.J[0], 1e-5)) << i << " " << j;
      universal_J.push_back(eu.J[1]);
      rigorous_J.push_back(er.J[1]);
      // Exactly F at the segment's predicted scan time and x ≈ U(X̄).
      const models::TaylorSegment& segment = table.Find(Xbar);
      Eigen::Vector2d unused;
      models::ChainParamJacobian<2> J_tau;
      ASSERT_TRUE(chain.EvaluateTakingAtTau(segment.ApproximateU(Xbar), segment.PredictTau(Xbar),
                                            &unused, &J_tau));
      const RowMatrix expected = -RowMatrix(J_tau.middleCols(nU, nF));
      EXPECT_TRUE(ColumnsNear(eu.J[1], expected, 1e-12, 1e-15)) << i << " " << j;
      ++n;
    }
  }
  EXPECT_GE(n, 15);
  // Against the rigorous parameter Jacobian at t*: the scan time from the
  // table is t* to ~1e-4 lines, so each entry agrees to 1e-6 of its
  // column's size over the image (a column that nearly vanishes at one
  // point — ∂s/∂κ0 ∝ d1 = 0, ∂s/∂p ∝ s − s_c near the centre sample —
  // changes relatively more there).
  Eigen::VectorXd column_scale = Eigen::VectorXd::Zero(nF);
  for (const RowMatrix& J : rigorous_J) {
    column_scale = column_scale.cwiseMax(J.cwiseAbs().colwise().maxCoeff().transpose());
  }
  for (size_t k = 0; k < rigorous_J.size(); ++k) {
    for (int c = 0; c < nF; ++c) {
      for (int r = 0; r < 2; ++r) {
        EXPECT_NEAR(universal_J[k](r, c), rigorous_J[k](r, c), 1e-6 * column_scale[c] + 1e-12)
            << "point " << k << ", residual " << r << ", parameter " << c;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Chains, Residuals,
                         ::testing::Values(Kind::kIdentityBrown, Kind::kCurvRef,
                                           Kind::kCurvRefBrown, Kind::kIdentityBrownBackward,
                                           Kind::kCurvRefBrownBackward),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           switch (info.param) {
                             case Kind::kIdentityBrown:
                               return std::string("FrameIdentityBrown");
                             case Kind::kCurvRef:
                               return std::string("FrameCurvatureRefraction");
                             case Kind::kCurvRefBrown:
                               return std::string("FrameCurvatureRefractionBrown");
                             case Kind::kIdentityBrownBackward:
                               return std::string("FrameIdentityBrownBackward");
                             case Kind::kCurvRefBrownBackward:
                               return std::string("FrameCurvatureRefractionBrownBackward");
                             default:
                               return std::string("Other");
                           }
                         });

TEST(UniversalResidual, EqualsTheAutodiffCollinearityResidualForFrameIdentity) {
  Block b = MakeBlock(Kind::kIdentity);
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  EXPECT_EQ(table.num_segments(), 1);  // the rigid solution
  Eigen::Matrix2d S;
  S << 1.5, 0.2, 0.0, 0.8;
  const std::vector<Eigen::Vector3d> points = SeenPoints(b);
  ASSERT_GT(points.size(), 10u);
  for (const Eigen::Vector3d& X : points) {
    const Eigen::Vector2d obs(10.0, 20.0);
    UniversalResidual universal(&chain, &table, obs, S);
    std::unique_ptr<ceres::CostFunction> textbook(CreateRigorousFrameResidual(obs, S));
    ASSERT_EQ(textbook->parameter_block_sizes(), universal.parameter_block_sizes());
    const std::vector<const double*> blocks = Blocks(&chain, X);
    const Evaluation eu = Evaluate(universal, blocks);
    const Evaluation et = Evaluate(*textbook, blocks);
    ASSERT_TRUE(eu.ok && et.ok);
    // |x'| <= 7000 px and K·dX̄ over ~1 km: rounding of ~1e-11 px.
    EXPECT_LT((eu.r - et.r).cwiseAbs().maxCoeff(), 1e-8) << "at " << X.transpose();
    // Point and frame Jacobians: closed form vs Jets, rounding only.
    EXPECT_TRUE(RowsNear(eu.J[0], et.J[0], 1e-10)) << "at " << X.transpose();
    EXPECT_TRUE(ColumnsNear(eu.J[1], et.J[1], 1e-10, 1e-14)) << "at " << X.transpose();
  }
}

TEST(UniversalResidual, PointInThePrincipalPlaneReturnsFalse) {
  // Vertical camera at Z0 = 1500 m: ξ = Z − Z0, so ξ = 0 exactly at Z = 1500.
  Block b = MakeBlock(Kind::kVertical);
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  UniversalResidual universal(&chain, &table, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  RigorousChainResidual rigorous(&chain, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(500100.0, 5400050.0, 1500.0),
                                   Eigen::Vector3d(500000.0, 5400000.0, 1500.0)}) {
    const std::vector<const double*> blocks = Blocks(&chain, X);
    EXPECT_FALSE(Evaluate(universal, blocks, false).ok) << X.transpose();
    EXPECT_FALSE(Evaluate(universal, blocks, true).ok) << X.transpose();
    EXPECT_FALSE(Evaluate(rigorous, blocks, false).ok) << X.transpose();
    EXPECT_FALSE(Evaluate(rigorous, blocks, true).ok) << X.transpose();
  }
  // Frame ∘ identity is exact (the rigid solution): next to the principal
  // plane it still holds and equals the chain (x' ~ 1.7e6 px there; 1e-9
  // relative is rounding).
  const Eigen::Vector3d near(500100.0, 5400050.0, 1499.0);
  const Evaluation eu = Evaluate(universal, Blocks(&chain, near), true);
  const Evaluation er = Evaluate(rigorous, Blocks(&chain, near), true);
  ASSERT_TRUE(eu.ok && er.ok);
  EXPECT_LT((eu.r - er.r).norm(), 1e-9 * er.r.norm());
  // ... and a point of the block is fine.
  EXPECT_TRUE(Evaluate(universal, Blocks(&chain, SeenPoints(b).front()), true).ok);
}

TEST(UniversalResidual, CurvatureRefractionUndefinedAtTheImageHeightReturnsFalse) {
  Block b = MakeBlock(Kind::kCurvRefBrown);
  models::ImageChain& chain = b.images[0].chain;
  models::SegmentTable table;
  models::Box box;
  std::string error;
  ASSERT_TRUE(BuildImageTable(b, 0, &table, &box, &error)) << error;
  UniversalResidual universal(&chain, &table, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  RigorousChainResidual rigorous(&chain, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  const Eigen::Vector3d eye = chain.eye();
  const Eigen::Vector3d X(eye[0] + 50.0, eye[1] - 30.0, eye[2]);
  EXPECT_FALSE(Evaluate(rigorous, Blocks(&chain, X), true).ok);
  EXPECT_FALSE(Evaluate(rigorous, Blocks(&chain, X), false).ok);
  EXPECT_FALSE(Evaluate(universal, Blocks(&chain, X), true).ok);
  EXPECT_FALSE(Evaluate(universal, Blocks(&chain, X), false).ok);
  // 1 m below the camera the chain is defined, but this form is not exact
  // and refuses a point so near its horizon (ξ0 + dξ < 0.05 ξ0).
  const Eigen::Vector3d near(eye[0] + 50.0, eye[1] - 30.0, eye[2] - 1.0);
  EXPECT_TRUE(Evaluate(rigorous, Blocks(&chain, near), true).ok);
  EXPECT_FALSE(Evaluate(universal, Blocks(&chain, near), true).ok);
  EXPECT_FALSE(Evaluate(universal, Blocks(&chain, near), false).ok);
}

// ---------------------------------------------------------------------------
// A small real solve: image parameters fixed, one object point perturbed.

struct SolveResult {
  Eigen::Vector3d truth, start, solved;
  int num_images = 0;
  ceres::Solver::Summary summary;
};

// Picks the demo point seen by the most images, observes it exactly (the
// rigorous chain) in every image that sees it, starts 3-5 m away and solves
// for it with the universal (or rigorous) residual.
SolveResult SolveOnePoint(io::Project* project, bool universal) {
  Block& b = project->block;
  SolveResult out;
  std::vector<int> best_images;
  for (const ObjectPoint& p : b.points) {
    std::vector<int> seeing;
    for (int i = 0; i < static_cast<int>(b.images.size()); ++i) {
      Eigen::Vector2d xp;
      const Eigen::Vector4d& e = b.cameras[b.images[i].camera].extent;
      if (b.images[i].chain.Project(p.Xbar, &xp) && xp[0] >= e[0] && xp[0] <= e[2] &&
          xp[1] >= e[1] && xp[1] <= e[3]) {
        seeing.push_back(i);
      }
    }
    if (seeing.size() > best_images.size()) {
      best_images = seeing;
      out.truth = p.Xbar;
    }
  }
  out.num_images = static_cast<int>(best_images.size());
  EXPECT_GE(out.num_images, 2);
  std::vector<models::SegmentTable> tables(best_images.size());
  ceres::Problem problem;
  out.start = out.truth + Eigen::Vector3d(3.0, -4.0, 5.0);
  Eigen::Vector3d X = out.start;
  for (size_t k = 0; k < best_images.size(); ++k) {
    Image& image = b.images[best_images[k]];
    Eigen::Vector2d obs;
    EXPECT_TRUE(image.chain.Project(out.truth, &obs));
    std::vector<double*> blocks = {X.data()};
    for (double* s : ChainParameterBlocks(&image.chain)) blocks.push_back(s);
    ceres::CostFunction* cost = nullptr;
    if (universal) {
      models::Box box;
      std::string error;
      EXPECT_TRUE(BuildImageTable(b, best_images[k], &tables[k], &box, &error)) << error;
      cost = new UniversalResidual(&image.chain, &tables[k], obs, Eigen::Matrix2d::Identity());
    } else {
      cost = new RigorousChainResidual(&image.chain, obs, Eigen::Matrix2d::Identity());
    }
    problem.AddResidualBlock(cost, nullptr, blocks);
    for (size_t s = 1; s < blocks.size(); ++s) problem.SetParameterBlockConstant(blocks[s]);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-14;
  options.max_num_iterations = 50;
  ceres::Solve(options, &problem, &out.summary);
  out.solved = X;
  return out;
}

TEST(UniversalResidualSolve, RecoversAPerturbedPointInACartesianBlock) {
  // U = identity: every table is the rigid solution, exact to rounding.
  nlohmann::json j = testing::DemoProjectJson();
  j.erase("object_system");
  io::Project project = io::ParseProject(j.dump(), testing::DemoProjectPath());
  const SolveResult r = SolveOnePoint(&project, /*universal=*/true);
  ASSERT_TRUE(r.summary.IsSolutionUsable()) << r.summary.FullReport();
  EXPECT_GE(r.num_images, 2);
  // Exact observations, exact form: the point to well below a millimetre
  // (1e-6 m ≈ 1e-5 px at 11 px/m).
  EXPECT_LT((r.solved - r.truth).norm(), 1e-6)
      << "start " << r.start.transpose() << " solved " << r.solved.transpose() << " truth "
      << r.truth.transpose() << "\n"
      << r.summary.BriefReport();
  EXPECT_LT(r.summary.final_cost, 1e-12);
  EXPECT_GT(r.summary.initial_cost, 1.0);
}

TEST(UniversalResidualSolve, CurvatureRefractionBlockMatchesTheRigorousSolution) {
  // Tables within 1e-3 px ≈ 1e-4 m on the ground; the intersection of 4-6
  // rays with base/height ~0.3-0.5 amplifies that a few times in height.
  io::Project universal_project = io::ReadProject(testing::DemoProjectPath());
  io::Project rigorous_project = io::ReadProject(testing::DemoProjectPath());
  const SolveResult u = SolveOnePoint(&universal_project, true);
  const SolveResult r = SolveOnePoint(&rigorous_project, false);
  ASSERT_TRUE(u.summary.IsSolutionUsable()) << u.summary.FullReport();
  ASSERT_TRUE(r.summary.IsSolutionUsable()) << r.summary.FullReport();
  EXPECT_LT((r.solved - r.truth).norm(), 1e-6) << r.summary.BriefReport();
  EXPECT_LT((u.solved - u.truth).norm(), 2e-3) << u.summary.BriefReport();
  EXPECT_LT((u.solved - r.solved).norm(), 2e-3);
}

}  // namespace
}  // namespace uniat::adjust
