// The block adjustment against the simulated truth (never against numbers it
// printed once): truth -> noisy observations -> perturbed start values ->
// adjust -> compare with the truth within the adjustment's own σ.

#include "adjust/adjustment.h"

#include <cmath>
#include <random>
#include <set>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "sim/simulate.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/transforms/helmert_transform.h"
#include "models/corrections/brown_backward_correction.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

// A block small enough for a unit test (~1 s), large enough for statistics.
FrameBlockOptions SmallBlock(uint32_t seed) {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 6;
  o.tie_points = 400;
  o.check_points = 10;
  o.seed = seed;
  return o;
}

AdjustOptions Quiet() {
  AdjustOptions o;
  o.progress = false;
  o.num_threads = 1;
  return o;
}

// Normalised errors e/σ of every adjusted quantity against the truth:
// points (X̄), projection centres, rotation angles, free camera parameters.
std::vector<double> NormalisedErrors(const SimulatedBlock& sim, const AdjustResult& r,
                                     const Block& adjusted) {
  std::vector<double> z;
  for (size_t i = 0; i < adjusted.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double e = adjusted.points[i].Xbar[a] - sim.truth.points[i].Xbar[a];
      z.push_back(e / r.point_sigma[i][a]);
    }
  }
  for (size_t j = 0; j < adjusted.images.size(); ++j) {
    const auto& p = adjusted.images[j].chain.F().params;
    const auto& t = sim.truth.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) z.push_back((p[a] - t[a]) / r.image_position_sigma[j][a]);
    double o1, p1, k1, o2, p2, k2;
    models::OmegaPhiKappaFromQuaternion(&p[3], &o1, &p1, &k1);
    models::OmegaPhiKappaFromQuaternion(&t[3], &o2, &p2, &k2);
    const double e[3] = {o1 - o2, p1 - p2, std::remainder(k1 - k2, 2.0 * M_PI)};
    for (int a = 0; a < 3; ++a) z.push_back(e[a] / r.image_rotation_sigma[j][a]);
  }
  return z;
}

double FractionWithin(const std::vector<double>& z, double k) {
  int n = 0;
  for (double v : z) n += std::abs(v) <= k ? 1 : 0;
  return static_cast<double>(n) / z.size();
}

TEST(Adjustment, SimulatedFrameBlockRecoversTruthWithinItsSigma) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(11));
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  ASSERT_TRUE(r.IsSolutionUsable());
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  // Gauss-Newton-like convergence from 3 m / 0.3° start errors takes a few
  // iterations with exact Jacobians (of the corrections, through the scales
  // and the quaternion's ∂q/∂δ); a wrong Jacobian needs many more or stalls.
  EXPECT_LE(r.summary.iterations.size(), 10u);
  EXPECT_EQ(r.summary.termination_type, ceres::CONVERGENCE);
  // σ0 of a correctly weighted adjustment: 1 within its sampling error
  // (redundancy ~1000: ±0.05 at 2σ); the band is 0.9–1.1.
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
  const std::vector<double> z = NormalisedErrors(sim, r, sim.block);
  ASSERT_GT(z.size(), 1000u);
  // Gaussian errors: 99.73 % within 3σ, 68.3 % within 1σ. With ~1500
  // correlated quantities "every one within 3σ" would fail by chance
  // (expected ~4 outside); 99 % and 4σ for all are the testable forms.
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);
  EXPECT_GT(FractionWithin(z, 1.0), 0.60);
  EXPECT_LT(FractionWithin(z, 1.0), 0.76);
  // Check points: RMSE consistent with the precision the adjustment
  // predicts for them (within a factor 2 either way for 10 points).
  ASSERT_EQ(r.check_points.count, 10);
  Eigen::Vector3d predicted = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    if (sim.block.points[i].kind != PointKind::kCheck) continue;
    predicted += r.point_sigma[i].cwiseAbs2();
    ++n;
  }
  predicted = (predicted / n).cwiseSqrt();
  const double rmse[3] = {r.check_points.rmse_x, r.check_points.rmse_y, r.check_points.rmse_z};
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(rmse[a], 2.0 * predicted[a]) << "axis " << a;
    EXPECT_GT(rmse[a], 0.4 * predicted[a]) << "axis " << a;
  }
  EXPECT_TRUE(r.flagged.size() <= 3u) << r.flagged.size() << " flagged without gross errors";
}

