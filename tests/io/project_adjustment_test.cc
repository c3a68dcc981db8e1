// io/project.h, the adjustment inputs: the observations, control, gnss and
// attitude tables, free/fixed lists, the "adjustment" settings, the points
// dropped with a warning, and the errors — each at the exact file:line of
// the offending row or JSON value (docs/FORMATS.md "Adjustment tables").
//
// The fixture is a project folder written per test: project.json (kJson,
// two inline images) and its tables; a test replaces one table or edits the
// JSON by exact text replacement, and expected lines are found with
// LineContaining on a marker, never counted by hand.

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "io/project.h"
#include "models/rotation_convention.h"
#include "io/report.h"
#include "io/rpc_file.h"
#include "io/read_error.h"
#include "io_test_util.h"
#include "universal/chain.h"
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

constexpr double kDeg = M_PI / 180.0;

const char* const kJson = R"({
  "uniat_project": 1,
  "angle_unit": "deg",
  "height_range": [0, 100],
  "cameras": [
    {"id": "cam",
     "unit": "mm",
     "extent": [-50, -50, 50, 50],
     "params": {"c": 100.0, "xp_H": 0.01},
     "corrections": [{"model": "brown", "params": {"k1": 1e-6}}],
     "sigma": [0.004, 0.005],
     "free": ["c", "k1"],
     "fixed": ["xp_H"]}
  ],
  "images": [
    {"id": "1", "camera": "cam",
     "params": {"X0": 0, "Y0": 0, "Z0": 1000, "omega": 0, "phi": 0, "kappa": 0}},
    {"id": "2", "camera": "cam",
     "params": {"X0": 400, "Y0": 0, "Z0": 1000, "omega": 0, "phi": 0, "kappa": 0},
     "fixed": ["rotation"]}
  ],
  "points": "points.txt",
  "observations": "observations.txt",
  "control": "control.txt",
  "gnss": "gnss.txt",
  "attitude": "attitude.txt",
  "adjustment": {
    "residual": "rigorous",
    "linear_solver": "dense_schur",
    "robustify": "huber",
    "robust_scale": 2.5,
    "flag_threshold": 4.0,
    "num_iterations": 7,
    "num_threads": 2,
    "covariance": false,
    "preconditioner": "jacobi"
  }
}
)";

const char* const kPoints =
    "# id X Y Z\n"
    "A 100 100 50\n"
    "B 300 -100 20\n"
    "C 200 0 0\n"
    "D 250 50 10\n";

// A and B in both images; C in image 1 only (dropped, with a warning); D
// in none (a tie point nobody observes: dropped silently); G1, a control
// point not in the points table, in image 2 only (kept: control).
const char* const kObservations =
    "# image point x y [sigma_x sigma_y]\n"
    "1 A 10.0 10.0\n"
    "2 A -30.0 10.0 0.002 0.003\n"
    "\n"
    "1 B 30.0 -10.0\n"
    "2 B -10.0 -10.0\n"
    "1 C 20.0 0.0\n"
    "2 G1 -35.0 -5.0\n";

const char* const kControl =
    "# point X Y Z sX sY sZ [check]\n"
    "A 100.01 99.98 50.02 0.02 0.02 0.03\n"
    "G1 50 -50 5 0.01 0.01 0.02\n"
    "B 300.1 -100.1 20.2 0.05 0.05 0.05 check\n";

const char* const kGnss =
    "# image X0 Y0 Z0 sX sY sZ\n"
    "1 0.1 -0.1 1000.2 0.05 0.06 0.07\n"
    "2 400.0 0.0 999.9 0.05 0.05 0.1\n";

const char* const kAttitude =
    "# image omega phi kappa s_omega s_phi s_kappa   (deg)\n"
    "2 0.5 -0.25 90 0.01 0.02 0.03\n";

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

class AdjustmentInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    tables_ = {{"points.txt", kPoints},   {"observations.txt", kObservations},
               {"control.txt", kControl}, {"gnss.txt", kGnss},
               {"attitude.txt", kAttitude}};
    json_ = kJson;
  }
  // Writes the project and its tables; returns the project path.
  std::string Write() {
    WriteTextFile(dir_.File("project.json"), json_);
    for (const auto& [name, text] : tables_) WriteTextFile(dir_.File(name), text);
    return dir_.File("project.json");
  }
  Project Read() { return ReadProject(Write()); }

  // Expects ReadProject to fail at the line of `marker` in table `name`
  // after that table's text became `text`.
  ::testing::AssertionResult TableFailsAt(const std::string& name, const std::string& text,
                                          const std::string& marker, const std::string& part) {
    tables_[name] = text;
    const int line = LineContaining(text, marker);
    if (line == 0) return ::testing::AssertionFailure() << "marker not in table: " << marker;
    const std::string path = Write();
    return ReadErrorAt([&] { ReadProject(path); }, dir_.File(name), line, part);
  }
  // The same for the project file (its text becoming `json`).
  ::testing::AssertionResult JsonFailsAt(const std::string& json, const std::string& marker,
                                         const std::string& part) {
    json_ = json;
    const int line = LineContaining(json, marker);
    if (line == 0) return ::testing::AssertionFailure() << "marker not in JSON: " << marker;
    const std::string path = Write();
    return ReadErrorAt([&] { ReadProject(path); }, path, line, part);
  }

  ScopedTempDir dir_;
  std::map<std::string, std::string> tables_;
  std::string json_;
};

// ---------------------------------------------------------------------------
// Valid inputs.

TEST_F(AdjustmentInputs, ObservationsWithDefaultAndOwnSigmaAndTheirLines) {
  const Project p = Read();
  const adjust::Block& b = p.block;
  // Kept: A, B (both images), G1 (control, one image); C and D dropped.
  ASSERT_EQ(b.points.size(), 3u);
  EXPECT_EQ(b.points[0].id, "A");
  EXPECT_EQ(b.points[1].id, "B");
  EXPECT_EQ(b.points[2].id, "G1");
  ASSERT_EQ(b.observations.size(), 5u);
  struct Expected {
    int image, point;
    double x, y, sx, sy;
    const char* marker;
  };
  const Expected expected[5] = {
      {0, 0, 10.0, 10.0, 0.004, 0.005, "1 A "},     // σ: the camera's
      {1, 0, -30.0, 10.0, 0.002, 0.003, "2 A "},    // σ: its own
      {0, 1, 30.0, -10.0, 0.004, 0.005, "1 B "},
      {1, 1, -10.0, -10.0, 0.004, 0.005, "2 B "},
      {1, 2, -35.0, -5.0, 0.004, 0.005, "2 G1 "},  // indices follow the drop
  };
  for (int k = 0; k < 5; ++k) {
    const adjust::Observation& o = b.observations[k];
    const Expected& e = expected[k];
    EXPECT_EQ(o.image, e.image) << k;
    EXPECT_EQ(o.point, e.point) << k;
    EXPECT_EQ(o.xp, Eigen::Vector2d(e.x, e.y)) << k;
    EXPECT_EQ(o.sigma, Eigen::Vector2d(e.sx, e.sy)) << k;
    EXPECT_EQ(o.line, LineContaining(kObservations, e.marker)) << k;
  }
  // All tables are inputs (outputs never overwrite them).
  const std::set<std::string> inputs(p.input_files.begin(), p.input_files.end());
  for (const char* f : {"project.json", "points.txt", "observations.txt", "control.txt",
                        "gnss.txt", "attitude.txt"}) {
    EXPECT_TRUE(inputs.count(dir_.File(f))) << f;
  }
}

TEST_F(AdjustmentInputs, PointsSeenOnceAreDroppedWithAWarning) {
  const Project p = Read();
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_EQ(p.warnings[0], dir_.File("project.json") +
                               ": 1 point(s) seen in fewer than two images were dropped (e.g. C)");
  for (const auto& o : p.block.observations) EXPECT_NE(p.block.points[o.point].id, "C");
  // Without C's row nothing is dropped and nothing is said (D, observed by
  // nobody, is no "seen once" case).
  tables_["observations.txt"] = Edit(kObservations, "1 C 20.0 0.0\n", "");
  EXPECT_TRUE(Read().warnings.empty());
}

TEST_F(AdjustmentInputs, ControlAndCheckPoints) {
  const adjust::Block b = Read().block;
  const adjust::ObjectPoint& a = b.points[0];
  EXPECT_EQ(a.kind, adjust::PointKind::kControl);
  EXPECT_EQ(a.Xbar, Eigen::Vector3d(100, 100, 50));  // start value: the points table
  EXPECT_EQ(a.reference, Eigen::Vector3d(100.01, 99.98, 50.02));
  EXPECT_EQ(a.sigma, Eigen::Vector3d(0.02, 0.02, 0.03));
  const adjust::ObjectPoint& chk = b.points[1];
  EXPECT_EQ(chk.kind, adjust::PointKind::kCheck);
  EXPECT_EQ(chk.reference, Eigen::Vector3d(300.1, -100.1, 20.2));
  EXPECT_EQ(chk.Xbar, Eigen::Vector3d(300, -100, 20));
  const adjust::ObjectPoint& g = b.points[2];
  EXPECT_EQ(g.kind, adjust::PointKind::kControl);
  EXPECT_EQ(g.Xbar, Eigen::Vector3d(50, -50, 5));  // not in the points table: its control value
  EXPECT_EQ(g.reference, g.Xbar);
  EXPECT_EQ(g.sigma, Eigen::Vector3d(0.01, 0.01, 0.02));
}

