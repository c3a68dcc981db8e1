// sim/simulate_rpc.h: the RPC fit to the pushbroom pair (error at the
// check grid), the delivery (file RPC + bias = the pushbroom truth), and the
// pair adjusted as written by io::WriteRpcProject and read back by
// io::ReadProject: bias free (σ0 ≈ 1, bias within 3σ, check points at the
// noise level) and bias fixed at 0 (check points at the bias level, σ0 ≫ 1).

#include "sim/simulate_rpc.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "io/project.h"
#include "io/rpc_writer.h"
#include "io_test_util.h"
#include "models/taking/rpc_model.h"

namespace uniat::adjust {
namespace {

using RK = models::RpcKernel;

const char* const kBiasNames[6] = {"line_a0",   "line_a_sample",   "line_a_line",
                                   "sample_b0", "sample_b_sample", "sample_b_line"};

TEST(FitRpc, FitErrorIsWellBelowAHundredthOfAPixel) {
  const RpcPairOptions options;
  const SimulatedRpcPair pair = SimulateRpcPair(options);
  ASSERT_EQ(pair.fits.size(), 2u);
  for (const RpcFitResult& fit : pair.fits) {
    std::cout << "RPC fit: max " << fit.max_error_px << " px, RMS " << fit.rms_error_px
              << " px at " << fit.check_points << " check nodes\n";
    EXPECT_EQ(fit.check_points, 14 * 14 * 6);
    EXPECT_LT(fit.max_error_px, 0.01);
    EXPECT_GT(fit.max_error_px, 0.0);
  }
}

// A target that is exactly an RPC00B (a ratio of cubics) is fitted exactly.
TEST(FitRpc, ReproducesAnRpcTarget) {
  const RpcPairOptions options;
  const SimulatedRpcPair pair = SimulateRpcPair(options);
  const models::ImageChain& chain = pair.sim.block.images[0].chain;  // bias 0
  auto target = [&](const Eigen::Vector3d& X, Eigen::Vector2d* xp) { return chain.Project(X, xp); };
  RpcFitResult fit;
  std::string error;
  ASSERT_TRUE(FitRpc(target, chain.U()[0].params, options.pushbroom.centre_easting_m,
                     options.pushbroom.centre_northing_m, 20000.0, 100.0, 1200.0, options.fit,
                     &fit, &error))
      << error;
  EXPECT_LT(fit.max_error_px, 1e-6);
}

TEST(FitRpc, FailsWhereTheTargetFails) {
  const std::vector<double> Up = {33, 1};
  RpcFitResult fit;
  std::string error;
  auto never = [](const Eigen::Vector3d&, Eigen::Vector2d*) { return false; };
  EXPECT_FALSE(FitRpc(never, Up, 680000, 5320000, 1000, 0, 100, RpcFitOptions(), &fit, &error));
  EXPECT_NE(error.find("the target fails at grid node"), std::string::npos) << error;
  RpcFitOptions small;
  small.grid_horizontal = 3;
  auto ok = [](const Eigen::Vector3d& X, Eigen::Vector2d* xp) {
    *xp = X.head<2>();
    return true;
  };
  EXPECT_FALSE(FitRpc(ok, Up, 680000, 5320000, 1000, 0, 100, small, &fit, &error));
  EXPECT_NE(error.find("at least"), std::string::npos) << error;
}

// The delivered file RPC + the true bias = the pushbroom truth (to the fit
// error) at every simulated point; the file alone is off by the bias.
TEST(SimulateRpcPair, FilePlusBiasIsThePushbroomTruth) {
  const RpcPairOptions options;
  const SimulatedRpcPair pair = SimulateRpcPair(options);
  const SimulatedBlock pushbroom = SimulatePushbroomPair(options.pushbroom);
  ASSERT_EQ(pair.sim.truth.points.size(), pushbroom.truth.points.size());
  double worst = 0.0, least_bias = 1e300;
  for (const Observation& o : pair.sim.block.observations) {
    const Eigen::Vector3d& X = pair.sim.truth.points[o.point].Xbar;
    Eigen::Vector2d truth, rpc, file;
    ASSERT_TRUE(pushbroom.truth.images[o.image].chain.Project(X, &truth));
    ASSERT_TRUE(pair.sim.truth.images[o.image].chain.Project(X, &rpc));
    ASSERT_TRUE(pair.sim.block.images[o.image].chain.Project(X, &file));
    worst = std::max(worst, (rpc - truth).cwiseAbs().maxCoeff());
    least_bias = std::min(least_bias, (file - truth).norm());
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(least_bias, 1.0);
  EXPECT_EQ(pair.sim.block.observations.size(), pushbroom.block.observations.size());
  EXPECT_NE(pair.sim.description.find("rpc-pair"), std::string::npos);
}

// The pair written as a project (RPC files beside it) and read back.
class RpcPairProject : public ::testing::Test {
 protected:
  io::Project Make(uint32_t seed, bool bias_fixed, RpcPairOptions options = RpcPairOptions()) {
    options.pushbroom.seed = seed;
    SimulatedRpcPair pair = SimulateRpcPair(options);
    if (bias_fixed) {
      pair.sim.block.cameras[0].freedom.fixed.assign(std::begin(kBiasNames), std::end(kBiasNames));
    }
    io::WriteRpcProject(dir_.path(), pair.sim.block, pair.sim.description);
    bias_ = options.bias;
    return io::ReadProject(dir_.File("project.json"));
  }

  AdjustResult Run(io::Project* project, bool covariance) {
    AdjustOptions options = project->adjust_options;
    options.progress = false;
    options.compute_covariance = covariance;
    AdjustResult result;
    std::string error;
    EXPECT_TRUE(Adjust(options, &project->block, &result, &error)) << error;
    EXPECT_TRUE(result.IsSolutionUsable());
    return result;
  }

  static Eigen::Vector3d CheckPointSigmaRms(const io::Project& p, const AdjustResult& r) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < p.block.points.size(); ++i) {
      if (p.block.points[i].kind != PointKind::kCheck) continue;
      sum += r.point_sigma[i].cwiseProduct(r.point_sigma[i]);
      ++n;
    }
    return (sum / std::max(n, 1)).cwiseSqrt();
  }

