// io/colmap.h: COLMAP text models onto frame + Brown and back.
//
// - COLMAP's projection is implemented here independently (Eigen quaternion,
//   x_cam = R X + t, COLMAP's Distortion() of each model, pixel = f·x_d + c)
//   and compared with the uniat chain ReadColmap builds, per camera model,
//   including OPENCV's tangential terms alone (p1 only, p2 only).
// - The writer is checked the same way: the files it writes are parsed here
//   and projected with that formula.
// - Round trips: a block → COLMAP → block; a centred-extent block (an exact
//   translation of the image coordinates); a BAL problem → COLMAP → block;
//   the shipped frame-block project.
// - The fixture tests/data/colmap/model (generate.py, pure Python) and every
//   bad input derived from it by text replacement, each with its file:line
//   located by LineContaining.

#include "io/colmap.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "io/bal.h"
#include "io/read_error.h"
#include "io_test_util.h"
#include "models/corrections/brown_correction.h"
#include "models/taking/frame_model.h"
#include "models/generated_model.h"
#include "models/registry.h"
#include "models/rotation.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;
using uniat::testing::LineContaining;
using uniat::testing::ReadErrorAt;
using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;
using FK = models::FrameKernel;

constexpr double kPi = 3.14159265358979323846;

const std::string kFixture = std::string(UNIAT_TEST_DATA_DIR) + "/colmap/model";

// ---------------------------------------------------------------- COLMAP's formula

// COLMAP's ImgFromCam for the five models (src/colmap/sensor/models.h),
// written from its definition, not from uniat's mapping.
Eigen::Vector2d ColmapProject(const std::string& model, const std::vector<double>& p, const double* q,
                              const double* t, const Eigen::Vector3d& X) {
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Eigen::Vector3d xc = R * X + Eigen::Vector3d(t[0], t[1], t[2]);
  const double u = xc.x() / xc.z(), v = xc.y() / xc.z();
  const double u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
  double fx = 0, fy = 0, cx = 0, cy = 0, du = 0, dv = 0;
  if (model == "SIMPLE_PINHOLE") {
    fx = fy = p[0], cx = p[1], cy = p[2];
  } else if (model == "PINHOLE") {
    fx = p[0], fy = p[1], cx = p[2], cy = p[3];
  } else if (model == "SIMPLE_RADIAL") {
    fx = fy = p[0], cx = p[1], cy = p[2];
    du = u * p[3] * r2;
    dv = v * p[3] * r2;
  } else if (model == "RADIAL") {
    fx = fy = p[0], cx = p[1], cy = p[2];
    const double radial = p[3] * r2 + p[4] * r2 * r2;
    du = u * radial;
    dv = v * radial;
  } else if (model == "OPENCV") {
    fx = p[0], fy = p[1], cx = p[2], cy = p[3];
    const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
    const double radial = k1 * r2 + k2 * r2 * r2;
    du = u * radial + 2.0 * p1 * uv + p2 * (r2 + 2.0 * u2);
    dv = v * radial + 2.0 * p2 * uv + p1 * (r2 + 2.0 * v2);
  } else {
    ADD_FAILURE() << "no formula for " << model;
  }
  return Eigen::Vector2d(fx * (u + du) + cx, fy * (v + dv) + cy);
}

// A written COLMAP model, parsed here (no uniat code).
struct ParsedModel {
  struct Camera {
    std::string model;
    long width = 0, height = 0;
    std::vector<double> params;
  };
  struct Image {
    unsigned long id = 0;
    double q[4], t[3];
    unsigned long camera = 0;
    std::string name;
    std::vector<Eigen::Vector2d> xy;
    std::vector<long long> point_ids;
  };
  std::map<unsigned long, Camera> cameras;
  std::vector<Image> images;
  std::map<long long, Eigen::Vector3d> points;
  std::map<long long, std::vector<std::pair<unsigned long, int>>> tracks;
};

std::vector<std::string> DataLines(const std::string& path, bool keep_blank) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '#') continue;
    if (line.empty() && !keep_blank) continue;
    lines.push_back(line);
  }
  return lines;
}

ParsedModel ParseWritten(const std::string& folder) {
  ParsedModel m;
  for (const std::string& line : DataLines(folder + "/cameras.txt", false)) {
    std::istringstream s(line);
    unsigned long id;
    ParsedModel::Camera c;
    s >> id >> c.model >> c.width >> c.height;
    for (double v; s >> v;) c.params.push_back(v);
    m.cameras[id] = c;
  }
  const std::vector<std::string> lines = DataLines(folder + "/images.txt", true);
  for (size_t i = 0; i + 1 < lines.size(); i += 2) {
    ParsedModel::Image im;
    std::istringstream s(lines[i]);
    s >> im.id >> im.q[0] >> im.q[1] >> im.q[2] >> im.q[3] >> im.t[0] >> im.t[1] >> im.t[2] >> im.camera >> im.name;
    std::istringstream p(lines[i + 1]);
    double x, y;
    long long id;
    while (p >> x >> y >> id) {
      im.xy.emplace_back(x, y);
      im.point_ids.push_back(id);
    }
    m.images.push_back(im);
  }
  for (const std::string& line : DataLines(folder + "/points3D.txt", false)) {
    std::istringstream s(line);
    long long id;
    Eigen::Vector3d X;
    int r, g, b;
    double error;
    s >> id >> X[0] >> X[1] >> X[2] >> r >> g >> b >> error;
    m.points[id] = X;
    unsigned long image;
    int idx;
    while (s >> image >> idx) m.tracks[id].emplace_back(image, idx);
  }
  return m;
}

// ---------------------------------------------------------------- blocks

// R_object_from_image (row-major) of a camera at C looking at the origin
// (along −z').
void LookAtOrigin(const Eigen::Vector3d& C, double* q) {
  const Eigen::Vector3d z = C.normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  double R[9];
  for (int i = 0; i < 3; ++i) {
    R[3 * i + 0] = x[i];
    R[3 * i + 1] = y[i];
    R[3 * i + 2] = z[i];
  }
  models::QuaternionFromRotation(R, q);
}

struct CameraSpec {
  std::string id;
  double c, xp_H, yp_H;
  std::vector<double> brown;  // empty: no G
  bool has_extent = true;
  Eigen::Vector4d extent = Eigen::Vector4d(0, -1080, 1920, 0);
};