TEST_F(AdjustmentInputs, ControlSigmaZeroFixesThatCoordinate) {
  tables_["control.txt"] = Edit(kControl, "G1 50 -50 5 0.01 0.01 0.02", "G1 50 -50 5 0 0 0.02");
  const adjust::Block b = Read().block;
  EXPECT_EQ(b.points[2].sigma, Eigen::Vector3d(0.0, 0.0, 0.02));  // X, Y fixed; Z weighted
}

TEST_F(AdjustmentInputs, DistancesTable) {
  json_.insert(json_.rfind('}'), ", \"distances\": \"distances.txt\"\n");
  const std::string d = "# point1 point2 distance sigma\nA B 123.25 0.001\n";
  tables_["distances.txt"] = d;
  const adjust::Block b = Read().block;
  ASSERT_EQ(b.distances.size(), 1u);
  EXPECT_EQ(b.points[b.distances[0].point1].id, "A");
  EXPECT_EQ(b.points[b.distances[0].point2].id, "B");
  EXPECT_EQ(b.distances[0].distance, 123.25);
  EXPECT_EQ(b.distances[0].sigma, 0.001);
  EXPECT_EQ(b.distances[0].line, 2);
  EXPECT_TRUE(TableFailsAt("distances.txt", Edit(d, "A B", "A Q"), "A Q", "unknown point 'Q'"));
  EXPECT_TRUE(TableFailsAt("distances.txt", Edit(d, "A B", "A A"), "A A", "a distance needs two points"));
  EXPECT_TRUE(TableFailsAt("distances.txt", Edit(d, "0.001", "0"), "A B", "'sigma' must be > 0"));
  EXPECT_TRUE(TableFailsAt("distances.txt", Edit(d, " 0.001", ""), "A B",
                           "expected 'point1 point2 distance sigma'"));
  EXPECT_TRUE(TableFailsAt("distances.txt", d + "B A 1 1\n", "B A", "duplicate distance B A"));
  // C is seen once and dropped: its distance cannot be kept.
  EXPECT_TRUE(TableFailsAt("distances.txt", Edit(d, "A B", "A C"), "A C",
                           "point 'C' of the distance is seen in fewer than two images"));
}

// "rotation": the attitude table's three values and an inline image's
// named angles in the project's convention (kappa-phi-omega: R = R_κ R_φ R_ω).
TEST_F(AdjustmentInputs, RotationConventionOfImagesAndAttitude) {
  json_ = Edit(json_, R"("angle_unit": "deg",)", R"("angle_unit": "deg", "rotation": "kappa-phi-omega",)");
  json_ = Edit(json_, R"("X0": 400, "Y0": 0, "Z0": 1000, "omega": 0, "phi": 0, "kappa": 0)",
               R"("X0": 400, "Y0": 0, "Z0": 1000, "omega": 1.5, "phi": -2, "kappa": 30)");
  const adjust::Block b = Read().block;
  const double a[3] = {30 * M_PI / 180, -2 * M_PI / 180, 1.5 * M_PI / 180};  // κ φ ω
  double q[4];
  models::QuaternionFromAngles(models::RotationConvention::kKappaPhiOmega, a, q);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(b.images[1].chain.F().params[3 + i], q[i], 1e-15);
  // attitude.txt "2 0.5 -0.25 90": κ = 0.5, φ = −0.25, ω = 90 (deg).
  ASSERT_EQ(b.attitude_priors.size(), 1u);
  const double t[3] = {0.5 * M_PI / 180, -0.25 * M_PI / 180, 90 * M_PI / 180};
  models::QuaternionFromAngles(models::RotationConvention::kKappaPhiOmega, t, q);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(b.attitude_priors[0].q[i], q[i], 1e-15);
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, R"("angle_unit": "deg",)", R"("angle_unit": "deg", "rotation": "opk",)"),
                          R"("rotation": "opk")", "\"rotation\" must be omega-phi-kappa, phi-omega-kappa or kappa-phi-omega"));
}

TEST_F(AdjustmentInputs, GnssAndAttitudePriors) {
  const adjust::Block b = Read().block;
  ASSERT_EQ(b.param_priors.size(), 6u);
  const char* names[3] = {"X0", "Y0", "Z0"};
  const double v[2][3] = {{0.1, -0.1, 1000.2}, {400.0, 0.0, 999.9}};
  const double s[2][3] = {{0.05, 0.06, 0.07}, {0.05, 0.05, 0.1}};
  for (int j = 0; j < 2; ++j) {
    for (int a = 0; a < 3; ++a) {
      const adjust::ParamPrior& pr = b.param_priors[3 * j + a];
      EXPECT_EQ(pr.image, j);
      EXPECT_EQ(pr.param, names[a]);
      EXPECT_EQ(pr.value, v[j][a]);
      EXPECT_EQ(pr.sigma, s[j][a]);
    }
  }
  ASSERT_EQ(b.attitude_priors.size(), 1u);
  const adjust::AttitudePrior& at = b.attitude_priors[0];
  EXPECT_EQ(at.image, 1);
  double q[4];
  models::QuaternionFromOmegaPhiKappa(0.5 * kDeg, -0.25 * kDeg, 90 * kDeg, q);
  // The same conversion of the same numbers: rounding only.
  EXPECT_NEAR((at.q - Eigen::Vector4d(q[0], q[1], q[2], q[3])).norm(), 0.0, 1e-15);
  EXPECT_NEAR((at.sigma - Eigen::Vector3d(0.01, 0.02, 0.03) * kDeg).norm(), 0.0, 1e-18);
}

TEST_F(AdjustmentInputs, AttitudeInTheProjectsAngleUnit) {
  json_ = Edit(kJson, "\"angle_unit\": \"deg\"", "\"angle_unit\": \"gon\"");
  const adjust::Block b = Read().block;
  ASSERT_EQ(b.attitude_priors.size(), 1u);
  double q[4];
  const double gon = M_PI / 200.0;
  models::QuaternionFromOmegaPhiKappa(0.5 * gon, -0.25 * gon, 90 * gon, q);
  EXPECT_NEAR((b.attitude_priors[0].q - Eigen::Vector4d(q[0], q[1], q[2], q[3])).norm(), 0.0,
              1e-15);
  EXPECT_NEAR(b.attitude_priors[0].sigma[2], 0.03 * gon, 1e-18);
}

TEST_F(AdjustmentInputs, FreeAndFixedListsAndAdjustmentSettings) {
  const Project p = Read();
  const adjust::Block& b = p.block;
  EXPECT_EQ(b.cameras[0].freedom.free, (std::vector<std::string>{"c", "k1"}));
  EXPECT_EQ(b.cameras[0].freedom.fixed, (std::vector<std::string>{"xp_H"}));
  EXPECT_TRUE(b.images[0].freedom.free.empty());
  EXPECT_TRUE(b.images[0].freedom.fixed.empty());
  EXPECT_EQ(b.images[1].freedom.fixed, (std::vector<std::string>{"rotation"}));
  const adjust::AdjustOptions& o = p.adjust_options;
  EXPECT_EQ(o.residual, adjust::ResidualKind::kRigorous);
  EXPECT_EQ(o.linear_solver, "dense_schur");
  EXPECT_EQ(o.preconditioner, "jacobi");
  EXPECT_EQ(o.loss, adjust::LossKind::kHuber);
  EXPECT_EQ(o.loss_scale, 2.5);
  EXPECT_EQ(o.flag_threshold, 4.0);
  EXPECT_EQ(o.num_iterations, 7);
  EXPECT_EQ(o.num_threads, 2);
  EXPECT_FALSE(o.compute_covariance);
  // Without "adjustment": the defaults.
  json_ = kJson;
  json_ = json_.substr(0, json_.find(",\n  \"adjustment\"")) + "\n}\n";
  const adjust::AdjustOptions d = Read().adjust_options;
  const adjust::AdjustOptions def;
  EXPECT_EQ(d.residual, def.residual);
  EXPECT_EQ(d.linear_solver, def.linear_solver);
  EXPECT_EQ(d.num_iterations, def.num_iterations);
  EXPECT_EQ(d.loss, def.loss);
}

TEST_F(AdjustmentInputs, FixedImagesFixTheirExteriorOrientation) {
  json_ = Edit(kJson, "\"covariance\": false,",
               "\"covariance\": false,\n    \"fixed_images\": [\"1\"],");
  // (Its GNSS row would weigh nothing on a fixed centre: refused, see below.)
  tables_["gnss.txt"] = Edit(kGnss, "1 0.1 -0.1 1000.2 0.05 0.06 0.07\n", "");
  const adjust::Block b = Read().block;
  EXPECT_EQ(b.images[0].freedom.fixed, (std::vector<std::string>{"X0", "Y0", "Z0", "rotation"}));
  EXPECT_EQ(b.images[1].freedom.fixed, (std::vector<std::string>{"rotation"}));
}

TEST_F(AdjustmentInputs, ObjectSystemFreedom) {
  // (Without the GNSS table: priors given in X̄ cannot follow an adjusted U.)
  json_ = Edit(Edit(kJson, "  \"gnss\": \"gnss.txt\",\n", ""), "  \"height_range\"",
               "  \"object_system\": {\"model\": \"helmert\", \"free\": [\"m\"]},\n"
               "  \"height_range\"");
  const adjust::Block b = Read().block;
  ASSERT_EQ(b.object_system_freedom.size(), 1u);
  EXPECT_EQ(b.object_system_freedom[0].free, (std::vector<std::string>{"m"}));
}

