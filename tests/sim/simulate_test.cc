// sim/simulate.h: SimulateFrameBlock, the synthetic block with its truth.
//
// Checks the generator's contract rather than its numbers: the same seed
// gives the same block (bit for bit) and another seed another block; every
// observation is the truth chain's projection of the true point plus noise
// of the stated σ (within 5σ) and lies inside the format (up to that noise);
// the control and check points the generator places are all kept; every kept
// point is seen in at least two images; start values and GNSS priors are the
// truth perturbed by their stated σ.

#include "sim/simulate.h"

#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "models/rotation.h"

namespace uniat::adjust {
namespace {

FrameBlockOptions Small(uint32_t seed) {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 4;
  o.tie_points = 150;
  o.check_points = 5;
  o.seed = seed;
  return o;
}

// Everything the generator draws at random, compared exactly.
void ExpectIdentical(const SimulatedBlock& a, const SimulatedBlock& b) {
  ASSERT_EQ(a.block.observations.size(), b.block.observations.size());
  for (size_t k = 0; k < a.block.observations.size(); ++k) {
    const Observation& x = a.block.observations[k];
    const Observation& y = b.block.observations[k];
    EXPECT_EQ(x.image, y.image) << k;
    EXPECT_EQ(x.point, y.point) << k;
    EXPECT_EQ(x.xp, y.xp) << k;
  }
  ASSERT_EQ(a.block.points.size(), b.block.points.size());
  for (size_t i = 0; i < a.block.points.size(); ++i) {
    EXPECT_EQ(a.block.points[i].id, b.block.points[i].id);
    EXPECT_EQ(a.block.points[i].Xbar, b.block.points[i].Xbar);
    EXPECT_EQ(a.block.points[i].reference, b.block.points[i].reference);
    EXPECT_EQ(a.truth.points[i].Xbar, b.truth.points[i].Xbar);
  }
  ASSERT_EQ(a.block.images.size(), b.block.images.size());
  for (size_t j = 0; j < a.block.images.size(); ++j) {
    EXPECT_EQ(a.block.images[j].chain.F().params, b.block.images[j].chain.F().params);
    EXPECT_EQ(a.truth.images[j].chain.F().params, b.truth.images[j].chain.F().params);
  }
  ASSERT_EQ(a.block.param_priors.size(), b.block.param_priors.size());
  for (size_t k = 0; k < a.block.param_priors.size(); ++k) {
    EXPECT_EQ(a.block.param_priors[k].value, b.block.param_priors[k].value);
  }
  EXPECT_EQ(a.description, b.description);
}

TEST(SimulateFrameBlock, SameSeedSameBlockOtherSeedOtherBlock) {
  const SimulatedBlock a = SimulateFrameBlock(Small(7));
  const SimulatedBlock b = SimulateFrameBlock(Small(7));
  ExpectIdentical(a, b);
  const SimulatedBlock c = SimulateFrameBlock(Small(8));
  ASSERT_EQ(c.block.images.size(), a.block.images.size());
  // Another seed draws other orientations (any shared value would be a
  // coincidence of probability ~0).
  EXPECT_NE(c.truth.images[0].chain.F().params[0], a.truth.images[0].chain.F().params[0]);
  EXPECT_NE(c.block.points[0].Xbar, a.block.points[0].Xbar);
  EXPECT_NE(a.description.find("seed 7"), std::string::npos) << a.description;
  EXPECT_NE(c.description.find("seed 8"), std::string::npos) << c.description;
}

TEST(SimulateFrameBlock, LayoutMatchesTheOptions) {
  const FrameBlockOptions o = Small(3);
  const SimulatedBlock sim = SimulateFrameBlock(o);
  const Block& b = sim.block;
  ASSERT_EQ(b.cameras.size(), 1u);
  ASSERT_EQ(sim.truth.cameras.size(), 1u);
  EXPECT_EQ(b.cameras[0].unit, "px");
  EXPECT_EQ(b.cameras[0].extent,
            Eigen::Vector4d(-0.5 * o.width_px, -0.5 * o.height_px, 0.5 * o.width_px,
                            0.5 * o.height_px));
  ASSERT_EQ(static_cast<int>(b.images.size()), o.strips * o.images_per_strip);
  ASSERT_EQ(sim.truth.images.size(), b.images.size());
  std::set<std::string> ids;
  for (size_t j = 0; j < b.images.size(); ++j) {
    EXPECT_TRUE(ids.insert(b.images[j].id).second) << "duplicate image id " << b.images[j].id;
    EXPECT_EQ(b.images[j].id, sim.truth.images[j].id);
    EXPECT_EQ(b.images[j].camera, 0);
    const auto& f = sim.truth.images[j].chain.F().params;
    // c in px, principal point and Brown terms as given.
    EXPECT_DOUBLE_EQ(f[7], o.c_mm / o.pixel_mm);
    EXPECT_EQ(f[8], o.xp_H_px);
    EXPECT_EQ(f[9], o.yp_H_px);
    ASSERT_EQ(b.images[j].chain.G().size(), 1u);
    const auto& g = b.images[j].chain.G()[0].params;
    EXPECT_EQ(g, (std::vector<double>{o.xp_H_px, o.yp_H_px, o.k1, o.k2, o.k3, o.p1, o.p2}));
    // Start interior orientation = truth (only exterior orientation is perturbed).
    EXPECT_EQ(b.images[j].chain.F().params[7], f[7]);
  }
  EXPECT_EQ(b.height_min, o.terrain_min_m);
  EXPECT_EQ(b.height_max, o.terrain_max_m);
}

TEST(SimulateFrameBlock, ObservationsAreTheTruthProjectionPlusNoiseInsideTheFormat) {
  const FrameBlockOptions o = Small(11);
  const SimulatedBlock sim = SimulateFrameBlock(o);
  const Block& b = sim.block;
  ASSERT_GT(b.observations.size(), 300u);
  const Eigen::Vector4d& e = b.cameras[0].extent;
  // Noise N(0, σ) per coordinate: 5σ is exceeded with probability 6e-7
  // per coordinate, i.e. never at a fixed seed for ~1000 observations;
  // a projection error of the generator (wrong chain, wrong point) would be
  // hundreds of px.
  const double k = 5.0 * o.image_sigma_px;
  double sum2 = 0.0;
  for (const Observation& ob : b.observations) {
    ASSERT_GE(ob.image, 0);
    ASSERT_LT(ob.image, static_cast<int>(b.images.size()));
    ASSERT_GE(ob.point, 0);
    ASSERT_LT(ob.point, static_cast<int>(b.points.size()));
    EXPECT_EQ(ob.sigma, Eigen::Vector2d::Constant(o.image_sigma_px));
    Eigen::Vector2d xp;
    ASSERT_TRUE(sim.truth.images[ob.image].chain.Project(sim.truth.points[ob.point].Xbar, &xp));
    const Eigen::Vector2d d = ob.xp - xp;
    EXPECT_LE(d.cwiseAbs().maxCoeff(), k)
        << "image " << b.images[ob.image].id << " point " << b.points[ob.point].id;
    sum2 += d.squaredNorm();
    // The true projection lies inside the format; the observation within the noise of it.
    EXPECT_TRUE(xp[0] >= e[0] && xp[0] <= e[2] && xp[1] >= e[1] && xp[1] <= e[3]) << xp.transpose();
    EXPECT_TRUE(ob.xp[0] >= e[0] - k && ob.xp[0] <= e[2] + k && ob.xp[1] >= e[1] - k &&
                ob.xp[1] <= e[3] + k)
        << ob.xp.transpose();
    // In front of the camera.
    EXPECT_TRUE(sim.truth.images[ob.image].chain.InFront(sim.truth.points[ob.point].Xbar));
  }
  // The noise has the stated σ: RMS over 2n coordinates within ±10 %
  // (the sampling error of an RMS over >600 values is ~3 %); zero noise or
  // a wrong σ would fail.
  const double rms = std::sqrt(sum2 / (2.0 * b.observations.size()));
  EXPECT_NEAR(rms, o.image_sigma_px, 0.1 * o.image_sigma_px);
}

TEST(SimulateFrameBlock, ControlAndCheckCountsAndEveryPointSeenTwice) {
  const FrameBlockOptions o = Small(5);
  const SimulatedBlock sim = SimulateFrameBlock(o);
  const Block& b = sim.block;
  ASSERT_EQ(b.points.size(), sim.truth.points.size());
  int control = 0, check = 0, tie = 0;
  std::vector<int> views(b.points.size(), 0);
  std::set<std::pair<int, int>> pairs;
  for (const Observation& ob : b.observations) {
    ++views[ob.point];
    EXPECT_TRUE(pairs.insert({ob.image, ob.point}).second) << "observed twice in one image";
  }
  for (size_t i = 0; i < b.points.size(); ++i) {
    const ObjectPoint& p = b.points[i];
    const ObjectPoint& t = sim.truth.points[i];
    EXPECT_EQ(p.id, t.id);
    EXPECT_EQ(p.kind, t.kind);
    EXPECT_GE(views[i], 2) << p.id;
    switch (p.kind) {
      case PointKind::kControl:
        ++control;
        EXPECT_EQ(p.id.rfind("GCP", 0), 0u) << p.id;
        EXPECT_EQ(p.sigma, Eigen::Vector3d::Constant(o.control_sigma_m));
        // Measured reference = truth + N(0, σ): within 5σ (see above).
        EXPECT_LE((p.reference - t.Xbar).cwiseAbs().maxCoeff(), 5.0 * o.control_sigma_m) << p.id;
        EXPECT_NE(p.reference, t.Xbar) << p.id << ": control without noise";
        break;
      case PointKind::kCheck:
        ++check;
        EXPECT_EQ(p.id.rfind("CHK", 0), 0u) << p.id;
        EXPECT_EQ(p.reference, t.Xbar) << p.id << ": check points compare with the truth";
        break;
      case PointKind::kTie:
        ++tie;
        EXPECT_EQ(p.id.rfind("T", 0), 0u) << p.id;
        break;
    }
    // Start values: truth + N(0, start_point_sigma) per axis, within 5σ.
    EXPECT_LE((p.Xbar - t.Xbar).cwiseAbs().maxCoeff(), 5.0 * o.start_point_sigma_m) << p.id;
    EXPECT_NE(p.Xbar, t.Xbar) << p.id;
  }
  // Every check point (20-80 % of the block) is seen twice at 60 % forward
  // overlap; of the 3 x 3 - 1 control points, the ones on the outer edges
  // of a 2 x 4 block may fall into one image only (see DefaultBlock... below).
  EXPECT_EQ(check, o.check_points);
  EXPECT_GE(control, 1);
  EXPECT_LE(control, 8);
  EXPECT_GT(tie, o.tie_points / 2);  // most tie points fall into two images
  EXPECT_LE(tie, o.tie_points);
}

// The default block is what `uniat simulate frame-block` writes and what
// data/synthetic/frame-block/README.md documents: "8 GCPs (σ 0.02 m) around
// the block, 12 check points inside". Control points must be seen in at
// least two images to be kept, so all 8 must lie in the multi-image area.
TEST(SimulateFrameBlock, DefaultBlockKeepsItsEightControlPointsAndTwelveCheckPoints) {
  const FrameBlockOptions o;  // the defaults: 3 strips x 8 images, seed 1
  const SimulatedBlock sim = SimulateFrameBlock(o);
  int control = 0, check = 0;
  std::string ids;
  for (const ObjectPoint& p : sim.block.points) {
    if (p.kind == PointKind::kControl) {
      ++control;
      ids += p.id + " ";
    }
    check += p.kind == PointKind::kCheck ? 1 : 0;
  }
  EXPECT_EQ(control, 8) << "kept control points: " << ids;
  EXPECT_EQ(check, o.check_points);
}

TEST(SimulateFrameBlock, StartOrientationsAndGnssPriorsPerturbTheTruthByTheirSigma) {
  FrameBlockOptions o = Small(9);
  const SimulatedBlock sim = SimulateFrameBlock(o);
  const Block& b = sim.block;
  ASSERT_EQ(b.param_priors.size(), 3 * b.images.size());
  const char* names[3] = {"X0", "Y0", "Z0"};
  for (size_t j = 0; j < b.images.size(); ++j) {
    const auto& p = b.images[j].chain.F().params;
    const auto& t = sim.truth.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(p[a] - t[a]), 5.0 * o.start_position_sigma_m) << j;  // 5σ, as above
      const ParamPrior& prior = b.param_priors[3 * j + a];
      EXPECT_EQ(prior.image, static_cast<int>(j));
      EXPECT_EQ(prior.param, names[a]);
      EXPECT_EQ(prior.sigma, o.gnss_sigma_m);
      EXPECT_LE(std::abs(prior.value - t[a]), 5.0 * o.gnss_sigma_m) << j;
      EXPECT_NE(prior.value, t[a]);
    }
    double o1, p1, k1, o2, p2, k2;
    models::OmegaPhiKappaFromQuaternion(&p[3], &o1, &p1, &k1);
    models::OmegaPhiKappaFromQuaternion(&t[3], &o2, &p2, &k2);
    const double limit = 5.0 * o.start_angle_sigma_deg * M_PI / 180.0;  // 5σ
    EXPECT_LE(std::abs(o1 - o2), limit) << j;
    EXPECT_LE(std::abs(p1 - p2), limit) << j;
    EXPECT_LE(std::abs(std::remainder(k1 - k2, 2.0 * M_PI)), limit) << j;
    // A unit quaternion (rounding only).
    EXPECT_NEAR(Eigen::Vector4d(p[3], p[4], p[5], p[6]).norm(), 1.0, 1e-14);
  }
  o.gnss = false;
  EXPECT_TRUE(SimulateFrameBlock(o).block.param_priors.empty());
}

}  // namespace
}  // namespace uniat::adjust