TEST(Adjustment, UniversalAndRigorousResidualsConvergeToTheSameSolution) {
  SimulatedBlock a = SimulateFrameBlock(SmallBlock(12));
  SimulatedBlock b = a;
  AdjustOptions options = Quiet();
  AdjustResult ra, rb;
  std::string error;
  options.residual = ResidualKind::kUniversal;
  ASSERT_TRUE(Adjust(options, &a.block, &ra, &error)) << error;
  options.residual = ResidualKind::kRigorous;
  ASSERT_TRUE(Adjust(options, &b.block, &rb, &error)) << error;
  EXPECT_GT(ra.table_refreshes + ra.table_builds, 0);
  EXPECT_EQ(rb.table_builds, 0);
  // Final costs equal to 1e-8 relative (the frame tables are exact).
  EXPECT_NEAR(ra.summary.final_cost, rb.summary.final_cost, 1e-8 * rb.summary.final_cost);
  // Parameters equal to 1e-3 of their σ.
  for (size_t i = 0; i < a.block.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(a.block.points[i].Xbar[k] - b.block.points[i].Xbar[k]),
                1e-3 * rb.point_sigma[i][k])
          << "point " << a.block.points[i].id;
    }
  }
  for (size_t j = 0; j < a.block.images.size(); ++j) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(a.block.images[j].chain.F().params[k] - b.block.images[j].chain.F().params[k]),
                1e-3 * rb.image_position_sigma[j][k]);
    }
  }
}

TEST(Adjustment, SelfCalibrationRecoversInteriorOrientationAndK1) {
  FrameBlockOptions o = SmallBlock(13);
  o.strips = 3;
  SimulatedBlock sim = SimulateFrameBlock(o);
  // Start from a wrong calibration: c +20 px, principal point +5/-4 px,
  // k1 = 0 (the truth has -3e-11 px^-2, ~8 px at the format corner).
  for (Image& image : sim.block.images) {
    auto& F = image.chain.mutable_F_params();
    F[7] += 20.0;
    F[8] += 5.0;
    F[9] -= 4.0;
    auto& G = image.chain.mutable_G_params(0);
    G[0] = F[8];
    G[1] = F[9];
    G[2] = 0.0;
    image.chain.Refresh();
  }
  sim.block.cameras[0].freedom.free = {"c", "xp_H", "yp_H", "k1"};
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  ASSERT_TRUE(r.covariance_ok);
  const auto& truth_F = sim.truth.images[0].chain.F().params;
  const auto& truth_G = sim.truth.images[0].chain.G()[0].params;
  std::map<std::string, double> truth = {
      {"c", truth_F[7]}, {"xp_H", truth_F[8]}, {"yp_H", truth_F[9]}, {"k1", truth_G[2]}};
  int checked = 0;
  for (const ParamEstimate& e : r.camera_params) {
    auto t = truth.find(e.name);
    if (t == truth.end() || !e.free) continue;
    ++checked;
    ASSERT_GT(e.sigma, 0.0) << e.name;
    EXPECT_LT(std::abs(e.value - t->second), 3.0 * e.sigma)
        << e.name << " = " << e.value << " ± " << e.sigma << ", truth " << t->second;
  }
  EXPECT_EQ(checked, 4);
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
}

TEST(Adjustment, FreeNetworkConvergesWithMinimalConstraints) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(14));
  sim.block.param_priors.clear();
  for (ObjectPoint& p : sim.block.points) {
    if (p.kind == PointKind::kControl) p.kind = PointKind::kTie;
  }
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  EXPECT_TRUE(r.IsSolutionUsable());
  EXPECT_NE(r.datum.find("minimal constraints"), std::string::npos) << r.datum;
  EXPECT_NE(r.datum.find(sim.block.images[0].id), std::string::npos) << r.datum;
  // The image geometry alone fits the noise.
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
  EXPECT_TRUE(r.covariance_ok) << r.covariance_message;
  // The first image did not move.
  const std::vector<double> start = SimulateFrameBlock(SmallBlock(14)).block.images[0].chain.F().params;
  for (int k = 0; k < 7; ++k) EXPECT_EQ(sim.block.images[0].chain.F().params[k], start[k]);
}

TEST(Adjustment, RobustLossKeepsTheSolutionAndFlagsTheGrossErrors) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(15));
  SimulatedBlock clean = sim;
  std::mt19937 rng(99);
  std::set<int> injected;
  const int n = static_cast<int>(sim.block.observations.size());
  // A gross error can be located only in a point with enough rays: in a
  // two-ray point both observations share it. Inject into points seen by
  // four or more images, one error per point.
  std::vector<int> views(sim.block.points.size(), 0);
  for (const Observation& o : sim.block.observations) ++views[o.point];
  std::set<int> hit_points;
  std::uniform_int_distribution<int> pick(0, n - 1);
  while (static_cast<int>(injected.size()) < n / 100) {
    const int k = pick(rng);
    const int point = sim.block.observations[k].point;
    if (views[point] < 4 || !hit_points.insert(point).second) continue;
    injected.insert(k);
    // 15-40 px (30-80 σ) in a random direction.
    const double angle = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
    const double size = std::uniform_real_distribution<double>(15, 40)(rng);
    sim.block.observations[k].xp += size * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  SimulatedBlock plain = sim;  // the same gross errors, adjusted without the loss
  AdjustOptions options = Quiet();
  options.loss = LossKind::kHuber;
  options.flag_threshold = 4.0;  // ~0.2 false flags expected among ~3000 coordinates
  AdjustResult r, r_clean;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &r, &error)) << error;
  ASSERT_TRUE(Adjust(Quiet(), &clean.block, &r_clean, &error)) << error;
  const std::set<int> flagged(r.flagged.begin(), r.flagged.end());
  EXPECT_EQ(flagged, injected);
  // The robust solution stays within 3σ (of the clean solution's σ) of the truth.
  const std::vector<double> z = NormalisedErrors(sim, r_clean, sim.block);
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  // Without the loss the same errors pull the block away.
  AdjustResult r_plain;
  ASSERT_TRUE(Adjust(Quiet(), &plain.block, &r_plain, &error)) << error;
  EXPECT_GT(r_plain.sigma0, 3.0) << "the injected errors should be visible without the loss";
}

