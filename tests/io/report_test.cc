// io/report.h: the adjustment's outputs.
//
// A small simulated block is written as a project, read back and adjusted
// for real (adjust::Adjust); WriteAdjustmentOutputs must then write exactly
// the five files, report.json must carry the documented keys with the
// AdjustResult's values (JSON doubles round-trip exactly), the tables one row
// per image / point / valid observation, and it must refuse to write into
// the folder of the inputs where the names collide, leaving it untouched.

#include "io/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/simulate.h"
#include "io/project.h"
#include "io/project_writer.h"
#include "io/rpc_file.h"
#include "io/text_table.h"
#include "io_test_util.h"
#include "models/transforms/map_projection_transform.h"
#include "models/rotation.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using nlohmann::json;
using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;

const std::vector<std::string> kOutputs = {"images.txt", "points.txt", "report.json", "report.md",
                                           "residuals.txt"};

// One adjusted project shared by the tests (the adjustment is the slow part).
class Adjusted : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    adjust::FrameBlockOptions o;
    o.strips = 2;
    o.images_per_strip = 4;
    o.tie_points = 120;
    o.check_points = 4;
    o.seed = 17;
    const adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(o);
    input_ = std::make_unique<ScopedTempDir>();
    WriteProject(input_->path(), sim.block, sim.description);
    project_ = std::make_unique<Project>(ReadProject(input_->File("project.json")));
    options_.progress = false;
    options_.num_threads = 1;
    result_ = std::make_unique<adjust::AdjustResult>();
    std::string error;
    ok_ = adjust::Adjust(options_, &project_->block, result_.get(), &error);
    error_ = error;
  }
  static void TearDownTestSuite() {
    result_.reset();
    project_.reset();
    input_.reset();
  }
  void SetUp() override {
    ASSERT_TRUE(ok_) << error_;
    ASSERT_TRUE(result_->IsSolutionUsable());
  }

  static std::map<std::string, std::string> Contents(const std::string& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      out[e.path().filename().string()] = ReadTextFile(e.path().string());
    }
    return out;
  }

  static std::unique_ptr<ScopedTempDir> input_;
  static std::unique_ptr<Project> project_;
  static adjust::AdjustOptions options_;
  static std::unique_ptr<adjust::AdjustResult> result_;
  static bool ok_;
  static std::string error_;
};
std::unique_ptr<ScopedTempDir> Adjusted::input_;
std::unique_ptr<Project> Adjusted::project_;
adjust::AdjustOptions Adjusted::options_;
std::unique_ptr<adjust::AdjustResult> Adjusted::result_;
bool Adjusted::ok_ = false;
std::string Adjusted::error_;

TEST_F(Adjusted, WritesTheFiveFilesAndNoTemporaries) {
  ScopedTempDir out;
  const std::string dir = out.File("a/b");  // created, parents included
  WriteAdjustmentOutputs(dir, *project_, options_, *result_);
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, kOutputs);
  // Written again into the same folder: replaced, still five files.
  WriteAdjustmentOutputs(dir, *project_, options_, *result_);
  EXPECT_EQ(Contents(dir).size(), 5u);
}