// ---------------------------------------------------------------------------
// Bad table rows: ReadError at the table file and the row's line.

TEST_F(AdjustmentInputs, BadObservationRows) {
  const std::string obs = kObservations;
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "1 B 30.0 -10.0", "1 B 30.0 -10.0 0.5"),
                           "1 B ", "expected 'image point x y [sigma_x sigma_y]'"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "1 B 30.0 -10.0", "1 B 30.0"), "1 B ",
                           "expected 'image point x y [sigma_x sigma_y]'"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "2 B ", "9 B "), "9 B ",
                           "unknown image '9'"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "2 B ", "2 Q "), "2 Q ",
                           "unknown point 'Q' (give its start values in the points table)"));
  EXPECT_TRUE(TableFailsAt("observations.txt", obs + "1 A 11.0 12.0\n", "1 A 11.0",
                           "point 'A' observed twice in image '1'"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "1 B 30.0", "1 B nan"), "1 B ",
                           "column 'x': 'nan' is not finite"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "-10.0 -10.0", "-10.0 inf"), "2 B ",
                           "column 'y': 'inf' is not finite"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "1 B 30.0", "1 B 30.0x"), "1 B ",
                           "column 'x': '30.0x' is not a number"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "0.002 0.003", "-0.002 0.003"), "2 A ",
                           "'sigma_x' must be > 0, got -0.002"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "0.002 0.003", "0.002 0"), "2 A ",
                           "'sigma_y' must be > 0, got 0"));
  EXPECT_TRUE(TableFailsAt("observations.txt", Edit(obs, "0.002 0.003", "0.002 nan"), "2 A ",
                           "'sigma_y'"));
}

TEST_F(AdjustmentInputs, BadControlRows) {
  const std::string c = kControl;
  EXPECT_TRUE(TableFailsAt("control.txt",
                           Edit(c, "G1 50 -50 5 0.01 0.01 0.02", "G1 50 -50 5 0.01 0.01"),
                           "G1 ", "expected 'point X Y Z sigmaX sigmaY sigmaZ [check]'"));
  EXPECT_TRUE(TableFailsAt("control.txt", c + "A 1 2 3 0.1 0.1 0.1\n", "A 1 2 3",
                           "duplicate control point 'A'"));
  EXPECT_TRUE(TableFailsAt("control.txt", Edit(c, "0.01 0.01 0.02", "0.01 0.01 -1"), "G1 ",
                           "'sigmaZ' must be >= 0 (0 fixes the coordinate), got -1"));
  EXPECT_TRUE(TableFailsAt("control.txt", Edit(c, "G1 50 -50", "G1 50 inf"), "G1 ",
                           "column 'Y': 'inf' is not finite"));
  EXPECT_TRUE(TableFailsAt("control.txt", Edit(c, "0.05 check", "0.05 chk"), "B 300",
                           "the 8th column may only be 'check', not 'chk'"));
}

TEST_F(AdjustmentInputs, BadGnssRows) {
  const std::string g = kGnss;
  EXPECT_TRUE(TableFailsAt("gnss.txt", Edit(g, "2 400.0", "7 400.0"), "7 400",
                           "unknown image '7'"));
  EXPECT_TRUE(TableFailsAt("gnss.txt", Edit(g, "0.05 0.05 0.1", "0.05 0.05"), "2 400",
                           "expected 'image X0 Y0 Z0 sigmaX sigmaY sigmaZ'"));
  EXPECT_TRUE(TableFailsAt("gnss.txt", Edit(g, "0.05 0.06 0.07", "0.05 0 0.07"), "1 0.1",
                           "'sigmaY' must be > 0, got 0"));
  EXPECT_TRUE(TableFailsAt("gnss.txt", Edit(g, "1 0.1 -0.1", "1 nan -0.1"), "1 nan",
                           "column 'X0': 'nan' is not finite"));
}

TEST_F(AdjustmentInputs, BadAttitudeRows) {
  const std::string a = kAttitude;
  EXPECT_TRUE(TableFailsAt("attitude.txt", Edit(a, "2 0.5", "8 0.5"), "8 0.5",
                           "unknown image '8'"));
  EXPECT_TRUE(TableFailsAt("attitude.txt", Edit(a, "0.01 0.02 0.03", "0.01 0.02"), "2 0.5",
                           "expected 'image omega phi kappa sigma_omega sigma_phi sigma_kappa'"));
  EXPECT_TRUE(TableFailsAt("attitude.txt", Edit(a, "0.01 0.02 0.03", "0.01 0.02 -0.03"), "2 0.5",
                           "'sigma_kappa' must be > 0, got -0.03"));
  EXPECT_TRUE(TableFailsAt("attitude.txt", Edit(a, "90 0.01", "ninety 0.01"), "2 0.5",
                           "column 'kappa': 'ninety' is not a number"));
}

// One prior per image and table: a second row for the same image is a
// duplicate (it would silently weigh that image's prior twice).
TEST_F(AdjustmentInputs, DuplicatePriorRowsForOneImage) {
  EXPECT_TRUE(TableFailsAt("gnss.txt", std::string(kGnss) + "1 0.2 -0.1 1000.1 0.05 0.05 0.05\n",
                           "1 0.2", "duplicate"));
  SetUp();
  EXPECT_TRUE(TableFailsAt("attitude.txt",
                           std::string(kAttitude) + "2 0.4 -0.2 90 0.01 0.01 0.01\n",
                           "2 0.4", "duplicate"));
}

TEST_F(AdjustmentInputs, MissingTableFile) {
  json_ = Edit(kJson, "\"gnss.txt\"", "\"no_gnss.txt\"");
  const std::string path = Write();
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(path); }, dir_.File("no_gnss.txt"), 0,
                          "cannot open the file"));
}

// ---------------------------------------------------------------------------
// Bad JSON values: ReadError at project.json and the value's line.

TEST_F(AdjustmentInputs, BadTableKeys) {
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"gnss\": \"gnss.txt\"", "\"gnss\": [1]"), "\"gnss\"",
                          "\"gnss\" must name a table file"));
}

TEST_F(AdjustmentInputs, BadFreeAndFixedLists) {
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"free\": [\"c\", \"k1\"]",
                               "\"free\": [\"c\",\n \"focal\"]"),
                          "\"focal\"", "\"free\": no parameter named 'focal'"));
  // An image's list names the taking model's parameters (not the camera's G).
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"fixed\": [\"rotation\"]", "\"fixed\": [\"k1\"]"),
                          "\"fixed\": [\"k1\"]", "\"fixed\": no parameter named 'k1'"));
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"fixed\": [\"xp_H\"]", "\"fixed\": \"xp_H\""),
                          "\"fixed\": \"xp_H\"", "\"fixed\" must be a list of names"));
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"fixed\": [\"xp_H\"]", "\"fixed\": [3]"),
                          "\"fixed\": [3]", "\"fixed\" must list names"));
}

TEST_F(AdjustmentInputs, BadAdjustmentSettings) {
  const std::string j = kJson;
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"residual\": \"rigorous\"", "\"residual\": \"exact\""),
                          "\"residual\"", "residual must be universal or rigorous"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"robustify\": \"huber\"", "\"robustify\": \"l1\""),
                          "\"robustify\"", "robustify must be none, huber or cauchy"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"num_iterations\": 7", "\"num_iterations\": -1"),
                          "\"num_iterations\"",
                          "\"num_iterations\" must be an integer in [0, 1000000]"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"num_threads\": 2", "\"num_threads\": 2.5"),
                          "\"num_threads\"", "\"num_threads\" must be an integer"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"covariance\": false", "\"covariance\": \"no\""),
                          "\"covariance\"", "\"covariance\" must be true or false"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"linear_solver\": \"dense_schur\"", "\"linear_solver\": 3"),
                          "\"linear_solver\"", "\"linear_solver\" must be a string"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"robust_scale\": 2.5", "\"robust_scale\": \"big\""),
                          "\"robust_scale\"", "robust_scale must be a number"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"preconditioner\": \"jacobi\"", "\"solver\": \"jacobi\""),
                          "\"solver\"", "unknown adjustment setting 'solver'"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"covariance\": false,",
                               "\"covariance\": false,\n    \"fixed_images\": [\"1\", \"9\"],"),
                          "\"fixed_images\"", "fixed_images: unknown image '9'"));
  const std::string not_an_object =
      j.substr(0, j.find(",\n  \"adjustment\"")) + ",\n  \"adjustment\": [\"rigorous\"]\n}\n";
  EXPECT_TRUE(JsonFailsAt(not_an_object, "\"adjustment\"", "\"adjustment\" must be an object"));
}

// Values valid as JSON but refused by AdjustOptions::Check name the
// offending setting's line, as every other bad setting does.
TEST_F(AdjustmentInputs, SettingsRefusedByTheSolverOptionsNameTheirLine) {
  const std::string j = kJson;
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"linear_solver\": \"dense_schur\"",
                               "\"linear_solver\": \"magic\""),
                          "\"linear_solver\"", "unknown linear_solver 'magic'"));
  EXPECT_TRUE(JsonFailsAt(Edit(j, "\"flag_threshold\": 4.0", "\"flag_threshold\": -1"),
                          "\"flag_threshold\"", "must be > 0"));
}

