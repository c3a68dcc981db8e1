// io/project_writer.h: WriteProject and WriteTruth.
//
// WriteProject followed by ReadProject must give back the block: the same
// cameras, images, points, observations, control and check points, GNSS
// priors and start values, to the precision of the files (12 significant
// digits in the tables, round-trip exact in the JSON). WriteTruth writes the
// truth tables. Outputs are written atomically (no temporaries left).

#include "io/project_writer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/simulate.h"
#include "sim/simulate_satellite.h"
#include "io/bal.h"
#include "io/project.h"
#include "io/text_table.h"
#include "io_test_util.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/rotation.h"

namespace uniat::io {
namespace {

using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

// The tables carry 12 significant digits: a value v comes back within
// 0.5e-11·|v| (half a unit in the 12th digit); 1e-11 relative allows that.
constexpr double kFileRel = 1e-11;

::testing::AssertionResult NearRel(double a, double b, double rel = kFileRel) {
  if (std::abs(a - b) <= rel * std::abs(b)) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s.precision(17);
  s << a << " vs " << b << " (rel diff " << std::abs(a - b) / std::abs(b) << ")";
  return ::testing::AssertionFailure() << s.str();
}

adjust::FrameBlockOptions SmallOptions() {
  adjust::FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 4;
  o.tie_points = 120;
  o.check_points = 4;
  o.seed = 21;
  return o;
}

Eigen::Matrix3d Rotation(const adjust::Image& image) {
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
  models::RotationFromQuaternion(&image.chain.F().params[3], R.data());
  return R;
}

TEST(WriteProject, ReadProjectGivesBackTheSimulatedBlock) {
  const adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  const adjust::Block& a = sim.block;
  ScopedTempDir dir;
  WriteProject(dir.path(), a, sim.description);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"control.txt", "gnss.txt", "images.txt",
                                                     "observations.txt", "points.txt",
                                                     "project.json"}));
  const Project p = ReadProject(dir.File("project.json"));
  EXPECT_TRUE(p.warnings.empty()) << p.warnings.front();
  const std::set<std::string> inputs(p.input_files.begin(), p.input_files.end());
  for (const char* f : {"project.json", "images.txt", "points.txt", "observations.txt",
                        "control.txt", "gnss.txt"}) {
    EXPECT_TRUE(inputs.count(dir.File(f))) << f << " is not among the project's inputs";
  }
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir.File("project.json")));
  EXPECT_EQ(j["description"], sim.description);
  const adjust::Block& b = p.block;

  ASSERT_EQ(b.cameras.size(), a.cameras.size());
  EXPECT_EQ(b.cameras[0].id, a.cameras[0].id);
  EXPECT_EQ(b.cameras[0].unit, a.cameras[0].unit);
  EXPECT_EQ(b.cameras[0].extent, a.cameras[0].extent);  // JSON: exact
  EXPECT_EQ(b.height_min, a.height_min);
  EXPECT_EQ(b.height_max, a.height_max);

  ASSERT_EQ(b.images.size(), a.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    const adjust::Image& x = a.images[i];
    const adjust::Image& y = b.images[i];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.camera, x.camera);
    const auto& fx = x.chain.F().params;
    const auto& fy = y.chain.F().params;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(NearRel(fy[k], fx[k])) << x.id << " X0+" << k;
    // ω φ κ in deg with 12 digits: |κ| <= 180° -> 5e-10° = 1e-11 rad; 2e-11
    // on the rotation matrix.
    EXPECT_LE((Rotation(y) - Rotation(x)).cwiseAbs().maxCoeff(), 2e-11) << x.id;
    for (int k = 7; k < 10; ++k) EXPECT_EQ(fy[k], fx[k]) << x.id << ": camera values are JSON";
    ASSERT_EQ(y.chain.G().size(), 1u);
    EXPECT_EQ(y.chain.G()[0].params, x.chain.G()[0].params) << x.id;
  }

  ASSERT_EQ(b.points.size(), a.points.size());
  int control = 0, check = 0;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const adjust::ObjectPoint& x = a.points[i];
    const adjust::ObjectPoint& y = b.points[i];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.kind, x.kind) << x.id;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(NearRel(y.Xbar[k], x.Xbar[k])) << x.id;
    if (x.kind != adjust::PointKind::kTie) {
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(NearRel(y.reference[k], x.reference[k])) << x.id;
    }
    if (x.kind == adjust::PointKind::kControl) {
      ++control;
      EXPECT_EQ(y.sigma, x.sigma) << x.id;  // 0.02 prints exactly
    }
    check += x.kind == adjust::PointKind::kCheck ? 1 : 0;
  }
  EXPECT_GT(control, 0);
  EXPECT_EQ(check, 4);

  ASSERT_EQ(b.observations.size(), a.observations.size());
  for (size_t k = 0; k < a.observations.size(); ++k) {
    const adjust::Observation& x = a.observations[k];
    const adjust::Observation& y = b.observations[k];
    EXPECT_EQ(y.image, x.image) << k;
    EXPECT_EQ(y.point, x.point) << k;
    EXPECT_TRUE(NearRel(y.xp[0], x.xp[0])) << k;
    EXPECT_TRUE(NearRel(y.xp[1], x.xp[1])) << k;
    EXPECT_EQ(y.sigma, x.sigma) << k;
    EXPECT_EQ(y.line, static_cast<int>(k) + 2) << "one header line in observations.txt";
  }

  ASSERT_EQ(b.param_priors.size(), a.param_priors.size());
  for (size_t k = 0; k < a.param_priors.size(); ++k) {
    EXPECT_EQ(b.param_priors[k].image, a.param_priors[k].image);
    EXPECT_EQ(b.param_priors[k].param, a.param_priors[k].param);
    EXPECT_TRUE(NearRel(b.param_priors[k].value, a.param_priors[k].value)) << k;
    EXPECT_EQ(b.param_priors[k].sigma, a.param_priors[k].sigma);
  }
  EXPECT_TRUE(b.attitude_priors.empty());
}