TEST_F(Adjusted, ReportJsonHasTheRequiredKeysWithTheResultsValues) {
  ScopedTempDir out;
  WriteAdjustmentOutputs(out.path(), *project_, options_, *result_);
  const json j = json::parse(ReadTextFile(out.File("report.json")));
  const adjust::AdjustResult& r = *result_;
  for (const char* key : {"sigma0", "iterations", "initial_cost", "final_cost",
                          "rms_image_residual", "check_points", "images"}) {
    ASSERT_TRUE(j.contains(key)) << key;
  }
  // nlohmann writes doubles in their shortest round-trip form: exact.
  EXPECT_EQ(j["sigma0"].get<double>(), r.sigma0);
  EXPECT_EQ(j["iterations"].get<int>(), static_cast<int>(r.summary.iterations.size()) - 1);
  EXPECT_EQ(j["initial_cost"].get<double>(), r.summary.initial_cost);
  EXPECT_EQ(j["final_cost"].get<double>(), r.summary.final_cost);
  EXPECT_EQ(j["rms_image_residual"].get<double>(), r.rms_image_residual);
  const json& cp = j["check_points"];
  for (const char* key : {"count", "rmse_x", "rmse_y", "rmse_z"}) {
    ASSERT_TRUE(cp.contains(key)) << key;
  }
  EXPECT_EQ(cp["count"].get<int>(), r.check_points.count);
  EXPECT_EQ(cp["count"].get<int>(), 4);  // the simulated block's check points
  EXPECT_EQ(cp["rmse_x"].get<double>(), r.check_points.rmse_x);
  EXPECT_EQ(cp["rmse_y"].get<double>(), r.check_points.rmse_y);
  EXPECT_EQ(cp["rmse_z"].get<double>(), r.check_points.rmse_z);
  ASSERT_TRUE(j["images"].is_array());
  ASSERT_EQ(j["images"].size(), r.images.size());
  ASSERT_EQ(r.images.size(), project_->block.images.size());
  for (size_t i = 0; i < r.images.size(); ++i) {
    const json& im = j["images"][i];
    EXPECT_EQ(im["id"].get<std::string>(), r.images[i].id);
    EXPECT_EQ(im["id"].get<std::string>(), project_->block.images[i].id);
    EXPECT_EQ(im["observations"].get<int>(), r.images[i].observations);
    EXPECT_EQ(im["rms"].get<double>(), r.images[i].rms);
  }
  // The values are the adjustment's own, not defaults: a converged
  // adjustment of a correctly weighted block has σ0 near 1 (redundancy
  // ~700: ±0.06 at 2σ; 0.8-1.2 is loose), a cost that fell, and image
  // residuals below the simulated σ = 0.5 px.
  EXPECT_GT(r.sigma0, 0.8);
  EXPECT_LT(r.sigma0, 1.2);
  EXPECT_LT(r.summary.final_cost, r.summary.initial_cost);
  EXPECT_GT(r.rms_image_residual, 0.0);
  EXPECT_LT(r.rms_image_residual, 0.5);
  // Timing and reliability (issue 13): the adjustment's own figures.
  const json& t = j["timing"];
  for (const char* key : {"read_s", "solve_s", "precision_s", "reliability_s", "write_s"}) {
    ASSERT_TRUE(t.contains(key)) << key;
  }
  EXPECT_EQ(t["solve_s"].get<double>(), r.seconds);
  EXPECT_EQ(t["precision_s"].get<double>(), r.precision_seconds);
  const json& rel = j["reliability"];
  ASSERT_TRUE(rel["computed"].get<bool>());
  for (const char* key : {"global_test", "flagged", "max_abs_w", "min_redundancy_number", "mdb_max"}) {
    ASSERT_TRUE(rel.contains(key)) << key;
  }
  EXPECT_EQ(rel["global_test"]["dof"].get<int>(), r.redundancy);
  EXPECT_NEAR(rel["sum_redundancy_numbers"].get<double>(), r.redundancy, 1e-6 * r.redundancy);
  // Check points one by one: adjusted − reference, and the 3-D RMSE.
  ASSERT_EQ(cp["points"].size(), 4u);
  double sum = 0.0;
  for (const json& p : cp["points"]) {
    const auto at = std::find_if(project_->block.points.begin(), project_->block.points.end(),
                                 [&](const adjust::ObjectPoint& q) { return q.id == p["id"]; });
    ASSERT_NE(at, project_->block.points.end());
    EXPECT_EQ(p["dz"].get<double>(), at->Xbar[2] - at->reference[2]);
    for (const char* d : {"dx", "dy", "dz"}) sum += p[d].get<double>() * p[d].get<double>();
  }
  EXPECT_NEAR(cp["rmse_3d"].get<double>(), std::sqrt(sum / 4.0), 1e-12);
  // The file is ReportJson of the same inputs (and the time it took to
  // write the other files).
  RunTiming timing;
  timing.write_s = t["write_s"].get<double>();
  EXPECT_EQ(j, ReportJson(*project_, options_, r, timing));
}

