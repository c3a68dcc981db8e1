// io/project.h: the project file. Valid projects become the block they
// describe; every bad input is a ReadError naming the file and the line of
// the offending value ("p.json:14: ...").
//
// The fixture kBase is edited by exact text replacement (Edit) and expected
// lines are located with LineContaining on a marker of the edited text, so
// the tests do not depend on counted line numbers.

#include "io/project.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include <GeographicLib/Geocentric.hpp>
#include <gtest/gtest.h>

#include "io/dg_metadata.h"
#include "io/read_error.h"
#include "io/rpc_file.h"
#include "io_test_util.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"
#include "models/rotation.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using uniat::testing::LineContaining;
using uniat::testing::ReadErrorAt;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

const char* const kPath = "proj/p.json";

const char* const kBase = R"({
  "uniat_project": 1,
  "angle_unit": "deg",
  "height_range": [0, 100],
  "cameras": [
    {"id": "cam",
     "model": "frame",
     "unit": "mm",
     "extent": [-50, -50,
                50, 50],
     "params": {
       "c": 100.0,
       "xp_H": 0.1,
       "yp_H": -0.2
     },
     "corrections": [
       {"model": "brown",
        "params": {"k1": 1e-5, "p1": 2e-6}}
     ]}
  ],
  "images": [
    {"id": "1",
     "camera": "cam",
     "params": {"X0": 10, "Y0": 20, "Z0": 1000,
                "omega": 1, "phi": -2, "kappa": 30}},
    {"id": "2",
     "camera": "cam",
     "params": {"X0": 500, "Y0": 20, "Z0": 1000,
                "omega": 0, "phi": 0, "kappa": 0}}
  ]
}
)";

// `text` with the one occurrence of `from` replaced by `to`.
std::string Edit(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture lacks: " << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "fixture has twice: " << from;
  if (at == std::string::npos) return text;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

double Param(const models::Model& model, const std::vector<double>& params,
             const std::string& name) {
  const int i = model.ParamIndex(name);
  EXPECT_GE(i, 0) << name;
  return i >= 0 ? params[i] : std::nan("");
}
double FParam(const adjust::Image& image, const std::string& name) {
  return Param(*image.chain.F().model, image.chain.F().params, name);
}
double GParam(const adjust::Image& image, int g, const std::string& name) {
  return Param(*image.chain.G()[g].model, image.chain.G()[g].params, name);
}
Eigen::Vector4d Quaternion(const adjust::Image& image) {
  return Eigen::Vector4d(FParam(image, "qw"), FParam(image, "qx"), FParam(image, "qy"),
                         FParam(image, "qz"));
}
Eigen::Vector4d QuaternionOfOpk(double omega, double phi, double kappa) {
  Eigen::Vector4d q;
  models::QuaternionFromOmegaPhiKappa(omega, phi, kappa, q.data());
  return q;
}

// Expects ParseProject(text) to fail at the line of `marker` in `text`.
::testing::AssertionResult FailsAt(const std::string& text, const std::string& marker,
                                   const std::string& message_part) {
  const int line = LineContaining(text, marker);
  if (line == 0) return ::testing::AssertionFailure() << "marker not in text: " << marker;
  return ReadErrorAt([&] { ParseProject(text, kPath); }, kPath, line, message_part);
}
// ... at a given line (1: the root object, for what is missing from it).
::testing::AssertionResult FailsAtLine(const std::string& text, int line,
                                       const std::string& message_part) {
  return ReadErrorAt([&] { ParseProject(text, kPath); }, kPath, line, message_part);
}

// ---------------------------------------------------------------------------
// Valid projects.

TEST(ParseProject, InlineProjectBecomesTheBlock) {
  const Project p = ParseProject(kBase, kPath);
  EXPECT_EQ(p.path, kPath);
  EXPECT_EQ(p.angle_unit, AngleUnit::kDeg);
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.cameras.size(), 1u);
  EXPECT_EQ(b.cameras[0].id, "cam");
  EXPECT_EQ(b.cameras[0].unit, "mm");
  EXPECT_EQ(b.cameras[0].extent, Eigen::Vector4d(-50, -50, 50, 50));
  ASSERT_EQ(b.images.size(), 2u);
  EXPECT_EQ(b.images[0].id, "1");
  EXPECT_EQ(b.images[1].id, "2");
  EXPECT_EQ(b.FindImage("2"), 1);
  EXPECT_EQ(b.FindImage("3"), -1);
  const adjust::Image& im = b.images[0];
  EXPECT_EQ(im.camera, 0);
  EXPECT_TRUE(im.chain.U().empty());  // no object_system: x = X̄
  EXPECT_EQ(im.chain.F().model->name(), "frame");
  EXPECT_EQ(FParam(im, "X0"), 10.0);
  EXPECT_EQ(FParam(im, "Y0"), 20.0);
  EXPECT_EQ(FParam(im, "Z0"), 1000.0);
  EXPECT_EQ(FParam(im, "c"), 100.0);  // camera-level
  EXPECT_EQ(FParam(im, "xp_H"), 0.1);
  EXPECT_EQ(FParam(im, "yp_H"), -0.2);
  // ω φ κ in deg -> the unit quaternion; rounding of the deg->rad product only.
  EXPECT_LT((Quaternion(im) - QuaternionOfOpk(1 * kDeg, -2 * kDeg, 30 * kDeg)).norm(), 1e-15);
  EXPECT_LT((Quaternion(b.images[1]) - Eigen::Vector4d(1, 0, 0, 0)).norm(), 1e-15);
  ASSERT_EQ(im.chain.G().size(), 1u);
  EXPECT_EQ(im.chain.G()[0].model->name(), "brown");
  EXPECT_EQ(GParam(im, 0, "k1"), 1e-5);
  EXPECT_EQ(GParam(im, 0, "p1"), 2e-6);
  EXPECT_EQ(GParam(im, 0, "k2"), 0.0);  // default
  EXPECT_TRUE(b.points.empty());
  EXPECT_EQ(b.height_min, 0.0);
  EXPECT_EQ(b.height_max, 100.0);
  EXPECT_EQ(b.table_options.tolerance, 0.0);  // the unit's default ...
  EXPECT_EQ(b.ToleranceFor(im), 1e-4);        // ... 1e-4 mm
}

TEST(ParseProject, RotationInDegGonAndRadGivesTheSameQuaternion) {
  const double omega_deg = 1.25, phi_deg = -2.5, kappa_deg = 137.0;
  auto project = [&](const std::string& unit, double factor) {
    std::string t = Edit(kBase, "\"angle_unit\": \"deg\"", "\"angle_unit\": \"" + unit + "\"");
    char opk[200];
    std::snprintf(opk, sizeof(opk), "\"omega\": %.17g, \"phi\": %.17g, \"kappa\": %.17g",
                  omega_deg * factor, phi_deg * factor, kappa_deg * factor);
    t = Edit(t, "\"omega\": 1, \"phi\": -2, \"kappa\": 30", opk);
    return ParseProject(t, kPath);
  };
  const Project deg = project("deg", 1.0);
  const Project gon = project("gon", 200.0 / 180.0);
  const Project rad = project("rad", kDeg);
  EXPECT_EQ(gon.angle_unit, AngleUnit::kGon);
  EXPECT_EQ(rad.angle_unit, AngleUnit::kRad);
  const Eigen::Vector4d expected =
      QuaternionOfOpk(omega_deg * kDeg, phi_deg * kDeg, kappa_deg * kDeg);
  // Unit conversions differ by a few ulps of the angle: 1e-15 on unit quaternions.
  EXPECT_LT((Quaternion(deg.block.images[0]) - expected).norm(), 1e-15);
  EXPECT_LT((Quaternion(gon.block.images[0]) - expected).norm(), 1e-15);
  EXPECT_LT((Quaternion(rad.block.images[0]) - expected).norm(), 1e-15);
  // Lengths are not angles: X0 is read as given whatever the angle unit.
  EXPECT_EQ(FParam(gon.block.images[0], "X0"), 10.0);
  EXPECT_EQ(FParam(rad.block.images[0], "c"), 100.0);
}