TEST(WriteProject, WithoutControlOrPriorsWritesNoSuchTables) {
  adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  sim.block.param_priors.clear();
  for (auto& p : sim.block.points) p.kind = adjust::PointKind::kTie;
  ScopedTempDir dir;
  WriteProject(dir.path(), sim.block, "ties only");
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"images.txt", "observations.txt",
                                                     "points.txt", "project.json"}));
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir.File("project.json")));
  EXPECT_FALSE(j.contains("control"));
  EXPECT_FALSE(j.contains("gnss"));
  const Project p = ReadProject(dir.File("project.json"));
  EXPECT_TRUE(p.block.param_priors.empty());
  for (const auto& pt : p.block.points) EXPECT_EQ(pt.kind, adjust::PointKind::kTie) << pt.id;
}

// A frame's X0 Y0 Z0 priors are a GNSS row whatever their order; other
// priors (here the camera's c) go to priors.txt. A prior on a parameter the
// model does not have cannot be written: WriteProject says so, and writes
// nothing, instead of writing a different problem.
TEST(WriteProject, GnssTriplesInAnyOrderAndOtherPriors) {
  adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  std::swap(sim.block.param_priors[4], sim.block.param_priors[5]);  // X0 Z0 Y0 of image 1
  sim.block.cameras[0].freedom.free = {"c"};
  sim.block.param_priors.push_back({0, "c", 120.02, 0.01});
  ScopedTempDir dir;
  WriteProject(dir.File("out"), sim.block, "x");
  const std::vector<TableRow> gnss = ReadTable(dir.File("out/gnss.txt"));
  EXPECT_EQ(3 * gnss.size() + 1, sim.block.param_priors.size());
  const std::vector<TableRow> priors = ReadTable(dir.File("out/priors.txt"));
  ASSERT_EQ(priors.size(), 1u);
  EXPECT_EQ(priors[0].fields, (std::vector<std::string>{sim.block.images[0].id, "c", "120.02", "0.01"}));
  const Project p = ReadProject(dir.File("out/project.json"));
  ASSERT_EQ(p.block.param_priors.size(), sim.block.param_priors.size());
  std::map<std::pair<int, std::string>, adjust::ParamPrior> read;
  for (const auto& q : p.block.param_priors) read[{q.image, q.param}] = q;
  for (const auto& q : sim.block.param_priors) {
    ASSERT_TRUE(read.count({q.image, q.param})) << q.param;
    EXPECT_TRUE(NearRel(read[{q.image, q.param}].value, q.value)) << q.param;
    const double sigma = read[{q.image, q.param}].sigma;
    EXPECT_EQ(sigma, q.sigma) << q.param;
  }

  sim.block.param_priors.push_back({1, "focal", 120.0, 0.01});
  EXPECT_THROW(WriteProject(dir.File("out2"), sim.block, "x"), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir.File("out2/project.json")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("out2/images.txt")));
}