TEST_F(Adjusted, TablesHaveOneRowPerImagePointAndObservation) {
  ScopedTempDir out;
  WriteAdjustmentOutputs(out.path(), *project_, options_, *result_);
  const adjust::Block& b = project_->block;
  const adjust::AdjustResult& r = *result_;

  const std::vector<TableRow> images = ReadTable(out.File("images.txt"));
  ASSERT_EQ(images.size(), b.images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    ASSERT_EQ(images[i].fields.size(), 13u) << "id X0 Y0 Z0 omega phi kappa + 6 sigmas";
    EXPECT_EQ(images[i].fields[0], b.images[i].id);
    // 12 significant digits of the adjusted value (5e-12 relative).
    EXPECT_NEAR(std::stod(images[i].fields[1]), b.images[i].chain.F().params[0],
                1e-11 * std::abs(b.images[i].chain.F().params[0]));
    double omega, phi, kappa;
    models::OmegaPhiKappaFromQuaternion(&b.images[i].chain.F().params[3], &omega, &phi, &kappa);
    EXPECT_NEAR(std::stod(images[i].fields[6]) * M_PI / 180.0, kappa, 1e-10);  // deg, 12 digits
    // σX0 (6 digits).
    EXPECT_NEAR(std::stod(images[i].fields[7]), r.image_position_sigma[i][0],
                1e-5 * r.image_position_sigma[i][0]);
    EXPECT_GT(r.image_position_sigma[i][0], 0.0);
  }

  const std::vector<TableRow> points = ReadTable(out.File("points.txt"));
  ASSERT_EQ(points.size(), b.points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(points[i].fields.size(), 10u) << "id X Y Z sX sY sZ kind rays max_angle";
    int rays = 0;
    for (const adjust::Observation& o : b.observations) rays += o.point == static_cast<int>(i) ? 1 : 0;
    EXPECT_EQ(std::stoi(points[i].fields[8]), rays) << b.points[i].id;
    const double angle = std::stod(points[i].fields[9]);
    EXPECT_GE(angle, 0.0);
    EXPECT_LE(angle, 180.0);
    if (rays >= 2) EXPECT_GT(angle, 0.1) << "an aerial tie point's rays meet at an angle";
    EXPECT_EQ(points[i].fields[0], b.points[i].id);
    EXPECT_NEAR(std::stod(points[i].fields[3]), b.points[i].Xbar[2], 1e-9);  // ~200 m, 12 digits
    const char* kind = b.points[i].kind == adjust::PointKind::kControl ? "control"
                       : b.points[i].kind == adjust::PointKind::kCheck ? "check"
                                                                        : "tie";
    EXPECT_EQ(points[i].fields[7], kind);
  }

  const std::vector<TableRow> residuals = ReadTable(out.File("residuals.txt"));
  std::vector<int> valid;
  for (size_t k = 0; k < r.observations.size(); ++k) {
    if (r.observations[k].valid) valid.push_back(static_cast<int>(k));
  }
  ASSERT_EQ(residuals.size(), valid.size());
  ASSERT_EQ(valid.size(), b.observations.size()) << "every observation still projects";
  for (size_t n = 0; n < valid.size(); ++n) {
    const adjust::Observation& o = b.observations[valid[n]];
    const adjust::ObservationResult& res = r.observations[valid[n]];
    ASSERT_EQ(residuals[n].fields.size(), 10u) << "... flag r_x r_y w_x w_y";
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(std::stod(residuals[n].fields[6 + a]), res.r[a], 1e-5 * std::abs(res.r[a]) + 1e-12);
      if (std::isnan(res.w[a])) {  // an uncontrolled coordinate (r < 1e-3)
        EXPECT_EQ(residuals[n].fields[8 + a], "nan");
      } else {
        EXPECT_NEAR(std::stod(residuals[n].fields[8 + a]), res.w[a], 1e-5 * std::abs(res.w[a]) + 1e-12);
      }
    }
    EXPECT_EQ(residuals[n].fields[0], b.images[o.image].id);
    EXPECT_EQ(residuals[n].fields[1], b.points[o.point].id);
    // 6 significant digits, plus an absolute floor for tiny residuals.
    EXPECT_NEAR(std::stod(residuals[n].fields[2]), res.v[0], 1e-5 * std::abs(res.v[0]) + 1e-12);
    EXPECT_NEAR(std::stod(residuals[n].fields[3]), res.v[1], 1e-5 * std::abs(res.v[1]) + 1e-12);
    EXPECT_EQ(residuals[n].fields[5], res.flagged ? "1" : "0");
  }
}