TEST(Adjustment, RefusesObservationsThatDoNotProject) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(16));
  // Move a point into the first camera's principal plane (ξ = 0).
  const Observation& o = sim.block.observations[0];
  const auto& F = sim.block.images[o.image].chain.F().params;
  sim.block.points[o.point].Xbar = Eigen::Vector3d(F[0], F[1], F[2]);
  AdjustResult r;
  std::string error;
  EXPECT_FALSE(Adjust(Quiet(), &sim.block, &r, &error));
  EXPECT_NE(error.find("do not project"), std::string::npos) << error;
  EXPECT_NE(error.find(sim.block.points[o.point].id), std::string::npos) << error;
}

TEST(Adjustment, OptionsAreChecked) {
  AdjustOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.linear_solver = "magic";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("magic"), std::string::npos);
  o = AdjustOptions{};
  o.loss_scale = -1;
  EXPECT_FALSE(o.Check(&error));
  ResidualKind kind;
  EXPECT_TRUE(ParseResidualKind("rigorous", &kind));
  EXPECT_EQ(kind, ResidualKind::kRigorous);
  EXPECT_FALSE(ParseResidualKind("fast", &kind));
  LossKind loss;
  EXPECT_TRUE(ParseLossKind("cauchy", &loss));
  EXPECT_EQ(loss, LossKind::kCauchy);
  EXPECT_FALSE(ParseLossKind("l1", &loss));
}

}  // namespace
}  // namespace uniat::adjust

namespace uniat::adjust {
namespace {

// The block seen through the paper's earth curvature + refraction U at its
// first point (R = 6371 km, k = 1.6e-5).
void WithCurvatureRefraction(Block* block) {
  std::shared_ptr<const models::ObjectTransform> U = models::MakeCurvatureRefractionTransform();
  const Eigen::Vector3d centre = block->points[0].Xbar;
  for (Image& image : block->images) {
    image.chain = models::ImageChain({{U, {centre[0], centre[1], 6371000.0, 1.6e-5}}},
                                     image.chain.F(), image.chain.G());
  }
}

// A block seen through the paper's earth curvature + refraction U: the
// tables are no longer exact (several segments per image), are rebuilt as
// the solver moves, and the universal residual must still land on the
// rigorous solution (to the table tolerance's effect, far below σ).
TEST(Adjustment, UniversalAndRigorousAgreeThroughANonLinearObjectSystem) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(17));
  WithCurvatureRefraction(&sim.block);
  sim.block.table_options.tolerance = 1e-4;  // px
  // A closed form this cheap would be evaluated directly (auto): tabulate it
  // to test the tables.
  sim.block.evaluation_mode = models::EvaluationMode::kTable;
  SimulatedBlock rigorous = sim;
  AdjustOptions options = Quiet();
  AdjustResult ru, rr;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &ru, &error)) << error;
  options.residual = ResidualKind::kRigorous;
  ASSERT_TRUE(Adjust(options, &rigorous.block, &rr, &error)) << error;
  int multi_segment = 0;
  for (int s : ru.segments) multi_segment += s > 1 ? 1 : 0;
  EXPECT_GT(multi_segment, 0) << "the curvature-refraction tables should need several segments";
  EXPECT_GT(ru.table_builds, static_cast<int>(sim.block.images.size()))
      << "tables are rebuilt as the orientation moves";
  // 1e-4 px of table error against σ = 0.5 px moves the solution by
  // ~2e-4 of its σ; 1e-2 σ leaves room for the segment switching.
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(sim.block.points[i].Xbar[k] - rigorous.block.points[i].Xbar[k]),
                1e-2 * rr.point_sigma[i][k])
          << "point " << sim.block.points[i].id;
    }
  }
  EXPECT_NEAR(ru.summary.final_cost, rr.summary.final_cost, 1e-4 * rr.summary.final_cost);
}