TEST(WriteProject, RefusesAnIncompleteTripleInsteadOfDroppingIt) {
  adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  sim.block.param_priors.resize(3 + 2);  // image 0 complete, image 1 X0 Y0 only
  ScopedTempDir dir;
  EXPECT_THROW(WriteProject(dir.File("out"), sim.block, "x"), std::runtime_error)
      << "the X0, Y0 priors of image " << sim.block.images[1].id << " would be lost";
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/project.json")));
}

// Freedom the block carries (BAL: c, k1, k2 free per camera; a project's
// free/fixed lists) is part of the problem: written and read back, the
// block must adjust the same parameters.
TEST(WriteProject, CameraAndImageFreedomSurviveTheRoundTrip) {
  adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  sim.block.cameras[0].freedom.free = {"c", "k1"};
  sim.block.cameras[0].freedom.fixed = {"p1"};
  sim.block.images[1].freedom.fixed = {"rotation"};
  ScopedTempDir dir;
  WriteProject(dir.path(), sim.block, "freedom");
  const Project p = ReadProject(dir.File("project.json"));
  EXPECT_EQ(p.block.cameras[0].freedom.free, (std::vector<std::string>{"c", "k1"}));
  EXPECT_EQ(p.block.cameras[0].freedom.fixed, (std::vector<std::string>{"p1"}));
  EXPECT_EQ(p.block.images[1].freedom.fixed, (std::vector<std::string>{"rotation"}));
}

// A BAL problem has no image format (Camera::has_extent false); its project
// must still be readable (`uniat convert --input_format=bal
// --output_format=project`, then adjust or convert back).
TEST(WriteProject, BlockWithoutImageFormatIsReadableAgain) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("t.bal"),
                "2 2 4\n0 0 10 20\n1 0 11 21\n0 1 -5 3\n1 1 -6 4\n"
                "0.01\n0.02\n0.03\n0.1\n0.2\n-10\n500\n-0.05\n0.01\n"
                "-0.02\n0.01\n0.05\n-0.5\n0.1\n-11\n510\n0.02\n-0.003\n"
                "0.5\n-0.4\n1\n-0.6\n0.3\n-1\n");
  const Project bal = ReadBal(dir.File("t.bal"));
  WriteProject(dir.File("proj"), bal.block, "converted");
  Project p;
  ASSERT_NO_THROW(p = ReadProject(dir.File("proj/project.json")));
  ASSERT_EQ(p.block.images.size(), 2u);
  EXPECT_EQ(p.block.cameras[1].freedom.free, (std::vector<std::string>{"c", "k1", "k2"}));
  for (size_t k = 0; k < bal.block.observations.size(); ++k) {
    Eigen::Vector2d xa, xb;
    const auto& o = bal.block.observations[k];
    ASSERT_TRUE(bal.block.images[o.image].chain.Project(bal.block.points[o.point].Xbar, &xa));
    ASSERT_TRUE(p.block.images[o.image].chain.Project(p.block.points[o.point].Xbar, &xb));
    // 12 digits of X0 (~10 m) and of the angles: 1e-8 px at f = 500 px.
    EXPECT_NEAR((xa - xb).norm(), 0.0, 1e-8) << k;
  }
}