TEST_F(Adjusted, MarkdownReportSummarises) {
  const std::string md = ReportMarkdown(*project_, options_, *result_);
  EXPECT_EQ(md.rfind("# uniat adjustment report\n", 0), 0u);
  for (const char* part : {"## Summary", "## Check points", "## Images", "## Cameras",
                           "## Flagged observations", "## Solver", "| σ0 (a posteriori) |",
                           "## Reliability", "| global test of σ0", "### Per image"}) {
    EXPECT_NE(md.find(part), std::string::npos) << part;
  }
  // One row per image in the image table.
  for (const auto& im : result_->images) {
    EXPECT_NE(md.find("\n| " + im.id + " | " + std::to_string(im.observations) + " | "),
              std::string::npos)
        << im.id;
  }
  ScopedTempDir out;
  WriteAdjustmentOutputs(out.path(), *project_, options_, *result_);
  EXPECT_EQ(ReadTextFile(out.File("report.md")), md);
}

TEST_F(Adjusted, RefusesToWriteOverTheInputsAndLeavesThemUntouched) {
  // The project's own folder holds images.txt and points.txt, inputs with
  // the names of two outputs.
  const std::map<std::string, std::string> before = Contents(input_->path());
  ASSERT_TRUE(before.count("images.txt"));
  ASSERT_TRUE(before.count("points.txt"));
  const std::string name = std::filesystem::path(input_->path()).filename().string();
  for (const std::string& dir :
       {input_->path(), input_->path() + "/.", input_->path() + "/../" + name}) {
    try {
      WriteAdjustmentOutputs(dir, *project_, options_, *result_);
      ADD_FAILURE() << "wrote into the input folder " << dir;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is an input of the project; choose another --out"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(Contents(input_->path()), before) << "after trying " << dir;
  }
}

TEST_F(Adjusted, InputsOfTheSameNameElsewhereAreNoConflict) {
  // An output folder that already holds files named like the inputs (but
  // are not them) is written normally.
  ScopedTempDir out;
  uniat::testing::WriteTextFile(out.File("images.txt"), "old\n");
  WriteAdjustmentOutputs(out.path(), *project_, options_, *result_);
  EXPECT_NE(ReadTextFile(out.File("images.txt")), "old\n");
  EXPECT_EQ(Contents(out.path()).size(), 5u);
}

}  // namespace
}  // namespace uniat::io

