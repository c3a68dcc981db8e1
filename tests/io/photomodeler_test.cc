// The PhotoModeler export reader (photomodeler.h): the layout DBAT's loadpm
// reads, the conversions to a uniat block, file:line errors, and — on the
// public DBAT projects in ../shared/data/dbat, skipped where absent — the
// published adjustments: DBAT's camcal with its camera model 3 (backward
// Brown + aspect) and −1 (forward), and the Prague camera with fixed
// control and interior orientation (with PhotoModeler's overall RMS).

#include "io/photomodeler.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "io/read_error.h"
#include "io_test_util.h"
#include "models/rotation.h"

namespace uniat::io {
namespace {

using testing::LineContaining;
using testing::ReadErrorAt;
using testing::ScopedTempDir;
using testing::WriteTextFile;

// Two photos, one control point (σ < 0: PhotoModeler's fixed), three
// object points, five marks; CRLF line ends as PhotoModeler writes them.
const char* const kExport =
    "Test project\r\n"
    " 0.000500 20 2000 1000\r\n"
    " 1.0 0.1 10.0 100.0 100.0 100.0 20.0 20.0 20.0\r\n"
    " 8.0 4.1 2.4 8.2 4.0 0.005 -0.0001 0.0 -0.00006 -0.00004\r\n"
    " 0.0 0.007 0.005 0.5 0.5 0.001 0.0001 0.0 0.001 0.001\r\n"
    "   0 images/a.jpg\r\n"
    "   0    0.5    1.8    1.5 -179.0   -1.5  -39.0\r\n"
    "   0   0.0002   0.0002   0.0002   0.0029   0.0080   0.0090\r\n"
    "\r\n"
    "   0   8.0 4.1 2.4 8.2 4.0 0.005 -0.0001 0.0 -0.00006 -0.00004\r\n"
    "   0   0.0 0.007 0.005 0.5 0.5 0.001 0.0001 0.0 0.001 0.001\r\n"
    "   1 images/b.jpg\r\n"
    "   1    0.4    2.0    1.6  -90.0   -1.8  -39.7\r\n"
    "   1   0.0002   0.0002   0.0002   0.0030   0.0093   0.0086\r\n"
    "   1   0.00001 0.00002 0.00003\r\n"
    "   1   8.0 4.1 2.4 8.2 4.0 0.005 -0.0001 0.0 -0.00006 -0.00004\r\n"
    "   1   0.0 0.007 0.005 0.5 0.5 0.001 0.0001 0.0 0.001 0.001\r\n"
    "\r\n"
    "    1001   0.0   1.0   0.0  -1.5  -1.5  -1.5\r\n"
    "\r\n"
    "       2   0.28   1.14  -0.001  0.00004 0.00004 0.00007\r\n"
    "       3   0.42   1.14  -0.0002 0.00004 0.00004 0.00007\r\n"
    "    1001   0.0    1.0    0.0    0.0     0.0     0.0\r\n"
    "\r\n"
    "   0        2 1429.1871 456.4278  0.10000  0.10000\r\n"
    "   0        3 1217.8557 456.1798  0.10000  0.20000\r\n"
    "   0     1001 1813.4284 266.2367  0.10000  0.10000\r\n"
    "   1        2  823.1854 457.4089  0.10000  0.10000\r\n"
    "   1        9  825.0757 262.5869  0.10000  0.10000\r\n"
    "\r\n"
    "   1    1        2\r\n";

class PhotoModelerExport : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    WriteTextFile(dir_.File("export.txt"), text);
    return dir_.File("export.txt");
  }
  ScopedTempDir dir_;
};