TEST(WriteTruth, WritesTheTrueOrientationsPointsAndCameras) {
  const adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(SmallOptions());
  ScopedTempDir dir;
  WriteTruth(dir.path(), sim.truth);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"truth_cameras.json", "truth_images.txt",
                                                     "truth_points.txt"}));
  const std::vector<TableRow> images = ReadTable(dir.File("truth_images.txt"));
  ASSERT_EQ(images.size(), sim.truth.images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    const adjust::Image& t = sim.truth.images[i];
    ASSERT_EQ(images[i].fields.size(), 7u) << "id X0 Y0 Z0 omega phi kappa";
    EXPECT_EQ(images[i].fields[0], t.id);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(NearRel(std::stod(images[i].fields[1 + k]), t.chain.F().params[k])) << t.id;
    }
    double q[4];
    const double deg = M_PI / 180.0;
    models::QuaternionFromOmegaPhiKappa(std::stod(images[i].fields[4]) * deg,
                                        std::stod(images[i].fields[5]) * deg,
                                        std::stod(images[i].fields[6]) * deg, q);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R;
    models::RotationFromQuaternion(q, R.data());
    EXPECT_LE((R - Rotation(t)).cwiseAbs().maxCoeff(), 2e-11) << t.id;  // as above
  }
  const std::vector<TableRow> points = ReadTable(dir.File("truth_points.txt"));
  ASSERT_EQ(points.size(), sim.truth.points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const adjust::ObjectPoint& t = sim.truth.points[i];
    ASSERT_EQ(points[i].fields.size(), 5u) << "id X Y Z kind";
    EXPECT_EQ(points[i].fields[0], t.id);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(NearRel(std::stod(points[i].fields[1 + k]), t.Xbar[k]));
    const char* kind = t.kind == adjust::PointKind::kControl ? "control"
                       : t.kind == adjust::PointKind::kCheck ? "check"
                                                             : "tie";
    EXPECT_EQ(points[i].fields[4], kind) << t.id;
  }
  const nlohmann::json cams = nlohmann::json::parse(ReadTextFile(dir.File("truth_cameras.json")));
  ASSERT_TRUE(cams.is_array());
  ASSERT_EQ(cams.size(), 1u);
  EXPECT_EQ(cams[0]["id"], "cam");
  EXPECT_EQ(cams[0]["params"]["c"].get<double>(), sim.truth.images[0].chain.F().params[7]);
  EXPECT_EQ(cams[0]["corrections"][0]["params"]["k1"].get<double>(),
            sim.truth.images[0].chain.G()[0].params[2]);
}