// Direct evaluation (the "table" of a cheap chain is the chain itself): the
// same residual lands on the rigorous solution to rounding, since both
// evaluate the same chain — only the derivatives' source differs.
TEST(Adjustment, DirectEvaluationEqualsRigorous) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(19));
  WithCurvatureRefraction(&sim.block);
  sim.block.evaluation_mode = models::EvaluationMode::kDirect;
  SimulatedBlock rigorous = sim;
  AdjustOptions options = Quiet();
  AdjustResult ru, rr;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &ru, &error)) << error;
  options.residual = ResidualKind::kRigorous;
  ASSERT_TRUE(Adjust(options, &rigorous.block, &rr, &error)) << error;
  ASSERT_EQ(ru.evaluation.size(), sim.block.images.size());
  for (size_t j = 0; j < sim.block.images.size(); ++j) {
    EXPECT_FALSE(ru.evaluation[j].table) << "image " << sim.block.images[j].id;
    EXPECT_EQ(ru.segments[j], 0);
  }
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(sim.block.points[i].Xbar[k] - rigorous.block.points[i].Xbar[k]),
                1e-4 * rr.point_sigma[i][k])
          << "point " << sim.block.points[i].id;
    }
  }
  EXPECT_NEAR(ru.summary.final_cost, rr.summary.final_cost, 1e-8 * rr.summary.final_cost);
}

// Auto: a frame block in a cartesian system is exact with one segment per
// image and tabulated; the paper's curvature + refraction (a closed form
// cheaper than a table lookup with its build amortised) is evaluated directly.
TEST(Adjustment, AutoEvaluationTabulatesExactFormsAndEvaluatesCheapChainsDirectly) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(23));
  SimulatedBlock curved = sim;
  AdjustOptions options = Quiet();
  options.compute_covariance = false;
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &r, &error)) << error;
  for (const models::EvaluationChoice& c : r.evaluation) {
    EXPECT_TRUE(c.table && c.exact) << c.reason;
  }
  WithCurvatureRefraction(&curved.block);
  ASSERT_TRUE(Adjust(options, &curved.block, &r, &error)) << error;
  int direct = 0;
  for (const models::EvaluationChoice& c : r.evaluation) direct += c.table ? 0 : 1;
  // Timing decides: allow the odd image to go the other way on a busy machine.
  EXPECT_GE(direct, static_cast<int>(0.75 * curved.block.images.size()));
}

}  // namespace
}  // namespace uniat::adjust

namespace uniat::adjust {
namespace {

// Attitude priors give the rotation datum of a free network: the first
// image's position (and one coordinate for the scale) is all that is fixed,
// and its own attitude prior stays an observation.
TEST(Adjustment, FreeNetworkTakesItsRotationFromAttitudePriors) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(14));
  sim.block.param_priors.clear();
  for (ObjectPoint& p : sim.block.points) {
    if (p.kind == PointKind::kControl) p.kind = PointKind::kTie;
  }
  for (size_t j = 0; j < sim.block.images.size(); ++j) {
    AttitudePrior prior;
    prior.image = static_cast<int>(j);
    const auto& t = sim.truth.images[j].chain.F().params;
    prior.q = Eigen::Vector4d(t[3], t[4], t[5], t[6]);
    prior.sigma = Eigen::Vector3d::Constant(1e-3);  // rad
    sim.block.attitude_priors.push_back(prior);
  }
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  EXPECT_TRUE(r.IsSolutionUsable());
  EXPECT_NE(r.datum.find("rotation from the attitude priors"), std::string::npos) << r.datum;
  EXPECT_GT(r.sigma0, 0.8);
  EXPECT_LT(r.sigma0, 1.2);
  // The first image's rotation was adjusted (its prior is an observation).
  const std::vector<double> start = SimulateFrameBlock(SmallBlock(14)).block.images[0].chain.F().params;
  double moved = 0.0;
  for (int k = 3; k < 7; ++k) moved += std::abs(sim.block.images[0].chain.F().params[k] - start[k]);
  EXPECT_GT(moved, 0.0);
}


