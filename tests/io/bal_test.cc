// io/bal.h: BAL problems read onto frame + Brown chains and written back.
//
// The reference is BAL's own projection, implemented here independently of
// src/io/bal.cc with ceres::AngleAxisRotatePoint:
//   P = R(aa)·X + t,  p = −P/P_z,  pixel = f·(1 + k1|p|² + k2|p|⁴)·p.
// A tiny problem written by the test (2 cameras, 3 points) must project
// through the chains to BAL's pixels within 1e-9 px; WriteBal/ReadBal keeps
// it; bad inputs are ReadErrors at the offending file:line. The real problems
// in ../shared/data/bal (if present) must give the initial costs their
// providers state (SOURCES.md) through the chains.

#include "io/bal.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include "sim/simulate.h"
#include "io/read_error.h"
#include "io_test_util.h"

namespace uniat::io {
namespace {

using uniat::testing::ReadErrorAt;
using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

struct BalCamera {
  double aa[3], t[3], f, k1, k2;
};

// BAL's projection (the format's definition, Agarwal et al.), independent of
// the code under test.
Eigen::Vector2d BalProject(const BalCamera& c, const Eigen::Vector3d& X) {
  double P[3];
  ceres::AngleAxisRotatePoint(c.aa, X.data(), P);
  for (int i = 0; i < 3; ++i) P[i] += c.t[i];
  const double px = -P[0] / P[2], py = -P[1] / P[2];
  const double r2 = px * px + py * py;
  const double d = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
  return Eigen::Vector2d(c.f * d * px, c.f * d * py);
}

const BalCamera kCameras[2] = {
    {{0.02, -0.15, 0.05}, {0.3, -0.2, -12.0}, 520.0, -0.08, 0.012},
    {{-0.1, 0.25, -0.3}, {-1.5, 0.4, -10.5}, 480.5, 0.05, -0.004},
};
const Eigen::Vector3d kPoints[3] = {
    Eigen::Vector3d(0.5, -0.7, 1.2), Eigen::Vector3d(-1.1, 0.3, -0.4),
    Eigen::Vector3d(2.0, 1.4, 0.9)};

// The tiny problem: every point in both cameras, observed with a small
// offset from BAL's pixel (observations need not fit; the cost sees them).
std::string TinyBal() {
  std::ostringstream s;
  s.precision(17);
  s << "2 3 6\n";
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d x = BalProject(kCameras[c], kPoints[i]);
      s << c << " " << i << "     " << x[0] + 0.25 * (i + 1) << " " << x[1] - 0.5 * c << "\n";
    }
  }
  for (const BalCamera& c : kCameras) {
    for (double v : {c.aa[0], c.aa[1], c.aa[2], c.t[0], c.t[1], c.t[2], c.f, c.k1, c.k2}) {
      s << v << "\n";
    }
  }
  for (const Eigen::Vector3d& X : kPoints) s << X[0] << "\n" << X[1] << "\n" << X[2] << "\n";
  return s.str();
}

