// The pushbroom stereo pair (simulate_satellite.h), adjusted and compared
// with its truth:
//   - geometry: ±27° off nadir from 830 km, ~60 km nadir swath, the start
//     values off the truth in the adjustable coefficients only;
//   - universal residual (ephemeris and attitude as weighted observations):
//     σ0 ≈ 1, points and orbit positions C0 within 3σ, attitude and C1
//     within 3 prior σ, check-point RMSE at the predicted σ;
//   - rigorous residual: the same solution (< 1e-3 σ), and the universal
//     residual through forced segment tables too;
//   - as shipped (C0 C1 fixed, attitude free, no priors): converges, σ0 ≈ 1,
//     points within 3σ;
//   - mixed block: two strips of aerial frame images over the scene centre,
//     adjusted together with the pair (no special case): σ0 ≈ 1, within
//     3σ, and the check points under the frames improve several-fold.

#include "sim/simulate_satellite.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "models/taking/line_scanner/pushbroom_model.h"

namespace uniat::adjust {
namespace {

using PB = models::PushbroomKernel;

AdjustOptions Quiet(ResidualKind residual = ResidualKind::kUniversal) {
  AdjustOptions o;
  o.progress = false;
  o.num_threads = 1;
  o.residual = residual;
  return o;
}

// e/σ of the points (X̄) and of the images' projection centres (x) against
// the truth.
std::vector<double> NormalisedErrors(const SimulatedBlock& sim, const AdjustResult& r,
                                     const Block& adjusted) {
  std::vector<double> z;
  for (size_t i = 0; i < adjusted.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      z.push_back((adjusted.points[i].Xbar[a] - sim.truth.points[i].Xbar[a]) / r.point_sigma[i][a]);
    }
  }
  for (size_t j = 0; j < adjusted.images.size(); ++j) {
    Eigen::Vector3d e, t;
    const auto& F = adjusted.images[j].chain.F();
    const auto& Ft = sim.truth.images[j].chain.F();
    EXPECT_TRUE(F.model->ProjectionCentre(F.params.data(), &e, nullptr));
    EXPECT_TRUE(Ft.model->ProjectionCentre(Ft.params.data(), &t, nullptr));
    for (int a = 0; a < 3; ++a) z.push_back((e[a] - t[a]) / r.image_position_sigma[j][a]);
  }
  return z;
}

double FractionWithin(const std::vector<double>& z, double k) {
  int n = 0;
  for (double v : z) n += std::abs(v) <= k ? 1 : 0;
  return static_cast<double>(n) / z.size();
}

// RMSE (per axis, m) of the check points whose id starts with `prefix`, and
// their predicted σ (RMS of the a-posteriori σ).
void CheckPoints(const SimulatedBlock& sim, const Block& adjusted, const AdjustResult& r,
                 const std::string& prefix, Eigen::Vector3d* rmse, Eigen::Vector3d* predicted,
                 int* count) {
  Eigen::Vector3d e2 = Eigen::Vector3d::Zero(), s2 = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < adjusted.points.size(); ++i) {
    if (adjusted.points[i].kind != PointKind::kCheck || adjusted.points[i].id.rfind(prefix, 0) != 0) {
      continue;
    }
    e2 += (adjusted.points[i].Xbar - sim.truth.points[i].Xbar).cwiseAbs2();
    s2 += r.point_sigma[i].cwiseAbs2();
    ++n;
  }
  *count = n;
  *rmse = (e2 / std::max(n, 1)).cwiseSqrt();
  *predicted = (s2 / std::max(n, 1)).cwiseSqrt();
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

TEST(PushbroomPair, GeometryIsTheSpotLikeAcrossTrackStereoPair) {
  const PushbroomPairOptions options;
  const SimulatedBlock sim = SimulatePushbroomPair(options);
  ASSERT_EQ(sim.block.images.size(), 2u);
  ASSERT_EQ(sim.truth.images.size(), 2u);
  int control = 0, check = 0, tie = 0;
  for (const ObjectPoint& p : sim.block.points) {
    control += p.kind == PointKind::kControl;
    check += p.kind == PointKind::kCheck;
    tie += p.kind == PointKind::kTie;
  }
  EXPECT_EQ(control, options.control_points) << "every GCP in both images";
  EXPECT_EQ(check, options.check_points) << "every check point in both images";
  EXPECT_GE(tie, 270) << "most tie points in both images";
  EXPECT_EQ(sim.block.observations.size(), 2u * sim.block.points.size());
  // Both passes see the scene centre at their centre line and sample, from
  // 830 km, at ±27° off nadir (the roll about the flight direction).
  for (int j = 0; j < 2; ++j) {
    const auto& p = sim.truth.images[j].chain.F().params;
    const Eigen::Vector3d C0(p[PB::kC0x], p[PB::kC0y], p[PB::kC0z]);
    EXPECT_NEAR(C0.z(), options.altitude_m, 25000.0) << "ENU height ≈ H (earth curvature)";
    const double off_nadir =
        std::acos((C0 - Eigen::Vector3d(0.0, 0.0, -6.37e6)).normalized().dot(C0.normalized()));
    EXPECT_NEAR(off_nadir / (M_PI / 180.0), options.roll_deg, 0.5);
    EXPECT_NEAR(std::hypot(p[PB::kC1x], p[PB::kC1y]), 7440.0, 20.0) << "m/s, circular at 830 km";
    Eigen::Vector2d ls;
    ASSERT_TRUE(sim.truth.images[j].chain.Project(
        Eigen::Vector3d(options.centre_easting_m, options.centre_northing_m, 750.0), &ls));
    EXPECT_NEAR(ls[0], 0.5 * (options.lines - 1), 30.0);
    EXPECT_NEAR(ls[1], 0.5 * (options.samples - 1), 30.0);
  }
  // Swath: the nadir swath p·samples/c·H ≈ 60 km; at 27° the line sees
  // 1/cos²η ≈ 1.26 times that across track.
  const auto& p = sim.truth.images[0].chain.F().params;
  const double nadir_swath = options.p_m * options.samples / options.c_m * options.altitude_m;
  EXPECT_NEAR(nadir_swath, 60000.0, 1000.0);
  Eigen::Vector3d a, b;
  ASSERT_TRUE(models::PushbroomModel::ImageToGround(p.data(), 0.5 * (options.lines - 1), 0.0, 750.0, &a));
  ASSERT_TRUE(models::PushbroomModel::ImageToGround(p.data(), 0.5 * (options.lines - 1),
                                                    options.samples - 1.0, 750.0, &b));
  EXPECT_GT((a - b).norm(), 1.15 * nadir_swath);
  EXPECT_LT((a - b).norm(), 1.45 * nadir_swath);
  // The start values differ from the truth in the adjustable coefficients
  // only (ephemeris and attitude noise), by about their σ.
  for (int j = 0; j < 2; ++j) {
    const auto& s = sim.block.images[j].chain.F().params;
    const auto& t = sim.truth.images[j].chain.F().params;
    for (int i = 0; i < PB::kNumParams; ++i) {
      const bool noisy = (i >= PB::kC0x && i <= PB::kC1z) || i == PB::kOmega0 || i == PB::kOmega1 ||
                         i == PB::kPhi0 || i == PB::kPhi1 || i == PB::kKappa0 || i == PB::kKappa1;
      if (!noisy) {
        EXPECT_EQ(s[i], t[i]) << "parameter " << i;
      } else {
        EXPECT_NE(s[i], t[i]) << "parameter " << i;
      }
    }
    EXPECT_LT(std::abs(s[PB::kC0x] - t[PB::kC0x]), 5.0 * options.start_position_sigma_m);
    EXPECT_LT(std::abs(s[PB::kOmega0] - t[PB::kOmega0]), 5.0 * options.start_angle_sigma_rad);
  }
}

TEST(PushbroomPair, UniversalAndRigorousResidualsRecoverTheTruth) {
  const PushbroomPairOptions options;
  const SimulatedBlock sim = SimulatePushbroomPair(options);
  std::string error;

  Block universal = sim.block;
  AdjustResult ru;
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(Adjust(Quiet(), &universal, &ru, &error)) << error;
  const double t_universal = Seconds(t0);
  ASSERT_TRUE(ru.IsSolutionUsable()) << ru.summary.BriefReport();
  ASSERT_TRUE(ru.covariance_ok) << ru.covariance_message;
  EXPECT_GT(ru.sigma0, 0.9);
  EXPECT_LT(ru.sigma0, 1.1);
  const std::vector<double> z = NormalisedErrors(sim, ru, universal);
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);
  // The attitude coefficients: AdjustResult has σ only for the centres, so
  // against their prior σ (≥ the a-posteriori σ: a weaker test) — the
  // adjusted ω0 φ0 κ0 ω1 φ1 κ1 and C1 are nearer the truth than 3 prior σ.
  double worst_attitude = 0.0;
  for (int j = 0; j < 2; ++j) {
    const auto& p = universal.images[j].chain.F().params;
    const auto& t = sim.truth.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) {
      worst_attitude = std::max(
          {worst_attitude,
           std::abs(p[PB::kOmega0 + 3 * a] - t[PB::kOmega0 + 3 * a]) / options.start_angle_sigma_rad,
           std::abs(p[PB::kOmega1 + 3 * a] - t[PB::kOmega1 + 3 * a]) / options.start_rate_sigma_radps,
           std::abs(p[PB::kC1x + a] - t[PB::kC1x + a]) / options.start_velocity_sigma_mps});
    }
  }
  EXPECT_LT(worst_attitude, 3.0) << "largest |adjusted − true| / prior σ of the attitude and C1";
  Eigen::Vector3d rmse, predicted;
  int n = 0;
  CheckPoints(sim, universal, ru, "CHK", &rmse, &predicted, &n);
  ASSERT_EQ(n, options.check_points);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(rmse[a], 0.3 * predicted[a]) << "axis " << a;
    EXPECT_LT(rmse[a], 2.0 * predicted[a]) << "axis " << a;
  }
  for (size_t j = 0; j < ru.evaluation.size(); ++j) {
    std::cout << "image " << universal.images[j].id << ": "
              << (ru.evaluation[j].table ? "table" : "direct") << ", "
              << ru.evaluation[j].segments << " segments, " << ru.evaluation[j].reason << "\n";
  }

  Block rigorous = sim.block;
  AdjustResult rr;
  t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(Adjust(Quiet(ResidualKind::kRigorous), &rigorous, &rr, &error)) << error;
  const double t_rigorous = Seconds(t0);
  ASSERT_TRUE(rr.IsSolutionUsable());
  EXPECT_NEAR(rr.sigma0, ru.sigma0, 1e-3 * ru.sigma0);
  double worst = 0.0;
  for (size_t i = 0; i < universal.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(universal.points[i].Xbar[a] - rigorous.points[i].Xbar[a]) /
                                  ru.point_sigma[i][a]);
    }
  }
  EXPECT_LT(worst, 1e-3) << "largest |X_universal − X_rigorous| / σ";
  double worst_centre = 0.0;
  for (size_t j = 0; j < universal.images.size(); ++j) {
    const auto& pu = universal.images[j].chain.F().params;
    const auto& pr = rigorous.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) {
      worst_centre = std::max(worst_centre, std::abs(pu[PB::kC0x + a] - pr[PB::kC0x + a]) /
                                                ru.image_position_sigma[j][a]);
    }
  }
  EXPECT_LT(worst_centre, 1e-3) << "largest |C0_universal − C0_rigorous| / σ";

  // The universal residual through segment tables (forced: auto evaluates
  // the pushbroom chain directly, see above): the tables' 0.001 px
  // tolerance is ~3e-3 of the image σ.
  Block tabulated = sim.block;
  tabulated.evaluation_mode = models::EvaluationMode::kTable;
  AdjustResult rt;
  t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(Adjust(Quiet(), &tabulated, &rt, &error)) << error;
  const double t_table = Seconds(t0);
  ASSERT_TRUE(rt.IsSolutionUsable());
  double worst_table = 0.0;
  for (size_t i = 0; i < tabulated.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      worst_table = std::max(worst_table, std::abs(tabulated.points[i].Xbar[a] - rigorous.points[i].Xbar[a]) /
                                              ru.point_sigma[i][a]);
    }
  }
  for (size_t j = 0; j < rt.evaluation.size(); ++j) {
    EXPECT_TRUE(rt.evaluation[j].table);
    EXPECT_LE(rt.table_max_error[j], 1.5e-3) << "px";
    std::cout << "image " << tabulated.images[j].id << " (forced table): " << rt.segments[j]
              << " segments, max error " << rt.table_max_error[j] << " px\n";
  }
  EXPECT_LT(worst_table, 1e-3) << "largest |X_table − X_rigorous| / σ";
  std::cout << "pushbroom pair: sigma0 " << ru.sigma0 << " (rigorous " << rr.sigma0 << "), "
            << ru.summary.iterations.size() << " / " << rr.summary.iterations.size()
            << " iterations; check points (" << n << ") RMSE E N h " << rmse.transpose()
            << " m, predicted " << predicted.transpose() << " m; attitude/C1 within "
            << worst_attitude << " prior sigma; C0 sigma "
            << ru.image_position_sigma[0].transpose() << " m; universal - rigorous: points "
            << worst << " sigma, C0 " << worst_centre << " sigma; time universal " << t_universal
            << " s (solve " << ru.seconds << " s), rigorous " << t_rigorous << " s (solve "
            << rr.seconds << " s); forced tables: points " << worst_table << " sigma, "
            << t_table << " s (solve " << rt.seconds << " s, " << rt.table_builds << " builds)\n";
}