TEST_F(PhotoModelerExport, CameraImagesPointsAndMarks) {
  const Project p = ReadPhotoModeler(Write(kExport));
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.cameras.size(), 1u);
  EXPECT_EQ(b.cameras[0].unit, "mm");
  const double s = 4.0 / 1000.0;  // mm per px: the format height / image height
  EXPECT_EQ(b.cameras[0].extent, Eigen::Vector4d(0.0, -1000 * s, 2000 * s, 0.0));
  ASSERT_EQ(b.images.size(), 2u);
  EXPECT_EQ(b.images[0].id, "a.jpg");
  const models::ImageChain& chain = b.images[1].chain;
  const std::vector<double>& F = chain.F().params;
  EXPECT_EQ(F[0], 0.4);
  EXPECT_EQ(F[2], 1.6);
  double omega, phi, kappa;
  models::OmegaPhiKappaFromQuaternion(&F[3], &omega, &phi, &kappa);
  // Exported as kappa phi omega.
  EXPECT_NEAR(omega * 180 / M_PI, -39.7, 1e-12);
  EXPECT_NEAR(phi * 180 / M_PI, -1.8, 1e-12);
  EXPECT_NEAR(kappa * 180 / M_PI, -90.0, 1e-12);
  EXPECT_EQ(F[7], 8.0);
  EXPECT_EQ(F[8], 4.1);
  EXPECT_EQ(F[9], -2.4);  // y up: the principal point below the top edge
  ASSERT_EQ(chain.G().size(), 1u);
  const auto& G = chain.G()[0];
  EXPECT_EQ(G.model->name(), "brown-backward");
  auto g = [&](const char* name) { return G.params[G.model->ParamIndex(name)]; };
  EXPECT_EQ(g("xp_H"), 4.1);
  EXPECT_EQ(g("yp_H"), -2.4);
  EXPECT_EQ(g("k1"), 0.005);  // PhotoModeler's backward model, sign for sign
  EXPECT_EQ(g("p2"), -0.00004);
  EXPECT_NEAR(g("aspect"), (8.2 / 2000) / s - 1.0, 1e-15);
  // Points: the object points, the control from the export's block with its
  // σ < 0 taken as fixed (and said so).
  ASSERT_EQ(b.points.size(), 3u);
  EXPECT_EQ(b.points[2].id, "1001");
  EXPECT_EQ(b.points[2].kind, adjust::PointKind::kControl);
  EXPECT_EQ(b.points[2].sigma, Eigen::Vector3d::Zero());
  bool warned_fixed = false, warned_mark = false;
  for (const std::string& w : p.warnings) {
    warned_fixed |= w.find("σ < 0 in the export: taken as fixed") != std::string::npos;
    warned_mark |= w.find("1 marked point(s) of no object point") != std::string::npos;
  }
  EXPECT_TRUE(warned_fixed);
  EXPECT_TRUE(warned_mark);
  // Marks: px (y down) to mm (y up); σ px to mm.
  ASSERT_EQ(b.observations.size(), 4u);
  const adjust::Observation& o = b.observations[1];
  EXPECT_EQ(o.image, 0);
  EXPECT_EQ(b.points[o.point].id, "3");
  EXPECT_NEAR(o.xp[0], 1217.8557 * s, 1e-15);
  EXPECT_NEAR(o.xp[1], -456.1798 * s, 1e-15);
  EXPECT_NEAR(o.sigma[1], 0.2 * s, 1e-18);
  EXPECT_EQ(o.line, LineContaining(kExport, "   0        3 1217"));
}

TEST_F(PhotoModelerExport, InteriorFreedomAndPriors) {
  const std::string path = Write(kExport);
  PhotoModelerOptions o;
  // export: σ > 0 free (xp yp K1 K2 P1 P2), c (σ 0) and K3 (σ 0) fixed;
  // the principal point's σ are priors.
  const Project p = ReadPhotoModeler(path, o);
  EXPECT_EQ(p.block.cameras[0].freedom.free,
            (std::vector<std::string>{"xp_H", "yp_H", "k1", "k2", "p1", "p2"}));
  ASSERT_EQ(p.block.param_priors.size(), 2u);
  EXPECT_EQ(p.block.param_priors[1].param, "yp_H");
  EXPECT_EQ(p.block.param_priors[1].value, -2.4);
  EXPECT_EQ(p.block.param_priors[1].sigma, 0.005);
  o.interior = PhotoModelerOptions::Interior::kAll;
  EXPECT_EQ(ReadPhotoModeler(path, o).block.cameras[0].freedom.free,
            (std::vector<std::string>{"c", "xp_H", "yp_H", "k1", "k2", "k3", "p1", "p2", "aspect"}));
  EXPECT_TRUE(ReadPhotoModeler(path, o).block.param_priors.empty());
  o.interior = PhotoModelerOptions::Interior::kFixed;
  EXPECT_TRUE(ReadPhotoModeler(path, o).block.cameras[0].freedom.free.empty());
  // The forward model starts from the first-order inverse, −K, and has no aspect.
  o.lens_model = "brown";
  const Project forward = ReadPhotoModeler(path, o);
  const auto& G = forward.block.images[0].chain.G()[0];
  EXPECT_EQ(G.params[G.model->ParamIndex("k1")], -0.005);
}