// ---------------------------------------------------------------------------
// Images without observations and empty blocks.

// The rest of an inline image "3" after its "id" and "camera".
const char* const kImage3 =
    "     \"params\": {\"X0\": 800, \"Y0\": 0, \"Z0\": 1000,\n"
    "                \"omega\": 0, \"phi\": 0, \"kappa\": 0}}\n";

TEST_F(AdjustmentInputs, ImageWithoutObservationsNamesTheImage) {
  const std::string j =
      Edit(kJson, "     \"fixed\": [\"rotation\"]}\n",
           "     \"fixed\": [\"rotation\"]},\n"
           "    {\"id\": \"3\", \"camera\": \"cam\",\n" +
               std::string(kImage3));
  // The message names the image; the line is that image's entry.
  EXPECT_TRUE(JsonFailsAt(j, "{\"id\": \"3\"", "image '3' has no observations"));
}

TEST_F(AdjustmentInputs, ImageWithoutObservationsInAnImageTable) {
  // The images as a table: the error names the table row of the image.
  const std::string images =
      "# id camera X0 Y0 Z0 omega phi kappa\n"
      "1 cam 0 0 1000 0 0 0\n"
      "2 cam 400 0 1000 0 0 0\n"
      "3 cam 800 0 1000 0 0 0\n";
  tables_["images.txt"] = images;
  const size_t from = std::string(kJson).find("  \"images\": [");
  const size_t to = std::string(kJson).find("  \"points\"");
  json_ = std::string(kJson).substr(0, from) + "  \"images\": \"images.txt\",\n" +
          std::string(kJson).substr(to);
  const std::string path = Write();
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(path); }, dir_.File("images.txt"),
                          LineContaining(images, "3 cam"), "image '3' has no observations"));
}

// An image whose only observations are of points dropped for being seen
// once is left without observations too: the same error, not a block with an
// unobserved (undetermined) image.
TEST_F(AdjustmentInputs, ImageLeftWithoutObservationsByTheDropIsAnError) {
  json_ = Edit(kJson, "     \"fixed\": [\"rotation\"]}\n",
               "     \"fixed\": [\"rotation\"]},\n"
               "    {\"id\": \"3\", \"camera\": \"cam\",\n" +
                   std::string(kImage3));
  tables_["observations.txt"] = std::string(kObservations) + "3 D 1.0 2.0\n";
  const std::string path = Write();
  try {
    const Project p = ReadProject(path);
    ADD_FAILURE() << "read a block whose image 3 has no observations left ("
                  << p.block.observations.size() << " observations, warnings: "
                  << (p.warnings.empty() ? "" : p.warnings[0]) << ")";
  } catch (const ReadError& e) {
    EXPECT_NE(std::string(e.what()).find("image '3'"), std::string::npos) << e.what();
  }
}

TEST_F(AdjustmentInputs, EmptyBlockIsAnError) {
  // Every tie point seen once and no control: nothing left to adjust.
  tables_["control.txt"] = "# none\n";
  tables_["observations.txt"] = "1 A 10 10\n2 B 10 10\n";
  const std::string path = Write();
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(path); }, path, 1,
                          "the block is empty: no usable observations"));
}

TEST_F(AdjustmentInputs, EmptyObservationTableIsAnError) {
  // An "observations" table without rows is an empty block like the one
  // above: refused, not read as a block without observations.
  tables_["observations.txt"] = "# image point x y\n";
  const std::string path = Write();
  try {
    const Project p = ReadProject(path);
    ADD_FAILURE() << "read a project whose observations table is empty ("
                  << p.block.observations.size() << " observations)";
  } catch (const ReadError& e) {
    EXPECT_NE(std::string(e.what()).find("observations"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------
// The priors table (`image param value sigma`): priors on any free parameter
// of an image's taking model, in the file's units. Frame rows on the fixture
// above; a pushbroom pair in UTM (PushbroomPriors below) for angles and
// projection-centre triples in X̄.

TEST_F(AdjustmentInputs, PriorsOnCameraParametersAndCentreTriples) {
  // Image 1 gives its centre here instead of in gnss.txt; image 2 keeps its
  // GNSS row. c is the camera's (free in the fixture).
  json_ = Edit(kJson, "  \"gnss\": \"gnss.txt\",\n",
               "  \"gnss\": \"gnss.txt\",\n  \"priors\": \"priors.txt\",\n");
  tables_["gnss.txt"] = Edit(kGnss, "1 0.1 -0.1 1000.2 0.05 0.06 0.07\n", "");
  tables_["priors.txt"] =
      "# image param value sigma\n"
      "1 Z0 1000.2 0.07\n"
      "1 c 100.5 0.2   # focal length\n"
      "\n"
      "1 X0 0.1 0.05\n"
      "1 Y0 -0.1 0.06\n";
  const Project p = Read();
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.param_priors.size(), 7u);
  // gnss first (image 2), then the priors table in file order, the centre
  // triple (in axis order) where its first row is.
  const struct {
    int image;
    const char* param;
    double value, sigma;
  } expected[7] = {{1, "X0", 400.0, 0.05}, {1, "Y0", 0.0, 0.05},  {1, "Z0", 999.9, 0.1},
                   {0, "X0", 0.1, 0.05},   {0, "Y0", -0.1, 0.06}, {0, "Z0", 1000.2, 0.07},
                   {0, "c", 100.5, 0.2}};
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(b.param_priors[k].image, expected[k].image) << k;
    EXPECT_EQ(b.param_priors[k].param, expected[k].param) << k;
    EXPECT_EQ(b.param_priors[k].value, expected[k].value) << k;  // cartesian U: as given
    EXPECT_EQ(b.param_priors[k].sigma, expected[k].sigma) << k;
  }
  const std::set<std::string> inputs(p.input_files.begin(), p.input_files.end());
  EXPECT_TRUE(inputs.count(dir_.File("priors.txt")));
}

TEST_F(AdjustmentInputs, BadPriorRows) {
  json_ = Edit(kJson, "  \"gnss\": \"gnss.txt\",\n",
               "  \"gnss\": \"gnss.txt\",\n  \"priors\": \"priors.txt\",\n");
  const std::string ok = "# image param value sigma\n1 c 100.5 0.2\n";
  tables_["priors.txt"] = ok;
  ASSERT_EQ(Read().block.param_priors.size(), 7u);
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 c 100.5\n", "1 c 100.5\n",
                           "expected 'image param value sigma'"));
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "9 k1 0 1e-7\n", "9 k1", "unknown image '9'"));
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 focal 100 1\n", "1 focal",
                           "image '1': taking model 'frame' has no parameter 'focal' (it has: X0 "));
  EXPECT_TRUE(TableFailsAt("priors.txt", Edit(ok, "100.5 0.2", "abc 0.2"), "1 c",
                           "column 'value': 'abc' is not a number"));
  EXPECT_TRUE(TableFailsAt("priors.txt", Edit(ok, "100.5 0.2", "inf 0.2"), "1 c",
                           "column 'value': 'inf' is not finite"));
  EXPECT_TRUE(TableFailsAt("priors.txt", Edit(ok, "100.5 0.2", "100.5 0"), "1 c",
                           "'sigma' must be > 0, got 0"));
  EXPECT_TRUE(TableFailsAt("priors.txt", Edit(ok, "100.5 0.2", "100.5 -1"), "1 c",
                           "'sigma' must be > 0, got -1"));
  EXPECT_TRUE(TableFailsAt("priors.txt", Edit(ok, "100.5 0.2", "100.5 nan"), "1 c",
                           "column 'sigma': 'nan' is not finite"));
  // c is one unknown of the camera: a second prior through image 2 is a duplicate.
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "2 c 100.4 0.1\n", "2 c",
                           "duplicate prior on 'c' of camera 'cam' (line 2)"));
  // The rotation has its own table.
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 omega 0 0.01\n", "1 omega",
                           "image '1': a prior on the rotation ('omega') goes in the attitude table"));
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 qx 0 0.01\n", "1 qx", "goes in the attitude table"));
  // Fixed parameters: xp_H by the camera's "fixed" list, Z0 of image 2 by
  // its own, yp_H by default; fixed_images fixes the whole centre.
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 xp_H 0.01 0.001\n", "1 xp_H",
                           "image '1': a prior on 'xp_H', which the adjustment keeps fixed"));
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 yp_H 0 0.001\n", "1 yp_H",
                           "fixed by default: free it in the camera's \"free\" list"));
  tables_["gnss.txt"] = Edit(kGnss, "2 400.0 0.0 999.9 0.05 0.05 0.1\n", "");
  json_ = Edit(json_, "\"fixed\": [\"rotation\"]", "\"fixed\": [\"Z0\", \"rotation\"]");
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "2 X0 400 1\n2 Y0 0 1\n2 Z0 1000 1\n", "2 Z0",
                           "image '2': a prior on 'Z0', which the adjustment keeps fixed"));
  json_ = Edit(json_, "\"fixed\": [\"Z0\", \"rotation\"]", "\"fixed\": [\"rotation\"]");
  json_ = Edit(json_, "\"covariance\": false,", "\"covariance\": false,\n    \"fixed_images\": [\"1\"],");
  tables_["gnss.txt"] = Edit(kGnss, "1 0.1 -0.1 1000.2 0.05 0.06 0.07\n", "");
  EXPECT_TRUE(TableFailsAt("priors.txt", ok + "1 X0 0 1\n1 Y0 0 1\n1 Z0 1000 1\n", "1 X0",
                           "image '1': a prior on 'X0', which the adjustment keeps fixed (a \"fixed\" "
                           "list or fixed_images names it)"));
}