// Images (two per camera) on a circle of radius 20 m looking at 40 points in
// [−5, 5]³; observations are the chain's projections plus N(0, 0.3 px)
// noise, where they fall inside the camera's extent.
adjust::Block MakeBlock(const std::vector<CameraSpec>& specs, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-5.0, 5.0);
  std::normal_distribution<double> noise(0.0, 0.3);
  adjust::Block block;
  auto F = std::make_shared<models::FrameModel>();
  std::shared_ptr<const models::ImageCorrection> brown = models::MakeBrownCorrection();
  for (int i = 0; i < 40; ++i) {
    adjust::ObjectPoint p;
    p.id = std::to_string(100 + i);
    p.Xbar = Eigen::Vector3d(box(rng), box(rng), box(rng));
    block.points.push_back(p);
  }
  int n = 0;
  const int num_images = 2 * static_cast<int>(specs.size());
  for (size_t k = 0; k < specs.size(); ++k) {
    const CameraSpec& s = specs[k];
    adjust::Camera camera;
    camera.id = s.id;
    camera.unit = "px";
    camera.has_extent = s.has_extent;
    camera.extent = s.has_extent ? s.extent : Eigen::Vector4d::Zero();
    block.cameras.push_back(camera);
    for (int m = 0; m < 2; ++m, ++n) {
      const double a = 2.0 * kPi * n / num_images;
      const Eigen::Vector3d C(20.0 * std::cos(a), 20.0 * std::sin(a), 6.0 + 2.0 * m);
      std::vector<double> p(FK::kNumParams);
      p[0] = C[0], p[1] = C[1], p[2] = C[2];
      LookAtOrigin(C, &p[FK::kQw]);
      p[FK::kC] = s.c, p[FK::kXpH] = s.xp_H, p[FK::kYpH] = s.yp_H;
      std::vector<models::Stage<models::ImageCorrection>> G;
      if (!s.brown.empty()) {
        std::vector<double> g = {s.xp_H, s.yp_H};
        g.insert(g.end(), s.brown.begin(), s.brown.end());
        G.push_back({brown, g});
      }
      adjust::Image image;
      image.id = std::to_string(11 + n);
      image.camera = static_cast<int>(k);
      image.chain = models::ImageChain({}, {F, p}, std::move(G));
      block.images.push_back(std::move(image));
    }
  }
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) {
    const auto& chain = block.images[j].chain;
    const auto& camera = block.cameras[block.images[j].camera];
    for (int i = 0; i < static_cast<int>(block.points.size()); ++i) {
      Eigen::Vector2d xp;
      if (!chain.InFront(block.points[i].Xbar) || !chain.Project(block.points[i].Xbar, &xp)) continue;
      const Eigen::Vector4d e = camera.has_extent ? camera.extent : Eigen::Vector4d(-1500, -1500, 1500, 1500);
      if (xp[0] < e[0] || xp[0] > e[2] || xp[1] < e[1] || xp[1] > e[3]) continue;
      adjust::Observation o;
      o.image = j;
      o.point = i;
      o.xp = xp + Eigen::Vector2d(noise(rng), noise(rng));
      block.observations.push_back(o);
    }
  }
  return block;
}

// One camera per COLMAP model the writer chooses: OPENCV (p1, p2 ≠ 0), RADIAL,
// SIMPLE_RADIAL, SIMPLE_PINHOLE (no G). Brown: k1 k2 k3 p1 p2 (image units).
std::vector<CameraSpec> FourCameras() {
  const double f = 1800.0;
  return {
      {"1", f, 1010.3, -530.7, {-0.08 / (f * f), 0.011 / (f * f * f * f), 0.0, 4e-4 / f, -7e-4 / f}},
      {"2", 1200.0, 401.2, -299.4, {0.05 / (1200.0 * 1200.0), -0.02 / std::pow(1200.0, 4), 0.0, 0.0, 0.0}},
      {"3", 950.0, 320.5, -240.5, {-0.1 / (950.0 * 950.0), 0.0, 0.0, 0.0, 0.0}},
      {"4", 2000.0, 960.0, -540.0, {}},
  };
}

// Relative closeness for round trips: 17 significant digits reproduce every
// double; what remains are the pose conversions (t = −R X0 and back, a few
// ulp of |X0|) and k·f²/f² (1–2 ulp), far below 1e-12.
::testing::AssertionResult CloseRel(double a, double b, double scale) {
  if (std::abs(a - b) <= 1e-12 * std::max({std::abs(a), std::abs(b), scale})) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (scale " << scale << ")";
}

// Chain parameters equal (the quaternions up to sign).
void ExpectSameChains(const adjust::Block& a, const adjust::Block& b) {
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t j = 0; j < a.images.size(); ++j) {
    SCOPED_TRACE("image " + a.images[j].id);
    const auto& p = a.images[j].chain.F().params;
    const auto& r = b.images[j].chain.F().params;
    const double scale = Eigen::Vector3d(p[0], p[1], p[2]).norm();
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(CloseRel(p[i], r[i], scale)) << "X0[" << i << "]";
    const double sign = p[FK::kQw] * r[FK::kQw] + p[FK::kQx] * r[FK::kQx] + p[FK::kQy] * r[FK::kQy] +
                                p[FK::kQz] * r[FK::kQz] < 0 ? -1.0 : 1.0;
    for (int i = FK::kQw; i <= FK::kQz; ++i) EXPECT_TRUE(CloseRel(p[i], sign * r[i], 1.0)) << "q[" << i << "]";
    for (int i = FK::kC; i <= FK::kYpH; ++i) EXPECT_TRUE(CloseRel(p[i], r[i], p[FK::kC])) << "F[" << i << "]";
    const auto& ga = a.images[j].chain.G();
    const auto& gb = b.images[j].chain.G();
    ASSERT_EQ(ga.size(), gb.size());
    if (ga.empty()) continue;
    EXPECT_EQ(gb[0].model->name(), "brown");
    const double f = p[FK::kC];
    // Scales of xp_H yp_H k1 k2 k3 p1 p2 (image units: a value of 1 at r = f).
    const double scales[7] = {f, f, 1 / (f * f), 1 / std::pow(f, 4), 1 / std::pow(f, 6), 1 / f, 1 / f};
    for (int i = 0; i < 7; ++i) {
      EXPECT_TRUE(CloseRel(ga[0].params[i], gb[0].params[i], scales[i])) << "brown[" << i << "]";
    }
  }
}

void ExpectSameObservationsAndPoints(const adjust::Block& a, const adjust::Block& b,
                                     const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (size_t k = 0; k < a.observations.size(); ++k) {
    const auto& o = a.observations[k];
    const auto& r = b.observations[k];
    EXPECT_EQ(a.images[o.image].id, b.images[r.image].id);
    EXPECT_EQ(a.points[o.point].id, b.points[r.point].id);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(CloseRel(o.xp[i] + shift[i], r.xp[i], 1e4)) << k;
    EXPECT_EQ(r.sigma, Eigen::Vector2d(1.0, 1.0));
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].id, b.points[i].id);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(CloseRel(a.points[i].Xbar[c], b.points[i].Xbar[c], 1.0));
  }
}