// Images whose taking model the table 'id camera X0 Y0 Z0 omega phi kappa'
// cannot carry (a pushbroom: C0..C3, omega0..kappa2) are written inline with
// all their image-scope parameters (C0 in X̄ like the table's centre, angles
// in degrees), and come back with every parameter.
TEST(WriteProject, PushbroomImagesAreWrittenInlineAndComeBack) {
  adjust::PushbroomPairOptions options;
  options.tie_points = 40;
  options.ephemeris_priors = false;
  options.fix_ephemeris = true;
  options.frame_images = 2;  // a frame image in the same project: inline too
  options.frame_tie_points = 10;
  options.frame_check_points = 1;
  const adjust::SimulatedBlock sim = adjust::SimulatePushbroomPair(options);
  const adjust::Block& a = sim.block;
  ASSERT_EQ(a.images.size(), 4u);
  ScopedTempDir dir;
  WriteProject(dir.path(), a, sim.description);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"control.txt", "gnss.txt", "observations.txt",
                                                     "points.txt", "project.json"}))
      << "no images.txt";
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir.File("project.json")));
  ASSERT_TRUE(j["images"].is_array());
  EXPECT_EQ(j["images"][0]["params"].size(), 21u) << "all image-scope pushbroom parameters";
  EXPECT_FALSE(j["images"][0]["params"].contains("c")) << "c is the camera's";
  EXPECT_NEAR(j["images"][0]["params"]["phi0"].get<double>(),
              a.images[0].chain.F().params[models::PushbroomKernel::kPhi0] * 180.0 / M_PI, 1e-12)
      << "angles in the project's degrees";
  EXPECT_NEAR(j["images"][0]["params"]["C0x"].get<double>(), options.centre_easting_m, 6.0e5)
      << "C0 in UTM like the points";

  const Project p = ReadProject(dir.File("project.json"));
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.images.size(), a.images.size());
  ASSERT_EQ(b.cameras.size(), 2u);
  EXPECT_EQ(b.cameras[0].extent, a.cameras[0].extent);
  for (size_t i = 0; i < a.images.size(); ++i) {
    const adjust::Image& x = a.images[i];
    const adjust::Image& y = b.images[i];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.chain.F().model->name(), x.chain.F().model->name());
    EXPECT_EQ(y.freedom.fixed, x.freedom.fixed) << x.id;
    const auto& fx = x.chain.F().params;
    const auto& fy = y.chain.F().params;
    ASSERT_EQ(fy.size(), fx.size());
    for (size_t k = 0; k < fx.size(); ++k) {
      // The centre goes x -> UTM -> x (GeographicLib, ~1e-9 m); angles
      // rad -> deg -> rad; everything else is exact JSON.
      EXPECT_NEAR(fy[k], fx[k], 1e-6 + 1e-14 * std::abs(fx[k])) << x.id << " parameter " << k;
    }
    // The same projections, to far below a pixel.
    for (const adjust::Observation& o : a.observations) {
      if (o.image != static_cast<int>(i)) continue;
      Eigen::Vector2d px, py;
      ASSERT_TRUE(x.chain.Project(a.points[o.point].Xbar, &px));
      ASSERT_TRUE(y.chain.Project(a.points[o.point].Xbar, &py));  // (points.txt has 12 digits)
      EXPECT_LT((px - py).norm(), 1e-5) << x.id;
    }
  }
  EXPECT_EQ(b.observations.size(), a.observations.size());
  EXPECT_EQ(b.param_priors.size(), a.param_priors.size()) << "the frames' GNSS";

  // The truth: truth_images.json with every parameter of the pushbroom images.
  ScopedTempDir truth_dir;
  WriteTruth(truth_dir.path(), sim.truth);
  const nlohmann::json t = nlohmann::json::parse(ReadTextFile(truth_dir.File("truth_images.json")));
  ASSERT_EQ(t["images"].size(), 2u) << "the pushbroom images only (the frames fit the table)";
  EXPECT_EQ(t["images"][1]["id"], sim.truth.images[1].id);
  EXPECT_EQ(t["images"][1]["params"]["omega1"].get<double>(),
            sim.truth.images[1].chain.F().params[models::PushbroomKernel::kOmega1])
      << "rad/s: not converted";
}

