// Segment tables (segment_table.h): a digital aerial camera's footprint box,
// one segment for a cartesian frame image, several for frame ∘
// curvature-refraction on an exaggerated sphere, the tolerance held at points
// the builder never sampled, lookup, limits and option checks.

#include "universal/segment_table.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "models/corrections/affine_correction.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/taking/frame_model.h"
#include "models/transforms/helmert_transform.h"
#include "models/pushbroom_chains.h"
#include "models/transforms/two_media_transform.h"
#include "test_util.h"

namespace uniat::models {
namespace {

// c = 10000 px, image ±5000 × ±3500 px, 1500 m above ground, heights 0..300 m.
const Eigen::Vector4d kExtent(-5000.0, -3500.0, 5000.0, 3500.0);
const Eigen::Vector3d kEye(2000.0, 3000.0, 1500.0);
constexpr double kHeightMin = 0.0, kHeightMax = 300.0;

std::vector<double> FrameParams() {
  double q[4];
  QuaternionFromOmegaPhiKappa(0.02, -0.015, 0.5, q);
  return {kEye[0], kEye[1], kEye[2], q[0], q[1], q[2], q[3], 10000.0, 1.5, -2.5};
}

ImageChain Chain(std::vector<Stage<ObjectTransform>> U,
                 std::vector<Stage<ImageCorrection>> G = {}) {
  ImageChain chain(std::move(U), {std::make_shared<FrameModel>(), FrameParams()}, std::move(G));
  std::string error;
  EXPECT_TRUE(chain.Check(&error)) << error;
  return chain;
}

// Curvature on a sphere of 2e5 m (32× the earth's curvature) and refraction
// k = 1e-4: needs several segments at 1e-3 px.
ImageChain CurvRefChain(double R = 2e5, double k = 1e-4,
                        std::vector<Stage<ImageCorrection>> G = {}) {
  return Chain({{std::shared_ptr<const ObjectTransform>(MakeCurvatureRefractionTransform()),
                 {kEye[0] + 800.0, kEye[1] - 600.0, R, k}}},
               std::move(G));
}

Box Footprint(const ImageChain& chain, const Eigen::Vector4d& extent = kExtent) {
  Box box;
  EXPECT_TRUE(FootprintBox(chain, extent, kHeightMin, kHeightMax,
                           Eigen::Vector3d(kEye[0], kEye[1], 0.0), &box));
  return box;
}

SegmentTable BuildTable(const ImageChain& chain, const Box& box, const SegmentTableOptions& o) {
  SegmentTable table;
  std::string error;
  EXPECT_TRUE(SegmentTable::Build(chain, box, o, &table, &error)) << error;
  return table;
}

std::vector<Eigen::Vector3d> RandomPoints(const Box& box, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d X;
    for (int a = 0; a < 3; ++a) X[a] = box.lo[a] + u(rng) * (box.hi[a] - box.lo[a]);
    out.push_back(X);
  }
  return out;
}

TEST(FootprintBox, CoversTheImageAtBothHeights) {
  const ImageChain chain = Chain({});
  const Box box = Footprint(chain);
  EXPECT_EQ(box.lo[2], kHeightMin);
  EXPECT_EQ(box.hi[2], kHeightMax);
  // 1500 m above a ground at 0..300 m with tan(half angles) 0.5 and 0.35 and
  // κ = 0.5 rad: about 1.6 × 1.5 km at the ground, not more than 2 km.
  EXPECT_GT(box.size()[0], 1000.0);
  EXPECT_LT(box.size()[0], 2000.0);
  EXPECT_GT(box.size()[1], 1000.0);
  EXPECT_LT(box.size()[1], 2000.0);
  // Every corner and edge midpoint of the image, at both heights, lies in
  // the box, and the box is no larger than they are.
  Box hull = Box::Empty();
  for (double x : {kExtent[0], 0.0, kExtent[2]}) {
    for (double y : {kExtent[1], 0.0, kExtent[3]}) {
      for (double h : {kHeightMin, kHeightMax}) {
        Eigen::Vector3d X;
        ASSERT_TRUE(ImageToObjectAtHeight(chain, Eigen::Vector2d(x, y), h, box.centre(), &X));
        // In the box up to the inverse's convergence (1e-6 m, the
        // ImageToObjectAtHeight test): FootprintBox started elsewhere.
        EXPECT_TRUE((X.array() >= box.lo.array() - 1e-6).all() &&
                    (X.array() <= box.hi.array() + 1e-6).all())
            << X.transpose();
        hull.Extend(X);
        Eigen::Vector2d xp;
        ASSERT_TRUE(chain.Project(X, &xp));
        EXPECT_LE((xp - Eigen::Vector2d(x, y)).norm(), 1e-6);  // Newton's residual
      }
    }
  }
  EXPECT_LE((hull.lo - box.lo).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((hull.hi - box.hi).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(FootprintBox, FailsWhereTheInverseFails) {
  // A vertical camera and the plane through its centre.
  const ImageChain chain({}, {std::make_shared<FrameModel>(), {0, 0, 1000, 1, 0, 0, 0, 100, 0, 0}},
                         {});
  Box box;
  EXPECT_FALSE(FootprintBox(chain, kExtent, 0.0, 1000.0, Eigen::Vector3d::Zero(), &box));
}

ImageChain TiltedChain(double omega) {
  double q[4];
  QuaternionFromOmegaPhiKappa(omega, 0.0, 0.0, q);
  return ImageChain({}, {std::make_shared<FrameModel>(),
                         {kEye[0], kEye[1], kEye[2], q[0], q[1], q[2], q[3], 10000.0, 0.0, 0.0}},
                    {});
}

TEST(FootprintBox, ObliqueViewBelowTheHorizon) {
  // Tilted by ω = 0.5 rad: the image's y' edges look at ω ± 19.3° (tan =
  // 0.35) from the nadir, all below the horizon. Start where the optical
  // axis R_ω·(0, 0, −1) = (0, sin ω, −cos ω) meets the ground.
  const double omega = 0.5;
  const ImageChain chain = TiltedChain(omega);
  Box box;
  ASSERT_TRUE(FootprintBox(chain, kExtent, kHeightMin, kHeightMax,
                           Eigen::Vector3d(kEye[0], kEye[1] + std::tan(omega) * kEye[2], 0.0),
                           &box));
  EXPECT_TRUE(chain.InFront(box.centre()));
}

TEST(FootprintBox, RefusesAViewAboveTheHorizon) {
  // At ω = 80° the image strip y' ∈ [3000, 3500] px looks 6.7°..9.3° above the
  // horizon: its rays meet the height planes only on their backward
  // continuation, behind the camera. Started there, the inverse converges at
  // every sample point, and only the in-front test can refuse the footprint.
  const double omega = 1.396;
  const ImageChain chain = TiltedChain(omega);
  const Eigen::Vector4d strip(-5000.0, 3000.0, 5000.0, 3500.0);
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  RotationFromOmegaPhiKappa(omega, 0.0, 0.0, R.data());
  const Eigen::Vector3d ray = R * Eigen::Vector3d(0.0, 3250.0, -10000.0);  // strip centre
  ASSERT_GT(ray[2], 0.0);                                                  // upwards
  const Eigen::Vector3d behind = kEye - kEye[2] / ray[2] * ray;            // at Z = 0
  Eigen::Vector3d X;
  ASSERT_TRUE(ImageToObjectAtHeight(chain, Eigen::Vector2d(0.0, 3250.0), 0.0, behind, &X));
  EXPECT_LE((X - behind).norm(), 1e-6);
  EXPECT_FALSE(chain.InFront(X));
  for (double x : {strip[0], strip[2]}) {
    for (double y : {strip[1], strip[3]}) {
      for (double h : {kHeightMin, kHeightMax}) {
        ASSERT_TRUE(ImageToObjectAtHeight(chain, Eigen::Vector2d(x, y), h, behind, &X));
      }
    }
  }
  Box box;
  EXPECT_FALSE(FootprintBox(chain, strip, kHeightMin, kHeightMax, behind, &box));
}

TEST(Box, Basics) {
  Box b = Box::Empty();
  EXPECT_TRUE(b.IsEmpty());
  b.Extend(Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(b.IsEmpty());
  b.Extend(Eigen::Vector3d(-1, 4, 3));
  EXPECT_EQ(b.lo, Eigen::Vector3d(-1, 2, 3));
  EXPECT_EQ(b.hi, Eigen::Vector3d(1, 4, 3));
  EXPECT_EQ(b.centre(), Eigen::Vector3d(0, 3, 3));
  EXPECT_EQ(b.size(), Eigen::Vector3d(2, 2, 0));
  EXPECT_TRUE(b.Contains(Eigen::Vector3d(1, 2, 3)));  // faces included
  EXPECT_FALSE(b.Contains(Eigen::Vector3d(1, 2, 3.0000001)));
}

TEST(SegmentTable, CartesianFrameImageNeedsOneSegment) {
  for (bool helmert : {false, true}) {
    std::vector<Stage<ObjectTransform>> U;
    if (helmert) {
      U.push_back({std::shared_ptr<const ObjectTransform>(MakeHelmertTransform()),
                   {10.0, -20.0, 5.0, 1.0002, 0.01, -0.02, 0.3}});
    }
    const ImageChain chain = Chain(std::move(U));
    const Box box = Footprint(chain);
    SegmentTableOptions options;
    options.tolerance = 1e-6;  // far tighter than any camera needs: still one
    const SegmentTable table = BuildTable(chain, box, options);
    EXPECT_EQ(table.num_segments(), 1) << (helmert ? "helmert" : "identity");
    EXPECT_EQ(table.stats().num_segments, 1);
    EXPECT_EQ(table.stats().depth, 0);
    EXPECT_TRUE(table.stats().met_tolerance);
    EXPECT_FALSE(table.segment(0).has_R);
    // Rounding only (terms of ~5000 px): the rigid solution.
    EXPECT_LE(table.stats().max_error, 1e-9);
    const TableErrorSample e = MeasureTableError(table, chain, box, 3000, 123);
    EXPECT_EQ(e.count, 3000);
    EXPECT_LE(e.max_error, 1e-9);
  }
}

TEST(SegmentTable, CurvatureRefractionNeedsSeveralSegmentsAndMeetsTheTolerance) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;  // px
  const SegmentTable table = BuildTable(chain, box, options);
  const SegmentTableStats& s = table.stats();
  std::cout << "curvature-refraction (R = 2e5 m): " << s.num_segments << " segments, depth "
            << s.depth << ", sampled max error " << s.max_error << " px\n";
  EXPECT_GT(table.num_segments(), 1);
  EXPECT_EQ(s.num_segments, table.num_segments());
  EXPECT_TRUE(s.met_tolerance);
  EXPECT_LE(s.max_error, options.tolerance);
  EXPECT_GT(s.max_error, 0.0);
  EXPECT_EQ(s.skipped_samples, 0);
  EXPECT_GE(s.rigorous_evaluations, table.num_segments() * (27 + options.random_samples));
  EXPECT_EQ(table.tolerance(), options.tolerance);
  EXPECT_EQ(table.box().lo, box.lo);
  EXPECT_EQ(table.box().hi, box.hi);
  EXPECT_GE(table.memory_bytes(), table.num_segments() * sizeof(TaylorSegment));

  // At points the builder never sampled (another generator and seed): the
  // builder verified each segment over a 1.25× enlarged box, so the
  // tolerance holds throughout its own box.
  const TableErrorSample e = MeasureTableError(table, chain, box, 4000, 20240611);
  EXPECT_EQ(e.count, 4000);
  EXPECT_LT(e.max_error, options.tolerance);
  EXPECT_LE(e.rms_error, e.max_error);
  EXPECT_GT(e.rms_error, 0.0);
}

// Two-media (a kink at the water surface): the table splits at Z = z_w first,
// no segment straddles it, and the tolerance holds on both sides at points
// the builder never sampled — a loose tolerance, where a table may pay.
TEST(SegmentTable, TwoMediaTableSplitsAtTheWaterSurface) {
  constexpr double kWater = 150.0;  // z_w inside the height range 0..300
  const ImageChain chain =
      Chain({{std::shared_ptr<const ObjectTransform>(MakeTwoMediaTransform()), {kWater, 1.0, 1.34}}});
  int axis = -1;
  double plane = 0.0;
  ASSERT_TRUE(chain.KinkPlane(&axis, &plane));
  EXPECT_EQ(axis, 2);
  EXPECT_EQ(plane, kWater);
  const Box box = Footprint(chain);
  ASSERT_LT(box.lo[2], kWater);
  ASSERT_GT(box.hi[2], kWater);
  SegmentTableOptions options;
  options.tolerance = 0.05;  // px
  const SegmentTable table = BuildTable(chain, box, options);
  EXPECT_TRUE(table.stats().met_tolerance) << table.num_segments() << " segments";
  int below = 0, above = 0;
  for (int i = 0; i < table.num_segments(); ++i) {
    const Box& b = table.segment_box(i);
    EXPECT_TRUE(b.hi[2] <= kWater || b.lo[2] >= kWater)
        << "segment " << i << " straddles the surface: " << b.lo[2] << " .. " << b.hi[2];
    (b.hi[2] <= kWater ? below : above) += 1;
  }
  EXPECT_GT(below, 0);
  EXPECT_GT(above, 0);
  const TableErrorSample e = MeasureTableError(table, chain, box, 4000, 777);
  EXPECT_EQ(e.count, 4000);
  EXPECT_LT(e.max_error, options.tolerance);
}

TEST(SegmentTable, OneSegmentWouldNotDo) {
  // The same chain with a single segment (no splitting allowed) misses the
  // tolerance, so the splitting above is needed, not incidental.
  const ImageChain chain = CurvRefChain();
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  options.max_segments = 1;
  const SegmentTable table = BuildTable(chain, Footprint(chain), options);
  EXPECT_EQ(table.num_segments(), 1);
  EXPECT_FALSE(table.stats().met_tolerance);
  EXPECT_GT(table.stats().max_error, options.tolerance);
}

TEST(SegmentTable, LookupFindsTheSegmentWhoseBoxContainsThePoint) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  const SegmentTable table = BuildTable(chain, box, options);
  ASSERT_GT(table.num_segments(), 4);
  // The leaves tile the box: their volumes add up, each centre in its box.
  double volume = 0.0;
  for (int i = 0; i < table.num_segments(); ++i) {
    const Box& b = table.segment_box(i);
    volume += b.size().prod();
    EXPECT_TRUE(b.Contains(table.segment(i).Xbar0));
    EXPECT_TRUE(table.segment(i).valid);
    EXPECT_EQ(table.FindIndex(b.centre()), i);
  }
  EXPECT_NEAR(volume, box.size().prod(), 1e-9 * box.size().prod());
  for (const Eigen::Vector3d& X : RandomPoints(box, 2000, 5)) {
    const int i = table.FindIndex(X);
    ASSERT_GE(i, 0);
    ASSERT_LT(i, table.num_segments());
    EXPECT_TRUE(table.segment_box(i).Contains(X)) << X.transpose();
    EXPECT_EQ(&table.Find(X), &table.segment(i));
    Eigen::Vector2d a, b;
    ASSERT_TRUE(table.ProjectIdeal(X, &a));
    ASSERT_TRUE(table.segment(i).Evaluate(X, &b));
    EXPECT_EQ(a, b);
  }
  // A point a little outside the box gets a leaf along the tree (here the
  // corner leaf), whose form still holds within the tolerance there: each
  // leaf is verified over its box enlarged 1.25×, i.e. 12.5% of its size
  // beyond each face; 10% beyond the corner is inside that.
  const int corner = table.FindIndex(box.hi);
  const Eigen::Vector3d outside = box.hi + 0.1 * table.segment_box(corner).size();
  EXPECT_EQ(table.FindIndex(outside), corner);
  Eigen::Vector2d form, rigorous;
  ASSERT_TRUE(table.ProjectIdeal(outside, &form));
  ASSERT_TRUE(chain.ProjectIdeal(outside, &rigorous));
  EXPECT_LT((form - rigorous).norm(), options.tolerance);
}

TEST(SegmentTable, TighterToleranceGivesMoreSegments) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  int previous = 0;
  for (double tolerance : {1e-1, 1e-2, 1e-3, 3e-4}) {
    SegmentTableOptions options;
    options.tolerance = tolerance;
    const SegmentTable table = BuildTable(chain, box, options);
    std::cout << "tolerance " << tolerance << " px: " << table.num_segments() << " segments\n";
    EXPECT_TRUE(table.stats().met_tolerance) << tolerance;
    EXPECT_GT(table.num_segments(), previous) << tolerance;
    previous = table.num_segments();
  }
}

TEST(SegmentTable, ToleranceIsInObservedUnits) {
  // An affine G that scales by 10 (observed units 10× finer than camera
  // units): the same tolerance is 10× tighter on x', so more segments.
  const std::vector<Stage<ImageCorrection>> G = {
      {std::make_shared<AffineCorrection>(), {0.0, 10.0, 0.0, 0.0, 0.0, 10.0}}};
  const ImageChain plain = CurvRefChain();
  const ImageChain scaled = CurvRefChain(2e5, 1e-4, G);
  const Box box = Footprint(plain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  const SegmentTable a = BuildTable(plain, box, options);
  const SegmentTable b = BuildTable(scaled, box, options);
  EXPECT_GT(b.num_segments(), a.num_segments());
  EXPECT_TRUE(b.stats().met_tolerance);
  EXPECT_LT(MeasureTableError(b, scaled, box, 2000, 77).max_error, options.tolerance);
}

TEST(SegmentTable, EarthRadiusFrameImage) {
  // The real earth (R = 6371 km, k = 1e-4) at 1e-3 px: few segments, and the
  // tolerance holds at unsampled points.
  const ImageChain chain = CurvRefChain(6.371e6, 1e-4);
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  const SegmentTable table = BuildTable(chain, box, options);
  EXPECT_TRUE(table.stats().met_tolerance);
  std::cout << "curvature-refraction (R = 6371 km): " << table.num_segments() << " segments\n";
  EXPECT_LT(MeasureTableError(table, chain, box, 2000, 99).max_error, options.tolerance);
}

TEST(SegmentTable, LimitsAreReported) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-8;
  options.max_segments = 8;
  const SegmentTable table = BuildTable(chain, box, options);
  EXPECT_LE(table.num_segments(), options.max_segments);
  EXPECT_FALSE(table.stats().met_tolerance);
  EXPECT_GT(table.stats().max_error, options.tolerance);
  // min_segment_size stops splitting too.
  SegmentTableOptions small;
  small.tolerance = 1e-8;
  small.min_segment_size = 500.0;  // m
  const SegmentTable coarse = BuildTable(chain, box, small);
  EXPECT_FALSE(coarse.stats().met_tolerance);
  for (int i = 0; i < coarse.num_segments(); ++i) {
    // A box is split only while its longest side exceeds 500 m.
    EXPECT_GT(coarse.segment_box(i).size().maxCoeff(), 250.0 - 1e-9);
  }
}

TEST(SegmentTableOptions, Check) {
  std::string error;
  EXPECT_TRUE(SegmentTableOptions().Check(&error)) << error;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto rejected = [](const SegmentTableOptions& o) {
    std::string e;
    const bool ok = o.Check(&e);
    return !ok && !e.empty();
  };
  for (double t : {0.0, -1e-3, nan, inf}) {
    SegmentTableOptions o;
    o.tolerance = t;
    EXPECT_TRUE(rejected(o)) << "tolerance " << t;
  }
  for (double v : {0.99, 4.01, nan}) {
    SegmentTableOptions o;
    o.verify_scale = v;
    EXPECT_TRUE(rejected(o)) << "verify_scale " << v;
  }
  for (double v : {1.0, 4.0}) {
    SegmentTableOptions o;
    o.verify_scale = v;
    EXPECT_FALSE(rejected(o)) << "verify_scale " << v;
  }
  {
    SegmentTableOptions o;
    o.random_samples = -1;
    EXPECT_TRUE(rejected(o));
    o.random_samples = 0;
    EXPECT_FALSE(rejected(o));
  }
  {
    SegmentTableOptions o;
    o.max_segments = 0;
    EXPECT_TRUE(rejected(o));
  }
  for (double m : {0.0, -1.0, nan}) {
    SegmentTableOptions o;
    o.min_segment_size = m;
    EXPECT_TRUE(rejected(o)) << "min_segment_size " << m;
  }
}

TEST(SegmentTable, BuildRejectsBadInput) {
  const ImageChain chain = Chain({});
  const Box box = Footprint(chain);
  SegmentTable table;
  std::string error;
  SegmentTableOptions bad;
  bad.tolerance = -1.0;
  EXPECT_FALSE(SegmentTable::Build(chain, box, bad, &table, &error));
  EXPECT_NE(error.find("tolerance"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(SegmentTable::Build(chain, Box::Empty(), SegmentTableOptions(), &table, &error));
  EXPECT_FALSE(error.empty());
  Box nan_box = box;
  nan_box.hi[0] = std::numeric_limits<double>::quiet_NaN();
  error.clear();
  EXPECT_FALSE(SegmentTable::Build(chain, nan_box, SegmentTableOptions(), &table, &error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace uniat::models

namespace uniat::models {
namespace {

// Refresh: the same split structure re-formed for moved parameters (what the
// solver does between iterations, so that observations keep their segments).
TEST(SegmentTable, RefreshKeepsTheStructureForASmallMove) {
  ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;  // px
  SegmentTable table = BuildTable(chain, box, options);
  const int n = table.num_segments();
  ASSERT_GT(n, 1);
  const Eigen::Vector2d xp0_before = table.segment(n / 2).xp0;
  chain.mutable_F_params()[0] += 0.05;  // 5 cm: an adjustment's step
  chain.Refresh();
  ASSERT_TRUE(table.Refresh(chain, options));
  EXPECT_EQ(table.num_segments(), n);
  EXPECT_NE(table.segment(n / 2).xp0, xp0_before) << "the coefficients follow the parameters";
  EXPECT_TRUE(table.stats().met_tolerance);
  // Against the moved chain at points the refresh never sampled.
  const TableErrorSample e = MeasureTableError(table, chain, box, 2000, 77);
  EXPECT_LT(e.max_error, options.tolerance);
}

TEST(SegmentTable, RefreshRefusesWhenTheStructureNoLongerHolds) {
  ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  SegmentTable table = BuildTable(chain, box, options);
  const Eigen::Vector2d xp0_before = table.segment(0).xp0;
  // Ten times the refraction: the old splits are far too coarse.
  chain.mutable_U_params(0)[3] *= 10.0;
  chain.Refresh();
  EXPECT_FALSE(table.Refresh(chain, options));
  EXPECT_EQ(table.segment(0).xp0, xp0_before) << "a refused refresh leaves the table as it was";
}

// A table its build could not bring below the tolerance (max_segments
// reached) is refreshed as long as each segment stays as good as it was
// built (×1.5) — not rebuilt at every evaluation — and still says it does
// not meet the tolerance; a large change is refused.
TEST(SegmentTable, RefreshKeepsATableThatNeverMetTheTolerance) {
  ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-6;  // px: far below what 3 segments reach
  options.max_segments = 3;
  SegmentTable table = BuildTable(chain, box, options);
  ASSERT_FALSE(table.stats().met_tolerance);
  chain.mutable_F_params()[0] += 0.05;
  chain.Refresh();
  EXPECT_TRUE(table.Refresh(chain, options));
  EXPECT_FALSE(table.stats().met_tolerance);
  EXPECT_EQ(table.num_segments(), 3);
  chain.mutable_U_params(0)[3] *= 10.0;
  chain.Refresh();
  EXPECT_FALSE(table.Refresh(chain, options));
}

TEST(SegmentTable, InvalidatedTableRefusesEveryPoint) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  SegmentTableOptions options;
  SegmentTable table = BuildTable(chain, box, options);
  Eigen::Vector2d xp;
  ASSERT_TRUE(table.ProjectIdeal(box.centre(), &xp));
  table.Invalidate();
  EXPECT_FALSE(table.stats().met_tolerance);
  for (const Eigen::Vector3d& X : RandomPoints(box, 50, 3)) EXPECT_FALSE(table.ProjectIdeal(X, &xp));
}


// A pushbroom behind a map projection (the satellite case): the build meets
// the tolerance at points it never sampled, skipping the levels whose
// parents erred by more than 8× the tolerance (fewer samples than one full
// verification per box of the tree); every segment carries the scan-time
// form.
TEST(SegmentTable, PushbroomTableSkipsLevelsThatCannotMeetTheTolerance) {
  const ImageChain chain = testing::PushbroomUtmChain();
  const Box box = testing::PushbroomFootprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;  // px
  SegmentTable table = BuildTable(chain, box, options);
  ASSERT_TRUE(table.stats().met_tolerance);
  const int n = table.num_segments();
  EXPECT_GE(n, 16);
  EXPECT_LE(n, 1024);
  const int samples_per_box = 27 + options.random_samples;
  // A tree of n leaves has 2n − 1 boxes; sampled in full it would cost
  // (2n − 1)·samples; the skipped levels leave at most the last two.
  EXPECT_LT(table.stats().rigorous_evaluations, (2 * n - 1) * samples_per_box);
  EXPECT_GE(table.stats().rigorous_evaluations, n * samples_per_box);
  for (int k = 0; k < n; ++k) ASSERT_TRUE(table.segment(k).has_tau) << k;
  const TableErrorSample e = MeasureTableError(table, chain, box, 2000, 91);
  EXPECT_LT(e.max_error, options.tolerance);
}

// Refresh after the solver moved F's parameters only: each segment is
// re-formed through its own U expansion (the same coefficients Build gives
// at its centre) and re-checked at its corners through U(X̄) kept from the
// first refresh; the moved table still meets the tolerance at unsampled
// points. A moved U is evaluated again.
TEST(SegmentTable, PushbroomRefreshReformsThroughTheUExpansion) {
  ImageChain chain = testing::PushbroomUtmChain();
  const Box box = testing::PushbroomFootprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  SegmentTable table = BuildTable(chain, box, options);
  const int n = table.num_segments();
  for (int step = 0; step < 2; ++step) {
    chain.mutable_F_params()[PushbroomKernel::kC0y] += 8.0;      // m
    chain.mutable_F_params()[PushbroomKernel::kPhi0] += 1.0e-5;  // rad
    chain.Refresh();
    ASSERT_TRUE(table.Refresh(chain, options)) << step;
    ASSERT_EQ(table.num_segments(), n);
    for (int k : {0, n / 3, n - 1}) {
      TaylorSegment built;
      ASSERT_TRUE(TaylorSegment::Build(chain, table.segment(k).Xbar0, &built));
      EXPECT_TRUE(testing::VectorNear(table.segment(k).xp0, built.xp0, 0.0, 0.0)) << k;
      EXPECT_TRUE(testing::MatrixNear(table.segment(k).K, built.K, 0.0, 0.0)) << k;
      EXPECT_EQ(table.segment(k).tau0, built.tau0) << k;
    }
    const TableErrorSample e = MeasureTableError(table, chain, box, 1000, 92 + step);
    EXPECT_LT(e.max_error, options.tolerance) << step;
  }
  // U moved (the tangent point 1e-6 rad, ~6 m, of longitude east): U is
  // evaluated again — x0 is the new U's, which a re-form through the old
  // expansion would not give.
  const Eigen::Vector3d x0_before = table.segment(0).x0;
  chain.mutable_U_params(0)[3] += 1e-6;
  chain.Refresh();
  ASSERT_TRUE(table.Refresh(chain, options));
  TaylorSegment built;
  ASSERT_TRUE(TaylorSegment::Build(chain, table.segment(0).Xbar0, &built));
  EXPECT_GT((built.x0 - x0_before).norm(), 1.0);
  EXPECT_TRUE(testing::VectorNear(table.segment(0).x0, built.x0, 0.0, 0.0));
  EXPECT_TRUE(testing::VectorNear(table.segment(0).xp0, built.xp0, 0.0, 0.0));
  const TableErrorSample e = MeasureTableError(table, chain, box, 1000, 95);
  EXPECT_LT(e.max_error, options.tolerance);
}

// A refused refresh changes nothing, not even what the table keeps of U:
// after a U move it refuses, moved back a refresh re-forms exactly as a
// build at the old parameters would. An invalidated table refuses every
// refresh (it must be built anew).
TEST(SegmentTable, RefusedRefreshKeepsItsStateAndInvalidatedTablesAreRebuilt) {
  ImageChain chain = testing::PushbroomUtmChain();
  const Box box = testing::PushbroomFootprint(chain);
  SegmentTableOptions options;
  options.tolerance = 1e-3;
  SegmentTable table = BuildTable(chain, box, options);
  ASSERT_TRUE(table.Refresh(chain, options));  // keeps U at the grid points
  const std::vector<double> F0 = chain.F().params;
  const Eigen::Vector2d xp0 = table.segment(0).xp0;
  // U moved by ~6 m and the focal length 30× (the form's error with it):
  // refused.
  chain.mutable_U_params(0)[2] += 1e-6;
  chain.mutable_F_params()[PushbroomKernel::kC] *= 30.0;
  chain.Refresh();
  EXPECT_FALSE(table.Refresh(chain, options));
  EXPECT_EQ(table.segment(0).xp0, xp0);
  chain.mutable_U_params(0)[2] -= 1e-6;
  chain.mutable_F_params() = F0;
  chain.mutable_F_params()[PushbroomKernel::kC0x] += 5.0;
  chain.Refresh();
  ASSERT_TRUE(table.Refresh(chain, options));
  TaylorSegment built;
  ASSERT_TRUE(TaylorSegment::Build(chain, table.segment(0).Xbar0, &built));
  EXPECT_TRUE(testing::VectorNear(table.segment(0).xp0, built.xp0, 0.0, 0.0));
  EXPECT_TRUE(MeasureTableError(table, chain, box, 500, 96).max_error < options.tolerance);

  table.Invalidate();
  EXPECT_FALSE(table.Refresh(chain, options));
  Eigen::Vector2d xp;
  EXPECT_FALSE(table.ProjectIdeal(box.centre(), &xp));
  chain.mutable_F_params() = F0;
  chain.Refresh();
  EXPECT_FALSE(table.Refresh(chain, options)) << "still invalid at other parameters";
}

}  // namespace
}  // namespace uniat::models