// Every observation of the written model equals the writer's input mapped
// (u = x' − xmin, v = ymax − y'), and COLMAP's formula on the written camera,
// pose and point reproduces the uniat chain's projection mapped the same way.
// `tolerance` (px): 1e-9 for the synthetic blocks (coordinates of ~1e3 px,
// object coordinates of ~10 m: double rounding is ~1e-12 px); see
// FrameBlockProject for UTM-sized coordinates.
void ExpectWrittenMatchesColmap(const std::string& folder, const adjust::Block& block,
                                double tolerance = 1e-9) {
  const ParsedModel m = ParseWritten(folder);
  ASSERT_EQ(m.images.size(), block.images.size());
  std::vector<int> seen(block.images.size(), 0);
  int checked = 0;
  for (size_t j = 0; j < block.images.size(); ++j) {
    const ParsedModel::Image& im = m.images[j];
    const ParsedModel::Camera& cam = m.cameras.at(im.camera);
    const adjust::Camera& camera = block.cameras[block.images[j].camera];
    const double xmin = camera.has_extent ? camera.extent[0] : 0.0;
    const double ymax = camera.has_extent ? camera.extent[3] : 0.0;
    size_t i = 0;
    for (const adjust::Observation& o : block.observations) {
      if (o.image != static_cast<int>(j)) continue;
      ASSERT_LT(i, im.xy.size());
      EXPECT_NEAR(im.xy[i].x(), o.xp[0] - xmin, 1e-9);
      EXPECT_NEAR(im.xy[i].y(), ymax - o.xp[1], 1e-9);
      const Eigen::Vector3d& X = m.points.at(im.point_ids[i]);
      EXPECT_EQ(X, block.points[o.point].Xbar);
      Eigen::Vector2d xpk;
      ASSERT_TRUE(block.images[j].chain.Project(X, &xpk));
      const Eigen::Vector2d uv = ColmapProject(cam.model, cam.params, im.q, im.t, X);
      EXPECT_NEAR(uv.x(), xpk[0] - xmin, tolerance) << "image " << im.id << " entry " << i;
      EXPECT_NEAR(uv.y(), ymax - xpk[1], tolerance) << "image " << im.id << " entry " << i;
      // The track lists this entry.
      const auto& track = m.tracks.at(im.point_ids[i]);
      EXPECT_NE(std::find(track.begin(), track.end(), std::make_pair(im.id, static_cast<int>(i))), track.end());
      ++i;
      ++checked;
    }
    EXPECT_EQ(i, im.xy.size());
  }
  EXPECT_EQ(checked, static_cast<int>(block.observations.size()));
}

// ---------------------------------------------------------------- model files

struct ModelText {
  std::string cameras, images, points;
};

void WriteModel(const std::string& folder, const ModelText& m) {
  fs::create_directories(folder);
  WriteTextFile(folder + "/cameras.txt", m.cameras);
  WriteTextFile(folder + "/images.txt", m.images);
  WriteTextFile(folder + "/points3D.txt", m.points);
}

ModelText Fixture() {
  return {ReadTextFile(kFixture + "/cameras.txt"), ReadTextFile(kFixture + "/images.txt"),
          ReadTextFile(kFixture + "/points3D.txt")};
}

// `text` with its one occurrence of `from` replaced by `to`.
std::string Edit(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture has no '" << from << "'";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' is not unique";
  if (at == std::string::npos) return text;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

std::string Fmt(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

// ================================================================ tests

// The shipped fixture (generate.py projects with COLMAP's formula and prints
// 3 decimals): every observation is reproduced by the uniat chain to the
// printing's 0.0005·√2 px (plus 1e-9 px for the arithmetic).
TEST(ReadColmap, FixtureModel) {
  std::vector<std::string> names;
  const Project project = ReadColmap(kFixture, &names);
  const adjust::Block& b = project.block;
  ASSERT_EQ(b.cameras.size(), 2u);  // camera 7 is used by no image
  EXPECT_EQ(b.cameras[0].id, "1");
  EXPECT_EQ(b.cameras[1].id, "2");
  EXPECT_EQ(b.cameras[0].unit, "px");
  EXPECT_TRUE(b.cameras[0].has_extent);
  EXPECT_EQ(b.cameras[0].extent, Eigen::Vector4d(0, -1080, 1920, 0));
  EXPECT_EQ(b.cameras[1].extent, Eigen::Vector4d(0, -600, 800, 0));
  EXPECT_EQ(b.cameras[0].freedom.free, (std::vector<std::string>{"c", "k1", "k2", "p1", "p2"}));
  EXPECT_EQ(b.cameras[1].freedom.free, (std::vector<std::string>{"c"}));
  ASSERT_EQ(b.images.size(), 4u);
  EXPECT_EQ(names, (std::vector<std::string>{"left.jpg", "right.jpg", "top.jpg", "far.jpg"}));
  const std::vector<std::string> ids = {"1", "2", "5", "9"};
  const std::vector<int> cams = {0, 0, 1, 1};
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(b.images[j].id, ids[j]);
    EXPECT_EQ(b.images[j].camera, cams[j]);
    std::string error;
    EXPECT_TRUE(b.images[j].chain.Check(&error)) << error;
  }
  EXPECT_EQ(b.images[0].chain.G().size(), 1u);  // OPENCV: Brown
  EXPECT_EQ(b.images[2].chain.G().size(), 0u);  // PINHOLE: none
  ASSERT_EQ(b.points.size(), 6u);
  EXPECT_EQ(b.points[0].id, "10");
  EXPECT_EQ(b.points[5].Xbar, Eigen::Vector3d(-1.7, 0.4, 0.0));
  EXPECT_DOUBLE_EQ(b.height_min, -0.7);
  EXPECT_DOUBLE_EQ(b.height_max, 0.9);
  // 5 + 5 + 4 + 3 entries with a 3-D point, on the POINTS2D lines.
  ASSERT_EQ(b.observations.size(), 17u);
  const std::string images = ReadTextFile(kFixture + "/images.txt");
  EXPECT_EQ(b.observations[0].line, LineContaining(images, "left.jpg") + 1);
  EXPECT_EQ(b.observations[13].line, LineContaining(images, "top.jpg") + 1);
  EXPECT_EQ(b.observations[0].xp, Eigen::Vector2d(1028.281, -289.357));
  for (const auto& o : b.observations) {
    Eigen::Vector2d xpk;
    ASSERT_TRUE(b.images[o.image].chain.Project(b.points[o.point].Xbar, &xpk));
    EXPECT_LE((xpk - o.xp).norm(), 0.0005 * std::sqrt(2.0) + 1e-9)
        << "image " << b.images[o.image].id << " point " << b.points[o.point].id;
    EXPECT_TRUE(b.images[o.image].chain.InFront(b.points[o.point].Xbar));
  }
  const std::string cameras_path = kFixture + "/cameras.txt";
  const int line7 = LineContaining(ReadTextFile(cameras_path), "7 SIMPLE_RADIAL");
  EXPECT_EQ(project.warnings, (std::vector<std::string>{
                                  cameras_path + ":" + std::to_string(line7) + ": camera 7 is used by no image; dropped"}));
  EXPECT_EQ(project.input_files.size(), 3u);
}

// Each camera model: points all over the image projected through the uniat
// chain equal COLMAP's formula to 1e-9 px (coordinates ~1e3 px; double
// rounding in both implementations is ~1e-12 px, the margin covers the
// quaternion → matrix conversions of two different codes).
TEST(ReadColmap, EachCameraModelMatchesColmapFormula) {
  struct Case {
    std::string model;
    std::vector<double> params;
    double tangential_effect;  // min max-effect of p1, p2 at the test points (px), 0: none
  };
  const std::vector<Case> cases = {
      {"SIMPLE_PINHOLE", {1500.0, 960.5, 540.25}, 0},
      {"PINHOLE", {1500.0, 1500.0, 960.5, 540.25}, 0},
      {"SIMPLE_RADIAL", {1500.0, 960.5, 540.25, -0.09}, 0},
      {"RADIAL", {1500.0, 960.5, 540.25, -0.09, 0.03}, 0},
      {"OPENCV", {1500.0, 1500.0, 960.5, 540.25, -0.09, 0.03, 0.0012, -0.0008}, 0.5},
      {"OPENCV", {1500.0, 1500.0, 960.5, 540.25, 0.0, 0.0, 0.0015, 0.0}, 0.5},  // p1 alone
      {"OPENCV", {1500.0, 1500.0, 960.5, 540.25, 0.0, 0.0, 0.0, -0.0015}, 0.5},  // p2 alone
  };
  const double q[4] = {0.8, 0.2, -0.3, 0.4};  // not unit: COLMAP normalises, so does the reader
  const double t[3] = {0.7, -1.2, 9.5};
  ScopedTempDir dir;
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.model);
    std::ostringstream cameras, images;
    cameras << "3 " << c.model << " 1920 1080";
    for (double v : c.params) cameras << " " << Fmt(v);
    cameras << "\n";
    images << "4 " << Fmt(q[0]) << " " << Fmt(q[1]) << " " << Fmt(q[2]) << " " << Fmt(q[3]) << " " << Fmt(t[0])
           << " " << Fmt(t[1]) << " " << Fmt(t[2]) << " 3 a.png\n100 200 1\n";
    const std::string folder = dir.File("m" + std::to_string(n++));
    // One observation (an image without any is refused).
    WriteModel(folder, {cameras.str(), images.str(), "1 0 0 0 0 0 0 0 4 0\n"});
    const Project project = ReadColmap(folder);
    ASSERT_EQ(project.block.images.size(), 1u);
    const auto& chain = project.block.images[0].chain;
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uni(-0.65, 0.65), depth(2.0, 60.0);
    double max_tangential = 0.0;
    for (int k = 0; k < 200; ++k) {
      // A point at normalised (x, y) and depth z in COLMAP's camera frame.
      const double z = depth(rng);
      const Eigen::Vector3d xc(uni(rng) * z, uni(rng) * z * 0.6, z);
      const Eigen::Vector3d X = R.transpose() * (xc - Eigen::Vector3d(t[0], t[1], t[2]));
      const Eigen::Vector2d uv = ColmapProject(c.model, c.params, q, t, X);
      Eigen::Vector2d xpk;
      ASSERT_TRUE(chain.Project(X, &xpk));
      EXPECT_TRUE(chain.InFront(X));
      EXPECT_NEAR(xpk[0], uv.x(), 1e-9) << "point " << k;
      EXPECT_NEAR(xpk[1], -uv.y(), 1e-9) << "point " << k;
      if (c.model == "OPENCV") {
        std::vector<double> no_tangential = c.params;
        no_tangential[6] = no_tangential[7] = 0.0;
        max_tangential = std::max(max_tangential, (ColmapProject(c.model, no_tangential, q, t, X) - uv).norm());
      }
    }
    // The tangential terms move these points by far more than the tolerance,
    // so the comparison above does test their mapping.
    EXPECT_GE(max_tangential, c.tangential_effect);
  }
}