TEST(AngleUnit, RadiansPerUnitAndParsing) {
  EXPECT_EQ(RadiansPer(AngleUnit::kRad), 1.0);
  EXPECT_NEAR(RadiansPer(AngleUnit::kDeg) * 180.0, kPi, 1e-15);
  EXPECT_NEAR(RadiansPer(AngleUnit::kGon) * 200.0, kPi, 1e-15);
  AngleUnit u = AngleUnit::kRad;
  EXPECT_TRUE(ParseAngleUnit("gon", &u));
  EXPECT_EQ(u, AngleUnit::kGon);
  EXPECT_TRUE(ParseAngleUnit("deg", &u));
  EXPECT_EQ(u, AngleUnit::kDeg);
  EXPECT_TRUE(ParseAngleUnit("rad", &u));
  EXPECT_EQ(u, AngleUnit::kRad);
  EXPECT_FALSE(ParseAngleUnit("grad", &u));
  EXPECT_FALSE(ParseAngleUnit("DEG", &u));
  EXPECT_FALSE(ParseAngleUnit("", &u));
  EXPECT_EQ(u, AngleUnit::kRad);  // unchanged on failure
}

TEST(ParseProject, QuaternionGivenDirectlyIsNormalised) {
  const std::string t = Edit(kBase, "\"omega\": 1, \"phi\": -2, \"kappa\": 30",
                             "\"qw\": 2, \"qx\": 0, \"qy\": 0, \"qz\": 2");
  const Project p = ParseProject(t, kPath);
  const double s = std::sqrt(0.5);
  EXPECT_LT((Quaternion(p.block.images[0]) - Eigen::Vector4d(s, 0, 0, s)).norm(), 1e-15);
}

TEST(ParseProject, CameraLevelParametersAndImageOverrides) {
  // The camera gives a rotation and Z0; image 2 overrides c and the
  // rotation, image 1 takes the camera's.
  std::string t = Edit(kBase, "\"c\": 100.0,",
                       "\"c\": 100.0, \"Z0\": 777, \"omega\": 0.5, \"phi\": 0.25, \"kappa\": 90,");
  t = Edit(t,
           "\"params\": {\"X0\": 10, \"Y0\": 20, \"Z0\": 1000,\n"
           "                \"omega\": 1, \"phi\": -2, \"kappa\": 30}",
           "\"params\": {\"X0\": 10, \"Y0\": 20}");
  t = Edit(t, "\"omega\": 0, \"phi\": 0, \"kappa\": 0}",
           "\"omega\": 0, \"phi\": 0, \"kappa\": 0, \"c\": 90}");
  const Project p = ParseProject(t, kPath);
  const adjust::Image& a = p.block.images[0];
  const adjust::Image& b = p.block.images[1];
  EXPECT_EQ(FParam(a, "Z0"), 777.0);
  EXPECT_EQ(FParam(b, "Z0"), 1000.0);
  EXPECT_EQ(FParam(a, "c"), 100.0);
  EXPECT_EQ(FParam(b, "c"), 90.0);
  EXPECT_LT((Quaternion(a) - QuaternionOfOpk(0.5 * kDeg, 0.25 * kDeg, 90 * kDeg)).norm(), 1e-15);
  EXPECT_LT((Quaternion(b) - Eigen::Vector4d(1, 0, 0, 0)).norm(), 1e-15);
}

TEST(ParseProject, ImageQuaternionReplacesACameraLevelOmegaPhiKappa) {
  // "Image rotation replaces a camera-level one entirely" (project.cc): this
  // must hold for an image rotation given as a quaternion too.
  std::string t = Edit(kBase, "\"c\": 100.0,",
                       "\"c\": 100.0, \"omega\": 0.5, \"phi\": 0.25, \"kappa\": 90,");
  t = Edit(t, "\"omega\": 1, \"phi\": -2, \"kappa\": 30",
           "\"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0");
  Project p;
  ASSERT_NO_THROW(p = ParseProject(t, kPath));
  EXPECT_LT((Quaternion(p.block.images[0]) - Eigen::Vector4d(1, 0, 0, 0)).norm(), 1e-15);
}

TEST(ParseProject, BrownCentreTakesTheCamerasPrincipalPointUnlessGiven) {
  {
    const Project p = ParseProject(kBase, kPath);
    EXPECT_EQ(GParam(p.block.images[0], 0, "xp_H"), 0.1);
    EXPECT_EQ(GParam(p.block.images[0], 0, "yp_H"), -0.2);
  }
  {  // Brown's own value wins.
    const Project p = ParseProject(
        Edit(kBase, "{\"k1\": 1e-5,", "{\"xp_H\": 0.5, \"k1\": 1e-5,"), kPath);
    EXPECT_EQ(GParam(p.block.images[0], 0, "xp_H"), 0.5);
    EXPECT_EQ(GParam(p.block.images[0], 0, "yp_H"), -0.2);  // still the camera's
    EXPECT_EQ(FParam(p.block.images[0], "xp_H"), 0.1);     // F keeps its own
  }
  {  // An image-level principal point reaches that image's Brown centre.
    const Project p = ParseProject(
        Edit(kBase, "\"Z0\": 1000,\n                \"omega\": 1,",
             "\"Z0\": 1000, \"yp_H\": 0.3,\n                \"omega\": 1,"),
        kPath);
    EXPECT_EQ(GParam(p.block.images[0], 0, "yp_H"), 0.3);
    EXPECT_EQ(GParam(p.block.images[1], 0, "yp_H"), -0.2);
  }
}

TEST(ParseProject, DefaultsModelFrameAndUnitPx) {
  std::string t = Edit(kBase, "     \"model\": \"frame\",\n", "");
  t = Edit(t, "     \"unit\": \"mm\",\n", "");
  const Project p = ParseProject(t, kPath);
  EXPECT_EQ(p.block.images[0].chain.F().model->name(), "frame");
  EXPECT_EQ(p.block.cameras[0].unit, "px");
  EXPECT_EQ(p.block.ToleranceFor(p.block.images[0]), 1e-3);  // px default
}

TEST(ParseProject, ObjectSystemAsOneTransformOrAList) {
  {
    const Project p = ParseProject(
        Edit(kBase, "  \"height_range\"",
             "  \"object_system\": {\"model\": \"helmert\",\n"
             "     \"params\": {\"xT\": 5, \"m\": 1.5, \"Omega\": 90, \"Kappa\": -45}},\n"
             "  \"height_range\""),
        kPath);
    const auto& U = p.block.images[1].chain.U();
    ASSERT_EQ(U.size(), 1u);
    EXPECT_EQ(U[0].model->name(), "helmert");
    EXPECT_EQ(Param(*U[0].model, U[0].params, "xT"), 5.0);
    EXPECT_EQ(Param(*U[0].model, U[0].params, "m"), 1.5);
    EXPECT_EQ(Param(*U[0].model, U[0].params, "zT"), 0.0);
    // Omega's unit is rad, so it is read in the file's angle unit (deg).
    EXPECT_NEAR(Param(*U[0].model, U[0].params, "Omega"), kPi / 2, 1e-15);
    EXPECT_NEAR(Param(*U[0].model, U[0].params, "Kappa"), -kPi / 4, 1e-15);
  }
  {
    const Project p = ParseProject(
        Edit(kBase, "  \"height_range\"",
             "  \"object_system\": [\n"
             "    {\"model\": \"identity\"},\n"
             "    {\"model\": \"curvature-refraction\",\n"
             "     \"params\": {\"xA\": 100, \"yA\": 200, \"R\": 6.4e6, \"k\": 1.3e-5}}],\n"
             "  \"height_range\""),
        kPath);
    const auto& U = p.block.images[0].chain.U();
    ASSERT_EQ(U.size(), 2u);
    EXPECT_EQ(U[0].model->name(), "identity");
    EXPECT_EQ(U[1].model->name(), "curvature-refraction");
    EXPECT_EQ(Param(*U[1].model, U[1].params, "R"), 6.4e6);
    EXPECT_EQ(Param(*U[1].model, U[1].params, "k"), 1.3e-5);  // unit 1: not an angle
    EXPECT_TRUE(p.block.images[0].chain.uses_eye());
  }
  {  // An empty list is the identity.
    const Project p = ParseProject(
        Edit(kBase, "  \"height_range\"", "  \"object_system\": [],\n  \"height_range\""), kPath);
    EXPECT_TRUE(p.block.images[0].chain.U().empty());
  }
}