// Whether each image's residuals take the "U fixed" shortcut, as Adjust lays
// the block out: true behind a Helmert U with its defaults (fixed), false
// once its scale is free, false behind a viewpoint-dependent U.
TEST(UFixedPerImage, FollowsTheObjectSystemsFreedomAndViewpoint) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(5));
  Block block = sim.block;
  std::shared_ptr<const models::ObjectTransform> helmert = models::MakeHelmertTransform();
  for (Image& image : block.images) {
    image.chain = models::ImageChain({{helmert, helmert->DefaultParams()}}, image.chain.F(),
                                     image.chain.G());
  }
  block.object_system_freedom.assign(1, ParamFreedom());
  std::vector<bool> u_fixed;
  std::string error;
  ASSERT_TRUE(UFixedPerImage(block, &u_fixed, &error)) << error;
  ASSERT_EQ(u_fixed.size(), block.images.size());
  for (bool f : u_fixed) EXPECT_TRUE(f);
  block.object_system_freedom[0].free = {"m"};
  ASSERT_TRUE(UFixedPerImage(block, &u_fixed, &error)) << error;
  for (bool f : u_fixed) EXPECT_FALSE(f) << "the scale m is an unknown";

  Block curved = sim.block;
  std::shared_ptr<const models::ObjectTransform> cr = models::MakeCurvatureRefractionTransform();
  for (Image& image : curved.images) {
    image.chain = models::ImageChain({{cr, {0.0, 0.0, 6371000.0, 1e-5}}}, image.chain.F(),
                                     image.chain.G());
  }
  curved.object_system_freedom.assign(1, ParamFreedom());
  ASSERT_TRUE(UFixedPerImage(curved, &u_fixed, &error)) << error;
  for (bool f : u_fixed) EXPECT_FALSE(f) << "the refraction term takes the viewpoint";
}

}  // namespace
}  // namespace uniat::adjust

namespace uniat::adjust {
namespace {

// Never σ = 0 for an unknown the adjustment did not determine: without the
// covariance every free unknown's σ is NaN (reported as nan / null), and the
// camera parameters the project fixes keep σ = 0 (known).
TEST(Adjust, SigmaIsNaNNotZeroWhereThePrecisionIsNotDetermined) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(5));
  AdjustOptions options = Quiet();
  options.compute_covariance = false;
  AdjustResult result;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &result, &error)) << error;
  for (const Eigen::Vector3d& s : result.point_sigma) EXPECT_TRUE(s.array().isNaN().all()) << s;
  for (const Eigen::Vector3d& s : result.image_position_sigma) EXPECT_TRUE(s.array().isNaN().all()) << s;
  for (const Eigen::Vector3d& s : result.image_rotation_sigma) EXPECT_TRUE(s.array().isNaN().all()) << s;
  int fixed = 0;
  for (const ParamEstimate& e : result.camera_params) {
    if (e.free) {
      EXPECT_TRUE(std::isnan(e.sigma)) << e.block << " " << e.name;
    } else {
      EXPECT_EQ(e.sigma, 0.0) << e.block << " " << e.name;
      ++fixed;
    }
  }
  EXPECT_GT(fixed, 0);
}

// A block simulated with the backward (photogrammetric) lens model: the
// observations are the truth's ideal points with B inverted (Newton), the
// adjustment forms its residuals in corrected coordinates, and the
// self-calibration recovers c, the principal point, k1 and the aspect
// within 3σ of the truth.
TEST(Adjustment, SelfCalibrationWithBackwardBrownRecoversTheTruth) {
  FrameBlockOptions o = SmallBlock(29);
  o.strips = 3;
  std::mt19937 rng(o.seed);
  Block truth = FrameBlockTruth(o, &rng);
  std::shared_ptr<const models::ImageCorrection> B = models::MakeBrownBackwardCorrection();
  // k1 = 3e-11 px^-2: ~9 px at the format corner; aspect 2e-4: ~1 px.
  const double k1 = 3.0e-11, aspect = 2.0e-4;
  for (Image& image : truth.images) {
    const std::vector<double>& F = image.chain.F().params;
    const std::vector<double> g = {F[8], F[9], k1, 0.0, 0.0, 2.0e-8, -1.0e-8, aspect, 0.0};
    image.chain = models::ImageChain(image.chain.U(), image.chain.F(), {{B, g}});
  }
  SimulatedBlock sim = ObserveTruth(truth, ObservationOptionsOf(o), &rng);
  for (Image& image : sim.block.images) {
    auto& F = image.chain.mutable_F_params();
    F[7] += 20.0;
    F[8] += 5.0;
    F[9] -= 4.0;
    auto& G = image.chain.mutable_G_params(0);
    G[0] = F[8];
    G[1] = F[9];
    G[2] = 0.0;
    G[7] = 0.0;
    image.chain.Refresh();
  }
  sim.block.cameras[0].freedom.free = {"c", "xp_H", "yp_H", "k1", "aspect"};
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  ASSERT_TRUE(r.covariance_ok);
  EXPECT_TRUE(r.residual_space_corrected);
  const auto& truth_F = sim.truth.images[0].chain.F().params;
  std::map<std::string, double> expected = {{"c", truth_F[7]}, {"xp_H", truth_F[8]},
                                            {"yp_H", truth_F[9]}, {"k1", k1},
                                            {"aspect", aspect}};
  int checked = 0;
  for (const ParamEstimate& e : r.camera_params) {
    auto t = expected.find(e.name);
    if (t == expected.end() || !e.free) continue;
    ++checked;
    ASSERT_GT(e.sigma, 0.0) << e.name;
    EXPECT_LT(std::abs(e.value - t->second), 3.0 * e.sigma)
        << e.name << " = " << e.value << " ± " << e.sigma << ", truth " << t->second;
  }
  EXPECT_EQ(checked, 5);
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
}