// Priors on other parameters than a frame's X0 Y0 Z0 (a pushbroom's
// observed ephemeris and attitude) go to priors.txt in the file's units —
// angles in deg, C0 as a centre in UTM like the images' — and come back
// equal; the frames' GNSS centres stay in gnss.txt.
TEST(WriteProject, PushbroomPriorsRoundTrip) {
  adjust::PushbroomPairOptions options;  // ephemeris_priors: the defaults
  options.tie_points = 20;
  options.frame_images = 2;
  options.frame_tie_points = 10;
  options.frame_check_points = 1;
  const adjust::SimulatedBlock sim = adjust::SimulatePushbroomPair(options);
  const adjust::Block& a = sim.block;
  ASSERT_EQ(a.param_priors.size(), 2u * 12u + 2u * 3u) << "12 per pushbroom, GNSS per frame";
  ScopedTempDir dir;
  WriteProject(dir.path(), a, sim.description);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"control.txt", "gnss.txt", "observations.txt",
                                                     "points.txt", "priors.txt", "project.json"}));
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir.File("project.json")));
  EXPECT_EQ(j["priors"], "priors.txt");
  EXPECT_EQ(j["gnss"], "gnss.txt");
  // The file's units: phi0 in deg, C0 in UTM (as the inline image gives it).
  const std::vector<TableRow> rows = ReadTable(dir.File("priors.txt"));
  ASSERT_EQ(rows.size(), 24u);
  std::map<std::string, std::vector<std::string>> row_of;
  for (const TableRow& r : rows) {
    ASSERT_EQ(r.fields.size(), 4u) << "image param value sigma, line " << r.line;
    row_of[r.fields[0] + " " + r.fields[1]] = r.fields;
  }
  const int PB_phi0 = models::PushbroomKernel::kPhi0;
  EXPECT_TRUE(NearRel(std::stod(row_of.at("west phi0")[2]),
                      a.images[0].chain.F().params[PB_phi0] * 180.0 / M_PI));
  EXPECT_TRUE(NearRel(std::stod(row_of.at("west phi0")[3]), options.start_angle_sigma_rad * 180.0 / M_PI));
  EXPECT_EQ(std::stod(row_of.at("east omega1")[3]), options.start_rate_sigma_radps)
      << "rad/s: not converted";
  EXPECT_TRUE(NearRel(std::stod(row_of.at("west C0y")[2]),
                      j["images"][0]["params"]["C0y"].get<double>()))
      << "C0 in UTM like the image's";
  EXPECT_EQ(std::stod(row_of.at("west C0z")[3]), options.start_position_sigma_m) << "m along x";

  const Project p = ReadProject(dir.File("project.json"));
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.param_priors.size(), a.param_priors.size());
  std::map<std::pair<int, std::string>, adjust::ParamPrior> read;
  for (const adjust::ParamPrior& q : b.param_priors) read[{q.image, q.param}] = q;
  ASSERT_EQ(read.size(), b.param_priors.size()) << "no prior twice";
  for (const adjust::ParamPrior& q : a.param_priors) {
    const auto it = read.find({q.image, q.param});
    ASSERT_NE(it, read.end()) << a.images[q.image].id << " " << q.param;
    // 12 digits in the table; C0 also went x -> UTM -> x (GeographicLib,
    // ~1e-9 m; 1e-11 of 830 km is ~1e-5 m).
    EXPECT_NEAR(it->second.value, q.value, 1e-5 + 1e-11 * std::abs(q.value))
        << a.images[q.image].id << " " << q.param;
    EXPECT_TRUE(NearRel(it->second.sigma, q.sigma)) << a.images[q.image].id << " " << q.param;
  }
  // In the simulator's order (file order, centre triples in place).
  for (size_t k = 0; k < a.param_priors.size(); ++k) {
    EXPECT_EQ(b.param_priors[k].image, a.param_priors[k].image) << k;
    EXPECT_EQ(b.param_priors[k].param, a.param_priors[k].param) << k;
  }
}

// A prior on part of a projection centre has no place in the files (they
// give a centre as a triple in X̄): refused, not dropped.
TEST(WriteProject, RefusesAnIncompleteCentrePrior) {
  adjust::PushbroomPairOptions options;
  options.tie_points = 20;
  adjust::SimulatedBlock sim = adjust::SimulatePushbroomPair(options);
  auto& priors = sim.block.param_priors;
  priors.erase(std::remove_if(priors.begin(), priors.end(),
                              [](const adjust::ParamPrior& q) { return q.param == "C0z"; }),
               priors.end());
  ScopedTempDir dir;
  EXPECT_THROW(WriteProject(dir.path(), sim.block, "priors"), std::runtime_error);
}