TEST(ParseProject, SegmentsSettings) {
  const Project p = ParseProject(
      Edit(kBase, "  \"height_range\"",
           "  \"segments\": {\"tolerance\": 0.01, \"max_segments\": 7, \"verify_scale\": 1.5,\n"
           "               \"evaluation\": \"direct\"},\n"
           "  \"height_range\""),
      kPath);
  EXPECT_EQ(p.block.evaluation_mode, models::EvaluationMode::kDirect);
  EXPECT_EQ(ParseProject(kBase, kPath).block.evaluation_mode, models::EvaluationMode::kAuto);
  EXPECT_EQ(p.block.table_options.tolerance, 0.01);
  EXPECT_EQ(p.block.table_options.max_segments, 7);
  EXPECT_EQ(p.block.table_options.verify_scale, 1.5);
  EXPECT_EQ(p.block.ToleranceFor(p.block.images[0]), 0.01);
}

TEST(ReadProject, TableFilesRelativeToTheProjectAndHeightRangeFromPoints) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("images.txt"),
                "# id camera X0 Y0 Z0 omega phi kappa (gon)\n"
                "\n"
                "1 cam 10 20 1000 1 -2 30\n"
                "2 cam 500 20 1000 0 0 0 # comment\n");
  WriteTextFile(dir.File("points.txt"), "# id X Y Z\nA 0 0 12.5\nB 100 100 -3\nC 50 50 40\n");
  std::string t = Edit(kBase, "\"angle_unit\": \"deg\"", "\"angle_unit\": \"gon\"");
  t = Edit(t, "  \"height_range\": [0, 100],\n", "  \"points\": \"points.txt\",\n");
  t = t.substr(0, t.find("  \"images\": [")) + "  \"images\": \"images.txt\"\n}\n";
  WriteTextFile(dir.File("p.json"), t);
  const Project p = ReadProject(dir.File("p.json"));
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.images.size(), 2u);
  EXPECT_EQ(b.images[0].id, "1");
  EXPECT_EQ(b.images[1].id, "2");
  EXPECT_EQ(FParam(b.images[0], "X0"), 10.0);
  EXPECT_EQ(FParam(b.images[1], "X0"), 500.0);
  EXPECT_EQ(FParam(b.images[0], "c"), 100.0);
  // Angles in the table are in the project's angle unit (gon here).
  const double gon = kPi / 200.0;
  EXPECT_LT((Quaternion(b.images[0]) - QuaternionOfOpk(1 * gon, -2 * gon, 30 * gon)).norm(),
            1e-15);
  ASSERT_EQ(b.points.size(), 3u);
  EXPECT_EQ(b.points[1].id, "B");
  EXPECT_EQ(b.points[1].Xbar, Eigen::Vector3d(100, 100, -3));
  EXPECT_EQ(b.height_min, -3.0);
  EXPECT_EQ(b.height_max, 40.0);
}

TEST(ReadProject, ReadsTheDemoBlock) {
  const Project p = ReadProject(uniat::testing::DemoProjectPath());
  EXPECT_EQ(p.block.images.size(), 18u);
  EXPECT_EQ(p.block.points.size(), 240u);
  EXPECT_EQ(p.block.cameras.size(), 1u);
  EXPECT_EQ(p.block.images[0].chain.U().size(), 1u);
  EXPECT_EQ(p.block.images[0].chain.U()[0].model->name(), "curvature-refraction");
  EXPECT_EQ(p.block.height_min, 0.0);
  EXPECT_EQ(p.block.height_max, 250.0);
}

// ---------------------------------------------------------------------------
// Bad inputs: each with its line.

TEST(ParseProjectErrors, NotAProject) {
  EXPECT_TRUE(FailsAtLine("[1, 2]", 1, "a project must be a JSON object"));
  EXPECT_TRUE(FailsAtLine("{\n  \"x\": 1\n}", 1, "missing \"uniat_project\""));
  EXPECT_TRUE(FailsAtLine(Edit(kBase, "  \"uniat_project\": 1,\n", ""), 1,
                          "missing \"uniat_project\": 1"));
  EXPECT_TRUE(ReadErrorAt([] { ParseProject("{\n  \"uniat_project\": 1,\n", kPath); }, kPath, 3,
                          "malformed JSON"));
}

TEST(ParseProjectErrors, WrongVersion) {
  for (const char* v : {"2", "0", "\"1\"", "1.5", "-1", "true", "null"}) {
    const std::string t =
        Edit(kBase, "\"uniat_project\": 1", std::string("\"uniat_project\": ") + v);
    EXPECT_TRUE(FailsAt(t, "\"uniat_project\"", "unsupported project version")) << v;
  }
}

TEST(ParseProjectErrors, VersionThatWrapsToOneIsStillWrong) {
  // 2^32 + 1 is an integer but not 1; a narrowing get<int>() must not make it 1.
  const std::string t = Edit(kBase, "\"uniat_project\": 1", "\"uniat_project\": 4294967297");
  EXPECT_TRUE(FailsAt(t, "\"uniat_project\"", "unsupported project version"));
}

TEST(ParseProjectErrors, MissingOrInvalidAngleUnit) {
  EXPECT_TRUE(FailsAtLine(Edit(kBase, "  \"angle_unit\": \"deg\",\n", ""), 1,
                          "missing \"angle_unit\" (deg, gon or rad)"));
  for (const char* v : {"\"grad\"", "\"Deg\"", "\"\"", "1", "null"}) {
    const std::string t =
        Edit(kBase, "\"angle_unit\": \"deg\"", std::string("\"angle_unit\": ") + v);
    EXPECT_TRUE(FailsAt(t, "\"angle_unit\"", "\"angle_unit\" must be deg, gon or rad")) << v;
  }
}

TEST(ParseProjectErrors, UnknownModelNames) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"model\": \"frame\"", "\"model\": \"pinhole\""),
                      "\"pinhole\"", "unknown taking model 'pinhole'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "{\"model\": \"brown\"", "{\"model\": \"zeiss\""), "\"zeiss\"",
                      "unknown image correction 'zeiss'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": {\n    \"model\": \"lambert\"},\n  \"height_range\""),
                      "\"lambert\"", "unknown object transform 'lambert'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": [{\"model\": \"identity\"},\n"
                           "    {\"model\": \"mercator\"}],\n  \"height_range\""),
                      "\"mercator\"", "unknown object transform 'mercator'"));
  // A misspelt key is named itself (not silently ignored).
  EXPECT_TRUE(FailsAt(Edit(kBase, "{\"model\": \"brown\",", "{\"modl\": \"brown\","), "\"modl\"",
                      "unknown correction key \"modl\""));
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"model\": \"frame\"", "\"model\": \"\""), "\"model\": \"\"",
                      "\"model\" must be a non-empty string"));
}