// Issue 11: a GNSS prior on a fixed image was refused by the adjustment
// without naming the gnss.txt row. Refused at the row, naming the fixed
// centre parameters.
TEST_F(AdjustmentInputs, GnssRowOnAFixedCentreIsRefusedAtItsRow) {
  json_ = Edit(kJson, "\"covariance\": false,", "\"covariance\": false,\n    \"fixed_images\": [\"1\"],");
  EXPECT_TRUE(TableFailsAt("gnss.txt", kGnss, "1 0.1 -0.1",
                           "image '1' is fixed in X0 Y0 Z0 (a \"fixed\" list or fixed_images names "
                           "it): a GNSS prior on its projection centre would weigh nothing"));
  json_ = Edit(kJson, "\"fixed\": [\"rotation\"]", "\"fixed\": [\"Z0\", \"rotation\"]");
  EXPECT_TRUE(TableFailsAt("gnss.txt", kGnss, "2 400.0", "image '2' is fixed in Z0 ("));
}

TEST_F(AdjustmentInputs, CentrePriorsComeAsTriplesAndNotBesideAGnssRow) {
  json_ = Edit(kJson, "  \"gnss\": \"gnss.txt\",\n",
               "  \"gnss\": \"gnss.txt\",\n  \"priors\": \"priors.txt\",\n");
  // Image 1 has a GNSS row: its centre cannot be given twice.
  EXPECT_TRUE(TableFailsAt("priors.txt", "1 c 100 1\n1 Y0 0.2 0.1\n", "1 Y0",
                           "image '1': the prior on its projection centre 'Y0' duplicates its GNSS "
                           "row (" + dir_.File("gnss.txt") + ":2)"));
  // Without it: all three or none, named at the triple's first row.
  tables_["gnss.txt"] = Edit(kGnss, "1 0.1 -0.1 1000.2 0.05 0.06 0.07\n", "");
  EXPECT_TRUE(TableFailsAt("priors.txt", "1 c 100 1\n1 Y0 0.2 0.1\n1 X0 0.1 0.1\n", "1 Y0",
                           "image '1': a prior on the projection centre needs all of X0 Y0 Z0 (a "
                           "centre in the object system; missing Z0)"));
  EXPECT_TRUE(TableFailsAt("priors.txt", "1 X0 0.1 0.1\n1 Y0 0.2 0.1\n1 X0 0.3 0.1\n", "1 X0 0.3",
                           "duplicate prior on 'X0' of image '1' (line 1)"));
  // Priors on the centre are given in X̄: not with an adjusted U.
  json_ = Edit(Edit(json_, "  \"gnss\": \"gnss.txt\",\n", ""), "  \"height_range\"",
               "  \"object_system\": {\"model\": \"helmert\", \"free\": [\"m\"]},\n"
               "  \"height_range\"");
  tables_["priors.txt"] = "1 X0 0.1 0.1\n1 Y0 0.2 0.1\n1 Z0 1000 0.1\n";
  EXPECT_TRUE(JsonFailsAt(json_, "\"priors\"",
                          "projection-centre priors cannot be combined with the adjusted "
                          "object-system parameter 'm' of 'helmert'"));
  // ... while priors on other parameters are fine with it.
  tables_["priors.txt"] = "1 c 100 1\n";
  EXPECT_EQ(Read().block.param_priors.size(), 1u);
}

// A pushbroom pair in UTM (zone 33, tangent point given): C0 in UTM E N and
// ellipsoidal height like the points, angles in the file's unit, rates
// (rad/s) as they are.
class PushbroomPriors : public ::testing::Test {
 protected:
  static constexpr const char* kProject = R"({
  "uniat_project": 1,
  "angle_unit": "deg",
  "object_system": {"model": "utm", "params": {"zone": 33, "lat0": 48.0, "lon0": 17.4, "h0": 0}},
  "height_range": [0, 1500],
  "cameras": [
    {"id": "hrv", "model": "pushbroom", "extent": [-0.5, -0.5, 5999.5, 5999.5],
     "params": {"c": 1.082, "p": 1.3e-5, "dt": 1.504e-3, "l_c": 2999.5, "s_c": 2999.5}}
  ],
  "images": [
    {"id": "west", "camera": "hrv",
     "params": {"C0x": 249594.3, "C0y": 5306514.2, "C0z": 829977.4, "C1y": 7435.1,
                "phi0": -30.9, "kappa0": 90.0, "phi1": 1.1e-6}},
    {"id": "east", "camera": "hrv",
     "params": {"C0x": 1111235.2, "C0y": 5333545.8, "C0z": 829976.9, "C1y": 7435.2,
                "phi0": 30.9, "kappa0": 90.0},
     "fixed": ["C1x"]}
  ],
  "priors": "priors.txt"
})";
  static constexpr const char* kPriors =
      "# image param value sigma   (angles in the file's unit, C0 in UTM, sigma in m)\n"
      "west C0x 249594.3 10\n"
      "west C0y 5306514.2 11\n"
      "west C0z 829977.4 12\n"
      "west phi0 -30.9 0.001\n"
      "west phi1 1.1e-6 5e-7\n"
      "east kappa0 90.0 0.002\n"
      "east C1y 7435.2 0.05\n";

  Project Read(const std::string& json, const std::string& priors) {
    WriteTextFile(dir_.File("project.json"), json);
    WriteTextFile(dir_.File("priors.txt"), priors);
    return ReadProject(dir_.File("project.json"));
  }
  ::testing::AssertionResult FailsAt(const std::string& priors, const std::string& marker,
                                     const std::string& part) {
    WriteTextFile(dir_.File("project.json"), kProject);
    WriteTextFile(dir_.File("priors.txt"), priors);
    return ReadErrorAt([&] { ReadProject(dir_.File("project.json")); }, dir_.File("priors.txt"),
                       LineContaining(priors, marker), part);
  }
  static const adjust::ParamPrior* Find(const adjust::Block& b, const std::string& image,
                                        const std::string& param) {
    for (const auto& p : b.param_priors) {
      if (b.images[p.image].id == image && p.param == param) return &p;
    }
    return nullptr;
  }
  ScopedTempDir dir_;
};

TEST_F(PushbroomPriors, ValuesInTheFilesUnitsAndTheCentreThroughUtm) {
  const Project p = Read(kProject, kPriors);
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.param_priors.size(), 7u);
  const auto& west = b.images[0].chain.F();
  // The centre: the same X̄ numbers as the image's C0 went the same way
  // into x (ENU at the tangent point: hundreds of km from the UTM numbers).
  for (const char* name : {"C0x", "C0y", "C0z"}) {
    const adjust::ParamPrior* c = Find(b, "west", name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_NEAR(c->value, west.params[west.model->ParamIndex(name)], 1e-6) << name;
  }
  EXPECT_GT(std::abs(Find(b, "west", "C0y")->value - 5306514.2), 1e5) << "converted from UTM";
  EXPECT_EQ(Find(b, "west", "C0x")->sigma, 10.0);  // m along x
  EXPECT_EQ(Find(b, "west", "C0y")->sigma, 11.0);
  EXPECT_EQ(Find(b, "west", "C0z")->sigma, 12.0);
  // And back: ObjectCentre of the prior's x is the file's X̄.
  const Eigen::Vector3d x(Find(b, "west", "C0x")->value, Find(b, "west", "C0y")->value,
                          Find(b, "west", "C0z")->value);
  const Eigen::Vector3d Xbar = adjust::ObjectCentre(b.images[0], x);
  EXPECT_NEAR(Xbar[0], 249594.3, 1e-6);
  EXPECT_NEAR(Xbar[1], 5306514.2, 1e-6);
  EXPECT_NEAR(Xbar[2], 829977.4, 1e-6);
  // An angle: value and σ in deg; a rate (rad/s) as it is.
  EXPECT_NEAR(Find(b, "west", "phi0")->value, -30.9 * kDeg, 1e-15);
  EXPECT_NEAR(Find(b, "west", "phi0")->sigma, 0.001 * kDeg, 1e-19);
  EXPECT_EQ(Find(b, "west", "phi1")->value, 1.1e-6);
  EXPECT_EQ(Find(b, "west", "phi1")->sigma, 5e-7);
  EXPECT_NEAR(Find(b, "east", "kappa0")->value, 90.0 * kDeg, 1e-15);
  EXPECT_EQ(Find(b, "east", "C1y")->value, 7435.2);  // m/s, in the ENU axes: not converted

  // The same file in gon: angles (and only they) in gon.
  const Project g = Read(Edit(kProject, "\"angle_unit\": \"deg\"", "\"angle_unit\": \"gon\""), kPriors);
  const double gon = M_PI / 200.0;
  EXPECT_NEAR(Find(g.block, "west", "phi0")->value, -30.9 * gon, 1e-15);
  EXPECT_NEAR(Find(g.block, "west", "phi0")->sigma, 0.001 * gon, 1e-19);
  EXPECT_EQ(Find(g.block, "west", "phi1")->sigma, 5e-7);
  // (The tangent point lat0 lon0 is in gon now too: the centre follows the
  // image's own C0 there.)
  const auto& west_g = g.block.images[0].chain.F();
  EXPECT_NEAR(Find(g.block, "west", "C0y")->value, west_g.params[west_g.model->ParamIndex("C0y")], 1e-6);
}

