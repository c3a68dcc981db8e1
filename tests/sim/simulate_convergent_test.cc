// The convergent close-range simulator (sim/simulate_convergent.h), run
// with the built-in frame camera (the fisheye block runs it with the plugin:
// tests/plugins): geometry of the rings, observations of the truth within
// the noise, the error paths, and an adjustment that recovers the truth.

#include "sim/simulate_convergent.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "models/taking/frame_model.h"
#include "models/generated_model.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

// A wide-angle frame camera: 1600 x 1200 px, c = 600 px (106° across).
ConvergentBlockOptions FrameOptions(uint32_t seed) {
  ConvergentBlockOptions o;
  o.camera_truth = {{"c", 600.0}, {"xp_H", 3.0}, {"yp_H", -2.0}};
  o.seed = seed;
  return o;
}

std::shared_ptr<const models::TakingModel> Frame() {
  return std::make_shared<models::FrameModel>();
}

Eigen::Matrix3d R(const std::vector<double>& p) {
  double r[9];
  models::RotationFromQuaternion(&p[3], r);
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
}

TEST(SimulateConvergentBlock, RingsAimedAtTheObject) {
  const ConvergentBlockOptions o = FrameOptions(3);
  SimulatedBlock sim;
  std::string error;
  ASSERT_TRUE(SimulateConvergentBlock(o, Frame(), &sim, &error)) << error;
  ASSERT_EQ(sim.truth.images.size(), 16u);
  ASSERT_EQ(sim.block.images.size(), 16u);
  EXPECT_EQ(sim.truth.images[0].id, "101");
  EXPECT_EQ(sim.truth.images[15].id, "208");
  for (size_t j = 0; j < sim.truth.images.size(); ++j) {
    const auto& p = sim.truth.images[j].chain.F().params;
    const Eigen::Vector3d eye(p[0], p[1], p[2]);
    EXPECT_NEAR(std::hypot(eye[0], eye[1]), o.ring_radius_m, 1e-12);
    EXPECT_NEAR(eye[2], j < 8 ? 2.0 : 3.5, 1e-12);
    // The optical axis −z' points at the target within the aim jitter
    // (2° σ per axis: 5 σ of the angle).
    const Eigen::Vector3d axis = -R(p).col(2);
    const double angle = std::acos(axis.dot((o.target - eye).normalized()));
    EXPECT_LT(angle, 5.0 * std::sqrt(3.0) * o.aim_jitter_deg * M_PI / 180.0) << j;
    // Even images upright (x' horizontal, y' upwards), odd ones rolled by
    // 90° (y' horizontal), up to the jitter (sin 14° = 0.25).
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const double x_up = R(p).col(0).dot(up), y_up = R(p).col(1).dot(up);
    if (j % 2 == 0) {
      EXPECT_LT(std::abs(x_up), 0.25) << j;
      EXPECT_GT(y_up, 0.5) << j;
    } else {
      EXPECT_LT(std::abs(y_up), 0.25) << j;
      EXPECT_GT(std::abs(x_up), 0.5) << j;
    }
    // Camera parameters of the truth by name, start values the same when
    // camera_start is empty.
    EXPECT_EQ(p[7], 600.0);
    EXPECT_EQ(p[8], 3.0);
    EXPECT_EQ(sim.block.images[j].chain.F().params[7], 600.0);
  }
}

TEST(SimulateConvergentBlock, ObservationsAreTheTruthPlusNoise) {
  const ConvergentBlockOptions o = FrameOptions(4);
  SimulatedBlock sim;
  std::string error;
  ASSERT_TRUE(SimulateConvergentBlock(o, Frame(), &sim, &error)) << error;
  ASSERT_EQ(sim.truth.points.size(), sim.block.points.size());
  ASSERT_GT(sim.block.observations.size(), 1000u);
  std::vector<int> seen(sim.block.points.size(), 0);
  double sum2 = 0.0;
  for (const Observation& ob : sim.block.observations) {
    Eigen::Vector2d xp;
    ASSERT_TRUE(sim.truth.images[ob.image].chain.Project(sim.truth.points[ob.point].Xbar, &xp));
    const Eigen::Vector2d e = (ob.xp - xp) / o.image_sigma;
    EXPECT_LT(e.cwiseAbs().maxCoeff(), 5.5);
    sum2 += e.squaredNorm();
    EXPECT_GE(xp[0], o.extent[0]);
    EXPECT_LE(xp[0], o.extent[2]);
    EXPECT_GE(xp[1], o.extent[1]);
    EXPECT_LE(xp[1], o.extent[3]);
    EXPECT_EQ(ob.sigma, Eigen::Vector2d::Constant(o.image_sigma));
    ++seen[ob.point];
  }
  // RMS of the normalised noise 1 within its sampling error.
  EXPECT_NEAR(std::sqrt(sum2 / (2.0 * sim.block.observations.size())), 1.0, 0.05);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_GE(seen[i], 2) << sim.block.points[i].id;
  int control = 0, check = 0;
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    const ObjectPoint& p = sim.block.points[i];
    EXPECT_EQ(p.id, sim.truth.points[i].id);
    if (p.kind == PointKind::kControl) {
      ++control;
      EXPECT_EQ(p.sigma, Eigen::Vector3d::Constant(o.control_sigma_m));
      EXPECT_LT((p.reference - sim.truth.points[i].Xbar).cwiseAbs().maxCoeff(),
                5.0 * o.control_sigma_m);
    }
    check += p.kind == PointKind::kCheck ? 1 : 0;
    // Start values moved by the start σ.
    EXPECT_LT((p.Xbar - sim.truth.points[i].Xbar).cwiseAbs().maxCoeff(),
              6.0 * o.start_point_sigma_m);
  }
  EXPECT_GE(control, 8);
  EXPECT_EQ(check, o.check_points);
}