// Object systems: centres are given in X̄ like the points and go through U
// into the taking model's x; a viewpoint-dependent U leaves them as given.
TEST(ParseProject, ProjectionCentresGoThroughTheObjectSystem) {
  const std::string utm = Edit(
      Edit(kBase, "\"X0\": 10, \"Y0\": 20, \"Z0\": 1000,",
           "\"X0\": 680000, \"Y0\": 5320000, \"Z0\": 1500,"),
      "  \"height_range\"",
      "  \"object_system\": {\"model\": \"utm\",\n"
      "    \"params\": {\"zone\": 33, \"north\": 1, \"lat0\": 48, \"lon0\": 17.4, \"h0\": 0}},\n"
      "  \"height_range\"");
  const Project p = ParseProject(Edit(utm, "\"X0\": 500, \"Y0\": 20,",
                                      "\"X0\": 681000, \"Y0\": 5320000,"),
                                 kPath);
  const adjust::Image& image = p.block.images[0];
  ASSERT_EQ(image.chain.U().size(), 1u);
  Eigen::Vector3d x;
  ASSERT_TRUE(image.chain.U()[0].model->Apply(image.chain.U()[0].params.data(), nullptr,
                                              Eigen::Vector3d(680000, 5320000, 1500), &x));
  EXPECT_NEAR(FParam(image, "X0"), x[0], 1e-6);
  EXPECT_NEAR(FParam(image, "Y0"), x[1], 1e-6);
  EXPECT_NEAR(FParam(image, "Z0"), x[2], 1e-6);
  EXPECT_GT(std::abs(FParam(image, "X0") - 680000.0), 1000.0) << "x is east-north-up, not UTM";
  const Eigen::Vector3d back = adjust::ObjectCentre(image);
  EXPECT_NEAR(back[0], 680000.0, 1e-6);
  EXPECT_NEAR(back[1], 5320000.0, 1e-6);
  EXPECT_NEAR(back[2], 1500.0, 1e-6);
  // Two-media leaves the centre as given.
  const Project w = ParseProject(
      Edit(kBase, "  \"height_range\"",
           "  \"object_system\": {\"model\": \"two-media\", \"params\": {\"z_w\": 12}},\n"
           "  \"height_range\""),
      kPath);
  EXPECT_EQ(FParam(w.block.images[0], "X0"), 10.0);
  EXPECT_EQ(FParam(w.block.images[0], "Z0"), 1000.0);
}

// The paper's curvature + refraction with its defaults: the tangent point at
// the centre of the points, R the Gaussian radius at the latitude the
// reference grid gives, k = −K of the standard atmosphere for the mean
// flying height over the centre's height.
TEST(ReadProject, CurvatureRefractionDefaultsFromTheBlockAndTheReferenceGrid) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("points.txt"),
                "# id E N h\n"
                "P1 679000 5319000 80\n"
                "P2 681000 5321000 120\n");
  const std::string text = Edit(
      Edit(Edit(Edit(kBase, "\"X0\": 10, \"Y0\": 20, \"Z0\": 1000,",
                     "\"X0\": 679500, \"Y0\": 5320000, \"Z0\": 1500,"),
                "\"X0\": 500, \"Y0\": 20, \"Z0\": 1000,",
                "\"X0\": 680500, \"Y0\": 5320000, \"Z0\": 1700,"),
           "\"height_range\": [0, 100],", "\"height_range\": [0, 200],"),
      "  \"height_range\"",
      "  \"object_system\": {\"model\": \"curvature-refraction\"},\n"
      "  \"reference_object_system\": {\"model\": \"utm\", \"params\": {\"zone\": 33}},\n"
      "  \"points\": \"points.txt\",\n  \"height_range\"");
  WriteTextFile(dir.File("p.json"), text);
  const Project p = ReadProject(dir.File("p.json"));
  ASSERT_EQ(p.reference_object_system.size(), 1u);
  const auto& U = p.block.images[0].chain.U()[0];
  EXPECT_EQ(U.params[0], 680000.0);
  EXPECT_EQ(U.params[1], 5320000.0);
  double lat, lon;
  ASSERT_TRUE(models::UtmToGeodetic(33, true, 680000.0, 5320000.0, &lat, &lon));
  EXPECT_NEAR(U.params[2], models::GaussianRadiusOfCurvature(lat), 1e-6);
  EXPECT_NEAR(U.params[3], -models::StandardAtmosphereRefractionK(1600.0, 100.0), 1e-15);
  // The centres stay as given (the paper's convention for this U).
  EXPECT_EQ(FParam(p.block.images[0], "Z0"), 1500.0);
}

TEST(ParseProjectErrors, ViewpointTransformMustBeLast) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": [{\"model\": \"two-media\", \"params\": {\"z_w\": 12}},\n"
                           "    {\"model\": \"helmert\", \"params\": {\"m\": 1}}],\n  \"height_range\""),
                      "{\"model\": \"helmert\"",
                      "'two-media' depends on the viewpoint and must be the last transform of the "
                      "object system (after 'helmert')"));
}

TEST(ReadProjectErrors, GnssWithAnAdjustedObjectSystem) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("gnss.txt"), "1 10 20 1000 0.1 0.1 0.1\n");
  WriteTextFile(dir.File("obs.txt"), "1 P1 0 0\n2 P1 1 1\n");
  WriteTextFile(dir.File("points.txt"), "P1 100 20 0\n");
  const std::string text =
      Edit(kBase, "  \"height_range\"",
           "  \"object_system\": {\"model\": \"helmert\", \"params\": {\"m\": 1},\n"
           "    \"free\": [\"xT\"]},\n"
           "  \"points\": \"points.txt\", \"observations\": \"obs.txt\", \"gnss\": \"gnss.txt\",\n"
           "  \"height_range\"");
  WriteTextFile(dir.File("p.json"), text);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(dir.File("p.json")); }, dir.File("p.json"),
                          LineContaining(text, "\"gnss\""),
                          "GNSS priors cannot be combined with the adjusted object-system parameter "
                          "'xT' of 'helmert'"));
}

TEST(ParseProjectErrors, ReferenceObjectSystem) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"reference_object_system\": {\"model\": \"two-media\"},\n"
                           "  \"height_range\""),
                      "\"reference_object_system\"",
                      "a reference object system must not depend on the viewpoint ('two-media')"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"reference_object_system\": {\"model\": \"gauss\"},\n"
                           "  \"height_range\""),
                      "\"gauss\"", "unknown object transform 'gauss'"));
}

TEST(ParseProjectErrors, ObjectSystemDomain) {
  // A UTM zone that does not exist (or none given).
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": {\"model\": \"utm\",\n"
                           "    \"params\": {\"zone\": 61}},\n  \"height_range\""),
                      "\"object_system\"", "utm: zone must be an integer 1..60 or 0 (UPS), got 61"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": {\"model\": \"utm\"},\n  \"height_range\""),
                      "\"object_system\"", "utm: zone must be an integer 1..60 or 0 (UPS)"));
  // N <= 0.
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": {\"model\": \"two-media\",\n"
                           "    \"params\": {\"z_w\": 12, \"n_b\": 0}},\n  \"height_range\""),
                      "\"object_system\"", "two-media: refractive index n_b must be > 0 (got 0)"));
  // A camera below the water surface: the image's line.
  const std::string water =
      Edit(kBase, "  \"height_range\"",
           "  \"object_system\": {\"model\": \"two-media\", \"params\": {\"z_w\": 1200}},\n"
           "  \"height_range\"");
  EXPECT_TRUE(FailsAt(water, "{\"id\": \"1\"",
                      "image '1': two-media: the camera (Z0 = 1000) is at or below the water "
                      "surface z_w = 1200"));
}

TEST(ReadProjectErrors, PointOnTheCylinderAxis) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("points.txt"),
                "# id s h d\n"
                "P1 0.5 2.0 0.0\n"
                "P2 1.0 3.0 -2.0\n");
  const std::string text =
      Edit(kBase, "  \"height_range\"",
           "  \"object_system\": {\"model\": \"cylinder\", \"params\": {\"rho\": 2}},\n"
           "  \"points\": \"points.txt\",\n  \"height_range\"");
  WriteTextFile(dir.File("p.json"), text);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(dir.File("p.json")); }, dir.File("points.txt"), 3,
                          "point 'P2': the object system 'cylinder' is singular there"));
}