// A block → COLMAP → block: the model per camera, ids, names, every value.
TEST(WriteColmap, RoundTrip) {
  const adjust::Block block = MakeBlock(FourCameras(), 1);
  ASSERT_GT(block.observations.size(), 100u);
  ScopedTempDir dir;
  const std::string folder = dir.File("model");  // created by the writer
  const std::vector<std::string> names = {"a.jpg", "b.jpg", "c.jpg", "d.jpg", "e.jpg", "f.jpg", "g.jpg", "h.jpg"};
  WriteColmap(folder, block, names);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"model"});
  const ParsedModel m = ParseWritten(folder);
  ASSERT_EQ(m.cameras.size(), 4u);
  EXPECT_EQ(m.cameras.at(1).model, "OPENCV");
  EXPECT_EQ(m.cameras.at(2).model, "RADIAL");
  EXPECT_EQ(m.cameras.at(3).model, "SIMPLE_RADIAL");
  EXPECT_EQ(m.cameras.at(4).model, "SIMPLE_PINHOLE");
  EXPECT_EQ(m.cameras.at(1).width, 1920);
  EXPECT_EQ(m.cameras.at(1).height, 1080);
  // OPENCV f f cx cy k1 k2 p1 p2 in COLMAP's terms: p1 = −f·p2_ours, p2 = f·p1_ours.
  const std::vector<double> opencv = {1800, 1800, 1010.3, 530.7, -0.08, 0.011, 7e-4, 4e-4};
  ASSERT_EQ(m.cameras.at(1).params.size(), opencv.size());
  for (size_t i = 0; i < opencv.size(); ++i) EXPECT_TRUE(CloseRel(m.cameras.at(1).params[i], opencv[i], 0)) << i;
  EXPECT_EQ(m.images[0].name, "a.jpg");
  EXPECT_EQ(m.images[0].id, 11u);
  ExpectWrittenMatchesColmap(folder, block);

  std::vector<std::string> read_names;
  const Project project = ReadColmap(folder, &read_names);
  EXPECT_EQ(read_names, names);
  const adjust::Block& b = project.block;
  ASSERT_EQ(b.cameras.size(), block.cameras.size());
  for (size_t k = 0; k < b.cameras.size(); ++k) {
    EXPECT_EQ(b.cameras[k].id, block.cameras[k].id);
    EXPECT_EQ(b.cameras[k].extent, block.cameras[k].extent);
  }
  EXPECT_EQ(b.cameras[0].freedom.free, (std::vector<std::string>{"c", "k1", "k2", "p1", "p2"}));
  EXPECT_EQ(b.cameras[1].freedom.free, (std::vector<std::string>{"c", "k1", "k2"}));
  EXPECT_EQ(b.cameras[2].freedom.free, (std::vector<std::string>{"c", "k1"}));
  EXPECT_EQ(b.cameras[3].freedom.free, (std::vector<std::string>{"c"}));
  for (size_t j = 0; j < b.images.size(); ++j) {
    EXPECT_EQ(b.images[j].id, block.images[j].id);
    EXPECT_EQ(b.images[j].camera, block.images[j].camera);
  }
  ExpectSameChains(block, b);
  ExpectSameObservationsAndPoints(block, b);
  EXPECT_TRUE(project.warnings.empty()) << project.warnings[0];

  // Without names the NAMEs are the image ids.
  WriteColmap(dir.File("ids"), b);
  EXPECT_EQ(ParseWritten(dir.File("ids")).images[2].name, "13");
}