// Control with σ = 0 (DBAT, PhotoModeler): the coordinate is a constant of
// the problem — it stays at its reference to the last bit, is neither an
// unknown nor an observation (the redundancy is unchanged), and the datum
// line says so. Per coordinate: X, Y fixed with Z weighted.
TEST(Adjustment, ControlWithSigmaZeroIsFixedPerCoordinate) {
  SimulatedBlock weighted = SimulateFrameBlock(SmallBlock(31));
  SimulatedBlock fixed = weighted;
  int num_control = 0;
  for (ObjectPoint& p : fixed.block.points) {
    if (p.kind != PointKind::kControl) continue;
    p.sigma[0] = p.sigma[1] = 0.0;  // X, Y fixed, Z weighted
    if (num_control++ == 0) p.sigma[2] = 0.0;  // and one point fixed in all three
  }
  ASSERT_GT(num_control, 3);
  AdjustResult rw, rf;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &weighted.block, &rw, &error)) << error;
  ASSERT_TRUE(Adjust(Quiet(), &fixed.block, &rf, &error)) << error;
  EXPECT_EQ(rf.redundancy, rw.redundancy);
  EXPECT_EQ(rf.num_unknowns, rw.num_unknowns - (2 * num_control + 1));
  EXPECT_NE(rf.datum.find("σ = 0 fixed"), std::string::npos) << rf.datum;
  bool first = true;
  for (size_t i = 0; i < fixed.block.points.size(); ++i) {
    const ObjectPoint& p = fixed.block.points[i];
    if (p.kind != PointKind::kControl) continue;
    EXPECT_EQ(p.Xbar[0], p.reference[0]);
    EXPECT_EQ(p.Xbar[1], p.reference[1]);
    EXPECT_EQ(rf.point_sigma[i][0], 0.0);
    if (first) {
      EXPECT_EQ(p.Xbar[2], p.reference[2]);
    } else {
      EXPECT_NE(p.Xbar[2], p.reference[2]);  // weighted: adjusted
      EXPECT_GT(rf.point_sigma[i][2], 0.0);
    }
    first = false;
  }
  EXPECT_GT(rf.sigma0, 0.8);
  EXPECT_LT(rf.sigma0, 1.2);
}

// A free network whose scale comes from one measured distance (a scale
// bar): the minimal constraints leave the scale free, the distance is an
// observation with its residual reported, and another distance across the
// block comes out as the truth's, not the start values' scale.
TEST(Adjustment, FreeNetworkTakesItsScaleFromADistance) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock(37));
  sim.block.param_priors.clear();
  for (ObjectPoint& p : sim.block.points) {
    if (p.kind == PointKind::kControl) p.kind = PointKind::kTie;
  }
  // The two pairs of tie points farthest apart in X and in Y.
  int west = -1, east = -1, south = -1, north = -1;
  for (int i = 0; i < static_cast<int>(sim.truth.points.size()); ++i) {
    const Eigen::Vector3d& X = sim.truth.points[i].Xbar;
    if (west < 0 || X[0] < sim.truth.points[west].Xbar[0]) west = i;
    if (east < 0 || X[0] > sim.truth.points[east].Xbar[0]) east = i;
    if (south < 0 || X[1] < sim.truth.points[south].Xbar[1]) south = i;
    if (north < 0 || X[1] > sim.truth.points[north].Xbar[1]) north = i;
  }
  auto truth_distance = [&](int a, int b) {
    return (sim.truth.points[a].Xbar - sim.truth.points[b].Xbar).norm();
  };
  sim.block.distances.push_back({west, east, truth_distance(west, east), 0.001, 1});
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
  EXPECT_NE(r.datum.find("scale from 1 distance"), std::string::npos) << r.datum;
  ASSERT_EQ(r.distances.size(), 1u);
  EXPECT_LT(std::abs(r.distances[0].normalized), 3.0);
  EXPECT_NEAR(r.distances[0].v, truth_distance(west, east) - r.distances[0].adjusted, 1e-12);
  // Across the block the other way (~1 km): points good to ~0.1 m.
  const double across = (sim.block.points[south].Xbar - sim.block.points[north].Xbar).norm();
  EXPECT_NEAR(across, truth_distance(south, north), 0.3);
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
}