TEST_F(PhotoModelerExport, ControlFileFixedAndWeighted) {
  const std::string path = Write(kExport);
  WriteTextFile(dir_.File("control.txt"),
                "# Id, name, X, Y, Z[, sigma]\n"
                "1001, CP1, 0.00, 1.00, 0.00\n"
                "3, CP3, 0.42, 1.14, 0.0, 0.001\n"
                "7, CP7, 1, 0, 0, 0.001, 0.002, 0.003\n");
  PhotoModelerOptions o;
  o.control_file = dir_.File("control.txt");
  const Project p = ReadPhotoModeler(path, o);
  const adjust::Block& b = p.block;
  ASSERT_EQ(b.points.size(), 4u);
  EXPECT_EQ(b.points[2].sigma, Eigen::Vector3d::Zero());  // no σ: fixed
  EXPECT_EQ(b.points[1].kind, adjust::PointKind::kControl);
  EXPECT_EQ(b.points[1].sigma, Eigen::Vector3d::Constant(0.001));
  EXPECT_EQ(b.points[3].id, "7");
  EXPECT_EQ(b.points[3].Xbar, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(b.points[3].sigma, Eigen::Vector3d(0.001, 0.002, 0.003));
  EXPECT_EQ(p.input_files.back(), o.control_file);
  WriteTextFile(dir_.File("control.txt"), "1001, CP1, 0.00, 1.00\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadPhotoModeler(path, o); }, o.control_file, 1,
                          "expected 'id, name, X, Y, Z[, sigma | sigmaX, sigmaY, sigmaZ]'"));
  WriteTextFile(dir_.File("control.txt"), "\n1001, CP1, 0.00, 1.00, 0, -1\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadPhotoModeler(path, o); }, o.control_file, 2,
                          "a σ must be >= 0"));
}

// `kExport` with the line containing `marker` replaced by `to`; or cut
// from that line on if `to` is null.
std::string Edit(const std::string& marker, const char* to) {
  std::string text = kExport;
  const size_t at = text.find(marker);
  EXPECT_NE(at, std::string::npos) << marker;
  const size_t end = text.find("\r\n", at);
  if (to == nullptr) return text.substr(0, at);
  return text.substr(0, at) + to + text.substr(end);
}

TEST_F(PhotoModelerExport, BadFilesNameTheLine) {
  auto fails_at = [&](const std::string& text, int line, const std::string& part) {
    const std::string path = Write(text);
    return ReadErrorAt([&] { ReadPhotoModeler(path); }, path, line, part);
  };
  // A missing block: the file ends before the marked points.
  EXPECT_TRUE(fails_at(Edit("   0        2 1429", nullptr),
                       LineContaining(kExport, "   0        2 1429") - 1,
                       "the file ends before the marked point 'photo id x y sx sy' block"));
  EXPECT_TRUE(fails_at(Edit(" 0.000500 20 2000 1000", " 0.000500 20"), 2,
                       "expected the image size 'width height'"));
  EXPECT_TRUE(fails_at(Edit("   1    0.4    2.0", "   1    0.4    2.0    1.6  -90.0   x  -39.7"),
                       LineContaining(kExport, "   1    0.4    2.0"), "'x' is not a finite number"));
  EXPECT_TRUE(fails_at(Edit("   1 images/b.jpg", "   3 images/b.jpg"),
                       LineContaining(kExport, "   1 images/b.jpg"),
                       "photo 3 where photo 1 was expected"));
  EXPECT_TRUE(fails_at(Edit("   1        2  823", "   5        2  823.1 457.4 0.1 0.1"),
                       LineContaining(kExport, "   1        2  823"), "marked point in unknown photo 5"));
  EXPECT_TRUE(fails_at(Edit("   1        2  823", "   0        2  823.1 457.4 0.1 0.1"),
                       LineContaining(kExport, "   1        2  823"),
                       "point 2 marked twice in photo 0"));
  EXPECT_TRUE(fails_at(Edit("       3   0.42", "       3   0.42   1.14"),
                       LineContaining(kExport, "       3   0.42"),
                       "expected object point 'id X Y Z sX sY sZ' (7 numbers), found 3"));
}