// Ids that are not COLMAP ids are numbered 1, 2, 3 ... in block order.
TEST(WriteColmap, NonNumericIdsAreNumbered) {
  adjust::Block block = MakeBlock({FourCameras()[0]}, 2);
  block.cameras[0].id = "dmc";
  block.images[0].id = "img-a";
  block.points[3].id = "P3";
  ScopedTempDir dir;
  WriteColmap(dir.path(), block);
  const ParsedModel m = ParseWritten(dir.path());
  EXPECT_EQ(m.cameras.count(1), 1u);
  EXPECT_EQ(m.images[0].id, 1u);
  EXPECT_EQ(m.images[0].name, "img-a");
  EXPECT_EQ(m.images[1].id, 2u);
  EXPECT_EQ(m.points.count(1), 1u);
  EXPECT_EQ(m.points.count(40), 1u);
  EXPECT_EQ(m.points.count(100), 0u);
  ExpectWrittenMatchesColmap(dir.path(), block);
}

// A centred extent (as uniat projects have) becomes COLMAP's top-left origin:
// the read-back block is the original translated by (−xmin, −ymax).
TEST(WriteColmap, CentredExtentIsTranslated) {
  std::vector<CameraSpec> specs = FourCameras();
  specs[0].extent = Eigen::Vector4d(-960, -540, 960, 540);
  specs[0].xp_H = 10.3;
  specs[0].yp_H = 9.3;
  specs[1].extent = Eigen::Vector4d(-400.5, -300, 400.5, 300);  // 801 px wide
  specs[1].xp_H = 0.7;
  specs[1].yp_H = 0.6;
  const adjust::Block block = MakeBlock(specs, 3);
  ScopedTempDir dir;
  WriteColmap(dir.path(), block);
  ExpectWrittenMatchesColmap(dir.path(), block);
  const ParsedModel m = ParseWritten(dir.path());
  EXPECT_EQ(m.cameras.at(1).width, 1920);
  EXPECT_EQ(m.cameras.at(1).height, 1080);
  EXPECT_EQ(m.cameras.at(2).width, 801);
  EXPECT_TRUE(CloseRel(m.cameras.at(1).params[2], 970.3, 0));  // cx = xp_H − xmin
  EXPECT_TRUE(CloseRel(m.cameras.at(1).params[3], 530.7, 0));  // cy = ymax − yp_H

  const adjust::Block b = ReadColmap(dir.path()).block;
  EXPECT_EQ(b.cameras[0].extent, Eigen::Vector4d(0, -1080, 1920, 0));
  EXPECT_EQ(b.cameras[1].extent, Eigen::Vector4d(0, -600, 801, 0));
  // Same projections, translated (1e-9 px as ExpectWrittenMatchesColmap).
  for (size_t j = 0; j < b.images.size(); ++j) {
    const Eigen::Vector4d& e = block.cameras[block.images[j].camera].extent;
    const Eigen::Vector2d shift(-e[0], -e[3]);
    for (const auto& pt : block.points) {
      Eigen::Vector2d a, r;
      if (!block.images[j].chain.InFront(pt.Xbar)) continue;
      ASSERT_TRUE(block.images[j].chain.Project(pt.Xbar, &a));
      ASSERT_TRUE(b.images[j].chain.Project(pt.Xbar, &r));
      EXPECT_NEAR(r[0], a[0] + shift[0], 1e-9);
      EXPECT_NEAR(r[1], a[1] + shift[1], 1e-9);
    }
  }
  // Observations translated the same way (values of ~1e3: 1e-12 relative).
  for (size_t k = 0; k < b.observations.size(); ++k) {
    const auto& o = block.observations[k];
    const Eigen::Vector4d& e = block.cameras[block.images[o.image].camera].extent;
    EXPECT_NEAR(b.observations[k].xp[0], o.xp[0] - e[0], 1e-9);
    EXPECT_NEAR(b.observations[k].xp[1], o.xp[1] - e[3], 1e-9);
  }
}

// A BAL problem → COLMAP → block: principal point 0 (cx = cy = 0), RADIAL,
// WIDTH × HEIGHT the observations' bounding box, the same chains.
TEST(WriteColmap, BalProblemRoundTrip) {
  // Two BAL cameras (angle-axis, t, f, k1, k2) and four points; observations
  // by BAL's formula P = R X + t, p = −P/P_z, f·(1 + k1|p|² + k2|p|⁴)·p.
  const double cams[2][9] = {{0.01, -0.02, 0.03, 0.1, -0.2, -10.0, 500.0, -0.05, 0.01},
                             {-0.03, 0.2, -0.01, -1.5, 0.3, -11.0, 520.0, -0.04, 0.02}};
  const double pts[4][3] = {{-1.0, -0.5, 0.2}, {1.2, -0.8, -0.3}, {0.4, 1.1, 0.5}, {-0.7, 0.9, -0.1}};
  std::ostringstream bal;
  bal << std::setprecision(17) << "2 4 8\n";
  for (int c = 0; c < 2; ++c) {
    const Eigen::Vector3d aa(cams[c][0], cams[c][1], cams[c][2]);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d P = R * Eigen::Vector3d(pts[i][0], pts[i][1], pts[i][2]) +
                                Eigen::Vector3d(cams[c][3], cams[c][4], cams[c][5]);
      const Eigen::Vector2d p = -P.head<2>() / P.z();
      const double r2 = p.squaredNorm();
      const Eigen::Vector2d pix = cams[c][6] * (1 + cams[c][7] * r2 + cams[c][8] * r2 * r2) * p;
      bal << c << " " << i << " " << pix.x() << " " << pix.y() << "\n";
    }
  }
  for (const auto& cam : cams) {
    for (double v : cam) bal << v << "\n";
  }
  for (const auto& p : pts) bal << p[0] << "\n" << p[1] << "\n" << p[2] << "\n";
  ScopedTempDir dir;
  WriteTextFile(dir.File("problem.txt"), bal.str());
  const Project bal_project = ReadBal(dir.File("problem.txt"));
  const adjust::Block& block = bal_project.block;
  ASSERT_FALSE(block.cameras[0].has_extent);

  WriteColmap(dir.File("model"), block);
  ExpectWrittenMatchesColmap(dir.File("model"), block);
  const ParsedModel m = ParseWritten(dir.File("model"));
  ASSERT_EQ(m.cameras.size(), 2u);  // ids c0 c1 are numbered 1 2
  for (unsigned long id : {1ul, 2ul}) {
    const ParsedModel::Camera& c = m.cameras.at(id);
    EXPECT_EQ(c.model, "RADIAL");
    // f cx cy k1 k2 in BAL's own (normalised) terms.
    const double* want = cams[id - 1];
    EXPECT_TRUE(CloseRel(c.params[0], want[6], 0));
    EXPECT_EQ(c.params[1], 0.0);
    EXPECT_EQ(c.params[2], 0.0);
    EXPECT_TRUE(CloseRel(c.params[3], want[7], 0));
    EXPECT_TRUE(CloseRel(c.params[4], want[8], 0));
    // WIDTH × HEIGHT: the bounding box of the camera's observations (u = x',
    // v = −y'), rounded up.
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (const auto& o : block.observations) {
      if (o.image != static_cast<int>(id - 1)) continue;
      umin = std::min(umin, o.xp[0]), umax = std::max(umax, o.xp[0]);
      vmin = std::min(vmin, -o.xp[1]), vmax = std::max(vmax, -o.xp[1]);
    }
    EXPECT_EQ(c.width, static_cast<long>(std::ceil(umax - umin)));
    EXPECT_EQ(c.height, static_cast<long>(std::ceil(vmax - vmin)));
  }
  EXPECT_EQ(m.images[1].id, 1u);  // BAL image ids 0 1 are COLMAP ids

  const adjust::Block b = ReadColmap(dir.File("model")).block;
  ExpectSameChains(block, b);
  ExpectSameObservationsAndPoints(block, b);
  EXPECT_EQ(b.cameras[0].freedom.free, block.cameras[0].freedom.free);  // c k1 k2
}