  uniat::testing::ScopedTempDir dir_;
  std::array<std::array<double, 6>, 2> bias_;
};

TEST_F(RpcPairProject, BiasFreeRecoversTheBiasAndCheckPointsReachTheNoiseLevel) {
  io::Project project = Make(17, false);
  ASSERT_EQ(project.block.images.size(), 2u);
  EXPECT_EQ(project.block.images[0].chain.F().model->name(), "rpc-affine");
  const AdjustResult r = Run(&project, true);
  const Eigen::Vector3d sigma = CheckPointSigmaRms(project, r);
  std::cout << "rpc-pair, bias free: sigma0 " << r.sigma0 << ", check RMSE E N h "
            << r.check_points.rmse_x << " " << r.check_points.rmse_y << " "
            << r.check_points.rmse_z << " m (a-posteriori sigma RMS " << sigma.transpose()
            << " m), " << r.check_points.count << " check points\n";
  EXPECT_GT(r.sigma0, 0.85);
  EXPECT_LT(r.sigma0, 1.15);
  EXPECT_EQ(r.check_points.count, 10);
  EXPECT_LT(r.check_points.rmse_x, 3.0 * sigma[0]);
  EXPECT_LT(r.check_points.rmse_y, 3.0 * sigma[1]);
  EXPECT_LT(r.check_points.rmse_z, 3.0 * sigma[2]);

  // σ of the bias estimates over more realisations (and the adjustment's
  // own σ checked against that spread): the seed-17 estimate (the shipped data's)
  // within 3σ of the truth and the mean of all within 4σ/√21 (testing each
  // of 21 × 16 estimates at 3σ would fail about once by chance). The
  // shifts a0, b0 act at (line_r, sample_r) = 0, the image corner, and
  // correlate with the affine terms; the bias at the image centre
  // (LINE_OFF, SAMP_OFF) is what the block determines best: better than
  // one observation (0.3 px).
  constexpr int kRuns = 20;
  double est[kRuns + 1][2][8];  // the six terms, then the centre bias (line, sample)
  auto take = [&](const io::Project& p, int run) {
    for (int k = 0; k < 2; ++k) {
      const std::vector<double>& q = p.block.images[k].chain.F().params;
      for (int i = 0; i < 6; ++i) est[run][k][i] = q[i];
      const double l = q[RK::kLineOff], s = q[RK::kSampOff];
      est[run][k][6] = q[0] + q[1] * s + q[2] * l;
      est[run][k][7] = q[3] + q[4] * s + q[5] * l;
    }
  };
  take(project, 0);
  for (int run = 1; run <= kRuns; ++run) {
    io::Project p = Make(100 + run, false);
    Run(&p, false);
    take(p, run);
  }
  for (int k = 0; k < 2; ++k) {
    const std::vector<double>& q = project.block.images[k].chain.F().params;
    const double l = q[RK::kLineOff], s = q[RK::kSampOff];
    const double truth[8] = {bias_[k][0], bias_[k][1], bias_[k][2], bias_[k][3], bias_[k][4],
                             bias_[k][5], bias_[k][0] + bias_[k][1] * s + bias_[k][2] * l,
                             bias_[k][3] + bias_[k][4] * s + bias_[k][5] * l};
    for (int i = 0; i < 8; ++i) {
      double mean = 0.0, var = 0.0;
      for (int run = 0; run <= kRuns; ++run) mean += est[run][k][i] / (kRuns + 1);
      for (int run = 0; run <= kRuns; ++run) var += std::pow(est[run][k][i] - mean, 2) / kRuns;
      const double sd = std::sqrt(var);
      const std::string name = i < 6 ? kBiasNames[i] : i == 6 ? "line bias at the centre" : "sample bias at the centre";
      std::cout << "image " << k << " " << name << ": truth " << truth[i] << ", estimate "
                << est[0][k][i] << ", mean of " << kRuns + 1 << " " << mean << ", sigma " << sd << "\n";
      EXPECT_LT(std::abs(est[0][k][i] - truth[i]), 3.0 * sd) << "image " << k << " " << name;
      EXPECT_LT(std::abs(mean - truth[i]), 4.0 * sd / std::sqrt(kRuns + 1.0))
          << "image " << k << " " << name;
      if (i >= 6) EXPECT_LT(sd, 0.3);
      // The adjustment's own σ of the six terms agrees with their spread
      // over the realisations (21 runs: the spread itself is good to ~16 %).
      if (i < 6) {
        double sigma = 0.0;
        for (const ParamEstimate& e : r.image_params) {
          if (e.block == project.block.images[k].id && e.name == kBiasNames[i]) sigma = e.sigma;
        }
        EXPECT_GT(sigma, 0.6 * sd) << "image " << k << " " << name;
        EXPECT_LT(sigma, 1.6 * sd) << "image " << k << " " << name;
      }
    }
  }
}

TEST_F(RpcPairProject, BiasFixedLeavesCheckPointsAtTheBiasLevel) {
  io::Project free_project = Make(17, false);
  const AdjustResult free_r = Run(&free_project, false);
  io::Project project = Make(17, true);
  const AdjustResult r = Run(&project, false);
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 6; ++i) EXPECT_EQ(project.block.images[k].chain.F().params[i], 0.0);
  }
  const double worst = std::max({r.check_points.rmse_x, r.check_points.rmse_y, r.check_points.rmse_z});
  const double worst_free =
      std::max({free_r.check_points.rmse_x, free_r.check_points.rmse_y, free_r.check_points.rmse_z});
  std::cout << "rpc-pair, bias fixed at 0: sigma0 " << r.sigma0 << ", RMS image residual "
            << r.rms_image_residual << " px, check RMSE E N h " << r.check_points.rmse_x << " "
            << r.check_points.rmse_y << " " << r.check_points.rmse_z << " m (bias free: "
            << worst_free << " m)\n";
  EXPECT_GT(r.sigma0, 5.0);
  EXPECT_GT(worst, 5.0 * worst_free);
  EXPECT_GT(worst, 5.0);  // m; a pixel is ~10 m, the bias a few px
}

