// Synthetic blocks in object systems (simulate_object_systems.h), adjusted
// and compared with their truth:
//   utm-block  with the rigorous map projection: σ0 ≈ 1, the adjusted
//              quantities within 3σ of the truth; as if UTM were cartesian:
//              check-point heights off far beyond the noise (earth
//              curvature); the paper's curvature correction removes most of it.
//   two-media  refraction modelled: underwater check points at the noise;
//              ignored: heights off by d·(N − 1)/N (the apparent depth is
//              d/N near the nadir); the water level recovered when free.

#include "sim/simulate_object_systems.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "adjust/compare.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/transforms/map_projection_transform.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

AdjustOptions Quiet() {
  AdjustOptions o;
  o.progress = false;
  o.num_threads = 1;
  return o;
}

// e/σ of points (X̄) and projection centres (x) against the truth.
std::vector<double> NormalisedErrors(const SimulatedBlock& sim, const AdjustResult& r,
                                     const Block& adjusted) {
  std::vector<double> z;
  for (size_t i = 0; i < adjusted.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      z.push_back((adjusted.points[i].Xbar[a] - sim.truth.points[i].Xbar[a]) / r.point_sigma[i][a]);
    }
  }
  for (size_t j = 0; j < adjusted.images.size(); ++j) {
    const auto& p = adjusted.images[j].chain.F().params;
    const auto& t = sim.truth.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) z.push_back((p[a] - t[a]) / r.image_position_sigma[j][a]);
  }
  return z;
}

double FractionWithin(const std::vector<double>& z, double k) {
  int n = 0;
  for (double v : z) n += std::abs(v) <= k ? 1 : 0;
  return static_cast<double>(n) / z.size();
}

// RMS of the height errors of the check points, and their mean σ.
void CheckHeights(const SimulatedBlock& sim, const Block& adjusted, const AdjustResult& r,
                  double* rmse, double* mean_sigma) {
  double s2 = 0.0, s = 0.0;
  int n = 0;
  for (size_t i = 0; i < adjusted.points.size(); ++i) {
    if (adjusted.points[i].kind != PointKind::kCheck) continue;
    const double e = adjusted.points[i].Xbar[2] - sim.truth.points[i].Xbar[2];
    s2 += e * e;
    s += r.point_sigma[i][2];
    ++n;
  }
  ASSERT_GT(n, 5);
  *rmse = std::sqrt(s2 / n);
  *mean_sigma = s / n;
}

// The block with its object system replaced by `U` (empty: X̄ taken as
// cartesian), centres carried over as the files give them (in X̄).
Block WithObjectSystem(const Block& block,
                       const std::vector<models::Stage<models::ObjectTransform>>& U) {
  Block out = block;
  out.object_system_freedom.assign(U.size(), ParamFreedom{});
  for (Image& image : out.images) {
    const Eigen::Vector3d centre = ObjectCentre(image);
    models::Stage<models::TakingModel> F = image.chain.F();
    Eigen::Vector3d x;
    EXPECT_TRUE(models::CentreToCartesian(U, centre, &x));
    EXPECT_TRUE(F.model->SetProjectionCentre(F.params.data(), x));
    image.chain = models::ImageChain(U, F, image.chain.G());
  }
  return out;
}