// The shipped frame block (c = 16666.7 px, centred 11000 × 7500 px format,
// UTM-sized coordinates, Brown with p1 p2): COLMAP's formula on the written
// model reproduces the chain, and the read-back block has the same chains up
// to the translation of the origin.
TEST(WriteColmap, FrameBlockProject) {
  const Project project = ReadProject(std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/frame-block/project.json");
  const adjust::Block& block = project.block;
  ScopedTempDir dir;
  WriteColmap(dir.path(), block);
  // 1e-7 px: COLMAP's x_cam = R X + t cancels terms of |X| ≈ 5.4e6 m, whose
  // rounding (a few ulp, ~4e-9 m) is ~5e-8 px at c/Z ≈ 11 px/m; uniat's
  // R(X − X0) subtracts first and does not lose it. (Observed up to ~1e-8.)
  ExpectWrittenMatchesColmap(dir.path(), block, 1e-7);
  const ParsedModel m = ParseWritten(dir.path());
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.cameras.begin()->second.model, "OPENCV");
  EXPECT_EQ(m.cameras.begin()->second.width, 11000);
  EXPECT_EQ(m.cameras.begin()->second.height, 7500);

  const adjust::Block b = ReadColmap(dir.path()).block;
  const Eigen::Vector4d e = block.cameras[0].extent;
  ASSERT_EQ(b.images.size(), block.images.size());
  for (size_t j = 0; j < b.images.size(); ++j) {
    const auto& p = block.images[j].chain.F().params;
    const auto& r = b.images[j].chain.F().params;
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(CloseRel(p[i], r[i], 5.4e6));
    EXPECT_TRUE(CloseRel(r[FK::kXpH], p[FK::kXpH] - e[0], 1e4));
    EXPECT_TRUE(CloseRel(r[FK::kYpH], p[FK::kYpH] - e[3], 1e4));
  }
  // Images and points keep their order (the observations come back grouped
  // by image). 1e-7 px as above: X0 → t = −R X0 → X0 rounds to a few ulp of
  // 5.4e6 m.
  ASSERT_EQ(b.points.size(), block.points.size());
  ASSERT_EQ(b.observations.size(), block.observations.size());
  for (const auto& o : block.observations) {
    Eigen::Vector2d a, r;
    ASSERT_TRUE(block.images[o.image].chain.Project(block.points[o.point].Xbar, &a));
    ASSERT_TRUE(b.images[o.image].chain.Project(b.points[o.point].Xbar, &r));
    EXPECT_NEAR(r[0], a[0] - e[0], 1e-7);
    EXPECT_NEAR(r[1], a[1] - e[3], 1e-7);
  }
}

// ---------------------------------------------------------------- refusals

// A simple non-frame taking model (the frame kernel under another name).
struct OtherKernel : models::FrameKernel {
  static constexpr const char* kName = "other";
};

TEST(WriteColmap, RefusesBlocksThatDoNotMap) {
  const adjust::Block good = MakeBlock({FourCameras()[0], FourCameras()[2]}, 4);
  const auto& registry = models::DefaultRegistry();
  struct Case {
    std::string what;
    std::function<void(adjust::Block*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"U", [&](adjust::Block* b) {
         auto& c = b->images[1].chain;
         c = models::ImageChain({{std::shared_ptr<const models::ObjectTransform>(registry.MakeTransform("identity")), {}}},
                                c.F(), c.G());
       }, "image 12: COLMAP has no object-system transform"},
      {"F", [&](adjust::Block* b) {
         auto& c = b->images[0].chain;
         c = models::ImageChain({}, {std::make_shared<models::GeneratedTakingModel<OtherKernel>>(), c.F().params}, c.G());
       }, "image 11: the taking model is not frame"},
      {"affine G", [&](adjust::Block* b) {
         auto& c = b->images[2].chain;
         c = models::ImageChain({}, c.F(), {{std::shared_ptr<const models::ImageCorrection>(registry.MakeCorrection("affine")), {0, 1, 0, 0, 0, 1}}});
       }, "image 13: the image corrections are not (at most) one brown"},
      {"two browns", [&](adjust::Block* b) {
         auto& c = b->images[2].chain;
         c = models::ImageChain({}, c.F(), {c.G()[0], c.G()[0]});
       }, "image 13: the image corrections are not (at most) one brown"},
      {"k3", [](adjust::Block* b) { b->images[0].chain.mutable_G_params(0)[4] = 1e-20; },
       "image 11: COLMAP's models have no k3"},
      {"distortion centre", [](adjust::Block* b) { b->images[0].chain.mutable_G_params(0)[0] += 1.0; },
       "image 11: the brown distortion centre is not the principal point"},
      {"unit", [](adjust::Block* b) { b->cameras[1].unit = "mm"; }, "image 13: camera 3 has unit mm; COLMAP needs px"},
      {"shared camera", [](adjust::Block* b) { b->images[1].chain.mutable_F_params()[FK::kC] *= 1.0 + 1e-9; },
       "image 12: its interior orientation or distortion differs from image 11 of the same camera 1"},
      {"shared distortion", [](adjust::Block* b) { b->images[3].chain.mutable_G_params(0)[2] *= 1.01; },
       "image 14: its interior orientation or distortion differs from image 13 of the same camera 3"},
      {"empty extent", [](adjust::Block* b) { b->cameras[0].extent = Eigen::Vector4d(0, 0, 100, 0); },
       "camera 1: its extent is empty"},
      {"bad observation", [](adjust::Block* b) { b->observations[5].point = 999; },
       "an observation refers to an image or point that does not exist"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    adjust::Block block = good;
    c.edit(&block);
    for (auto& image : block.images) image.chain.Refresh();
    ScopedTempDir dir;
    const std::string folder = dir.File("out");
    try {
      WriteColmap(folder, block);
      ADD_FAILURE() << "not refused";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(folder + ": " + c.message, 0), 0u) << e.what();
    }
    EXPECT_FALSE(fs::exists(folder)) << "a refused block wrote files";
  }
  // Names: wrong count, blanks, duplicates.
  ScopedTempDir dir;
  const std::vector<std::pair<std::vector<std::string>, std::string>> names = {
      {{"a", "b"}, "2 image name(s) for 4 image(s)"},
      {{"a", "b c", "d", "e"}, "image 12: the NAME 'b c' is empty or has blanks"},
      {{"a", "", "d", "e"}, "image 12: the NAME '' is empty or has blanks"},
      {{"a", "b", "a", "e"}, "image 13: duplicate NAME 'a'"},
  };
  for (const auto& [n, message] : names) {
    try {
      WriteColmap(dir.File("out"), good, n);
      ADD_FAILURE() << "not refused: " << message;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), dir.File("out") + ": " + message);
    }
  }
  EXPECT_TRUE(dir.Entries().empty());
}