TEST(ParseProjectErrors, UnknownParameterNames) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"xp_H\": 0.1,", "\"xp_H\": 0.1, \"f\": 3,"), "\"f\"",
                      "model 'frame' has no parameter 'f' (it has: X0 Y0 Z0 qw qx qy qz c xp_H "
                      "yp_H omega phi kappa)"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"X0\": 500,", "\"Xo\": 500,"), "\"Xo\"",
                      "model 'frame' has no parameter 'Xo'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "{\"k1\": 1e-5,", "{\"k4\": 1e-5,"), "\"k4\"",
                      "model 'brown' has no parameter 'k4' (it has: xp_H yp_H k1 k2 k3 p1 p2)"));
  // ω φ κ are only for taking models with a quaternion.
  EXPECT_TRUE(FailsAt(Edit(kBase, "{\"k1\": 1e-5,", "{\"omega\": 1,"), "{\"omega\": 1,",
                      "model 'brown' has no parameter 'omega'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"object_system\": {\"model\": \"helmert\",\n"
                           "    \"params\": {\"omega\": 1}},\n  \"height_range\""),
                      "{\"omega\": 1}", "model 'helmert' has no parameter 'omega'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"params\": {\"k1\": 1e-5, \"p1\": 2e-6}",
                           "\"params\": [1e-5, 2e-6]"),
                      "[1e-5, 2e-6]", "\"params\" must be an object of name: value"));
}

TEST(ParseProjectErrors, NonNumericAndNonFiniteValues) {
  for (const char* v : {"\"100\"", "null", "true", "[100]", "{}"}) {
    const std::string t = Edit(kBase, "\"c\": 100.0", std::string("\"c\": ") + v);
    EXPECT_TRUE(FailsAt(t, "\"c\"", "parameter 'c' must be a number")) << v;
  }
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"phi\": -2,", "\"phi\": \"-2\","), "\"phi\": \"-2\"",
                      "parameter 'phi' must be a number"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"p1\": 2e-6", "\"p1\": 2e-6,\n \"k3\": \"x\""), "\"k3\"",
                      "parameter 'k3' must be a number"));
  // JSON has no NaN literal: a NaN is a syntax error on its line.
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"yp_H\": -0.2", "\"yp_H\": NaN"), "NaN", "malformed JSON"));
}

TEST(ParseProjectErrors, OverflowingNumberIsAReadErrorWithItsLine) {
  // nlohmann reports 1e999 as out_of_range, not parse_error.
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"c\": 100.0", "\"c\": 1e999"), "1e999", ""));
}

TEST(ParseProjectErrors, BadExtent) {
  // Without "extent" a camera has no format (BAL, COLMAP): the project reads,
  // and the camera says so.
  std::string t = Edit(kBase, "     \"extent\": [-50, -50,\n                50, 50],\n", "");
  EXPECT_FALSE(ParseProject(t, "proj/p.json").block.cameras[0].has_extent);
  EXPECT_TRUE(ParseProject(kBase, "proj/p.json").block.cameras[0].has_extent);
  t = Edit(kBase, "[-50, -50,\n                50, 50]", "[-50, -50, 50]");
  EXPECT_TRUE(FailsAt(t, "\"extent\"", "\"extent\" must be [xmin, ymin, xmax, ymax]"));
  t = Edit(kBase, "[-50, -50,\n                50, 50]", "{\"xmin\": 1}");
  EXPECT_TRUE(FailsAt(t, "\"extent\"", "\"extent\" must be [xmin, ymin, xmax, ymax]"));
  t = Edit(kBase, "                50, 50],", "                \"50\", 50],");
  EXPECT_TRUE(FailsAt(t, "\"50\"", "extent must be a number"));
  t = Edit(kBase, "[-50, -50,\n                50, 50]", "[50, -50,\n                -50, 50]");
  EXPECT_TRUE(FailsAt(t, "\"extent\"", "\"extent\" must have xmax > xmin and ymax > ymin"));
  t = Edit(kBase, "[-50, -50,\n                50, 50]", "[-50, 7,\n                50, 7]");
  EXPECT_TRUE(FailsAt(t, "\"extent\"", "xmax > xmin and ymax > ymin"));
}

TEST(ParseProjectErrors, BadCameraUnitAndCameraList) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "\"unit\": \"mm\"", "\"unit\": \"cm\""), "\"unit\"",
                      "camera unit must be px, mm or um, not 'cm'"));
  const std::string base = kBase;  // cut the whole "cameras" list out
  const size_t a = base.find("  \"cameras\"");
  const size_t b = base.find("  \"images\"");
  EXPECT_TRUE(FailsAtLine(base.substr(0, a) + base.substr(b), 1,
                          "\"cameras\" must be a non-empty list"));
  EXPECT_TRUE(FailsAt(base.substr(0, a) + "  \"cameras\": [],\n" + base.substr(b),
                      "\"cameras\": []", "\"cameras\" must be a non-empty list"));
  EXPECT_TRUE(FailsAt(base.substr(0, a) + "  \"cameras\": {\"id\": \"cam\"},\n" + base.substr(b),
                      "\"cameras\": {", "\"cameras\" must be a non-empty list"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "{\"id\": \"cam\",", "{\"id\": 7,"), "{\"id\": 7,",
                      "\"id\" must be a non-empty string"));
}

TEST(ParseProjectErrors, DuplicateCameraId) {
  // A second camera with the same id, on a line of its own.
  const std::string dup = Edit(kBase, "     ]}\n  ],",
                               "     ]},\n    {\"id\": \"cam\", \"extent\": [0, 0, 1, 1]}\n  ],");
  EXPECT_TRUE(FailsAt(dup, "{\"id\": \"cam\", \"extent\"", "duplicate camera id 'cam'"));
}

TEST(ParseProjectErrors, DuplicateImageId) {
  const std::string t = Edit(kBase, "    {\"id\": \"2\",", "    {\"id\": \"1\",");
  // The second image object starts two lines above its "X0": 500.
  const int second = LineContaining(t, "\"X0\": 500") - 2;
  EXPECT_TRUE(FailsAtLine(t, second, "duplicate image id '1'"));
}

TEST(ParseProjectErrors, UnknownCamera) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "    {\"id\": \"2\",\n     \"camera\": \"cam\"",
                           "    {\"id\": \"2\",\n     \"camera\": \"nikon\""),
                      "\"nikon\"", "image '2': unknown camera 'nikon'"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "    {\"id\": \"2\",\n     \"camera\": \"cam\",",
                           "    {\"id\": \"2\",\n     \"kamera\": \"cam\","),
                      "\"kamera\"", "unknown image key \"kamera\""));
  EXPECT_TRUE(FailsAt(Edit(kBase, "    {\"id\": \"2\",\n     \"camera\": \"cam\",", "    {\"id\": \"2\","),
                      "{\"id\": \"2\"", "missing \"camera\""));
}

TEST(ParseProjectErrors, MissingOrEmptyImages) {
  const std::string base = kBase;
  const std::string no_images =
      base.substr(0, base.find("],\n  \"images\"") + 1) + "\n}\n";  // cut "images"
  EXPECT_TRUE(FailsAtLine(no_images, 1, "missing \"images\""));
  const std::string empty = base.substr(0, base.find("  \"images\"")) + "  \"images\": []\n}\n";
  EXPECT_TRUE(FailsAt(empty, "\"images\"", "the project has no images"));
  const std::string number = base.substr(0, base.find("  \"images\"")) + "  \"images\": 3\n}\n";
  EXPECT_TRUE(FailsAt(number, "\"images\"", "\"images\" must be a list or a table file name"));
}

TEST(ParseProjectErrors, BothOmegaPhiKappaAndQuaternion) {
  const std::string t = Edit(kBase, "\"omega\": 1, \"phi\": -2, \"kappa\": 30",
                             "\"omega\": 1, \"phi\": -2, \"kappa\": 30, \"qw\": 1");
  EXPECT_TRUE(FailsAt(t, "{\"id\": \"1\"",
                      "give the rotation either as omega phi kappa or as qw qx qy qz, not both"));
  const std::string two = Edit(kBase, "\"omega\": 1, \"phi\": -2, \"kappa\": 30",
                               "\"omega\": 1, \"phi\": -2");
  EXPECT_TRUE(FailsAt(two, "{\"id\": \"1\"", "give all of omega, phi, kappa (or none)"));
  const std::string zero = Edit(kBase, "\"omega\": 1, \"phi\": -2, \"kappa\": 30",
                                "\"qw\": 0, \"qx\": 0, \"qy\": 0, \"qz\": 0");
  EXPECT_TRUE(FailsAt(zero, "{\"id\": \"1\"", "the quaternion qw qx qy qz must not be zero"));
}