TEST_F(PushbroomPriors, Errors) {
  const std::string ok = kPriors;
  EXPECT_TRUE(FailsAt(Edit(ok, "west C0z 829977.4 12\n", ""), "west C0x",
                      "image 'west': a prior on the projection centre needs all of C0x C0y C0z (a "
                      "centre in the object system; missing C0z)"));
  // C2x: fixed by default; C1x of east: by its "fixed" list.
  EXPECT_TRUE(FailsAt(ok + "west C2x 0.25 0.01\n", "west C2x",
                      "image 'west': a prior on 'C2x', which the adjustment keeps fixed (fixed by "
                      "default: free it in the image's \"free\" list)"));
  EXPECT_TRUE(FailsAt(ok + "east C1x 0.05 0.05\n", "east C1x",
                      "image 'east': a prior on 'C1x', which the adjustment keeps fixed"));
  EXPECT_TRUE(FailsAt(ok + "east omega 0 1\n", "east omega",
                      "image 'east': taking model 'pushbroom' has no parameter 'omega'"));
  EXPECT_TRUE(FailsAt(ok + "west phi0 -30.8 0.001\n", "west phi0 -30.8",
                      "duplicate prior on 'phi0' of image 'west' (line 5)"));
  // Camera parameters: fixed by default.
  EXPECT_TRUE(FailsAt(ok + "east c 1.08 0.001\n", "east c",
                      "fixed by default: free it in the camera's \"free\" list"));
}

// A GNSS row on a pushbroom is a prior on its centre C0 (the same code path).
TEST_F(PushbroomPriors, GnssRowOnAPushbroomIsItsCentre) {
  std::string json = Edit(kProject, "\"priors\": \"priors.txt\"", "\"gnss\": \"gnss.txt\"");
  WriteTextFile(dir_.File("gnss.txt"), "west 249594.3 5306514.2 829977.4 10 11 12\n");
  const Project p = Read(json, "");
  ASSERT_EQ(p.block.param_priors.size(), 3u);
  const auto& west = p.block.images[0].chain.F();
  for (const char* name : {"C0x", "C0y", "C0z"}) {
    EXPECT_NEAR(Find(p.block, "west", name)->value, west.params[west.model->ParamIndex(name)], 1e-6);
  }
  EXPECT_EQ(Find(p.block, "west", "C0z")->sigma, 12.0);
  // ... and then not again in the priors table.
  json = Edit(kProject, "\"priors\": \"priors.txt\"", "\"gnss\": \"gnss.txt\", \"priors\": \"priors.txt\"");
  WriteTextFile(dir_.File("project.json"), json);
  WriteTextFile(dir_.File("priors.txt"), kPriors);
  EXPECT_TRUE(ReadErrorAt([&] { ReadProject(dir_.File("project.json")); }, dir_.File("priors.txt"),
                          LineContaining(kPriors, "west C0x"),
                          "image 'west': the prior on its projection centre 'C0x' duplicates its GNSS row (" +
                              dir_.File("gnss.txt") + ":1)"));
}

// The shipped pushbroom pair (data/synthetic/pushbroom-pair, README.md) as
// `uniat adjust` reads it: its ephemeris and attitude are weighted
// observations from priors.txt. Adjusted, every free coefficient — C0 and C1,
// the attitude offsets and rates — lies within 3σ of the truth
// (truth_images.json, C0 in UTM like the project's), and so do the check
// points.
TEST(ShippedPushbroomPair, PriorsRecoverTheTruthWithinThreeSigma) {
  const std::string dir = std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/pushbroom-pair";
  Project project = ReadProject(dir + "/project.json");
  ASSERT_EQ(project.block.images.size(), 2u);
  ASSERT_EQ(project.block.param_priors.size(), 24u) << "C0 C1 ω0 φ0 κ0 ω1 φ1 κ1 of both images";
  adjust::AdjustOptions options = project.adjust_options;
  options.progress = false;
  adjust::AdjustResult r;
  std::string error;
  ASSERT_TRUE(adjust::Adjust(options, &project.block, &r, &error)) << error;
  ASSERT_TRUE(r.IsSolutionUsable());
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_GT(r.sigma0, 0.85);
  EXPECT_LT(r.sigma0, 1.15);

  const nlohmann::json truth = nlohmann::json::parse(uniat::testing::ReadTextFile(dir + "/truth_images.json"));
  ASSERT_EQ(truth["angle_unit"], "deg");
  ASSERT_EQ(truth["images"].size(), 2u);
  std::map<std::pair<std::string, std::string>, const adjust::ParamEstimate*> estimate;
  for (const auto& e : r.image_params) estimate[{e.block, e.name}] = &e;
  double worst_C0 = 0.0, worst_other = 0.0;  // largest |estimate − truth|/σ
  for (size_t j = 0; j < 2; ++j) {
    const adjust::Image& image = project.block.images[j];
    const nlohmann::json& t = truth["images"][j];
    ASSERT_EQ(t["id"], image.id);
    const auto& F = image.chain.F();
    // C0: the truth's X̄ (UTM) into x as the reader takes centres; σ in m along x.
    const Eigen::Vector3d C0_Xbar(t["params"]["C0x"].get<double>(), t["params"]["C0y"].get<double>(),
                                  t["params"]["C0z"].get<double>());
    Eigen::Vector3d C0_true;
    ASSERT_TRUE(models::CentreToCartesian(image.chain.U(), C0_Xbar, &C0_true));
    const Eigen::Vector3d C0(F.params[F.model->ParamIndex("C0x")], F.params[F.model->ParamIndex("C0y")],
                             F.params[F.model->ParamIndex("C0z")]);
    const Eigen::Vector3d sigma = r.image_position_sigma[j];
    std::cout << image.id << ": C0 - truth " << (C0 - C0_true).transpose() << " m, sigma "
              << sigma.transpose() << " m\n";
    for (int a = 0; a < 3; ++a) {
      ASSERT_GT(sigma[a], 0.0);
      EXPECT_LT(std::abs(C0[a] - C0_true[a]), 3.0 * sigma[a]) << image.id << " axis " << a;
      worst_C0 = std::max(worst_C0, std::abs(C0[a] - C0_true[a]) / sigma[a]);
      EXPECT_LT(sigma[a], 10.0) << "the priors' 10 m, improved by the images";
    }
    // C1, ω0 φ0 κ0, ω1 φ1 κ1 (angles in the truth's deg).
    for (const char* name : {"C1x", "C1y", "C1z", "omega0", "phi0", "kappa0", "omega1", "phi1", "kappa1"}) {
      const auto it = estimate.find({image.id, name});
      ASSERT_NE(it, estimate.end()) << image.id << " " << name;
      const bool angle = F.model->params_info()[F.model->ParamIndex(name)].unit == "rad";
      const double value_true = t["params"][name].get<double>() * (angle ? kDeg : 1.0);
      EXPECT_LT(std::abs(it->second->value - value_true), 3.0 * it->second->sigma)
          << image.id << " " << name << ": " << it->second->value << " vs " << value_true;
      worst_other = std::max(worst_other, std::abs(it->second->value - value_true) / it->second->sigma);
    }
  }
  std::cout << "largest |estimate - truth|/sigma: C0 " << worst_C0 << ", C1 and attitude " << worst_other
            << "\n";
  // Check points: within 3σ per axis of their reference (the truth).
  int n = 0;
  for (size_t i = 0; i < project.block.points.size(); ++i) {
    const adjust::ObjectPoint& p = project.block.points[i];
    if (p.kind != adjust::PointKind::kCheck) continue;
    ++n;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(p.Xbar[a] - p.reference[a]), 3.0 * r.point_sigma[i][a]) << p.id << " axis " << a;
    }
  }
  EXPECT_EQ(n, 10);
  EXPECT_EQ(r.check_points.count, 10);
}


// ---------------------------------------------------------------------------
// An RPC stereo pair adjusted end to end (issue 5: "bias-compensated
// adjustment with tie points and a few GCPs brings check-point errors from
// the bias level down to the noise level; with the bias model off the report
// shows the bias"). Self-contained: image "a" is tests/data/rpc/
// synthetic_a_RPC.TXT (~3.5 m pixels, 0.16 / −0.22 px per m of height in line
// / sample), image "b" the same RPC with its height terms LINE_NUM_COEFF_4 and
// SAMP_NUM_COEFF_4 negated (the opposite viewing direction: a convergent
// pair). Object system: "utm-geodetic" zone 6 S (UTM E N h → the RPCs' lat
// lon h). The truth: 7 × 7 ground points over |P|, |L| <= 0.75,
// |H| <= 0.5 in the RPCs' normalised coordinates, plus one point "OUT" at
// P = 1.3 (outside the validity box); observations projected through the
// RPCs plus a known bias (a: line +4, sample −3 px; b: −2.5, +1.5 px) plus
// N(0, 0.3 px) noise; 5 GCPs (σ 0.3 m, reference with that noise), 7 check
// points, the rest tie points; start values 15 m / 10 m / 20 m off.
class RpcPairAdjustment : public ::testing::Test {
 protected:
  static constexpr double kSigmaPx = 0.3;
  static constexpr double kSigmaGcp_m = 0.3;
  static constexpr double kBias[2][2] = {{4.0, -3.0}, {-2.5, 1.5}};  // (line_a0, sample_b0)