// Camera "rpc" (shifts only) on a shift-only bias: the shifts are
// recovered to a fraction of a pixel, σ0 ≈ 1.
TEST_F(RpcPairProject, ShiftOnlyModel) {
  RpcPairOptions options;
  options.affine = false;
  for (auto& b : options.bias) b[1] = b[2] = b[4] = b[5] = 0.0;
  io::Project project = Make(17, false, options);
  EXPECT_EQ(project.block.images[0].chain.F().model->name(), "rpc");
  const AdjustResult r = Run(&project, false);
  std::cout << "rpc-pair, shifts only: sigma0 " << r.sigma0 << ", check RMSE E N h "
            << r.check_points.rmse_x << " " << r.check_points.rmse_y << " "
            << r.check_points.rmse_z << " m\n";
  EXPECT_GT(r.sigma0, 0.85);
  EXPECT_LT(r.sigma0, 1.15);
  for (int k = 0; k < 2; ++k) {
    const std::vector<double>& q = project.block.images[k].chain.F().params;
    EXPECT_NEAR(q[RK::kLineA0], bias_[k][0], 0.3) << k;
    EXPECT_NEAR(q[RK::kSampleB0], bias_[k][3], 0.3) << k;
    EXPECT_EQ(q[RK::kLineASample], 0.0);  // fixed by the "rpc" model
  }
}

}  // namespace
}  // namespace uniat::adjust