// ---------------------------------------------------------------------------
// The published projects (../shared/data/dbat; DBAT's own result files).

std::string Dbat(const std::string& relative) {
  return std::string(UNIAT_SHARED_DATA_DIR) + "/dbat/" + relative;
}

#define SKIP_IF_ABSENT(path)                                                            \
  if (!std::filesystem::exists(path)) {                                                 \
    GTEST_SKIP() << "shared data absent: " << (path) << " (../shared/data/dbat)";       \
  }

adjust::AdjustResult AdjustExport(const std::string& path, const PhotoModelerOptions& o,
                                  adjust::Block* block) {
  Project p = ReadPhotoModeler(path, o);
  adjust::AdjustOptions options = p.adjust_options;
  options.progress = false;
  adjust::AdjustResult r;
  std::string error;
  EXPECT_TRUE(adjust::Adjust(options, &p.block, &r, &error)) << error;
  *block = p.block;
  return r;
}

double CameraParam(const adjust::AdjustResult& r, const std::string& name) {
  for (const auto& e : r.camera_params) {
    if (e.name == name) return e.value;
  }
  ADD_FAILURE() << "no camera parameter " << name;
  return NAN;
}

// DBAT's printed value `printed` with `digits` significant digits: ours
// within `units` of its last digit.
::testing::AssertionResult Printed(double ours, double printed, int digits, double units = 0.5) {
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(printed))) - (digits - 1));
  if (std::abs(ours - printed) <= units * unit) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << ours << " vs DBAT's " << printed << " (" << digits
                                       << " digits): " << std::abs(ours - printed) / unit
                                       << " units of the last digit";
}

// camcal-dbatreport-model3.txt: 9 IO (cc px py as K1 K2 K3 P1 P2), fixed
// control (ref/camcal-fixed.txt), redundancy 3725, σ0 1.6148 (0.16148 px:
// the marks' σ is 0.1 px). Our k1..p2 are DBAT's printed values as they are;
// yp_H = −py (y up). DBAT stops at a relative tolerance of 1e-6: K2, P1,
// P2 and the aspect differ by 1–2 units of its 6th digit (< 1e-4 σ).
TEST(PhotoModelerDbat, CamcalModel3BackwardBrownWithAspect) {
  const std::string path = Dbat("dbat/pmexports/camcal-pmexport.txt");
  SKIP_IF_ABSENT(path);
  PhotoModelerOptions o;
  o.control_file = Dbat("dbat/ref/camcal-fixed.txt");
  o.interior = PhotoModelerOptions::Interior::kAll;
  adjust::Block b;
  const adjust::AdjustResult r = AdjustExport(path, o, &b);
  EXPECT_EQ(r.redundancy, 3725);
  EXPECT_TRUE(Printed(r.sigma0, 1.6148, 5));
  EXPECT_TRUE(Printed(r.sigma0 * 0.1, 0.16148, 5));
  EXPECT_TRUE(Printed(CameraParam(r, "c"), 7.457, 4));
  EXPECT_TRUE(Printed(CameraParam(r, "xp_H"), 3.61546, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "yp_H"), 2.61329, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "k1"), 0.00458861, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "k2"), -4.51351e-05, 6, 2.0));
  EXPECT_TRUE(Printed(CameraParam(r, "k3"), -2.05253e-06, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "p1"), -6.12803e-05, 6, 2.0));
  EXPECT_TRUE(Printed(CameraParam(r, "p2"), -4.41172e-05, 6, 2.0));
  EXPECT_TRUE(Printed(CameraParam(r, "aspect"), 0.000389598, 6, 2.0));
}