TEST(UtmBlock, RigorousMapProjectionRecoversTheTruthAndCurvatureShowsWithoutIt) {
  const UtmBlockOptions options;
  const SimulatedBlock sim = SimulateUtmBlock(options);
  ASSERT_EQ(sim.block.images.size(), 45u);
  const models::Box extent = [&] {
    models::Box b = models::Box::Empty();
    for (const auto& p : sim.truth.points) b.Extend(p.Xbar);
    return b;
  }();
  EXPECT_GT(extent.size()[0], 9000.0) << "about 10 km";
  EXPECT_GT(extent.size()[1], 6000.0);

  // Rigorous: U = UTM -> geodetic -> local east-north-up.
  Block rigorous = sim.block;
  AdjustResult rr;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &rigorous, &rr, &error)) << error;
  EXPECT_GT(rr.sigma0, 0.9);
  EXPECT_LT(rr.sigma0, 1.1);
  const std::vector<double> z = NormalisedErrors(sim, rr, rigorous);
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);
  double rmse_rigorous, sigma_z;
  CheckHeights(sim, rigorous, rr, &rmse_rigorous, &sigma_z);
  EXPECT_GT(rmse_rigorous, 0.4 * sigma_z);
  EXPECT_LT(rmse_rigorous, 2.0 * sigma_z);
  // Table or chain is a timed choice (it flipped under load); what does not
  // depend on the machine: a table meeting the tolerance was formed, and the
  // choice was between the two costs.
  for (const auto& c : rr.evaluation) {
    EXPECT_TRUE(c.met_tolerance) << c.reason;
    EXPECT_GT(c.segments, 0) << c.reason;
    EXPECT_TRUE(c.reason.rfind("table ", 0) == 0 || c.reason.rfind("chain ", 0) == 0) << c.reason;
  }

  // UTM taken as cartesian: earth curvature (~d²/2R: 2 m at 5 km) bends the
  // heights between the corner control far beyond the noise.
  Block flat = WithObjectSystem(sim.block, {});
  AdjustResult rf;
  ASSERT_TRUE(Adjust(Quiet(), &flat, &rf, &error)) << error;
  double rmse_flat, ignored;
  CheckHeights(sim, flat, rf, &rmse_flat, &ignored);
  EXPECT_GT(rmse_flat, 2.5 * rmse_rigorous);
  EXPECT_GT(rmse_flat, 3.0 * sigma_z);

  // The paper's curvature correction at the block centre with the Gaussian
  // radius there (no refraction was simulated: k = 0).
  double lat0, lon0;
  ASSERT_TRUE(models::UtmToGeodetic(options.zone, options.north, options.centre_easting_m,
                                    options.centre_northing_m, &lat0, &lon0));
  std::shared_ptr<const models::ObjectTransform> cr = models::MakeCurvatureRefractionTransform();
  Block curved = WithObjectSystem(
      sim.block, {{cr,
                   {options.centre_easting_m, options.centre_northing_m,
                    models::GaussianRadiusOfCurvature(lat0), 0.0}}});
  AdjustResult rc;
  ASSERT_TRUE(Adjust(Quiet(), &curved, &rc, &error)) << error;
  // What the report states: each system against the rigorous one, after a
  // similarity transform: earth curvature (≈ d²/2R, 2 m at 5 km) without U,
  // millimetres with the paper's correction.
  const auto& utm = sim.block.images[0].chain.U();
  const ObjectSystemDifference d_flat = CompareObjectSystems(flat, utm);
  const ObjectSystemDifference d_curved = CompareObjectSystems(curved, utm);
  const ObjectSystemDifference d_same = CompareObjectSystems(rigorous, utm);
  ASSERT_TRUE(d_flat.error.empty()) << d_flat.error;
  EXPECT_GT(d_flat.max_vertical, 1.5);
  EXPECT_LT(d_curved.max_vertical, 0.02);
  EXPECT_LT(d_curved.max_horizontal, 0.2) << "the grid's scale varies by 4e-5 over the block";
  EXPECT_LT(d_same.max_vertical, 1e-9);
  EXPECT_LT(d_same.max_horizontal, 1e-9);
  double rmse_curved;
  CheckHeights(sim, curved, rc, &rmse_curved, &ignored);
  EXPECT_LT(rmse_curved - rmse_rigorous, 0.2 * (rmse_flat - rmse_rigorous))
      << "curvature correction: " << rmse_curved << " m, rigorous " << rmse_rigorous
      << " m, none " << rmse_flat << " m";
}