// The σ of every point against ceres::Covariance (SPARSE_QR) on the
// adjustment's own problem at the solution, and the redundancy numbers
// summing to the redundancy.
TEST(Adjust, PrecisionEqualsCeresCovarianceAndRedundancyNumbersSumToTheRedundancy) {
  FrameBlockOptions o = SmallBlock(31);
  o.tie_points = 150;
  SimulatedBlock sim = SimulateFrameBlock(o);
  AdjustOptions options = Quiet();
  std::vector<Eigen::Vector3d> reference;  // diag of ceres' covariance, per point
  options.at_solution = [&](ceres::Problem* problem, const std::vector<double*>& points,
                            const std::vector<double*>& others) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (double* p : points) pairs.push_back({p, p});
    ASSERT_TRUE(covariance.Compute(pairs, problem));
    for (double* p : points) {
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> C;
      covariance.GetCovarianceBlock(p, p, C.data());
      reference.push_back(C.diagonal());
    }
  };
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(options, &sim.block, &r, &error)) << error;
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  int compared = 0;
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    if (!r.point_sigma[i].allFinite()) continue;
    ASSERT_LT(static_cast<size_t>(compared), reference.size());
    const Eigen::Vector3d expected = r.sigma0 * reference[compared].cwiseSqrt();
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(r.point_sigma[i][a], expected[a], 1e-8 * expected[a]) << sim.block.points[i].id;
    }
    ++compared;
  }
  EXPECT_EQ(static_cast<size_t>(compared), reference.size());
  ASSERT_TRUE(r.reliability.computed);
  EXPECT_NEAR(r.reliability.sum_redundancy, r.redundancy, 1e-6 * r.redundancy);
  EXPECT_GT(r.reliability.min_redundancy_number, 0.0);
  EXPECT_LT(r.reliability.min_redundancy_number, 1.0);
  EXPECT_NEAR(r.reliability.delta0, 4.1321, 1e-4);
  // A clean block: no |w| beyond ~5 (P(|z| > 5.5) ~ 4e-8 per coordinate);
  // uncontrolled coordinates (r < 1e-3) have no w and are never snooped.
  EXPECT_LT(r.reliability.max_abs_w, 5.5);
  for (const ObservationResult& v : r.observations) {
    for (int a = 0; a < 2; ++a) {
      if (v.valid && v.r[a] < 1e-3) {
        EXPECT_TRUE(std::isnan(v.w[a]));
        EXPECT_TRUE(std::isinf(v.mdb[a]));
      }
    }
  }
  // The global test on a block with the a-priori σ's right.
  EXPECT_TRUE(r.reliability.global_test_passed) << r.reliability.chi2 << " " << r.reliability.chi2_critical;
}

// Baarda: a blunder of 5 MDB on one image coordinate is flagged, and iterated
// snooping removes it first; one of 0.5 MDB is not flagged.
TEST(Adjust, SnoopingFindsAFiveMdbBlunderAndNotAHalfMdbOne) {
  SimulatedBlock clean = SimulateFrameBlock(SmallBlock(32));
  Block start = clean.block;
  AdjustResult r0;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &clean.block, &r0, &error)) << error;
  ASSERT_TRUE(r0.reliability.computed);
  // An observation of good redundancy whose w is small without the blunder.
  int k = -1;
  for (size_t q = 0; q < r0.observations.size() && k < 0; ++q) {
    const ObservationResult& v = r0.observations[q];
    if (v.valid && v.r[0] > 0.5 && std::abs(v.w[0]) < 0.3) k = static_cast<int>(q);
  }
  ASSERT_GE(k, 0);
  const double mdb = r0.observations[k].mdb[0];
  EXPECT_NEAR(mdb, start.observations[k].sigma[0] * r0.reliability.delta0 / std::sqrt(r0.observations[k].r[0]),
              1e-12 * mdb);

  Block five = start;
  five.observations[k].xp[0] += 5.0 * mdb;
  AdjustOptions iterate = Quiet();
  iterate.snooping_iterate = true;
  AdjustResult r5;
  ASSERT_TRUE(AdjustWithSnooping(iterate, &five, &r5, &error)) << error;
  ASSERT_FALSE(r5.snooping_removed.empty());
  EXPECT_EQ(r5.snooping_removed[0].image, start.images[start.observations[k].image].id);
  EXPECT_EQ(r5.snooping_removed[0].point, start.points[start.observations[k].point].id);
  EXPECT_GT(r5.snooping_removed[0].w, r0.reliability.critical_w);
  EXPECT_TRUE(r5.reliability.snooped.empty());  // iterated until none is left

  Block half = start;
  half.observations[k].xp[0] += 0.5 * mdb;
  AdjustResult rh;
  ASSERT_TRUE(Adjust(Quiet(), &half, &rh, &error)) << error;
  EXPECT_FALSE(rh.observations[k].snooped) << rh.observations[k].w.transpose();
  EXPECT_LT(std::abs(rh.observations[k].w[0]), r0.reliability.critical_w);
}