// camcal-dbatreport-model2.txt: backward Brown without the aspect (DBAT
// takes the y pixel size for both axes and fixes the aspect at 0), 8 IO,
// σ0 1.68901 (0.168901 px), redundancy 3726; P1 within 1 unit.
TEST(PhotoModelerDbat, CamcalModel2BackwardBrown) {
  const std::string path = Dbat("dbat/pmexports/camcal-pmexport.txt");
  SKIP_IF_ABSENT(path);
  PhotoModelerOptions o;
  o.control_file = Dbat("dbat/ref/camcal-fixed.txt");
  o.interior = PhotoModelerOptions::Interior::kAll;
  Project p = ReadPhotoModeler(path, o);
  auto& free = p.block.cameras[0].freedom.free;
  free.erase(std::find(free.begin(), free.end(), "aspect"));
  for (adjust::Image& image : p.block.images) {
    const int a = image.chain.G()[0].model->ParamIndex("aspect");
    image.chain.mutable_G_params(0)[a] = 0.0;
  }
  adjust::AdjustOptions options = p.adjust_options;
  options.progress = false;
  adjust::AdjustResult r;
  std::string error;
  ASSERT_TRUE(adjust::Adjust(options, &p.block, &r, &error)) << error;
  EXPECT_EQ(r.redundancy, 3726);
  EXPECT_TRUE(Printed(r.sigma0 * 0.1, 0.168901, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "c"), 7.4574, 5));
  EXPECT_TRUE(Printed(CameraParam(r, "xp_H"), 3.61589, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "yp_H"), 2.60842, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "k1"), 0.00457215, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "k2"), -4.26222e-05, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "k3"), -2.16112e-06, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "p1"), -6.56706e-05, 6, 1.0));
  EXPECT_TRUE(Printed(CameraParam(r, "p2"), -2.96421e-05, 6));
}

// camcal-dbatreport-model-1.txt: the forward (computer-vision) model, 8 IO,
// σ0 1.62168 (0.162168 px). DBAT prints the forward coefficients with the
// opposite sign of ours (x'_k = x' + Δ(x')).
TEST(PhotoModelerDbat, CamcalModelMinus1ForwardBrown) {
  const std::string path = Dbat("dbat/pmexports/camcal-pmexport.txt");
  SKIP_IF_ABSENT(path);
  PhotoModelerOptions o;
  o.control_file = Dbat("dbat/ref/camcal-fixed.txt");
  o.interior = PhotoModelerOptions::Interior::kAll;
  o.lens_model = "brown";
  adjust::Block b;
  const adjust::AdjustResult r = AdjustExport(path, o, &b);
  EXPECT_EQ(r.redundancy, 3726);
  EXPECT_TRUE(Printed(r.sigma0 * 0.1, 0.162168, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "c"), 7.45748, 6));
  EXPECT_TRUE(Printed(CameraParam(r, "xp_H"), 3.61634, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "yp_H"), 2.60757, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "k1"), 0.00453336, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "k2"), -9.80889e-05, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "k3"), 1.82929e-07, 6));
  EXPECT_TRUE(Printed(-CameraParam(r, "p1"), -5.69267e-05, 6, 2.0));
  EXPECT_TRUE(Printed(-CameraParam(r, "p2"), -2.75179e-05, 6));
}

// prague2016/cam, fixed control (ref/ctrlpts-fixed.txt) and fixed IO:
// DBAT σ0 1.78095 (0.178095 px), redundancy 3734; PhotoModeler's report
// (fixed-with-orient-pmreport.txt): overall RMS 0.229 px, the RMS length
// of the residual vectors of the backward model in observed coordinates.
TEST(PhotoModelerDbat, PragueFixedControlAndInterior) {
  const std::string path = Dbat("prague2016/cam/pmexports/fixed-with-orient-pmexport.txt");
  SKIP_IF_ABSENT(path);
  PhotoModelerOptions o;
  o.control_file = Dbat("prague2016/cam/ref/ctrlpts-fixed.txt");
  o.interior = PhotoModelerOptions::Interior::kFixed;
  adjust::Block b;
  const adjust::AdjustResult r = AdjustExport(path, o, &b);
  EXPECT_EQ(r.redundancy, 3734);
  EXPECT_TRUE(Printed(r.sigma0, 1.78095, 6));
  EXPECT_TRUE(r.residual_space_corrected);
  const double pixel_mm = 5.43990 / 1704;
  EXPECT_TRUE(Printed(r.rms_observed_vector / pixel_mm, 0.229, 3));
}

}  // namespace
}  // namespace uniat::io