TEST(ParseProjectErrors, BadHeightRange) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "[0, 100]", "[0]"), "\"height_range\"",
                      "\"height_range\" must be [min, max]"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "[0, 100]", "[100, 0]"), "\"height_range\"",
                      "\"height_range\" must have max >= min"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "[0, 100]", "[0, \"x\"]"), "\"height_range\"",
                      "height_range must be a number"));
  EXPECT_TRUE(FailsAtLine(Edit(kBase, "  \"height_range\": [0, 100],\n", ""), 1,
                          "missing \"height_range\" [min, max] (and no points to take it from)"));
}

TEST(ParseProjectErrors, BadSegmentsSettings) {
  auto with = [](const std::string& s) {
    return Edit(kBase, "  \"height_range\"",
                "  \"segments\": {\n    " + s + "},\n  \"height_range\"");
  };
  EXPECT_TRUE(FailsAt(with("\"tolerence\": 1"), "\"tolerence\"",
                      "unknown segments setting 'tolerence' "
                      "(tolerance, max_segments, verify_scale, evaluation)"));
  EXPECT_TRUE(FailsAt(with("\"evaluation\": \"fast\""), "\"evaluation\"",
                      "evaluation must be \"auto\", \"table\" or \"direct\""));
  EXPECT_TRUE(FailsAt(with("\"tolerance\": 0"), "\"tolerance\"", "tolerance must be > 0"));
  EXPECT_TRUE(FailsAt(with("\"tolerance\": -1e-3"), "\"tolerance\"", "tolerance must be > 0"));
  EXPECT_TRUE(FailsAt(with("\"tolerance\": \"1\""), "\"tolerance\"", "tolerance must be a number"));
  EXPECT_TRUE(FailsAt(with("\"max_segments\": 0"), "\"max_segments\"",
                      "max_segments must be an integer in [1, 1000000]"));
  EXPECT_TRUE(FailsAt(with("\"max_segments\": 2.5"), "\"max_segments\"",
                      "max_segments must be an integer in [1, 1000000]"));
  EXPECT_TRUE(FailsAt(with("\"verify_scale\": 5"), "\"verify_scale\"",
                      "verify_scale must lie in [1, 4]"));
  EXPECT_TRUE(FailsAt(with("\"verify_scale\": 0.5"), "\"verify_scale\"",
                      "verify_scale must lie in [1, 4]"));
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"", "  \"segments\": 3,\n  \"height_range\""),
                      "\"segments\"", "\"segments\" must be an object"));
}

TEST(ParseProjectErrors, PointsMustNameATable) {
  EXPECT_TRUE(FailsAt(Edit(kBase, "  \"height_range\"",
                           "  \"points\": [1, 2],\n  \"height_range\""),
                      "\"points\"", "\"points\" must name a table file 'id X Y Z'"));
}

// Errors inside table files name the table file and its line.
class ProjectTables : public ::testing::Test {
 protected:
  // The base project with "images": "images.txt" (and optionally points)
  // written to the temp dir; returns the project path.
  std::string WriteProject(const std::string& images_table, const char* points_table = nullptr) {
    std::string t = kBase;
    t = t.substr(0, t.find("  \"images\": [")) + "  \"images\": \"images.txt\"";
    if (points_table != nullptr) t += ",\n  \"points\": \"points.txt\"";
    t += "\n}\n";
    WriteTextFile(dir_.File("p.json"), t);
    if (!images_table.empty()) WriteTextFile(dir_.File("images.txt"), images_table);
    if (points_table != nullptr) WriteTextFile(dir_.File("points.txt"), points_table);
    return dir_.File("p.json");
  }
  ScopedTempDir dir_;
};

TEST_F(ProjectTables, MissingTableFiles) {
  const std::string p = WriteProject("");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, dir_.File("images.txt"), 0,
                          "cannot open the file"));
  const std::string q = WriteProject("1 cam 0 0 1000 0 0 0\n", "A 1 2 3\n");
  std::remove(dir_.File("points.txt").c_str());
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(q); }, dir_.File("points.txt"), 0,
                          "cannot open the file"));
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(dir_.File("nope.json")); }, dir_.File("nope.json"), 0,
                          "cannot open the file"));
}

TEST_F(ProjectTables, ImageTableErrors) {
  const std::string images = dir_.File("images.txt");
  std::string p = WriteProject("# header\n1 cam 0 0 1000 0 0 0\n1 cam 5 0 1000 0 0 0\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, images, 3, "duplicate image id '1'"));
  p = WriteProject("1 cam 0 0 1000 0 0 0\n\n2 nikon 5 0 1000 0 0 0\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, images, 3, "image '2': unknown camera 'nikon'"));
  p = WriteProject("1 cam 0 0 1000 0 0\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, images, 1,
                          "expected 'id camera X0 Y0 Z0 omega phi kappa'"));
  p = WriteProject("1 cam 0 0 1000 0 nan 0\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, images, 1, "column 'phi': 'nan' is not finite"));
  p = WriteProject("1 cam 0 zero 1000 0 0 0\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, images, 1,
                          "column 'Y0': 'zero' is not a number"));
}

TEST_F(ProjectTables, PointTableErrors) {
  const std::string points = dir_.File("points.txt");
  std::string p = WriteProject("1 cam 0 0 1000 0 0 0\n", "A 1 2 3\nA 1 2 3\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, points, 2, "duplicate point id 'A'"));
  p = WriteProject("1 cam 0 0 1000 0 0 0\n", "# x\nA 1 inf 3\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, points, 2, "column 'Y': 'inf' is not finite"));
}


// ---------------------------------------------------------------------------
// RPC images: a camera of model rpc / rpc-affine, each image's 90 RPC numbers
// from its "rpc_file" (relative to the project file), the bias in "params".
// The RPC files are the synthetic ones of tests/data/rpc, copied into the
// temp dir (synthetic_a_RPC.TXT: text layout, no image size;
// synthetic_b_dg.xml: DigitalGlobe XML, 28000 rows × 36000 columns), and the
// malformed ones (missing_term_RPC.TXT, non_numeric_RPC.TXT).
class RpcProject : public ::testing::Test {
 protected:
  static std::string RpcData(const std::string& name) {
    return std::string(UNIAT_SOURCE_DIR) + "/tests/data/rpc/" + name;
  }
  void SetUp() override {
    std::filesystem::create_directories(dir_.File("rpc"));
    for (const char* f : {"synthetic_a_RPC.TXT", "synthetic_b_dg.xml", "missing_term_RPC.TXT",
                          "non_numeric_RPC.TXT"}) {
      std::filesystem::copy_file(RpcData(f), dir_.File(std::string("rpc/") + f));
    }
  }
  // A project with one rpc camera (`camera` is its JSON) and the images
  // `images` (JSON list body); returns its path.
  std::string Write(const std::string& camera, const std::string& images) {
    text_ = std::string("{\n  \"uniat_project\": 1,\n  \"angle_unit\": \"deg\",\n") +
            "  \"height_range\": [0, 1000],\n  \"cameras\": [\n    " + camera + "\n  ],\n" +
            "  \"images\": [\n" + images + "\n  ]\n}\n";
    WriteTextFile(dir_.File("p.json"), text_);
    return dir_.File("p.json");
  }
  ScopedTempDir dir_;
  std::string text_;
};

TEST_F(RpcProject, ImagesTakeTheirRpcFromTheFileAndTheBiasFromParams) {
  const std::string p = Write(
      R"({"id": "wv", "model": "rpc", "unit": "px", "params": {"sample_b0": -0.5}})",
      R"(    {"id": "a", "camera": "wv", "rpc_file": "rpc/synthetic_a_RPC.TXT",
     "params": {"line_a0": 1.25}},
    {"id": "b", "camera": "wv", "rpc_file": "rpc/synthetic_b_dg.xml",
     "free": ["line_a_line"]})");
  const Project project = ReadProject(p);
  const adjust::Block& block = project.block;
  ASSERT_EQ(block.images.size(), 2u);
  const RpcFile a = ReadRpcFile(RpcData("synthetic_a_RPC.TXT"));
  const RpcFile b = ReadRpcFile(RpcData("synthetic_b_dg.xml"));
  const std::vector<double> pa = RpcModelParams(a, {1.25, 0, 0, -0.5, 0, 0});
  const std::vector<double> pb = RpcModelParams(b, {0, 0, 0, -0.5, 0, 0});
  EXPECT_EQ(block.images[0].chain.F().model->name(), "rpc");
  EXPECT_EQ(block.images[0].chain.F().params, pa);
  EXPECT_EQ(block.images[1].chain.F().params, pb);
  EXPECT_EQ(block.images[1].freedom.free, std::vector<std::string>{"line_a_line"});
  // The camera had no extent: the union of the images' formats, (line,
  // sample): b's file has 28000 × 36000 px; a's has no size, so
  // LINE_OFF ± LINE_SCALE, SAMP_OFF ± SAMP_SCALE.
  ASSERT_TRUE(block.cameras[0].has_extent);
  const Eigen::Vector4d e = block.cameras[0].extent;
  EXPECT_DOUBLE_EQ(e[0], std::min(0.0, a.line_off - a.line_scale));
  EXPECT_DOUBLE_EQ(e[1], std::min(0.0, a.samp_off - a.samp_scale));
  EXPECT_DOUBLE_EQ(e[2], std::max(27999.0, a.line_off + a.line_scale));
  EXPECT_DOUBLE_EQ(e[3], std::max(35999.0, a.samp_off + a.samp_scale));
  // The RPC files are inputs (not to be overwritten by outputs).
  EXPECT_NE(std::find(project.input_files.begin(), project.input_files.end(),
                      dir_.File("rpc/synthetic_a_RPC.TXT")),
            project.input_files.end());
  // The RPC's own offset point projects to its (LINE_OFF, SAMP_OFF) + bias.
  Eigen::Vector2d xp;
  ASSERT_TRUE(block.images[0].chain.F().model->Project(
      pa.data(), Eigen::Vector3d(a.lat_off, a.long_off, a.height_off), &xp));
  EXPECT_NEAR(xp[0], a.line_off + a.line_scale * a.line_num[0] + 1.25, 1e-6);
}

TEST_F(RpcProject, ExtentFromTheImageSizeAndAGivenExtentWins) {
  std::string p = Write(R"({"id": "wv", "model": "rpc-affine"})",
                        R"(    {"id": "b", "camera": "wv", "rpc_file": "rpc/synthetic_b_dg.xml"})");
  Project project = ReadProject(p);
  EXPECT_TRUE(project.block.cameras[0].extent.isApprox(Eigen::Vector4d(0, 0, 27999, 35999)));
  EXPECT_EQ(project.block.images[0].chain.F().model->name(), "rpc-affine");
  p = Write(R"({"id": "wv", "model": "rpc", "extent": [100, 200, 900, 1200]})",
            R"(    {"id": "b", "camera": "wv", "rpc_file": ")" + dir_.File("rpc/synthetic_b_dg.xml") +
                R"("})");  // an absolute path
  project = ReadProject(p);
  EXPECT_TRUE(project.block.cameras[0].extent.isApprox(Eigen::Vector4d(100, 200, 900, 1200)));
}