namespace uniat::io {
namespace {

// What the reader dropped or doubts (e.g. BAL points behind the camera)
// reaches both reports.
TEST_F(Adjusted, ReadWarningsAppearInBothReports) {
  Project with_warnings = *project_;
  with_warnings.warnings = {"p.txt: 3 observation(s) have their point behind the camera"};
  const nlohmann::json j = ReportJson(with_warnings, options_, *result_);
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_EQ(j["warnings"], nlohmann::json(with_warnings.warnings));
  const std::string md = ReportMarkdown(with_warnings, options_, *result_);
  EXPECT_NE(md.find("- p.txt: 3 observation(s) have their point behind the camera"), std::string::npos);
  EXPECT_EQ(ReportMarkdown(*project_, options_, *result_).find("## Warnings"), std::string::npos);
}


// ---------------------------------------------------------------------------
// The RPC validity box: one warning per observation of a point whose
// normalised coordinates lie beyond ±(1 + 0.1) in an RPC image; frame images
// and points inside (or within the margin) give none.
TEST(RpcValidityWarnings, OneLinePerObservationOutsideTheBoxNamingTheCoordinate) {
  const RpcFile rpc = ReadRpcFile(std::string(UNIAT_SOURCE_DIR) + "/tests/data/rpc/synthetic_b.RPB");
  adjust::Block block;
  block.cameras.push_back(adjust::Camera{});
  block.cameras[0].id = "sat";
  models::Stage<models::TakingModel> F;
  F.model = std::make_shared<models::RpcModel>();
  F.params = RpcModelParams(rpc);
  // x = X̄ = (lat, lon, h) (no object transform), and through utm-geodetic.
  adjust::Image direct;
  direct.id = "105";
  direct.camera = 0;
  direct.chain = models::ImageChain({}, F, {});
  block.images.push_back(direct);
  auto point = [&](const std::string& id, double P, double L, double H) {
    adjust::ObjectPoint p;
    p.id = id;
    p.Xbar = Eigen::Vector3d(rpc.lat_off + P * rpc.lat_scale, rpc.long_off + L * rpc.long_scale,
                             rpc.height_off + H * rpc.height_scale);
    block.points.push_back(p);
    adjust::Observation o;
    o.image = 0;
    o.point = static_cast<int>(block.points.size()) - 1;
    block.observations.push_back(o);
  };
  point("P1", 0.3, -0.5, 0.9);    // inside
  point("P2", 0.2, 0.1, 1.05);    // within the 0.1 margin
  point("P12", 0.2, -1.25, 0.5);  // |L| = 1.25
  point("P13", -1.5, 0.0, 1.2);   // |P| = 1.5 is the largest
  const std::vector<std::string> w = RpcValidityWarnings(block);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], "point P12 lies outside image 105's RPC validity box (|L| = 1.250): extrapolated");
  EXPECT_EQ(w[1], "point P13 lies outside image 105's RPC validity box (|P| = 1.500): extrapolated");
  // A tighter margin catches P2; none warns with a huge one.
  EXPECT_EQ(RpcValidityWarnings(block, 0.0).size(), 3u);
  EXPECT_TRUE(RpcValidityWarnings(block, 1.0).empty());
  // The same points in UTM through utm-geodetic (zone 13 N: lon −102°).
  models::Stage<models::ObjectTransform> U;
  U.model = models::MakeUtmGeodeticTransform();
  U.params = {13, 1};
  block.images[0].chain = models::ImageChain({U}, F, {});
  for (auto& p : block.points) {
    Eigen::Vector3d E;
    ASSERT_TRUE(U.model->Inverse(U.params.data(), nullptr, p.Xbar, &E));
    p.Xbar = E;
  }
  EXPECT_EQ(RpcValidityWarnings(block), w);
  // The report counts and lists them.
  adjust::AdjustResult r;
  r.images.resize(1);
  r.segments.assign(1, 0);
  r.image_position_sigma.assign(1, Eigen::Vector3d::Zero());
  r.image_rotation_sigma.assign(1, Eigen::Vector3d::Zero());
  r.observations.resize(block.observations.size());
  Project project;
  project.block = block;
  const std::string md = ReportMarkdown(project, adjust::AdjustOptions{}, r);
  EXPECT_NE(md.find("| points outside an RPC validity box | 2 |"), std::string::npos);
  EXPECT_NE(md.find("## Points outside an RPC validity box"), std::string::npos);
  EXPECT_NE(md.find("- " + w[1] + "\n"), std::string::npos);
  const json j = ReportJson(project, adjust::AdjustOptions{}, r);
  EXPECT_EQ(j["rpc_validity_warnings"].get<std::vector<std::string>>(), w);
  EXPECT_EQ(j["rpc_bias"].size(), 1u);
  EXPECT_EQ(j["rpc_bias"][0]["image"], "105");
  // images.txt has no row of NaN for it, only a comment saying where it is.
  r.point_sigma.assign(block.points.size(), Eigen::Vector3d::Zero());
  ScopedTempDir out;
  WriteAdjustmentOutputs(out.path(), project, adjust::AdjustOptions{}, r);
  const std::string images = ReadTextFile(out.File("images.txt"));
  EXPECT_EQ(images.find("nan"), std::string::npos) << images;
  EXPECT_EQ(images.find("\n105 "), std::string::npos) << images;
  EXPECT_NE(images.find("# 1 image(s) whose taking model has no centre and rotation"),
            std::string::npos)
      << images;
}

