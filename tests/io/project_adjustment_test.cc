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
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "io/project.h"
#include "io/read_error.h"
#include "io_test_util.h"
#include "models/rotation.h"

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
     "fixed": ["Z0", "rotation"]}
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
  EXPECT_EQ(b.images[1].freedom.fixed, (std::vector<std::string>{"Z0", "rotation"}));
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
  const adjust::Block b = Read().block;
  EXPECT_EQ(b.images[0].freedom.fixed, (std::vector<std::string>{"X0", "Y0", "Z0", "rotation"}));
  EXPECT_EQ(b.images[1].freedom.fixed, (std::vector<std::string>{"Z0", "rotation"}));
}

TEST_F(AdjustmentInputs, ObjectSystemFreedom) {
  json_ = Edit(kJson, "  \"height_range\"",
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
                           "'sigmaZ' must be > 0, got -1"));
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
  EXPECT_TRUE(JsonFailsAt(Edit(kJson, "\"fixed\": [\"Z0\", \"rotation\"]", "\"fixed\": [\"k1\"]"),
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
      Edit(kJson, "     \"fixed\": [\"Z0\", \"rotation\"]}\n",
           "     \"fixed\": [\"Z0\", \"rotation\"]},\n"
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
  json_ = Edit(kJson, "     \"fixed\": [\"Z0\", \"rotation\"]}\n",
               "     \"fixed\": [\"Z0\", \"rotation\"]},\n"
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

}  // namespace
}  // namespace uniat::io