TEST_F(RpcProject, Errors) {
  const std::string cam = R"({"id": "wv", "model": "rpc"})";
  // A missing file: the project's line of "rpc_file".
  std::string p = Write(cam, R"(    {"id": "a", "camera": "wv",
     "rpc_file": "rpc/absent_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "absent_RPC"),
                          "image 'a': cannot open the RPC file '" +
                              dir_.File("rpc/absent_RPC.TXT") + "'"));
  // Malformed files: the reader's file:line passes through.
  p = Write(cam, R"(    {"id": "a", "camera": "wv", "rpc_file": "rpc/missing_term_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, dir_.File("rpc/missing_term_RPC.TXT"), 49,
                          "LINE_DEN_COEFF_7 missing"));
  p = Write(cam, R"(    {"id": "a", "camera": "wv", "rpc_file": "rpc/non_numeric_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, dir_.File("rpc/non_numeric_RPC.TXT"), 8,
                          "LAT_SCALE: '0.1O5' is not a number"));
  // rpc_file on a frame camera.
  p = Write(R"({"id": "wv", "model": "frame", "extent": [0, 0, 10, 10]})",
            R"(    {"id": "x", "camera": "wv",
     "rpc_file": "rpc/synthetic_a_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"rpc_file\""),
                          "image 'x': rpc_file needs an rpc or rpc-affine camera"));
  // Not a string.
  p = Write(cam, R"(    {"id": "a", "camera": "wv",
     "rpc_file": 3})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"rpc_file\""),
                          "\"rpc_file\" must name an RPC file"));
  // An RPC image without its file (the RPC numbers would be defaults).
  p = Write(cam, R"(    {"id": "a", "camera": "wv",
     "params": {"line_a0": 1}})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "{\"id\": \"a\""),
                          "image 'a': an rpc camera's image needs \"rpc_file\""));
  // An RPC camera in mm.
  p = Write(R"({"id": "wv", "model": "rpc", "unit": "mm"})",
            R"(    {"id": "a", "camera": "wv", "rpc_file": "rpc/synthetic_a_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"unit\""),
                          "an rpc camera measures in px, not 'mm'"));
  // A misspelt key is still refused, and the message lists rpc_file.
  p = Write(cam, R"(    {"id": "a", "camera": "wv", "rpcfile": "rpc/synthetic_a_RPC.TXT"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "rpcfile"),
                          "unknown image key \"rpcfile\" (known: id, camera, params, free, fixed, "
                          "rpc_file, model_data)"));
}

// Issue 11: RPC numbers out of their physical range were accepted. Given
// in "params" instead of a file, they get the same checks, at their line.
TEST_F(RpcProject, InlineRpcNumbersGetThePhysicalChecksOfAnRpcFile) {
  const std::vector<double> v = RpcModelParams(ReadRpcFile(RpcData("synthetic_a_RPC.TXT")));
  const models::RpcModel model;
  auto write = [&](const std::string& bad_name, double bad_value) {
    std::ostringstream params;
    params.precision(17);
    for (int q = models::RpcKernel::kNumBiasParams; q < models::RpcKernel::kNumParams; ++q) {
      const std::string& name = model.params_info()[q].name;
      params << (q == models::RpcKernel::kNumBiasParams ? "" : ",\n") << "       \"" << name
             << "\": " << (name == bad_name ? bad_value : v[q]);
    }
    return Write(R"({"id": "wv", "model": "rpc", "unit": "px"})",
                 "    {\"id\": \"a\", \"camera\": \"wv\",\n     \"params\": {\n" + params.str() + "}}");
  };
  EXPECT_EQ(ReadProject(write("", 0.0)).block.images.size(), 1u);
  std::string p = write("HEIGHT_SCALE", -750.0);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"HEIGHT_SCALE\""),
                          "image 'a': HEIGHT_SCALE must lie in (0, 100 km] (m), got -750"));
  p = write("LAT_OFF", 200.0);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"LAT_OFF\""),
                          "image 'a': LAT_OFF must lie in [-90, 90] (degrees), got 200"));
}

// The image table stays frame-only: an RPC camera's tabulated image has no
// RPC and is refused at its line.
TEST_F(RpcProject, TabulatedImagesOfAnRpcCameraAreRefused) {
  WriteTextFile(dir_.File("images.txt"), "# id camera X0 Y0 Z0 omega phi kappa\na wv 0 0 0 0 0 0\n");
  text_ = R"({"uniat_project": 1, "angle_unit": "deg", "height_range": [0, 1000],
  "cameras": [{"id": "wv", "model": "rpc", "extent": [0, 0, 10, 10]}],
  "images": "images.txt"})";
  WriteTextFile(dir_.File("p.json"), text_);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(dir_.File("p.json")); }, dir_.File("images.txt"), 2,
                          "needs \"rpc_file\""));
}