TEST(ReadBal, TinyProblemProjectsAsBalThroughTheRigorousChain) {
  ScopedTempDir dir;
  const std::string path = dir.File("tiny.bal");
  WriteTextFile(path, TinyBal());
  const Project p = ReadBal(path);
  const adjust::Block& b = p.block;
  EXPECT_EQ(p.path, path);
  EXPECT_EQ(p.input_files, std::vector<std::string>{path});
  EXPECT_TRUE(p.warnings.empty()) << p.warnings.front();
  EXPECT_FALSE(p.adjust_options.automatic_datum);
  ASSERT_EQ(b.images.size(), 2u);
  ASSERT_EQ(b.cameras.size(), 2u);
  ASSERT_EQ(b.points.size(), 3u);
  ASSERT_EQ(b.observations.size(), 6u);
  for (int c = 0; c < 2; ++c) {
    const adjust::Image& image = b.images[c];
    EXPECT_EQ(image.id, std::to_string(c));
    EXPECT_EQ(image.camera, c);  // a camera of its own per BAL camera
    EXPECT_EQ(b.cameras[c].unit, "px");
    EXPECT_FALSE(b.cameras[c].has_extent);
    EXPECT_EQ(b.cameras[c].freedom.free, (std::vector<std::string>{"c", "k1", "k2"}));
    EXPECT_TRUE(image.chain.U().empty());
    ASSERT_EQ(image.chain.F().model->name(), "frame");
    ASSERT_EQ(image.chain.G().size(), 1u);
    ASSERT_EQ(image.chain.G()[0].model->name(), "brown");
    // The documented map: c = f, principal point 0, k1/f², k2/f⁴, no k3 p1 p2.
    const auto& f = image.chain.F().params;
    const auto& g = image.chain.G()[0].params;
    const BalCamera& k = kCameras[c];
    EXPECT_EQ(f[7], k.f);
    EXPECT_EQ(f[8], 0.0);
    EXPECT_EQ(f[9], 0.0);
    // Rounding of one division (and of f² / f⁴): a few ulp.
    EXPECT_NEAR(g[2], k.k1 / (k.f * k.f), 1e-15 * std::abs(k.k1 / (k.f * k.f)));
    EXPECT_NEAR(g[3], k.k2 / std::pow(k.f, 4), 1e-15 * std::abs(k.k2 / std::pow(k.f, 4)));
    EXPECT_EQ(g[0], 0.0);
    EXPECT_EQ(g[1], 0.0);
    EXPECT_EQ(g[4], 0.0);
    EXPECT_EQ(g[5], 0.0);
    EXPECT_EQ(g[6], 0.0);
    // X0 = −R_balᵀ t: the camera centre maps to P = 0.
    double P[3];
    ceres::AngleAxisRotatePoint(k.aa, f.data(), P);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(P[i] + k.t[i], 0.0, 1e-13);  // ~10 m scale, rounding
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.points[i].id, std::to_string(i));
    EXPECT_EQ(b.points[i].Xbar, kPoints[i]);
  }
  for (const adjust::Observation& o : b.observations) {
    EXPECT_EQ(o.sigma, Eigen::Vector2d::Ones());  // σ = 1 px: uniat's cost is BAL's
    EXPECT_EQ(o.line, 2 + 3 * o.image + o.point);
    Eigen::Vector2d xp;
    ASSERT_TRUE(b.images[o.image].chain.Project(b.points[o.point].Xbar, &xp));
    const Eigen::Vector2d expected = BalProject(kCameras[o.image], kPoints[o.point]);
    // Pixels of a few hundred: 1e-9 px is ~1e-12 relative, rounding of two
    // different but equivalent formulas (quaternion vs angle-axis).
    EXPECT_NEAR(xp[0], expected[0], 1e-9) << "camera " << o.image << " point " << o.point;
    EXPECT_NEAR(xp[1], expected[1], 1e-9) << "camera " << o.image << " point " << o.point;
  }
  // Heights cover the points.
  EXPECT_EQ(b.height_min, -0.4);
  EXPECT_EQ(b.height_max, 1.2);
}

TEST(ReadBal, PointsBehindTheCameraAreKeptAndCounted) {
  ScopedTempDir dir;
  std::string text = TinyBal();
  // Point 2 moved behind both cameras (P_z = Z − ~11 > 0 for Z = 40).
  const std::string last = "0.90000000000000002\n";
  ASSERT_EQ(text.substr(text.size() - last.size()), last);
  text = text.substr(0, text.size() - last.size()) + "40\n";
  WriteTextFile(dir.File("behind.bal"), text);
  const Project p = ReadBal(dir.File("behind.bal"));
  EXPECT_EQ(p.block.observations.size(), 6u);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_EQ(p.warnings[0].rfind(dir.File("behind.bal") + ": 2 observation(s)", 0), 0u)
      << p.warnings[0];
}