  struct Truth {
    std::string id;
    Eigen::Vector3d Xbar;  // UTM E N h
    std::string kind;      // tie, control, check
  };

  static std::string Replace(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }

  void SetUp() override {
    const std::string source =
        std::string(UNIAT_SOURCE_DIR) + "/tests/data/rpc/synthetic_a_RPC.TXT";
    const std::string a = uniat::testing::ReadTextFile(source);
    std::string b = Replace(a, "LINE_NUM_COEFF_4: 0.0494421158", "LINE_NUM_COEFF_4: -0.0494421158");
    b = Replace(b, "SAMP_NUM_COEFF_4: -0.0423894727", "SAMP_NUM_COEFF_4: 0.0423894727");
    std::filesystem::create_directories(dir_.File("rpc"));
    WriteTextFile(dir_.File("rpc/a_RPC.TXT"), a);
    WriteTextFile(dir_.File("rpc/b_RPC.TXT"), b);
    rpc_[0] = ReadRpcFile(dir_.File("rpc/a_RPC.TXT"));
    rpc_[1] = ReadRpcFile(dir_.File("rpc/b_RPC.TXT"));
    // The ground truth in normalised coordinates -> lat lon h -> UTM.
    const RpcFile& r = rpc_[0];
    int n = 0;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double P = -0.75 + 0.25 * i, L = -0.75 + 0.25 * j;
        const double H = 0.5 * std::sin(1.7 * i + 0.9 * j);
        const Eigen::Vector3d x(r.lat_off + P * r.lat_scale, r.long_off + L * r.long_scale,
                                r.height_off + H * r.height_scale);
        Truth t;
        t.id = "P" + std::to_string(n++);
        EXPECT_TRUE(U_->Inverse(kUtm, nullptr, x, &t.Xbar));
        const bool corner = (i == 0 || i == 6) && (j == 0 || j == 6);
        t.kind = corner || (i == 3 && j == 3) ? "control" : (i + 2 * j) % 6 == 1 ? "check" : "tie";
        truth_.push_back(t);
      }
    }
    Truth out;
    out.id = "OUT";
    EXPECT_TRUE(U_->Inverse(kUtm, nullptr,
                            Eigen::Vector3d(r.lat_off + 1.3 * r.lat_scale,
                                            r.long_off + 0.2 * r.long_scale, r.height_off),
                            &out.Xbar));
    out.kind = "tie";
    truth_.push_back(out);
  }

  // Writes the project (observations with noise of `seed`) and reads it.
  // `camera_extra`: more keys of the camera (e.g. a "fixed" list).
  Project Make(unsigned seed, const std::string& camera_extra = "") {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::ostringstream points, observations, control;
    points.precision(12);
    observations.precision(12);
    control.precision(12);
    const Eigen::Vector3d start_offset(15.0, -10.0, 20.0);
    for (const Truth& t : truth_) {
      const Eigen::Vector3d start = t.Xbar + start_offset;
      points << t.id << " " << start[0] << " " << start[1] << " " << start[2] << "\n";
      for (int k = 0; k < 2; ++k) {
        const std::vector<double> params = RpcModelParams(rpc_[k], {kBias[k][0], 0, 0, kBias[k][1], 0, 0});
        Eigen::Vector3d x;
        Eigen::Vector2d xp;
        EXPECT_TRUE(U_->Apply(kUtm, nullptr, t.Xbar, &x));
        EXPECT_TRUE(F_.Project(params.data(), x, &xp));
        xp += kSigmaPx * Eigen::Vector2d(noise(rng), noise(rng));
        observations << (k == 0 ? "a" : "b") << " " << t.id << " " << xp[0] << " " << xp[1] << "\n";
      }
      if (t.kind != "tie") {
        const double s = t.kind == "control" ? kSigmaGcp_m : 1.0;
        const Eigen::Vector3d ref =
            t.Xbar + (t.kind == "control" ? kSigmaGcp_m : 0.0) *
                         Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        control << t.id << " " << ref[0] << " " << ref[1] << " " << ref[2] << " " << s << " " << s
                << " " << s << (t.kind == "check" ? " check" : "") << "\n";
      }
    }
    WriteTextFile(dir_.File("points.txt"), points.str());
    WriteTextFile(dir_.File("observations.txt"), observations.str());
    WriteTextFile(dir_.File("control.txt"), control.str());
    WriteTextFile(dir_.File("project.json"), R"({
  "uniat_project": 1,
  "angle_unit": "deg",
  "object_system": {"model": "utm-geodetic", "params": {"zone": 6, "north": 0}},
  "cameras": [{"id": "sat", "model": "rpc", "sigma": [0.3, 0.3])" + camera_extra + R"(}],
  "images": [
    {"id": "a", "camera": "sat", "rpc_file": "rpc/a_RPC.TXT"},
    {"id": "b", "camera": "sat", "rpc_file": "rpc/b_RPC.TXT"}
  ],
  "points": "points.txt",
  "observations": "observations.txt",
  "control": "control.txt",
  "adjustment": {"residual": "universal", "num_threads": 1}
})");
    return ReadProject(dir_.File("project.json"));
  }

  adjust::AdjustResult Run(Project* project, bool covariance = true) {
    adjust::AdjustOptions options = project->adjust_options;
    options.progress = false;
    options.compute_covariance = covariance;
    adjust::AdjustResult result;
    std::string error;
    EXPECT_TRUE(adjust::Adjust(options, &project->block, &result, &error)) << error;
    EXPECT_TRUE(result.IsSolutionUsable());
    return result;
  }

  static double Bias(const Project& p, int image, int which) {
    const auto& F = p.block.images[image].chain.F();
    return F.params[which == 0 ? models::RpcKernel::kLineA0 : models::RpcKernel::kSampleB0];
  }

  // RMS over the check points of their a-posteriori σ per axis.
  static Eigen::Vector3d CheckPointSigmaRms(const Project& p, const adjust::AdjustResult& r) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < p.block.points.size(); ++i) {
      if (p.block.points[i].kind != adjust::PointKind::kCheck) continue;
      sum += r.point_sigma[i].cwiseProduct(r.point_sigma[i]);
      ++n;
    }
    return (sum / n).cwiseSqrt();
  }

  static constexpr double kUtm[2] = {6, 0};
  ScopedTempDir dir_;
  RpcFile rpc_[2];
  std::vector<Truth> truth_;
  std::unique_ptr<models::ObjectTransform> U_ = models::MakeUtmGeodeticTransform();
  models::RpcModel F_;
};

TEST_F(RpcPairAdjustment, BiasIsRecoveredAndCheckPointsReachTheNoiseLevel) {
  Project project = Make(11);
  ASSERT_EQ(project.block.images.size(), 2u);
  // The camera's extent came from the file's LINE_OFF ± LINE_SCALE.
  EXPECT_TRUE(project.block.cameras[0].has_extent);
  const adjust::AdjustResult r = Run(&project);
  EXPECT_GT(r.sigma0, 0.7);
  EXPECT_LT(r.sigma0, 1.3);
  const Eigen::Vector3d sigma = CheckPointSigmaRms(project, r);
  int n_check = 0;
  for (const Truth& t : truth_) n_check += t.kind == "check";
  ASSERT_EQ(r.check_points.count, n_check);
  std::cout << "RPC pair, bias free: sigma0 " << r.sigma0 << ", check RMSE E N h "
            << r.check_points.rmse_x << " " << r.check_points.rmse_y << " " << r.check_points.rmse_z
            << " m (their a-posteriori sigma RMS " << sigma.transpose() << " m)\n";
  EXPECT_LT(r.check_points.rmse_x, 3.0 * sigma[0]);
  EXPECT_LT(r.check_points.rmse_y, 3.0 * sigma[1]);
  EXPECT_LT(r.check_points.rmse_z, 3.0 * sigma[2]);
  EXPECT_LT(std::max({r.check_points.rmse_x, r.check_points.rmse_y, r.check_points.rmse_z}), 2.0);

  // The bias: AdjustResult has no σ for image-scope parameters, so σ of the
  // estimate is measured over 12 more noise realisations; each estimate lies
  // within 3σ of the truth and their mean within 4σ/√13 (4, not 3: the two
  // images' sample shifts are one datum quantity, fixed by the GCPs' east
  // coordinates — σ 0.3 m = 0.5 px of sample — so they move together, and
  // the mean test is not two independent ones).
  constexpr int kRuns = 12;
  double est[kRuns + 1][2][2];
  for (int k = 0; k < 2; ++k)
    for (int w = 0; w < 2; ++w) est[0][k][w] = Bias(project, k, w);
  for (int run = 1; run <= kRuns; ++run) {
    Project p = Make(100 + run);
    Run(&p, false);
    for (int k = 0; k < 2; ++k)
      for (int w = 0; w < 2; ++w) est[run][k][w] = Bias(p, k, w);
  }
  for (int k = 0; k < 2; ++k) {
    for (int w = 0; w < 2; ++w) {
      double mean = 0.0, var = 0.0;
      for (int run = 0; run <= kRuns; ++run) mean += est[run][k][w] / (kRuns + 1);
      for (int run = 0; run <= kRuns; ++run) var += std::pow(est[run][k][w] - mean, 2) / kRuns;
      const double s = std::sqrt(var);
      std::cout << "image " << "ab"[k] << (w == 0 ? " line_a0" : " sample_b0") << ": truth "
                << kBias[k][w] << ", estimate " << est[0][k][w] << ", mean of " << kRuns + 1
                << " " << mean << ", sigma " << s << " px\n";
      EXPECT_LT(s, kSigmaPx);  // better than one observation
      for (int run = 0; run <= kRuns; ++run) EXPECT_LT(std::abs(est[run][k][w] - kBias[k][w]), 3.0 * s);
      EXPECT_LT(std::abs(mean - kBias[k][w]), 4.0 * s / std::sqrt(kRuns + 1.0));
    }
  }

  // The point outside the validity box is named in the report, once per image.
  const nlohmann::json report = ReportJson(project, project.adjust_options, r);
  const std::vector<std::string> warnings = report["rpc_validity_warnings"];
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0].rfind("point OUT lies outside image a's RPC validity box (|P| = 1.30", 0), 0u)
      << warnings[0];
  EXPECT_NE(warnings[0].find("): extrapolated"), std::string::npos);
  EXPECT_EQ(warnings[1].rfind("point OUT lies outside image b's RPC validity box (|P| = 1.30", 0), 0u)
      << warnings[1];
  const std::string md = ReportMarkdown(project, project.adjust_options, r);
  EXPECT_NE(md.find("| points outside an RPC validity box | 2 |"), std::string::npos);
  EXPECT_NE(md.find("- " + warnings[0]), std::string::npos);
  EXPECT_NE(md.find("## RPC bias"), std::string::npos);
  EXPECT_NEAR(report["rpc_bias"][0]["line_a0"].get<double>(), Bias(project, 0, 0), 0.0);
}