// The alternative to the ephemeris priors (fix_ephemeris; `uniat simulate
// pushbroom-pair` writes the priors, tests/io/project_adjustment_test.cc
// ShippedPushbroomPair): C0 C1 fixed at the noisy ephemeris, the attitude
// offsets and rates free without priors; they absorb the position error (a
// 10 m shift and a 1.2e-5 rad rotation differ by ~1 % across the 4° field
// of view), so the points still come out at the noise.
TEST(PushbroomPair, EphemerisFixedAttitudeFree) {
  PushbroomPairOptions options;
  options.ephemeris_priors = false;
  options.fix_ephemeris = true;
  const SimulatedBlock sim = SimulatePushbroomPair(options);
  EXPECT_TRUE(sim.block.param_priors.empty());
  Block block = sim.block;
  AdjustResult r;
  std::string error;
  ASSERT_TRUE(Adjust(Quiet(), &block, &r, &error)) << error;
  ASSERT_EQ(r.summary.termination_type, ceres::CONVERGENCE) << r.summary.BriefReport();
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_GT(r.sigma0, 0.9);
  EXPECT_LT(r.sigma0, 1.1);
  std::vector<double> z;
  for (size_t i = 0; i < block.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      z.push_back((block.points[i].Xbar[a] - sim.truth.points[i].Xbar[a]) / r.point_sigma[i][a]);
    }
  }
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);
  Eigen::Vector3d rmse, predicted;
  int n = 0;
  CheckPoints(sim, block, r, "CHK", &rmse, &predicted, &n);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(rmse[a], 0.3 * predicted[a]) << "axis " << a;
    EXPECT_LT(rmse[a], 2.0 * predicted[a]) << "axis " << a;
  }
  // C0 did not move.
  for (int j = 0; j < 2; ++j) {
    for (int i = PB::kC0x; i <= PB::kC1z; ++i) {
      EXPECT_EQ(block.images[j].chain.F().params[i], sim.block.images[j].chain.F().params[i]);
    }
  }
  std::cout << "ephemeris fixed: sigma0 " << r.sigma0 << ", " << r.summary.iterations.size()
            << " iterations, check points RMSE " << rmse.transpose() << " m, predicted "
            << predicted.transpose() << " m\n";
}