TEST(WriteBal, RoundTripKeepsTheProblem) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("a.bal"), TinyBal());
  const Project a = ReadBal(dir.File("a.bal"));
  WriteBal(dir.File("b.bal"), a.block);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"a.bal", "b.bal"}));  // no temporaries
  const Project b = ReadBal(dir.File("b.bal"));
  ASSERT_EQ(b.block.observations.size(), a.block.observations.size());
  for (size_t k = 0; k < a.block.observations.size(); ++k) {
    EXPECT_EQ(b.block.observations[k].image, a.block.observations[k].image);
    EXPECT_EQ(b.block.observations[k].point, a.block.observations[k].point);
    EXPECT_EQ(b.block.observations[k].xp, a.block.observations[k].xp);  // 17 digits: exact
  }
  for (size_t i = 0; i < a.block.points.size(); ++i) {
    EXPECT_EQ(b.block.points[i].Xbar, a.block.points[i].Xbar);
  }
  for (size_t j = 0; j < a.block.images.size(); ++j) {
    const auto& fa = a.block.images[j].chain.F().params;
    const auto& fb = b.block.images[j].chain.F().params;
    // quaternion -> angle-axis -> quaternion and X0 -> t -> X0: rounding
    // (1e-12 relative of ~10 m; quaternion components ~1).
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(fb[i], fa[i], 1e-12 * 10.0) << j;
    for (int i = 3; i < 7; ++i) EXPECT_NEAR(fb[i], fa[i], 1e-14) << j;
    EXPECT_EQ(fb[7], fa[7]);
    const auto& ga = a.block.images[j].chain.G()[0].params;
    const auto& gb = b.block.images[j].chain.G()[0].params;
    for (int i = 2; i < 4; ++i) EXPECT_NEAR(gb[i], ga[i], 1e-14 * std::abs(ga[i])) << j;
  }
  // And the written file projects as BAL with the original cameras.
  for (const adjust::Observation& o : b.block.observations) {
    Eigen::Vector2d xp;
    ASSERT_TRUE(b.block.images[o.image].chain.Project(b.block.points[o.point].Xbar, &xp));
    EXPECT_NEAR((xp - BalProject(kCameras[o.image], kPoints[o.point])).norm(), 0.0, 1e-9);
  }
}