TEST(SimulateConvergentBlock, SeedDecides) {
  SimulatedBlock a, b, c;
  std::string error;
  ASSERT_TRUE(SimulateConvergentBlock(FrameOptions(5), Frame(), &a, &error));
  ASSERT_TRUE(SimulateConvergentBlock(FrameOptions(5), Frame(), &b, &error));
  ASSERT_TRUE(SimulateConvergentBlock(FrameOptions(6), Frame(), &c, &error));
  ASSERT_EQ(a.block.observations.size(), b.block.observations.size());
  for (size_t k = 0; k < a.block.observations.size(); ++k) {
    ASSERT_EQ(a.block.observations[k].xp, b.block.observations[k].xp);
  }
  EXPECT_NE(a.block.observations[0].xp, c.block.observations[0].xp);
  EXPECT_NE(a.description.find("seed 5"), std::string::npos) << a.description;
}

// A taking model without the exterior parameters the simulator sets.
struct NoCentreKernel {
  static constexpr const char* kName = "no-centre";
  static constexpr const char* kDescription = "test model without X0";
  static constexpr int kNumParams = 1;
  static constexpr bool kHasRatio = false;
  static std::vector<models::ParamInfo> Params() { return {{"a", "1", 0.0}}; }
  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    xp[0] = x[0];
    xp[1] = x[1];
    return true;
  }
  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    return false;
  }
};

TEST(SimulateConvergentBlock, Errors) {
  SimulatedBlock sim;
  std::string error;
  EXPECT_FALSE(SimulateConvergentBlock(
      FrameOptions(1), std::make_shared<models::GeneratedTakingModel<NoCentreKernel>>(), &sim,
      &error));
  EXPECT_EQ(error, "taking model 'no-centre' has no parameter 'X0'");
  ConvergentBlockOptions o = FrameOptions(1);
  o.camera_start = {{"focal", 500.0}};
  EXPECT_FALSE(SimulateConvergentBlock(o, Frame(), &sim, &error));
  EXPECT_EQ(error, "taking model 'frame' has no parameter 'focal'");
  EXPECT_FALSE(SimulateConvergentBlock(FrameOptions(1), nullptr, &sim, &error));
  EXPECT_EQ(error, "no taking model");
}

TEST(SimulateConvergentBlock, FrameBlockAdjustsToTheTruth) {
  ConvergentBlockOptions o = FrameOptions(7);
  o.camera_start = {{"c", 603.0}, {"xp_H", 0.0}, {"yp_H", 0.0}};
  o.free_camera_params = {"c", "xp_H", "yp_H"};
  SimulatedBlock sim;
  std::string error;
  ASSERT_TRUE(SimulateConvergentBlock(o, Frame(), &sim, &error)) << error;
  EXPECT_EQ(sim.block.cameras[0].freedom.free, o.free_camera_params);
  AdjustOptions options;
  options.progress = false;
  options.num_threads = 1;
  AdjustResult r;
  ASSERT_TRUE(Adjust(options, &sim.block, &r, &error)) << error;
  ASSERT_TRUE(r.IsSolutionUsable());
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_GT(r.sigma0, 0.93);
  EXPECT_LT(r.sigma0, 1.07);
  int z_total = 0, z_within = 0;
  for (size_t i = 0; i < sim.block.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double z = (sim.block.points[i].Xbar[a] - sim.truth.points[i].Xbar[a]) / r.point_sigma[i][a];
      ++z_total;
      z_within += std::abs(z) <= 3.0 ? 1 : 0;
      EXPECT_LT(std::abs(z), 4.5) << sim.block.points[i].id;
    }
  }
  EXPECT_GE(static_cast<double>(z_within) / z_total, 0.99);
  for (const ParamEstimate& e : r.camera_params) {
    const auto t = o.camera_truth.find(e.name);
    if (t == o.camera_truth.end()) continue;
    ASSERT_GT(e.sigma, 0.0) << e.name;
    EXPECT_LT(std::abs(e.value - t->second), 3.0 * e.sigma) << e.name;
  }
}

}  // namespace
}  // namespace uniat::adjust