// Förstner's iterated variance components recover a group whose a-priori σ
// is 3× wrong: the image coordinates (σ 3× too large), and the GNSS centres
// (σ 3× too small), each to ±10 %; the other groups stay near 1.
TEST(Adjust, VarianceComponentsRecoverAGroupWhoseSigmaIsThreeTimesWrong) {
  AdjustOptions options = Quiet();
  options.variance_components = true;
  {
    SimulatedBlock sim = SimulateFrameBlock(SmallBlock(33));
    for (Observation& o : sim.block.observations) o.sigma *= 3.0;
    AdjustResult r;
    std::string error;
    ASSERT_TRUE(AdjustWithVarianceComponents(options, &sim.block, &r, &error)) << error;
    ASSERT_FALSE(r.variance_components.empty());
    EXPECT_GT(r.variance_component_iterations, 0);
    for (const AdjustResult::VarianceComponent& g : r.variance_components) {
      if (g.group.rfind("image coordinates", 0) == 0) {
        EXPECT_NEAR(g.sigma_factor, 1.0 / 3.0, 0.1 / 3.0) << g.group;
      }
    }
  }
  {
    FrameBlockOptions o = SmallBlock(34);
    o.strips = 4;
    o.images_per_strip = 10;
    // GNSS coarser than the images determine the centres: nearly all of its
    // 120 observations are redundant (r ~ 1), so σ̂ of the group is known to
    // ~1/sqrt(2·120) = 6.5 %.
    o.gnss_sigma_m = 0.5;
    SimulatedBlock sim = SimulateFrameBlock(o);
    for (ParamPrior& p : sim.block.param_priors) p.sigma /= 3.0;
    AdjustResult r;
    std::string error;
    ASSERT_TRUE(AdjustWithVarianceComponents(options, &sim.block, &r, &error)) << error;
    bool found = false;
    double share = 0.0;
    for (const AdjustResult::VarianceComponent& g : r.variance_components) {
      share += g.redundancy / r.redundancy;
      if (g.group == "parameter priors (GNSS)") {
        found = true;
        EXPECT_NEAR(g.sigma_factor, 3.0, 0.3) << g.redundancy << " of " << g.observations;
      } else if (g.group.rfind("image coordinates", 0) == 0) {
        EXPECT_NEAR(g.sigma_factor, 1.0, 0.1) << g.group;
      }
    }
    EXPECT_TRUE(found);
    EXPECT_NEAR(share, 1.0, 1e-6);
  }
}

// A gauge left to the solver (BAL's way) gets no precision, decided before
// any work; a block rank-deficient beyond its datum (an image left with two
// observations and no GNSS centre: 4 equations for 6 unknowns) names the image in a warning, and every σ is NaN, never 0.
TEST(Adjust, NoPrecisionForAGaugeLeftToTheSolverAndTheUndeterminedImageIsNamed) {
  {
    SimulatedBlock sim = SimulateFrameBlock(SmallBlock(35));
    sim.block.param_priors.clear();
    for (ObjectPoint& p : sim.block.points) {
      if (p.kind == PointKind::kControl) p.kind = PointKind::kTie;
    }
    AdjustOptions options = Quiet();
    options.automatic_datum = false;
    bool reached = false;
    options.at_solution = [&](ceres::Problem*, const std::vector<double*>&,
                              const std::vector<double*>&) { reached = true; };
    AdjustResult r;
    std::string error;
    ASSERT_TRUE(Adjust(options, &sim.block, &r, &error)) << error;
    EXPECT_FALSE(r.covariance_ok);
    EXPECT_FALSE(reached) << "no work towards a precision the datum cannot have";
    EXPECT_NE(r.covariance_message.find("gauge left to the solver"), std::string::npos);
    EXPECT_FALSE(r.reliability.computed);
    for (const Eigen::Vector3d& s : r.point_sigma) EXPECT_TRUE(s.array().isNaN().all());
  }
  {
    SimulatedBlock sim = SimulateFrameBlock(SmallBlock(36));
    const int j = 3;
    int kept = 0;
    std::vector<Observation> observations;
    for (const Observation& o : sim.block.observations) {
      if (o.image == j && ++kept > 2) continue;
      observations.push_back(o);
    }
    sim.block.observations = observations;
    std::vector<ParamPrior> priors;  // and no GNSS centre for it
    for (const ParamPrior& p : sim.block.param_priors) {
      if (p.image != j) priors.push_back(p);
    }
    sim.block.param_priors = priors;
    AdjustResult r;
    std::string error;
    ASSERT_TRUE(Adjust(Quiet(), &sim.block, &r, &error)) << error;
    EXPECT_FALSE(r.covariance_ok);
    EXPECT_NE(r.covariance_message.find("of image " + sim.block.images[j].id), std::string::npos)
        << r.covariance_message;
    bool warned = false;
    for (const std::string& w : r.warnings) warned = warned || w.find("not determined") != std::string::npos;
    EXPECT_TRUE(warned);
    for (const Eigen::Vector3d& s : r.image_position_sigma) EXPECT_TRUE(s.array().isNaN().all()) << s;
    for (const Eigen::Vector3d& s : r.point_sigma) EXPECT_TRUE(s.array().isNaN().all()) << s;
  }
}

}  // namespace
}  // namespace uniat::adjust