TEST(WriteBal, RefusesBlocksBalCannotExpress) {
  ScopedTempDir dir;
  adjust::FrameBlockOptions o;
  o.strips = 1;
  o.images_per_strip = 2;
  o.tie_points = 20;
  o.check_points = 0;
  const adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(o);  // principal point (12, -8)
  try {
    WriteBal(dir.File("x.bal"), sim.block);
    ADD_FAILURE() << "WriteBal accepted a principal point";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("BAL has no principal point"), std::string::npos)
        << e.what();
  }
  o.xp_H_px = o.yp_H_px = 0.0;  // now p1 p2 are the problem
  const adjust::SimulatedBlock sim2 = adjust::SimulateFrameBlock(o);
  try {
    WriteBal(dir.File("x.bal"), sim2.block);
    ADD_FAILURE() << "WriteBal accepted decentering distortion";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("BAL has only k1 and k2"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(dir.Entries().empty()) << "nothing written";
}

// ---------------------------------------------------------------------------
// Bad inputs: ReadError at the file and line of the offending token.

class BadBal : public ::testing::Test {
 protected:
  // `text` written to bad.bal; expects ReadBal to fail at `line`.
  ::testing::AssertionResult FailsAt(const std::string& text, int line, const std::string& part) {
    WriteTextFile(path_, text);
    return ReadErrorAt([&] { ReadBal(path_); }, path_, line, part);
  }
  // TinyBal with line `line` (1-based) replaced by `with`.
  static std::string WithLine(int line, const std::string& with) {
    const std::string t = TinyBal();
    size_t begin = 0;
    for (int i = 1; i < line; ++i) begin = t.find('\n', begin) + 1;
    const size_t end = t.find('\n', begin);
    return t.substr(0, begin) + with + t.substr(end);
  }
  ScopedTempDir dir_;
  std::string path_ = dir_.File("bad.bal");
};

// Lines of TinyBal: 1 header, 2-7 observations, 8-16 camera 0 (f on 14),
// 17-25 camera 1 (f on 23), 26-34 points.
TEST_F(BadBal, MissingFileAndMissingNumbers) {
  EXPECT_TRUE(ReadErrorAt([&] { ReadBal(dir_.File("none.bal")); }, dir_.File("none.bal"), 0,
                          "cannot open the file"));
  EXPECT_TRUE(FailsAt("", 0, "unexpected end of file: expected number of cameras"));
  EXPECT_TRUE(FailsAt("2 3\n", 1, "unexpected end of file: expected number of observations"));
  // The last point coordinate missing: the end of the file after line 33.
  const std::string t = TinyBal();
  const std::string cut = t.substr(0, t.rfind('\n', t.size() - 2) + 1);
  EXPECT_TRUE(FailsAt(cut, 33, "unexpected end of file: expected point 2 coordinate"));
  // A header promising one observation more than the file has: the first
  // camera parameter (line 8) is read as a camera index.
  EXPECT_TRUE(FailsAt(WithLine(1, "2 3 7"), 8, "camera index: '0.02' is not an integer"));
}

TEST_F(BadBal, NonNumericValues) {
  EXPECT_TRUE(FailsAt(WithLine(1, "2 three 6"), 1, "number of points: 'three' is not an integer"));
  EXPECT_TRUE(FailsAt(WithLine(4, "0 2 12.5x -3"), 4, "x: '12.5x' is not a number"));
  EXPECT_TRUE(FailsAt(WithLine(12, "-12.0abc"), 12,
                      "camera 0 parameter 5: '-12.0abc' is not a number"));
  EXPECT_TRUE(FailsAt(WithLine(30, "nan"), 30, "point 1 coordinate: 'nan' is not finite"));
  EXPECT_TRUE(FailsAt(WithLine(5, "1.5 0 1 2"), 5, "camera index: '1.5' is not an integer"));
}

TEST_F(BadBal, IndexOutOfRange) {
  EXPECT_TRUE(FailsAt(WithLine(6, "2 1 10 20"), 6, "camera index 2 out of range [0, 1]"));
  EXPECT_TRUE(FailsAt(WithLine(3, "0 3 10 20"), 3, "point index 3 out of range [0, 2]"));
  EXPECT_TRUE(FailsAt(WithLine(3, "-1 0 10 20"), 3, "camera index -1 out of range [0, 1]"));
  EXPECT_TRUE(FailsAt(WithLine(1, "0 3 6"), 1, "number of cameras 0 out of range"));
}

TEST_F(BadBal, TrailingData) {
  EXPECT_TRUE(FailsAt(TinyBal() + "\n7\n", 36, "unexpected data after the last point"));
  EXPECT_TRUE(FailsAt(TinyBal() + "0.5 0.5\n", 35, "unexpected data after the last point"));
}

TEST_F(BadBal, FocalLengthMustBePositive) {
  // The error names the line of f, not of a later parameter.
  EXPECT_TRUE(FailsAt(WithLine(14, "0"), 14, "camera 0: focal length must be > 0"));
  EXPECT_TRUE(FailsAt(WithLine(23, "-480.5"), 23, "camera 1: focal length must be > 0"));
}

// Issue 11: "3 7 999999999" on a 3 kB file gave std::bad_alloc with no
// line. A header is a count the reader has not seen: refused at its line
// when the file is too short to hold it, before anything is allocated.
TEST_F(BadBal, HeaderCountsTheFileCannotHoldAreRefusedAtTheHeader) {
  std::string body;
  while (body.size() < 3000) body += "0 1 10.5 20.5\n";
  EXPECT_TRUE(FailsAt("3 7 999999999\n" + body, 1,
                      "the header announces 3 cameras, 7 points and 999999999 observations, which "
                      "take at least 8000000087 bytes; the file has "));
  EXPECT_TRUE(FailsAt("10000000 100000000 1\n0 0 1 2\n", 1, "which take at least"));
  // A header that fits the file is read on; a short body is then the
  // end-of-file error at its line (as before).
  EXPECT_TRUE(FailsAt("1 1 1\n0 0 1 2\n" + std::string(30, ' ') + "\n", 3,
                      "unexpected end of file: expected camera 0 parameter 1"));
}

TEST_F(BadBal, AFolderIsNotABalFile) {
  EXPECT_TRUE(ReadErrorAt([&] { ReadBal(dir_.path()); }, dir_.path(), 0, "is a folder, not a file"));
}

// Issue 11: an image nothing observes got as far as the adjustment ("image
// 1: no observed point and no format to build a table over", no file). BAL
// has no image format: refused at the camera's first parameter line.
TEST_F(BadBal, ACameraWithoutObservationsIsRefusedAtItsParameters) {
  std::string t = TinyBal();
  // Lines 5-7 (camera 1's observations) become camera 0's.
  size_t begin = 0;
  for (int i = 1; i < 5; ++i) begin = t.find('\n', begin) + 1;
  for (int i = 0; i < 3; ++i) {
    t[begin] = '0';
    begin = t.find('\n', begin) + 1;
  }
  EXPECT_TRUE(FailsAt(t, 17, "image '1' (camera 1) has no observations"));
}

TEST_F(BadBal, CamerasWithoutAFinitePoseOrDistortionAreRefused) {
  // f = 1e-300 is > 0 but k1/f² overflows; a rotation of 1e300 rad has no
  // finite matrix. Reported at the camera's last parameter line.
  EXPECT_TRUE(FailsAt(WithLine(14, "1e-300"), 16, "camera 0: k1/f² or k2/f⁴ is not finite"));
  EXPECT_TRUE(FailsAt(WithLine(8, "1e300"), 16, "camera 0: its rotation or translation gives no finite pose"));
}

// ---------------------------------------------------------------------------
// The real problems (../shared/data/bal), skipped where that folder is absent.

std::string SharedBal(const std::string& name) {
#ifdef UNIAT_SHARED_DATA_DIR
  return std::string(UNIAT_SHARED_DATA_DIR) + "/bal/" + name;
#else
  return "";
#endif
}

// ½Σ|x'_obs − G(F(X̄))|² through the chains (σ = 1 px).
double InitialCost(const adjust::Block& b) {
  double cost = 0.0;
  for (const adjust::Observation& o : b.observations) {
    Eigen::Vector2d xp;
    EXPECT_TRUE(b.images[o.image].chain.Project(b.points[o.point].Xbar, &xp));
    cost += 0.5 * (o.xp - xp).squaredNorm();
  }
  return cost;
}

TEST(ReadBalSharedData, Dubrovnik3x7InitialCost) {
  const std::string path = SharedBal("dubrovnik-3-7-pre.txt");
  if (path.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data absent: " << path << " (../shared/data/bal)";
  }
  const Project p = ReadBal(path);
  EXPECT_EQ(p.block.images.size(), 3u);
  EXPECT_EQ(p.block.points.size(), 7u);
  EXPECT_EQ(p.block.observations.size(), 19u);
  // The provider's value (SOURCES.md) has 11 significant digits; 1e-9
  // relative leaves room for summation order only.
  const double expected = 2.7642199844e3;
  EXPECT_NEAR(InitialCost(p.block), expected, 1e-9 * expected);
}

TEST(ReadBalSharedData, Problem49InitialCostAndPointsBehindTheCamera) {
  const std::string path = SharedBal("problem-49-7776-pre.txt");
  if (path.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data absent: " << path << " (../shared/data/bal)";
  }
  const Project p = ReadBal(path);
  EXPECT_EQ(p.block.images.size(), 49u);
  EXPECT_EQ(p.block.points.size(), 7776u);
  EXPECT_EQ(p.block.observations.size(), 31843u);
  const double expected = 8.5091246068e5;  // SOURCES.md; 1e-9 relative as above
  EXPECT_NEAR(InitialCost(p.block), expected, 1e-9 * expected);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_NE(p.warnings[0].find(": 31 observation(s) have their point behind the camera"),
            std::string::npos)
      << p.warnings[0];
}

}  // namespace
}  // namespace uniat::io