TEST(TwoMediaBlock, RefractionModelledMatchesNoiseAndIgnoredShowsTheApparentDepth) {
  const TwoMediaBlockOptions options;
  const SimulatedBlock sim = SimulateTwoMediaBlock(options);
  int underwater_checks = 0;
  for (const auto& p : sim.truth.points) {
    if (p.kind == PointKind::kCheck) {
      EXPECT_LT(p.Xbar[2], options.water_level_m - options.depth_min_m + 1e-9);
      ++underwater_checks;
    }
    if (p.kind == PointKind::kControl) {
      EXPECT_GT(p.Xbar[2], options.water_level_m);
    }
  }
  EXPECT_GE(underwater_checks, 10);

  Block modelled = sim.block;
  AdjustResult rm;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &modelled, &rm, &error)) << error;
  EXPECT_GT(rm.sigma0, 0.9);
  EXPECT_LT(rm.sigma0, 1.1);
  double rmse, sigma_z;
  CheckHeights(sim, modelled, rm, &rmse, &sigma_z);
  EXPECT_GT(rmse, 0.4 * sigma_z);
  EXPECT_LT(rmse, 2.0 * sigma_z);
  EXPECT_GE(FractionWithin(NormalisedErrors(sim, rm, modelled), 3.0), 0.99);

  // Refraction ignored: the bottom appears at its apparent depth, ≈ d/N
  // near the nadir, so heights come out too high by ≈ d·(N − 1)/N.
  Block ignored = WithObjectSystem(sim.block, {});
  AdjustResult ri;
  ASSERT_TRUE(Adjust(Quiet(), &ignored, &ri, &error)) << error;
  const double N = options.refractive_index;
  double ratio_sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < ignored.points.size(); ++i) {
    if (ignored.points[i].kind != PointKind::kCheck) continue;
    const double depth = options.water_level_m - sim.truth.points[i].Xbar[2];
    const double e = ignored.points[i].Xbar[2] - sim.truth.points[i].Xbar[2];
    EXPECT_GT(e, 10.0 * sigma_z) << ignored.points[i].id << " depth " << depth;
    ratio_sum += e / (depth * (N - 1.0) / N);
    ++n;
  }
  const double mean_ratio = ratio_sum / n;
  EXPECT_GT(mean_ratio, 0.8);
  EXPECT_LT(mean_ratio, 1.25);

  // The water level free: recovered within 3σ (started 0.3 m off).
  Block free_level = sim.block;
  free_level.object_system_freedom.assign(1, ParamFreedom{});
  free_level.object_system_freedom[0].free = {"z_w"};
  for (Image& image : free_level.images) {
    image.chain.mutable_U_params(0)[0] = options.water_level_m + 0.3;
    image.chain.Refresh();
  }
  AdjustResult rz;
  ASSERT_TRUE(Adjust(Quiet(), &free_level, &rz, &error)) << error;
  bool found = false;
  for (const ParamEstimate& p : rz.camera_params) {
    if (p.name != "z_w") continue;
    found = true;
    ASSERT_TRUE(p.free);
    ASSERT_GT(p.sigma, 0.0);
    EXPECT_LT(std::abs(p.value - options.water_level_m), 3.0 * p.sigma)
        << "z_w = " << p.value << " ± " << p.sigma;
  }
  EXPECT_TRUE(found);
}

// The cylinder block: adjusted in developed coordinates with the axis,
// radius and zero azimuth free (started off the truth): points and cylinder
// parameters within 3σ of the truth; the cartesian points are the developed
// ones through the adjusted cylinder (checked by the formula itself).
TEST(CylinderBlock, DevelopedAdjustmentRecoversPointsAndAxis) {
  const CylinderBlockOptions options;
  const SimulatedBlock sim = SimulateCylinderBlock(options);
  ASSERT_EQ(sim.block.images.size(), 48u);
  Block block = sim.block;
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &block, &r, &error)) << error;
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
  std::vector<double> z = NormalisedErrors(sim, r, block);
  const std::vector<double>& truth = sim.truth.images[0].chain.U()[0].params;
  const std::vector<std::string> names = {"Cx", "Cy", "Cz", "rho", "Omega", "Phi", "Kappa"};
  int found = 0;
  for (const ParamEstimate& p : r.camera_params) {
    for (size_t q = 0; q < names.size(); ++q) {
      if (p.name != names[q]) continue;
      ++found;
      ASSERT_TRUE(p.free) << p.name;
      ASSERT_GT(p.sigma, 0.0) << p.name;
      EXPECT_LT(std::abs(p.value - truth[q]), 3.0 * p.sigma)
          << p.name << " = " << p.value << " ± " << p.sigma << ", truth " << truth[q];
    }
  }
  EXPECT_EQ(found, 7);
  // Every image shares the one adjusted cylinder.
  const std::vector<double>& U = block.images[0].chain.U()[0].params;
  for (const Image& image : block.images) EXPECT_EQ(image.chain.U()[0].params, U);
  // The positions after the first (fixed) image contribute NaN σ: skip them.
  z.erase(std::remove_if(z.begin(), z.end(), [](double v) { return !std::isfinite(v); }), z.end());
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);

  double E[9];
  models::RotationFromOmegaPhiKappa(U[4], U[5], U[6], E);
  for (const ObjectPoint& p : block.points) {
    Eigen::Vector3d x;
    ASSERT_TRUE(models::CentreToCartesian(block.images[0].chain.U(), p.Xbar, &x));
    const double s = p.Xbar[0], h = p.Xbar[1], d = p.Xbar[2], rho = U[3];
    for (int m = 0; m < 3; ++m) {
      const double expected = U[m] + (rho + d) * (std::cos(s / rho) * E[3 * m] +
                                                  std::sin(s / rho) * E[3 * m + 1]) +
                              h * E[3 * m + 2];
      EXPECT_NEAR(x[m], expected, 1e-9) << p.id;
    }
    Eigen::Vector3d back;
    ASSERT_TRUE(models::CentreToObject(block.images[0].chain.U(), x, &back));
    EXPECT_LT((back - p.Xbar).norm(), 1e-9) << p.id;
  }
}

}  // namespace
}  // namespace uniat::adjust