// A frame block has no RPC image: no warnings, no summary row, no bias table.
TEST_F(Adjusted, FrameBlockHasNoRpcValidityLines) {
  const json j = ReportJson(*project_, options_, *result_);
  EXPECT_TRUE(j["rpc_validity_warnings"].empty());
  EXPECT_TRUE(j["rpc_bias"].empty());
  const std::string md = ReportMarkdown(*project_, options_, *result_);
  EXPECT_EQ(md.find("RPC validity box"), std::string::npos);
  EXPECT_EQ(md.find("RPC bias"), std::string::npos);
}


// A pushbroom image has no row in images.txt (no rotation of its own): its
// adjusted centre C0 comes first in image_parameters, in the object system
// as the files give centres (UTM and ellipsoidal height here), with the σ of
// images.txt; angle parameters are in the project's angle unit.
TEST(ReportImageParameters, PushbroomCentreInTheObjectSystemAndAnglesInTheFileUnit) {
  const std::string dir = std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/pushbroom-pair";
  Project project = ReadProject(dir + "/project.json");
  ASSERT_EQ(project.angle_unit, AngleUnit::kDeg);
  adjust::AdjustOptions options = project.adjust_options;
  options.progress = false;
  adjust::AdjustResult r;
  std::string error;
  ASSERT_TRUE(adjust::Adjust(options, &project.block, &r, &error)) << error;
  const json report = ReportJson(project, options, r);
  const json& params = report.at("image_parameters");
  for (size_t j = 0; j < project.block.images.size(); ++j) {
    const adjust::Image& image = project.block.images[j];
    const Eigen::Vector3d centre = adjust::ObjectCentre(image);
    const char* names[3] = {"C0x", "C0y", "C0z"};
    int found = 0;
    for (const json& e : params) {
      if (e.at("image") != image.id) continue;
      for (int a = 0; a < 3; ++a) {
        if (e.at("name") != names[a]) continue;
        EXPECT_NEAR(e.at("value").get<double>(), centre[a], 1e-6) << image.id << " " << a;
        EXPECT_DOUBLE_EQ(e.at("sigma").get<double>(), r.image_position_sigma[j][a]);
        EXPECT_GT(e.at("sigma").get<double>(), 0.0);
        EXPECT_EQ(e.at("unit"), "object system");
        ++found;
      }
      if (e.at("name") == "omega0") {
        const int q = image.chain.F().model->ParamIndex("omega0");
        EXPECT_NEAR(e.at("value").get<double>(), image.chain.F().params[q] * 180.0 / M_PI, 1e-9);
        EXPECT_EQ(e.at("unit"), "deg");
      }
    }
    EXPECT_EQ(found, 3) << image.id;
    // The UTM centre, not the cartesian C0 (hundreds of km of northing).
    EXPECT_GT(centre[1], 5.0e6);
  }
  const std::string md = ReportMarkdown(project, options, r);
  EXPECT_NE(md.find("| west | C0y |"), std::string::npos);
}

}  // namespace
}  // namespace uniat::io
