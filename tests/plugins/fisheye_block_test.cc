// The shipped fisheye block (data/synthetic/fisheye-block), adjusted by the
// library with the universal residual after loading the fisheye plugin,
// against its truth files (never against numbers it printed once): every
// adjusted point, projection centre, rotation and camera parameter within
// the adjustment's own σ of the truth.

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "adjust/adjustment.h"
#include "io/project.h"
#include "io/text_table.h"
#include "models/plugin.h"
#include "models/registry.h"
#include "models/rotation.h"

namespace uniat {
namespace {

constexpr double kDeg = M_PI / 180.0;
const std::string kBlock = std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/fisheye-block";

class FisheyeBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    ASSERT_TRUE(models::LoadPlugin(UNIAT_FISHEYE_PLUGIN, &models::DefaultRegistry(), &error))
        << error;
  }
};

std::map<std::string, std::vector<double>> TruthTable(const std::string& file, size_t fields) {
  std::map<std::string, std::vector<double>> out;
  const std::string path = kBlock + "/" + file;
  for (const io::TableRow& row : io::ReadTable(path)) {
    EXPECT_GE(row.fields.size(), fields) << path << ":" << row.line;
    std::vector<double> v;
    for (size_t i = 1; i < fields; ++i) v.push_back(io::ParseNumber(path, row, i, "value"));
    out[row.fields[0]] = v;
  }
  return out;
}

double FractionWithin(const std::vector<double>& z, double k) {
  int n = 0;
  for (double v : z) n += std::abs(v) <= k ? 1 : 0;
  return static_cast<double>(n) / z.size();
}

TEST_F(FisheyeBlock, UniversalAdjustmentRecoversTheTruthWithinItsSigma) {
  io::Project project = io::ReadProject(kBlock + "/project.json");
  adjust::Block& block = project.block;
  ASSERT_EQ(block.images.size(), 16u);
  ASSERT_EQ(block.images[0].chain.F().model->name(), "fisheye");
  adjust::AdjustOptions options = project.adjust_options;
  ASSERT_EQ(options.residual, adjust::ResidualKind::kUniversal);
  options.progress = false;
  options.num_threads = 1;
  adjust::AdjustResult r;
  std::string error;
  ASSERT_TRUE(adjust::Adjust(options, &block, &r, &error)) << error;
  ASSERT_TRUE(r.IsSolutionUsable());
  EXPECT_EQ(r.summary.termination_type, ceres::CONVERGENCE);
  EXPECT_LE(r.summary.iterations.size(), 10u);
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  // σ0 of a correctly weighted adjustment (redundancy ~12000: 1 ± 0.013 at 2σ).
  EXPECT_GT(r.sigma0, 0.95);
  EXPECT_LT(r.sigma0, 1.05);

  // Normalised errors e/σ of points, centres and ω φ κ against the truth.
  const auto truth_points = TruthTable("truth_points.txt", 4);
  const auto truth_images = TruthTable("truth_images.txt", 7);
  std::vector<double> z;
  ASSERT_EQ(truth_points.size(), block.points.size());
  for (size_t i = 0; i < block.points.size(); ++i) {
    const std::vector<double>& t = truth_points.at(block.points[i].id);
    for (int a = 0; a < 3; ++a) z.push_back((block.points[i].Xbar[a] - t[a]) / r.point_sigma[i][a]);
  }
  ASSERT_EQ(truth_images.size(), block.images.size());
  for (size_t j = 0; j < block.images.size(); ++j) {
    const std::vector<double>& t = truth_images.at(block.images[j].id);
    const auto& p = block.images[j].chain.F().params;
    for (int a = 0; a < 3; ++a) z.push_back((p[a] - t[a]) / r.image_position_sigma[j][a]);
    double q_true[4], opk_true[3], opk[3];
    models::QuaternionFromOmegaPhiKappa(t[3] * kDeg, t[4] * kDeg, t[5] * kDeg, q_true);
    models::OmegaPhiKappaFromQuaternion(q_true, &opk_true[0], &opk_true[1], &opk_true[2]);
    models::OmegaPhiKappaFromQuaternion(&p[3], &opk[0], &opk[1], &opk[2]);
    for (int a = 0; a < 3; ++a) {
      z.push_back(std::remainder(opk[a] - opk_true[a], 2.0 * M_PI) / r.image_rotation_sigma[j][a]);
    }
  }
  ASSERT_GT(z.size(), 1400u);
  // As adjustment_test: 99 % within 3σ (Gaussian 99.73 %), all within 4.5σ.
  EXPECT_GE(FractionWithin(z, 3.0), 0.99);
  EXPECT_GE(FractionWithin(z, 4.5), 1.0);
  EXPECT_GT(FractionWithin(z, 1.0), 0.60);
  EXPECT_LT(FractionWithin(z, 1.0), 0.76);

  // The self-calibrated camera: each of c, xp_H, yp_H within 3σ.
  std::ifstream in(kBlock + "/truth_cameras.json");
  const nlohmann::json cameras = nlohmann::json::parse(in);
  const nlohmann::json& truth = cameras.at(0).at("params");
  int checked = 0;
  for (const adjust::ParamEstimate& e : r.camera_params) {
    if (!truth.contains(e.name)) continue;
    ASSERT_TRUE(e.free) << e.name;
    ASSERT_GT(e.sigma, 0.0) << e.name;
    const double t = truth.at(e.name).get<double>();
    EXPECT_LT(std::abs(e.value - t), 3.0 * e.sigma)
        << e.name << " = " << e.value << " ± " << e.sigma << ", truth " << t;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
  // Check points: RMSE of the order the adjustment predicts (a few mm).
  ASSERT_EQ(r.check_points.count, 6);
  EXPECT_LT(r.check_points.rmse_x, 0.003);
  EXPECT_LT(r.check_points.rmse_y, 0.003);
  EXPECT_LT(r.check_points.rmse_z, 0.003);
}

TEST_F(FisheyeBlock, ProjectNeedsThePlugin) {
  // Without the plugin the model is unknown: a one-line read error naming
  // the file (here: a registry with the built-ins only).
  models::ModelRegistry builtins;
  models::RegisterBuiltinModels(&builtins);
  try {
    io::ReadProject(kBlock + "/project.json", builtins);
    FAIL() << "read a fisheye project without the plugin";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("project.json"), std::string::npos) << what;
    EXPECT_NE(what.find("fisheye"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace uniat