// ---------------------------------------------------------------- bad inputs

enum class File { kCameras, kImages, kPoints };

struct BadCase {
  File file;
  std::string from, to;
  std::string marker;  // the reported line contains it (in the edited file); "" for line 0
  std::string message;
  int line_offset = 0;  // added to the marker's line
  File error_file = File::kCameras;
  bool error_in_other_file = false;
};

std::string FileName(File f) {
  return f == File::kCameras ? "cameras.txt" : f == File::kImages ? "images.txt" : "points3D.txt";
}

TEST(ReadColmap, BadInputsNameFileAndLine) {
  const ModelText base = Fixture();
  // Lines of the fixture referred to by messages.
  const int image1_points = LineContaining(base.images, "left.jpg") + 1;
  const int image5_points = LineContaining(base.images, "top.jpg") + 1;
  const int image2_points = LineContaining(base.images, "right.jpg") + 1;
  const int point15 = LineContaining(base.points, "\n15 ") + 1;
  const std::vector<BadCase> cases = {
      // cameras.txt
      {File::kCameras, "2 PINHOLE 800 600 700.0 700.0", "2 PINHOLE 800 600 700.0 700.1", "2 PINHOLE",
       "camera model PINHOLE: fx = 700 and fy = 700.10000000000002 differ (more than 1e-9 relative); a frame camera "
       "has one principal distance"},
      {File::kCameras, "1500.0 1500.0", "1500.0 1500.00001", "1 OPENCV", "camera model OPENCV: fx = 1500 and fy ="},
      {File::kCameras, "7 SIMPLE_RADIAL 640 480 500.0 320.0 240.0 0.05",
       "7 FULL_OPENCV 640 480 500 500 320 240 0 0 0 0 0 0 0 0", "7 FULL",
       "camera model FULL_OPENCV does not map onto frame + Brown (supported: SIMPLE_PINHOLE, PINHOLE, "
       "SIMPLE_RADIAL, RADIAL, OPENCV)"},
      {File::kCameras, "7 SIMPLE_RADIAL 640 480 500.0 320.0 240.0 0.05", "7 OPENCV_FISHEYE 640 480 500 500 320 240 0 0 0 0",
       "7 OPENCV_FISHEYE", "camera model OPENCV_FISHEYE does not map onto frame + Brown"},
      {File::kCameras, "7 SIMPLE_RADIAL", "7 Simple_Radial", "7 Simple", "camera model Simple_Radial does not map"},
      {File::kCameras, "240.0 0.05", "240.0", "7 SIMPLE", "camera model SIMPLE_RADIAL takes 4 parameters (f cx cy k), got 3"},
      {File::kCameras, "700.0 700.0 400.0 300.0", "700.0 700.0 400.0 300.0 1", "2 PINHOLE",
       "camera model PINHOLE takes 4 parameters (fx fy cx cy), got 5"},
      {File::kCameras, "7 SIMPLE_RADIAL 640 480 500.0 320.0 240.0 0.05", "7 SIMPLE_RADIAL 640", "7 SIMPLE",
       "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]', got 3 field(s)"},
      {File::kCameras, "7 SIMPLE_RADIAL", "2 SIMPLE_RADIAL", "2 SIMPLE", "duplicate camera id 2"},
      {File::kCameras, "1 OPENCV", "x1 OPENCV", "x1 OPENCV", "CAMERA_ID: 'x1' is not an id (an integer in [0, 4294967294])"},
      {File::kCameras, "1 OPENCV", "4294967295 OPENCV", "4294967295 OPENCV", "CAMERA_ID: '4294967295' is not an id"},
      {File::kCameras, "960.5", "nan", "1 OPENCV", "cx: 'nan' is not finite"},
      {File::kCameras, "0.012", "inf", "1 OPENCV", "k2: 'inf' is not finite"},
      {File::kCameras, "-0.081", "-0.08x", "1 OPENCV", "k1: '-0.08x' is not a number"},
      {File::kCameras, "1 OPENCV 1920", "1 OPENCV 0", "1 OPENCV", "WIDTH: '0' is not a positive integer"},
      {File::kCameras, "1920 1080", "1920 -1080", "1 OPENCV", "HEIGHT: '-1080' is not a positive integer"},
      {File::kCameras, "1920 1080", "1920 1080.5", "1 OPENCV", "HEIGHT: '1080.5' is not a positive integer"},
      {File::kCameras, "500.0 320.0", "-500.0 320.0", "7 SIMPLE", "the focal length must be > 0"},
      {File::kCameras, "1500.0 1500.0", "1e-300 1e-300", "1 OPENCV",
       "camera 1: its distortion divided by f (k1/f², k2/f⁴, p/f) is not finite (f = 1e-300)"},
      // images.txt
      {File::kImages, " 1 left.jpg", " 1", "8.602325267042627 1",
       "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', got 9 field(s)"},
      {File::kImages, "left.jpg", "left image.jpg", "left image",
       "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', got 11 field(s) (an image NAME cannot contain blanks)"},
      {File::kImages, "\n5 0.92", "\n2 0.92", "top.jpg", "duplicate image id 2"},
      {File::kImages, "top.jpg", "left.jpg", " 2 left.jpg",
       "duplicate image name 'left.jpg' (also on line " + std::to_string(image1_points - 1) + ")"},
      {File::kImages, " 2 top.jpg", " 3 top.jpg", "top.jpg", "image 5 refers to camera 3, which cameras.txt does not have"},
      {File::kImages, " 2 top.jpg", " -2 top.jpg", "top.jpg", "CAMERA_ID: '-2' is not an id"},
      {File::kImages, "1 0.7969151028818746", "1 nan", "left.jpg", "QW: 'nan' is not finite"},
      {File::kImages, "8.602325267042627", "-inf", "left.jpg", "TZ: '-inf' is not finite"},
      {File::kImages, "-0.0 0.0 -0.346946247734936 0.937885014904625", "0 0 0 0", "far.jpg",
       "image 9: the quaternion QW QX QY QZ must have a non-zero, finite norm"},
      {File::kImages, "1028.281 289.357 10 ", "1028.281 289.357 ", "13.500 34.250",
       "POINTS2D of image 1: expected (X Y POINT3D_ID) triples, got 17 field(s)"},
      {File::kImages, "1196.587", "nan", "13.500 34.250", "POINTS2D entry 2 of image 1: X: 'nan' is not finite"},
      {File::kImages, "650.093", "6.5e", "13.500 34.250", "POINTS2D entry 2 of image 1: Y: '6.5e' is not a number"},
      {File::kImages, "772.392 12", "772.392 -2", "13.500 34.250",
       "POINTS2D entry 3 of image 1: POINT3D_ID (or -1): '-2' is not an id"},
      {File::kImages, "772.392 12", "772.392 99", "13.500 34.250",
       "image 1 POINT2D_IDX 3 refers to 3-D point 99, which points3D.txt does not have"},
      {File::kImages, "far.jpg\n334.591 379.617 11 13.500 34.250 -1 282.232 248.054 12 453.558 252.559 13\n",
       "far.jpg\n", "far.jpg", "image 9: the POINTS2D line is missing (end of file)"},
      {File::kImages, "left.jpg\n", "left.jpg\n# a comment\n", "# a comment",
       "expected the POINTS2D line of image 1 (line " + std::to_string(image1_points - 1) + "), got a comment"},
      // points3D.txt
      {File::kPoints, "1 2 3 0.00035 2 5 5 3", "1 2 3", "\n15 ",
       "expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]' with (IMAGE_ID POINT2D_IDX) pairs, got 7 field(s)", 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 5 5", "\n15 ", "got 11 field(s)", 1},
      {File::kPoints, "\n15 -1.7", "\n14 -1.7", "\n14 -1.7", "duplicate point id 14", 1},
      {File::kPoints, "\n15 -1.7", "\nP15 -1.7", "\nP15", "POINT3D_ID: 'P15' is not an id", 1},
      {File::kPoints, "12 1.5 0.7 0.2", "12 1.5 nan 0.2", "12 1.5", "Y: 'nan' is not finite"},
      {File::kPoints, "128 128 128", "128 300 128", "128 300", "G: '300' is not a colour value (0 to 255)"},
      {File::kPoints, "1 2 3 0.00035", "1 2 3 nan", "\n15 ", "ERROR: 'nan' is not finite", 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 5 5 x", "\n15 ", "track element 1: POINT2D_IDX: 'x' is not an id", 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 5 6 3", "\n15 ", "track of point 15: image 6 is not in images.txt", 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 5 5 30", "\n15 ",
       "track of point 15: image 5 has no POINT2D_IDX 30 (its POINTS2D, images.txt:" + std::to_string(image5_points) +
           ", has 5 entries)", 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 4 5 3", "\n15 ",
       "track of point 15: image 2 POINT2D_IDX 4 belongs to 3-D point 14 in images.txt:" +
           std::to_string(image2_points), 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 3 5 3", "\n15 ",
       "track of point 15: image 2 POINT2D_IDX 3 belongs to no 3-D point (-1) in images.txt:" +
           std::to_string(image2_points), 1},
      {File::kPoints, "0.00035 2 5 5 3", "0.00035 2 5 5 3 2 5", "\n15 ", "track of point 15 lists image 2 POINT2D_IDX 5 twice", 1},
  };
  ScopedTempDir dir;
  int n = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(FileName(c.file) + ": '" + c.to + "'");
    ModelText m = base;
    std::string* text = c.file == File::kCameras ? &m.cameras : c.file == File::kImages ? &m.images : &m.points;
    *text = Edit(*text, c.from, c.to);
    const std::string folder = dir.File("bad" + std::to_string(n++));
    WriteModel(folder, m);
    const int line = LineContaining(*text, c.marker) + c.line_offset;
    ASSERT_GT(line, 0) << "no marker '" << c.marker << "'";
    EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(folder); }, folder + "/" + FileName(c.file), line, c.message));
  }

  // A POINTS2D entry that its point's track does not list: reported at the
  // entry's line in images.txt.
  {
    ModelText m = base;
    m.points = Edit(m.points, "0.00035 2 5 5 3", "0.00035 2 5");
    WriteModel(dir.File("untracked"), m);
    EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(dir.File("untracked")); }, dir.File("untracked/images.txt"), image5_points,
                            "image 5 POINT2D_IDX 3 refers to 3-D point 15, whose track (points3D.txt:" +
                                std::to_string(point15) + ") does not list it"));
  }
  // Missing files (line 0), with a hint when the binary model is there.
  for (const std::string file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    const std::string folder = dir.File("missing_" + file);
    WriteModel(folder, base);
    fs::remove(folder + "/" + file);
    EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(folder); }, folder + "/" + file, 0, "cannot open the file"));
  }
  {
    const std::string folder = dir.File("binary");
    fs::create_directories(folder);
    WriteTextFile(folder + "/cameras.bin", "x");
    EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(folder); }, folder + "/cameras.txt", 0,
                            "cannot open the file (the folder holds the binary model; convert it with `colmap "
                            "model_converter --output_type TXT`)"));
  }
  EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(dir.File("no_such_folder")); }, dir.File("no_such_folder/cameras.txt"), 0,
                          "cannot open the file"));
}