// truth_images.txt has rows only for images with a centre and a rotation of
// their own; a pushbroom (and an RPC) is in truth_images.json, and a
// comment says so (no rows of zeros or NaN).
TEST(WriteTruth, ImagesWithoutCentreAndRotationHaveNoRow) {
  adjust::PushbroomPairOptions options;
  options.tie_points = 20;
  options.frame_images = 2;
  options.frame_tie_points = 10;
  options.frame_check_points = 1;
  const adjust::SimulatedBlock sim = adjust::SimulatePushbroomPair(options);
  ScopedTempDir dir;
  WriteTruth(dir.path(), sim.truth);
  const std::vector<TableRow> rows = ReadTable(dir.File("truth_images.txt"));
  ASSERT_EQ(rows.size(), 2u) << "the frames only";
  EXPECT_EQ(rows[0].fields[0], sim.truth.images[2].id);
  EXPECT_EQ(rows[1].fields[0], sim.truth.images[3].id);
  const std::string text = ReadTextFile(dir.File("truth_images.txt"));
  EXPECT_NE(text.find("# 2 image(s) whose taking model has no centre and rotation of its own (RPC, "
                      "pushbroom): see truth_images.json\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
}

// The three rotation conventions (models/rotation_convention.h): the
// shipped frame block written in each — its image table in that
// convention's angles, the project naming it — reads back as the same
// block and adjusts to the same solution.
TEST(WriteProject, RotationConventionsGiveTheSameAdjustedBlock) {
  const Project original =
      ReadProject(std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/frame-block/project.json");
  std::vector<adjust::Block> adjusted;
  for (models::RotationConvention c : {models::RotationConvention::kOmegaPhiKappa,
                                       models::RotationConvention::kPhiOmegaKappa,
                                       models::RotationConvention::kKappaPhiOmega}) {
    SCOPED_TRACE(models::ToString(c));
    ScopedTempDir dir;
    WriteProject(dir.path(), original.block, "frame block", c);
    const std::array<std::string, 3> names = models::AngleNames(c);
    const std::string images = testing::ReadTextFile(dir.File("images.txt"));
    EXPECT_NE(images.find("X0 Y0 Z0 " + names[0] + " " + names[1] + " " + names[2]),
              std::string::npos) << images.substr(0, 200);
    Project p = ReadProject(dir.File("project.json"));
    EXPECT_EQ(p.rotation, c);
    // The angles in the file are this convention's: rows differ from ω-φ-κ's
    // (except for the default) but give the same rotation.
    for (size_t j = 0; j < p.block.images.size(); ++j) {
      const auto& q = p.block.images[j].chain.F().params;
      const auto& q0 = original.block.images[j].chain.F().params;
      for (int i = 3; i < 7; ++i) EXPECT_NEAR(q[i], q0[i], 1e-11);
    }
    adjust::AdjustOptions options = p.adjust_options;
    options.progress = false;
    options.num_threads = 1;
    adjust::AdjustResult r;
    std::string error;
    ASSERT_TRUE(adjust::Adjust(options, &p.block, &r, &error)) << error;
    adjusted.push_back(p.block);
  }
  for (size_t k = 1; k < adjusted.size(); ++k) {
    for (size_t i = 0; i < adjusted[0].points.size(); ++i) {
      EXPECT_LT((adjusted[k].points[i].Xbar - adjusted[0].points[i].Xbar).norm(), 1e-6)
          << adjusted[0].points[i].id;
    }
    for (size_t j = 0; j < adjusted[0].images.size(); ++j) {
      for (int i = 0; i < 7; ++i) {
        EXPECT_NEAR(adjusted[k].images[j].chain.F().params[i],
                    adjusted[0].images[j].chain.F().params[i], 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace uniat::io