// With the bias fixed at 0 the residuals carry it: σ0 and the RMS image
// residual at the bias level, check points off by metres.
TEST_F(RpcPairAdjustment, WithTheBiasFixedTheResidualsShowIt) {
  Project project = Make(11, R"(, "fixed": ["line_a0", "sample_b0"])");
  const adjust::AdjustResult r = Run(&project);
  EXPECT_EQ(Bias(project, 0, 0), 0.0);
  EXPECT_EQ(Bias(project, 1, 1), 0.0);
  const nlohmann::json report = ReportJson(project, project.adjust_options, r);
  std::cout << "RPC pair, bias fixed at 0: sigma0 " << r.sigma0 << ", RMS image residual "
            << r.rms_image_residual << " px, check RMSE E N h " << r.check_points.rmse_x << " "
            << r.check_points.rmse_y << " " << r.check_points.rmse_z << " m\n";
  EXPECT_GT(r.sigma0, 5.0);
  EXPECT_GT(report["rms_image_residual"].get<double>(), 1.0);  // px; the noise is 0.3
  EXPECT_GT(std::max({r.check_points.rmse_x, r.check_points.rmse_y, r.check_points.rmse_z}), 3.0);
}


// The real WorldView metadata (../shared/data/rpc/rpc_WV3.xml; skipped where
// absent) as a pushbroom-ephemeris image of a project in UTM: exact image
// points of 36 control points on the ground (the model's own rays at 50 m),
// the sensor position started 20 m off; adjusting the position offsets
// (attitude fixed) recovers the truth, with no special case for the model.
TEST(ProjectModelData, RealDigitalGlobeImageAdjustedInUtm) {
  const std::string xml = std::string(UNIAT_SOURCE_DIR) + "/../shared/data/rpc/rpc_WV3.xml";
  if (!std::filesystem::exists(xml)) GTEST_SKIP() << "shared data absent: " << xml;
  uniat::testing::ScopedTempDir dir;
  const auto write_project = [&](const std::string& start, bool with_tables) {
    uniat::testing::WriteTextFile(
        dir.File("p.json"),
        std::string(R"({"uniat_project": 1, "angle_unit": "deg",
  "object_system": {"model": "utm", "params": {"zone": 44}},
  "cameras": [{"id": "wv1", "model": "pushbroom-ephemeris", "unit": "px",
               "extent": [0, 0, 23968, 35179], "sigma": [0.5, 0.5]}],
  "images": [{"id": "wv", "camera": "wv1", "model_data": ")") + xml + R"(",
              "params": )" + start + R"(, "fixed": ["roll", "pitch", "yaw"]}],
  "height_range": [0, 100])" +
            (with_tables ? R"(, "points": "points.txt", "observations": "observations.txt",
  "control": "control.txt")"
                         : "") +
            "}");
  };
  // The truth: no corrections. Points from the model's rays.
  write_project(R"({"dX": 0})", false);
  const Project truth = ReadProject(dir.File("p.json"));
  const models::ImageChain& chain = truth.block.images[0].chain;
  const auto* F = dynamic_cast<const models::PushbroomEphemerisModel*>(chain.F().model.get());
  ASSERT_NE(F, nullptr);
  std::ostringstream points, observations, control;
  points.precision(12);
  observations.precision(12);
  control.precision(12);
  points << "# id X Y Z\n";
  observations << "# image point x y\n";
  control << "# point X Y Z sx sy sz\n";
  int n = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double line = 1000.0 + 4300.0 * i, sample = 1500.0 + 6400.0 * j;
      Eigen::Vector3d x, Xbar;
      ASSERT_TRUE(F->ImageToGround(chain.F().params.data(), line, sample, 50.0, &x));
      ASSERT_TRUE(models::CentreToObject(chain.U(), x, &Xbar));
      Eigen::Vector2d xp;
      ASSERT_TRUE(chain.Project(Xbar, &xp));
      const std::string id = "G" + std::to_string(n++);
      points << id << " " << Xbar.transpose() << "\n";
      control << id << " " << Xbar.transpose() << " 0.01 0.01 0.01\n";
      observations << "wv " << id << " " << xp[0] << " " << xp[1] << "\n";
    }
  }
  uniat::testing::WriteTextFile(dir.File("points.txt"), points.str());
  uniat::testing::WriteTextFile(dir.File("observations.txt"), observations.str());
  uniat::testing::WriteTextFile(dir.File("control.txt"), control.str());
  write_project(R"({"dX": 20, "dY": -15, "dZ": 10})", true);
  Project project = ReadProject(dir.File("p.json"));
  adjust::AdjustOptions options = project.adjust_options;
  options.progress = false;
  adjust::AdjustResult r;
  std::string error;
  ASSERT_TRUE(adjust::Adjust(options, &project.block, &r, &error)) << error;
  ASSERT_TRUE(r.IsSolutionUsable()) << r.summary.BriefReport();
  const std::vector<double>& p = project.block.images[0].chain.F().params;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], 0.0, 1e-3) << "position offset " << k;
  EXPECT_LT(r.rms_image_residual, 1e-4);
}

}  // namespace
}  // namespace uniat::io

namespace uniat::io {
namespace {

// The datum and the tests of the reliability: read, and refused at their
// line when they cannot hold (an unknown datum point, datum points on one
// line, a level outside (0, 1)).
TEST_F(AdjustmentInputs, DatumAndSnoopingSettingsAreReadOrRefusedAtTheirLine) {
  const std::string with = "\"covariance\": false,\n    \"datum\": \"inner-constraints\",\n"
                           "    \"datum_points\": [\"A\", \"B\", \"G1\"],\n"
                           "    \"alpha0\": 0.01, \"beta0\": 0.9, \"alpha_global\": 0.01,";
  json_ = Edit(kJson, "\"covariance\": false,", with);
  const Project p = Read();
  EXPECT_TRUE(p.adjust_options.inner_constraints);
  EXPECT_EQ(p.adjust_options.datum_points, (std::vector<std::string>{"A", "B", "G1"}));
  EXPECT_EQ(p.adjust_options.alpha0, 0.01);
  EXPECT_EQ(p.adjust_options.beta0, 0.9);
  EXPECT_EQ(p.adjust_options.alpha_global, 0.01);

  const std::string j = kJson;
  auto edited = [&](const std::string& setting) {
    return Edit(j, "\"covariance\": false,", "\"covariance\": false,\n    " + setting + ",");
  };
  EXPECT_TRUE(JsonFailsAt(edited("\"datum_points\": [\"A\", \"Z\", \"G1\"]"), "\"datum_points\"",
                          "datum_points: unknown point 'Z'"));
  EXPECT_TRUE(JsonFailsAt(edited("\"datum_points\": [\"A\", \"B\"]"), "\"datum_points\"",
                          "datum_points cannot fix the datum"));
  EXPECT_TRUE(JsonFailsAt(edited("\"datum\": \"outer\""), "\"datum\"",
                          "datum must be inner-constraints or minimal-constraints"));
  EXPECT_TRUE(JsonFailsAt(edited("\"alpha0\": 1.5"), "\"alpha0\"", "\"alpha0\" must be in (0, 1)"));
  EXPECT_TRUE(JsonFailsAt(edited("\"beta0\": 0"), "\"beta0\"", "\"beta0\" must be in (0, 1)"));
}

}  // namespace
}  // namespace uniat::io