// Issue 11: an image without observations was kept (redundancy −7, σ NaN)
// where the project reader refuses it. Refused at the image's line, with
// the project reader's words; keypoints without a 3-D point (-1) do not
// count.
TEST(ReadColmap, AnImageWithoutObservationsIsRefusedAtItsLine) {
  const std::string far_points =
      "334.591 379.617 11 13.500 34.250 -1 282.232 248.054 12 453.558 252.559 13";
  for (const std::string& points2d : {std::string(""), std::string("10.5 20.5 -1 30.5 40.5 -1")}) {
    SCOPED_TRACE("POINTS2D '" + points2d + "'");
    ModelText m = Fixture();
    m.images = Edit(m.images, far_points, points2d);
    // Image 9's observations leave the tracks too.
    m.points = Edit(m.points, "0.00035 1 2 2 0 9 0", "0.00035 1 2 2 0");
    m.points = Edit(m.points, "0.00035 1 3 2 2 9 2", "0.00035 1 3 2 2");
    m.points = Edit(m.points, "0.00035 1 4 5 1 9 3", "0.00035 1 4 5 1");
    ScopedTempDir dir;
    WriteModel(dir.File("m"), m);
    const int line = LineContaining(m.images, "far.jpg");
    EXPECT_TRUE(ReadErrorAt([&] { ReadColmap(dir.File("m")); }, dir.File("m") + "/images.txt", line,
                            "image '9' has no observations (its POINTS2D line, " +
                                std::to_string(line + 1) + ", has no entry with a 3-D point)"));
  }
}

// Accepted variations: fx = fy within 1e-9 (f their mean), a trailing slash,
// CRLF line ends, comments between images, a rigs.txt (warned about).
TEST(ReadColmap, AcceptedVariations) {
  ModelText m = Fixture();
  m.cameras = Edit(m.cameras, "2 PINHOLE 800 600 700.0 700.0", "2 PINHOLE 800 600 700.0 700.0000001");
  m.images = Edit(m.images, "\n2 0.75", "\n# between images\n\n2 0.75");
  std::string crlf;
  for (char ch : m.points) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  m.points = crlf;
  ScopedTempDir dir;
  WriteModel(dir.File("m"), m);
  WriteTextFile(dir.File("m/rigs.txt"), "# rigs\n");
  const Project project = ReadColmap(dir.File("m/"));
  EXPECT_EQ(project.block.images.size(), 4u);
  EXPECT_EQ(project.block.observations.size(), 17u);
  EXPECT_DOUBLE_EQ(project.block.images[2].chain.F().params[FK::kC], 700.00000005);
  EXPECT_EQ(project.block.observations[5].line, LineContaining(m.images, "right.jpg") + 1);
  bool warned = false;
  for (const auto& w : project.warnings) warned = warned || w.find("rigs.txt: not read") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace uniat::io