// ---------------------------------------------------------------------------
// Data models: a "pushbroom-ephemeris" camera, each image's DigitalGlobe
// metadata file as its "model_data" (tests/data/dg/minimal.xml, copied into
// the temp dir; the real rpc_WV3.xml from ../shared/data/rpc where present).
class ModelDataProject : public ::testing::Test {
 protected:
  static std::string DgData(const std::string& name) {
    return std::string(UNIAT_SOURCE_DIR) + "/tests/data/dg/" + name;
  }
  void SetUp() override {
    std::filesystem::create_directories(dir_.File("dg"));
    for (const char* f : {"minimal.xml", "unclosed.xml"}) {
      std::filesystem::copy_file(DgData(f), dir_.File(std::string("dg/") + f));
    }
  }
  // A project with `object_system` (JSON, may be empty), one camera and the
  // images `images` (JSON list body); returns its path.
  std::string Write(const std::string& object_system, const std::string& camera,
                    const std::string& images) {
    text_ = std::string("{\n  \"uniat_project\": 1,\n  \"angle_unit\": \"deg\",\n") +
            (object_system.empty() ? "" : "  \"object_system\": " + object_system + ",\n") +
            "  \"height_range\": [0, 1000],\n  \"cameras\": [\n    " + camera + "\n  ],\n" +
            "  \"images\": [\n" + images + "\n  ]\n}\n";
    WriteTextFile(dir_.File("p.json"), text_);
    return dir_.File("p.json");
  }
  ScopedTempDir dir_;
  std::string text_;
};

TEST_F(ModelDataProject, EachImageBringsItsEphemerisAndTheObjectSystemItsFrame) {
  const std::string cam =
      R"({"id": "dg", "model": "pushbroom-ephemeris", "extent": [0, 0, 99, 199]})";
  const std::string p = Write("", cam, R"(    {"id": "a", "camera": "dg", "model_data": "dg/minimal.xml",
     "params": {"roll": 0.001}, "free": ["roll_rate"]})");
  const Project project = ReadProject(p);
  ASSERT_EQ(project.block.images.size(), 1u);
  const models::ImageChain& chain = project.block.images[0].chain;
  EXPECT_EQ(chain.F().model->name(), "pushbroom-ephemeris");
  const auto* F = dynamic_cast<const models::PushbroomEphemerisModel*>(chain.F().model.get());
  ASSERT_NE(F, nullptr) << "the image's own model, not the camera's description";
  EXPECT_FALSE(F->has_object_frame()) << "no object system: ECEF";
  EXPECT_NEAR(chain.F().params[F->ParamIndex("roll")], 0.001 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(project.block.images[0].freedom.free, std::vector<std::string>{"roll_rate"});
  EXPECT_NE(std::find(project.input_files.begin(), project.input_files.end(),
                      dir_.File("dg/minimal.xml")),
            project.input_files.end());
  // Priors on the position corrections are on the corrections (not a
  // centre in X̄ as for a frame camera's X0 Y0 Z0).
  WriteTextFile(dir_.File("priors.txt"), "# image param value sigma\na dX 0.5 3\na dY 0 3\n");
  std::string with_priors = text_;
  with_priors.replace(with_priors.find("\"images\""), 0, "\"priors\": \"priors.txt\",\n  ");
  WriteTextFile(dir_.File("p.json"), with_priors);
  const Project priors = ReadProject(dir_.File("p.json"));
  ASSERT_EQ(priors.block.param_priors.size(), 2u);
  EXPECT_EQ(priors.block.param_priors[0].param, "dX");
  EXPECT_EQ(priors.block.param_priors[0].value, 0.5);
  EXPECT_EQ(priors.block.param_priors[1].sigma, 3.0);
  // With a map projection its tangent point is the model's object frame.
  const Project utm = ReadProject(Write(R"({"model": "utm", "params": {"zone": 32}})", cam,
                                        R"(    {"id": "a", "camera": "dg", "model_data": "dg/minimal.xml"})"));
  const auto* G = dynamic_cast<const models::PushbroomEphemerisModel*>(
      utm.block.images[0].chain.F().model.get());
  ASSERT_NE(G, nullptr);
  EXPECT_TRUE(G->has_object_frame());
  const models::Stage<models::ObjectTransform>& U = utm.block.images[0].chain.U()[0];
  const double lat0 = U.params[U.model->ParamIndex("lat0")];
  const double lon0 = U.params[U.model->ParamIndex("lon0")];
  const double h0 = U.params[U.model->ParamIndex("h0")];
  double X, Y, Z;
  GeographicLib::Geocentric::WGS84().Forward(lat0 * 180.0 / M_PI, lon0 * 180.0 / M_PI, h0, X, Y, Z);
  EXPECT_LT((G->ToEcef(Eigen::Vector3d::Zero()) - Eigen::Vector3d(X, Y, Z)).norm(), 1e-6);
}

TEST_F(ModelDataProject, Errors) {
  const std::string cam =
      R"({"id": "dg", "model": "pushbroom-ephemeris", "extent": [0, 0, 99, 199]})";
  // An image without its data.
  std::string p = Write("", cam, R"(    {"id": "a", "camera": "dg"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"id\": \"a\""),
                          "image 'a': a pushbroom-ephemeris camera's image needs \"model_data\""));
  // A missing file: the project's line of "model_data".
  p = Write("", cam, R"(    {"id": "a", "camera": "dg",
     "model_data": "dg/absent.xml"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "absent.xml"),
                          "image 'a': cannot open the model data file '" +
                              dir_.File("dg/absent.xml") + "'"));
  // A malformed file: the reader's file:line passes through.
  p = Write("", cam, R"(    {"id": "a", "camera": "dg", "model_data": "dg/unclosed.xml"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, dir_.File("dg/unclosed.xml"), 93,
                          "end tag </isd> does not match <IMD> of line 4"));
  // model_data on a frame camera.
  p = Write("", R"({"id": "f", "model": "frame", "extent": [0, 0, 10, 10]})",
            R"(    {"id": "x", "camera": "f",
     "model_data": "dg/minimal.xml"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"model_data\""),
                          "image 'x': \"model_data\" needs a camera whose model takes it"));
  // An object system without a tangent point, and a free one.
  p = Write(R"({"model": "helmert"})", cam,
            R"(    {"id": "a", "camera": "dg", "model_data": "dg/minimal.xml"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"id\": \"a\""),
                          "needs no object system (ECEF) or one map projection"));
  p = Write(R"({"model": "utm", "params": {"zone": 32}, "free": ["lat0"]})", cam,
            R"(    {"id": "a", "camera": "dg", "model_data": "dg/minimal.xml"})");
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(p); }, p, LineContaining(text_, "\"id\": \"a\""),
                          "needs the object system's tangent point fixed ('lat0' is free)"));
}

// The real WorldView metadata through a project: in geodetic X̄ the IMD's
// corner coordinates land on the corner pixels (as the model alone puts
// them, tests/io/dg_metadata_test.cc).
TEST_F(ModelDataProject, RealDigitalGlobeImageCornersThroughTheProject) {
  const std::string path = std::string(UNIAT_SOURCE_DIR) + "/../shared/data/rpc/rpc_WV3.xml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const DgMetadata dg = ReadDgMetadata(path);
  const std::string cam = R"({"id": "wv", "model": "pushbroom-ephemeris", "extent": [0, 0, )" +
                          std::to_string(dg.num_rows - 1) + ", " +
                          std::to_string(dg.num_columns - 1) + "]}";
  const Project project = ReadProject(
      Write(R"({"model": "geodetic"})", cam,
            R"(    {"id": "wv", "camera": "wv", "model_data": ")" + path + R"("})"));
  const models::ImageChain& chain = project.block.images[0].chain;
  const double H = dg.num_rows - 1.0, W = dg.num_columns - 1.0;
  const Eigen::Vector2d pixels[4] = {{0, 0}, {0, W}, {H, W}, {H, 0}};  // UL UR LR LL
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d xp;
    ASSERT_TRUE(chain.Project(
        Eigen::Vector3d(dg.corners[k].lat_deg, dg.corners[k].lon_deg, dg.corners[k].height_m), &xp));
    EXPECT_LT((xp - pixels[k]).norm(), 0.05) << "corner " << k << ": " << xp.transpose();
  }
}

}  // namespace
}  // namespace uniat::io