TEST(PushbroomPair, MixedWithAerialFrameImagesAdjustsTogether) {
  PushbroomPairOptions options;
  options.frame_images = 6;
  const SimulatedBlock sim = SimulatePushbroomPair(options);
  ASSERT_EQ(sim.block.images.size(), 8u);
  ASSERT_EQ(sim.block.cameras.size(), 2u);
  int frame_checks = 0;
  for (const ObjectPoint& p : sim.block.points) {
    frame_checks += p.id.rfind("FCHK", 0) == 0;
  }
  ASSERT_EQ(frame_checks, options.frame_check_points) << "every check point under the frames kept";
  std::string error;
  Block mixed = sim.block;
  AdjustResult rm;
  ASSERT_TRUE(Adjust(Quiet(), &mixed, &rm, &error)) << error;
  ASSERT_TRUE(rm.IsSolutionUsable());
  ASSERT_TRUE(rm.covariance_ok) << rm.covariance_message;
  EXPECT_GT(rm.sigma0, 0.9);
  EXPECT_LT(rm.sigma0, 1.1);
  const std::vector<double> z = NormalisedErrors(sim, rm, mixed);
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);

  // The same block without the frame images: the pair alone.
  Block pair = sim.block;
  SimulatedBlock sim_pair = sim;
  {
    std::vector<Observation> obs;
    for (const Observation& o : pair.observations) {
      if (o.image < 2) obs.push_back(o);
    }
    pair.observations = obs;
    pair.images.resize(2);
    pair.param_priors.clear();
    pair.cameras.resize(1);
    sim_pair.truth.images.resize(2);
  }
  AdjustResult rp;
  ASSERT_TRUE(Adjust(Quiet(), &pair, &rp, &error)) << error;
  Eigen::Vector3d rmse_mixed, predicted_mixed, rmse_pair, predicted_pair;
  int n = 0;
  CheckPoints(sim, mixed, rm, "FCHK", &rmse_mixed, &predicted_mixed, &n);
  CheckPoints(sim_pair, pair, rp, "FCHK", &rmse_pair, &predicted_pair, &n);
  ASSERT_EQ(n, options.frame_check_points);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(predicted_mixed[a], 0.2 * predicted_pair[a]) << "axis " << a;
    EXPECT_LT(rmse_mixed[a], 0.3 * rmse_pair[a]) << "axis " << a;
    EXPECT_LT(rmse_mixed[a], 2.5 * predicted_mixed[a]) << "axis " << a;
  }
  for (size_t j = 0; j < rm.evaluation.size(); ++j) {
    std::cout << "image " << mixed.images[j].id << ": " << (rm.evaluation[j].table ? "table" : "direct")
              << ", " << rm.evaluation[j].segments << " segments, " << rm.evaluation[j].reason << "\n";
  }
  std::cout << "mixed block: sigma0 " << rm.sigma0 << "; check points under the frames (" << n
            << ") RMSE E N h " << rmse_mixed.transpose() << " m (predicted "
            << predicted_mixed.transpose() << "), pair alone " << rmse_pair.transpose()
            << " m (predicted " << predicted_pair.transpose() << "), " << rm.seconds << " s\n";
}

}  // namespace
}  // namespace uniat::adjust
