// RPC file readers (rpc_file.h): every real file in ../shared/data/rpc
// (skipped where absent) parses and is consistent with its own offsets and
// scales; GDAL's asserted ground <-> pixel pairs confirm the pixel
// convention; the synthetic files in tests/data/rpc (the rpc00b.json sets
// written in each layout) reproduce the reference vectors; malformed files
// name the file and line.

#include "io/rpc_file.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "io/read_error.h"
#include "models/taking/rpc_model.h"
#include "test_util.h"

namespace uniat::io {
namespace {

using models::RpcModel;
using testing::Json;
using testing::JsonVector;
using testing::VectorNear;

std::string SharedRpc(const std::string& name) {
#ifdef UNIAT_SHARED_DATA_DIR
  return std::string(UNIAT_SHARED_DATA_DIR) + "/rpc/" + name;
#else
  return "";
#endif
}

std::string LocalRpc(const std::string& name) { return testing::DataPath("rpc/" + name); }

#define SKIP_IF_ABSENT(path)                                                  \
  if ((path).empty() || !std::filesystem::exists(path)) {                     \
    GTEST_SKIP() << "shared data absent: " << (path) << " (../shared/data/rpc)"; \
  }

Eigen::Vector2d Project(const RpcFile& rpc, double lat, double lon, double h) {
  const RpcModel model;
  const std::vector<double> p = RpcModelParams(rpc);
  Eigen::Vector2d xp(NAN, NAN);
  EXPECT_TRUE(model.Project(p.data(), Eigen::Vector3d(lat, lon, h), &xp));
  return xp;
}

// The message of the ReadError that reading `path` throws ("" if none).
std::string ReadErrorOf(const std::string& path) {
  try {
    ReadRpcFile(path);
  } catch (const ReadError& e) {
    return e.what();
  }
  return "";
}

std::string ParseErrorOf(const std::string& text) {
  try {
    ParseRpcText(text, "mem.txt");
  } catch (const ReadError& e) {
    return e.what();
  }
  return "";
}

struct SharedFile {
  const char* name;
  RpcFormat format;
  int rows, cols;  // 0: the file does not say
};

const SharedFile kSharedFiles[] = {
    {"rpc_IKONOS.txt", RpcFormat::kKeyValueText, 0, 0},
    {"rpc_PLANET_L1A.txt", RpcFormat::kKeyValueText, 0, 0},
    {"rpc_PLANET_L1B.txt", RpcFormat::kKeyValueText, 0, 0},
    {"20191015_073816_ssc1d3_0011_basic_l1a_panchromatic_dn_RPC.TXT", RpcFormat::kKeyValueText,
     0, 0},
    {"voxelglobe_RPC.TXT", RpcFormat::kKeyValueText, 0, 0},
    {"rpc_WV2.xml", RpcFormat::kDigitalGlobeXml, 20289, 28244},
    {"rpc_WV3.xml", RpcFormat::kDigitalGlobeXml, 23969, 35180},
    {"rpc_PLEIADES.xml", RpcFormat::kDimapXml, 36176, 40000},
    {"rpc_SPOT6.xml", RpcFormat::kDimapXml, 24777, 21953},
    {"gdal/rpc_test11_inline.txt", RpcFormat::kKeyValueText, 0, 0},
    {"gdal/rpc_test15_inline_antimeridian.txt", RpcFormat::kKeyValueText, 0, 0},
};

TEST(RpcFileShared, EveryFileParsesAndIsConsistentWithItsOffsetsAndScales) {
  for (const SharedFile& f : kSharedFiles) {
    const std::string path = SharedRpc(f.name);
    SKIP_IF_ABSENT(path);
    SCOPED_TRACE(f.name);
    const RpcFile rpc = ReadRpcFile(path);
    EXPECT_EQ(rpc.source, path);
    EXPECT_EQ(rpc.format, f.format) << RpcFormatName(rpc.format);
    EXPECT_EQ(rpc.image_rows, f.rows);
    EXPECT_EQ(rpc.image_cols, f.cols);
    const std::vector<double> p = RpcModelParams(rpc);
    ASSERT_EQ(p.size(), 96u);
    std::string error;
    EXPECT_TRUE(RpcModel().CheckParams(p.data(), &error)) << error;

    // The offset point (P = L = H = 0, T = (1, 0, ..., 0)) projects exactly
    // onto OFF + SCALE·NUM_1/DEN_1: the offsets themselves where the constant
    // numerator term is 0 (most files; Planet's is 4.2, its offset point is
    // 4.2 LINE_SCALE below LINE_OFF).
    const Eigen::Vector2d centre = Project(rpc, rpc.lat_off, rpc.long_off, rpc.height_off);
    EXPECT_EQ(centre[0], rpc.line_num[0] / rpc.line_den[0] * rpc.line_scale + rpc.line_off);
    EXPECT_EQ(centre[1], rpc.samp_num[0] / rpc.samp_den[0] * rpc.samp_scale + rpc.samp_off);

    // The 8 corners of the validity box project (non-zero denominators) and
    // their image spans the central part of the image the offsets and scales
    // describe, [OFF − SCALE/2, OFF + SCALE/2] in line and sample. (The box
    // is the ground footprint's bounding box, so its corners may lie far
    // outside the image: up to ~750 SCALE for SkySat's 1° scales.)
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int corner = 0; corner < 8; ++corner) {
      const double P = (corner & 1) ? 1.0 : -1.0, L = (corner & 2) ? 1.0 : -1.0,
                   H = (corner & 4) ? 1.0 : -1.0;
      const Eigen::Vector3d x(rpc.lat_off + P * rpc.lat_scale, rpc.long_off + L * rpc.long_scale,
                              rpc.height_off + H * rpc.height_scale);
      EXPECT_TRUE(RpcModel::InValidityBox(p.data(), x, 1e-12));
      EXPECT_FALSE(RpcModel::InValidityBox(
          p.data(), x + Eigen::Vector3d(P * 0.01 * rpc.lat_scale, 0.0, 0.0)));
      const Eigen::Vector2d xp = Project(rpc, x[0], x[1], x[2]);
      ASSERT_TRUE(std::isfinite(xp[0]) && std::isfinite(xp[1]));
      const double n[2] = {(xp[0] - rpc.line_off) / rpc.line_scale,
                           (xp[1] - rpc.samp_off) / rpc.samp_scale};
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], n[k]);
        hi[k] = std::max(hi[k], n[k]);
      }
    }
    for (int k = 0; k < 2; ++k) {
      EXPECT_LE(lo[k], -0.5) << (k == 0 ? "line" : "sample");
      EXPECT_GE(hi[k], 0.5) << (k == 0 ? "line" : "sample");
    }
    // Where the file gives the image size, the offsets are its centre
    // (pixel centres 0 .. rows−1) and the scales its half size, within 5 %.
    if (f.rows > 0) {
      EXPECT_NEAR(rpc.line_off, 0.5 * (f.rows - 1), 0.05 * f.rows);
      EXPECT_NEAR(rpc.samp_off, 0.5 * (f.cols - 1), 0.05 * f.cols);
      EXPECT_NEAR(rpc.line_scale, 0.5 * f.rows, 0.05 * f.rows);
      EXPECT_NEAR(rpc.samp_scale, 0.5 * f.cols, 0.05 * f.cols);
    }
  }
}

TEST(RpcFileShared, KeyValueDetails) {
  const std::string path = SharedRpc("rpc_IKONOS.txt");
  SKIP_IF_ABSENT(path);
  // CRLF lines, "+005124.00 pixels" values with units.
  const RpcFile rpc = ReadRpcFile(path);
  EXPECT_EQ(rpc.line_off, 5124.0);
  EXPECT_EQ(rpc.lat_off, -34.903);
  EXPECT_EQ(rpc.height_scale, 82.0);
  EXPECT_EQ(rpc.line_num[1], 1.221942364020734E+00);
  EXPECT_EQ(rpc.samp_den[19], 1.929684859424581E-09);
  EXPECT_EQ(rpc.err_bias, 3.31);
  EXPECT_EQ(rpc.err_rand, 0.5);
  EXPECT_EQ(rpc.pixel_origin_line, 0.0);
}

TEST(RpcFileShared, DigitalGlobeXml) {
  const std::string path = SharedRpc("rpc_WV2.xml");
  SKIP_IF_ABSENT(path);
  const RpcFile rpc = ReadRpcFile(path);
  EXPECT_EQ(rpc.line_off, 10108.0);
  EXPECT_EQ(rpc.samp_off, 14104.0);
  EXPECT_EQ(rpc.lat_off, 45.6543);
  EXPECT_EQ(rpc.long_scale, 0.0636);
  EXPECT_EQ(rpc.line_num[0], 1.594159e-03);
  EXPECT_EQ(rpc.line_den[0], 1.0);
  EXPECT_EQ(rpc.samp_num[1], 9.908708000000001e-01);
  EXPECT_EQ(rpc.err_bias, 26.68);
}

// DIMAP's 1-based pixels: the centre of the first pixel is (1, 1) there,
// (0, 0) here, so LINE_OFF and SAMP_OFF drop by 1; the inverse (ground ->
// image) model is the one read.
TEST(RpcFileShared, DimapUsesTheInverseModelAndZeroBasedPixels) {
  const std::string path = SharedRpc("rpc_PLEIADES.xml");
  SKIP_IF_ABSENT(path);
  const RpcFile rpc = ReadRpcFile(path);
  EXPECT_EQ(rpc.pixel_origin_line, 1.0);
  EXPECT_EQ(rpc.pixel_origin_sample, 1.0);
  EXPECT_EQ(rpc.line_off, 18087.5);
  EXPECT_EQ(rpc.samp_off, 19999.5);
  EXPECT_EQ(rpc.line_scale, 18087.5);
  EXPECT_EQ(rpc.lat_off, -34.8627648855538);
  EXPECT_EQ(rpc.samp_num[0], -0.002348990492619796);  // Inverse_Model, not Direct_Model
  EXPECT_EQ(rpc.line_num[2], -1.027459999277219);
  EXPECT_EQ(rpc.line_den[19], -5.361223700726976e-10);
  // The image spans pixel centres 0 .. 36175 x 0 .. 39999: its centre is the
  // offset point's (constant terms ~1e-3 of the scale).
  const Eigen::Vector2d centre = Project(rpc, rpc.lat_off, rpc.long_off, rpc.height_off);
  EXPECT_NEAR(centre[0], 0.5 * (36176 - 1), 0.001 * 18087.5 + 1.0);
  EXPECT_NEAR(centre[1], 0.5 * (40000 - 1), 0.003 * 19999.5 + 1.0);
}

// GDAL's own test suite (gdal/EXPECTED.txt): GDAL pixel/line (pixel-corner
// frame, the first pixel's centre at 0.5) = RPC sample/line + 0.5. Its
// ground coordinates are GDAL's iterative inverse, converged to a fraction
// of a pixel (0.014 and 0.018 px off here; EXPECTED.txt: "within 0.05 px"),
// so 0.05 px: far below the 0.5 px a wrong convention would give.
TEST(RpcFileShared, AgreesWithGdalsPixelConvention) {
  const std::string p11 = SharedRpc("gdal/rpc_test11_inline.txt");
  SKIP_IF_ABSENT(p11);
  const RpcFile r11 = ReadRpcFile(p11);
  EXPECT_TRUE(VectorNear(Project(r11, 38.739703990877814, 77.350939956024618, 1150.0),
                         Eigen::Vector2d(0.0 - 0.5, 0.0 - 0.5), 0.0, 0.05));

  const std::string p15 = SharedRpc("gdal/rpc_test15_inline_antimeridian.txt");
  SKIP_IF_ABSENT(p15);
  RpcFile r15 = ReadRpcFile(p15);
  ASSERT_EQ(r15.long_off, 179.9);
  const Eigen::Vector2d first_pixel(-0.5, -0.5);
  EXPECT_TRUE(VectorNear(Project(r15, 0.061069145746997976, 180.02280735469199, 50.0),
                         first_pixel, 0.0, 0.05));
  // The same ground point with its longitude in (−180, 180].
  EXPECT_TRUE(VectorNear(Project(r15, 0.061069145746997976, 180.02280735469199 - 360.0, 50.0),
                         first_pixel, 0.0, 0.05));
  // GDAL's variant with LONG_OFF = −179.9: pixel 6600, line 4400.
  r15.long_off = -179.9;
  EXPECT_TRUE(VectorNear(Project(r15, -0.061398913932229765, -180.02313813793387, 50.0),
                         Eigen::Vector2d(4400.0 - 0.5, 6600.0 - 0.5), 0.0, 0.05));
}

// The first "<tag>number</tag>" in the text (the IMD corner coordinates).
double FirstTagValue(const std::string& text, const std::string& tag) {
  const size_t at = text.find("<" + tag + ">");
  EXPECT_NE(at, std::string::npos) << tag;
  return at == std::string::npos ? NAN : std::strtod(text.c_str() + at + tag.size() + 2, nullptr);
}

// WorldView-3 (a level-1B image): its IMD corner coordinates project through
// its RPB onto the CENTRES of the corner pixels, (0, 0) .. (rows−1, cols−1)
// (SOURCES.md: within about 0.1 px), which pins the DigitalGlobe pixel
// origin: a corner-of-pixel convention would be 0.5 px off in each.
TEST(RpcFileShared, DigitalGlobeCornersProjectOntoCornerPixelCentres) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  const RpcFile rpc = ReadRpcFile(path);
  std::ifstream in(path);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const double last_line = rpc.image_rows - 1.0, last_sample = rpc.image_cols - 1.0;
  const struct {
    const char* corner;
    double line, sample;
  } corners[] = {{"UL", 0.0, 0.0},
                 {"UR", 0.0, last_sample},
                 {"LR", last_line, last_sample},
                 {"LL", last_line, 0.0}};
  for (const auto& c : corners) {
    const std::string k = c.corner;
    const Eigen::Vector2d xp = Project(rpc, FirstTagValue(text, k + "LAT"),
                                       FirstTagValue(text, k + "LON"),
                                       FirstTagValue(text, k + "HAE"));
    EXPECT_TRUE(VectorNear(xp, Eigen::Vector2d(c.line, c.sample), 0.0, 0.2)) << k;
  }
}

TEST(RpcFileShared, RefusesUnsupportedXml) {
  const std::string path = SharedRpc("rpc_unsupported.xml");
  SKIP_IF_ABSENT(path);
  EXPECT_EQ(ReadErrorOf(path),
            path + ":1: unsupported RPC file: XML root element <VRTDataset>; supported are "
                   "DigitalGlobe/Maxar <isd> with an <RPB> block and DIMAP <Dimap_Document> "
                   "with a <Rational_Function_Model>");
}

// ---------------------------------------------------------------------------
// The rpc00b.json sets written in each layout (tests/data/rpc/synthetic_*):
// the reader must reproduce the reference values to the README's 1e-9 px.

void ExpectReproducesVectors(const RpcFile& rpc, const std::string& set) {
  const Json file = testing::LoadVectors("rpc00b.json");
  int n = 0;
  for (const Json& c : file["cases"]) {
    if (c["params"]["rpc"] != set) continue;
    ++n;
    const Eigen::Vector3d x = JsonVector(c["point"]);
    EXPECT_TRUE(VectorNear(Project(rpc, x[0], x[1], x[2]), JsonVector(c["value"]), 0.0, 1e-9))
        << c["id"];
  }
  EXPECT_EQ(n, 12);
}

TEST(RpcFileLocal, KeyValueText) {
  const RpcFile rpc = ReadRpcFile(LocalRpc("synthetic_a_RPC.TXT"));
  EXPECT_EQ(rpc.format, RpcFormat::kKeyValueText);
  EXPECT_EQ(rpc.err_bias, 1.5);
  EXPECT_EQ(rpc.err_rand, 0.25);
  ExpectReproducesVectors(rpc, "synthetic_a");
}

TEST(RpcFileLocal, Rpb) {
  const RpcFile rpc = ReadRpcFile(LocalRpc("synthetic_b.RPB"));
  EXPECT_EQ(rpc.format, RpcFormat::kRpb);
  EXPECT_EQ(rpc.err_bias, 2.0);
  EXPECT_EQ(rpc.err_rand, 0.5);
  ExpectReproducesVectors(rpc, "synthetic_b");
}

TEST(RpcFileLocal, DigitalGlobeXml) {
  const RpcFile rpc = ReadRpcFile(LocalRpc("synthetic_b_dg.xml"));
  EXPECT_EQ(rpc.format, RpcFormat::kDigitalGlobeXml);
  EXPECT_EQ(rpc.image_rows, 28000);
  EXPECT_EQ(rpc.image_cols, 36000);
  EXPECT_EQ(rpc.err_bias, 3.0);
  ExpectReproducesVectors(rpc, "synthetic_b");
}

// Written with 1-based offsets (the set's + 1) and a decoy Direct_Model.
TEST(RpcFileLocal, Dimap) {
  const RpcFile rpc = ReadRpcFile(LocalRpc("synthetic_a_dimap.xml"));
  EXPECT_EQ(rpc.format, RpcFormat::kDimapXml);
  EXPECT_EQ(rpc.image_rows, 30000);
  EXPECT_EQ(rpc.image_cols, 34000);
  ExpectReproducesVectors(rpc, "synthetic_a");
}

TEST(RpcFileLocal, ModelParamsOrderAndBias) {
  const RpcFile rpc = ReadRpcFile(LocalRpc("synthetic_a_RPC.TXT"));
  const std::vector<double> p = RpcModelParams(rpc, {1, 2, 3, 4, 5, 6});
  ASSERT_EQ(p.size(), 96u);
  const RpcModel model;
  for (int q = 0; q < 6; ++q) EXPECT_EQ(p[q], q + 1.0);
  EXPECT_EQ(p[model.ParamIndex("LINE_OFF")], rpc.line_off);
  EXPECT_EQ(p[model.ParamIndex("HEIGHT_SCALE")], rpc.height_scale);
  EXPECT_EQ(p[model.ParamIndex("LINE_DEN_COEFF_1")], rpc.line_den[0]);
  EXPECT_EQ(p[model.ParamIndex("SAMP_NUM_COEFF_7")], rpc.samp_num[6]);
  EXPECT_EQ(p[model.ParamIndex("SAMP_DEN_COEFF_20")], rpc.samp_den[19]);
}

// ---------------------------------------------------------------------------
// Malformed files: "file:line: what is wrong".

TEST(RpcFileErrors, MalformedFilesNameFileAndLine) {
  const struct {
    const char* file;
    const char* message;
  } cases[] = {
      {"missing_term_RPC.TXT",
       ":49: LINE_DEN_COEFF: 19 of 20 coefficients given, LINE_DEN_COEFF_7 missing"},
      {"non_numeric_RPC.TXT", ":8: LAT_SCALE: '0.1O5' is not a number"},
      {"wrong_count.RPB", ":38: lineDenCoef: expected 20 coefficients (RPC00B), got 19"},
      {"non_numeric.RPB", ":64: sampNumCoef coefficient 5: '3.2e-0.5' is not a number"},
      {"missing_scale_dg.xml", ":10: <IMAGE> has no <LATSCALE>"},
      {"wrong_count_dg.xml", ":29: SAMPNUMCOEF: expected 20 coefficients (RPC00B), got 21"},
      {"non_numeric_dimap.xml", ":33: <SAMP_DEN_COEFF_5>: '-1.2e-7e' is not a number"},
      {"unclosed_dimap.xml",
       ":108: end tag </Rational_Function_Model> does not match <Global_RFM> of line 4"},
  };
  for (const auto& c : cases) {
    const std::string path = LocalRpc(c.file);
    EXPECT_EQ(ReadErrorOf(path), path + c.message);
  }
  EXPECT_EQ(ReadErrorOf(LocalRpc("no_such_file.txt")),
            LocalRpc("no_such_file.txt") + ": cannot open the file");
}

// The rest of the checks on text in memory, from a valid key: value file.
std::string ValidText() {
  std::ifstream in(LocalRpc("synthetic_a_RPC.TXT"));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ReplaceLine(const std::string& text, int line, const std::string& with) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string l;
  for (int n = 1; std::getline(in, l); ++n) out << (n == line ? with : l) << "\n";
  return out.str();
}

TEST(RpcFileErrors, KeyValueText) {
  const std::string ok = ValidText();
  ASSERT_EQ(ParseErrorOf(ok), "");
  // Line 3 is LAT_OFF, line 11 LINE_NUM_COEFF_1.
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 3, "LINE_OFF: 12")),
            "mem.txt:3: duplicate LINE_OFF (first given at line 1)");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 3, "")), "mem.txt: missing LAT_OFF");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 11, "LINE_NUM_COEFF_21: 0.5")),
            "mem.txt:11: LINE_NUM_COEFF_21: term index 21 outside 1..20 (RPC00B has 20 terms)");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 11, "LINE_NUM_COEFF_1: 0.5 0.25")),
            "mem.txt:11: LINE_NUM_COEFF_1: expected one value, got 2");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 3, "LAT_OFF: 1 2 degrees")),
            "mem.txt:3: LAT_OFF: expected one value, got 3");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 3, "LAT_OFF: nan")),
            "mem.txt:3: LAT_OFF: 'nan' is not finite");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 8, "LAT_SCALE: 0")),
            "mem.txt:8: LAT_SCALE must not be zero");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 31, "LINE_DEN_COEFF_1: 0")),
            "mem.txt:31: LINE_DEN_COEFF_1 (the constant denominator term) must not be zero");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 5, "this is not a key")),
            "mem.txt:5: expected 'KEY: value', got 'this is not a key'");
  EXPECT_EQ(ParseErrorOf(""), "mem.txt: empty file");
  EXPECT_EQ(ParseErrorOf("FOO: 1\nBAR: 2\n")
                .rfind("mem.txt: unsupported RPC file: no RPC00B keys", 0),
            0u);
  // GDAL's one-line lists.
  std::string gdal = "LINE_OFF=1\nSAMP_OFF=2\nLAT_OFF=3\nLONG_OFF=4\nHEIGHT_OFF=5\n"
                     "LINE_SCALE=6\nSAMP_SCALE=7\nLAT_SCALE=8\nLONG_SCALE=9\nHEIGHT_SCALE=10\n";
  const std::string twenty = " 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  EXPECT_EQ(ParseErrorOf(gdal + "LINE_NUM_COEFF=" + twenty + "LINE_DEN_COEFF=" + twenty +
                         "SAMP_NUM_COEFF=" + twenty + "SAMP_DEN_COEFF= 1 2 3\n"),
            "mem.txt:14: SAMP_DEN_COEFF: expected 20 coefficients (RPC00B), got 3");
  const RpcFile g = ParseRpcText(gdal + "LINE_NUM_COEFF=" + twenty + "LINE_DEN_COEFF=" + twenty +
                                     "SAMP_NUM_COEFF=" + twenty + "SAMP_DEN_COEFF=" + twenty,
                                 "mem.txt");
  EXPECT_EQ(g.height_scale, 10.0);
  EXPECT_EQ(g.samp_den[0], 1.0);
  EXPECT_EQ(g.source, "mem.txt");
}

// Issue 11: an RPC with HEIGHT_SCALE −750 or LAT_OFF 200 was accepted.
// Offsets and scales outside their physical range are refused at their
// line, in every layout. (Lines 1..10 of ValidText: LINE_OFF .. HEIGHT_SCALE.)
TEST(RpcFileErrors, OffsetsAndScalesOutsidePhysicalRanges) {
  const std::string ok = ValidText();
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 10, "HEIGHT_SCALE: -750")),
            "mem.txt:10: HEIGHT_SCALE must lie in (0, 100 km] (m), got -750");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 3, "LAT_OFF: 200")),
            "mem.txt:3: LAT_OFF must lie in [-90, 90] (degrees), got 200");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 4, "LONG_OFF: -190")),
            "mem.txt:4: LONG_OFF must lie in [-180, 360] (degrees), got -190");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 5, "HEIGHT_OFF: 1e6")),
            "mem.txt:5: HEIGHT_OFF must lie within 100 km of the ellipsoid (m), got 1e+06");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 6, "LINE_SCALE: -100")),
            "mem.txt:6: LINE_SCALE must be > 0 (px), got -100");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 7, "SAMP_SCALE: -1")),
            "mem.txt:7: SAMP_SCALE must be > 0 (px), got -1");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 8, "LAT_SCALE: 91")),
            "mem.txt:8: LAT_SCALE must be non-zero with |LAT_SCALE| <= 90 (degrees), got 91");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 9, "LONG_SCALE: 200")),
            "mem.txt:9: LONG_SCALE must be non-zero with |LONG_SCALE| <= 180 (degrees), got 200");
  // Accepted: longitudes 0..360, and a negative LAT_SCALE (Planet L1B).
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 4, "LONG_OFF: 350")), "");
  EXPECT_EQ(ParseErrorOf(ReplaceLine(ok, 8, "LAT_SCALE: -0.0234")), "");
  // The RPB and XML layouts name their own keys.
  EXPECT_EQ(ParseErrorOf("BEGIN_GROUP = IMAGE\n lineOffset = 1;\n sampOffset = 2;\n"
                         " latOffset = 100;\n longOffset = 4;\n heightOffset = 5;\n"
                         " lineScale = 6;\n sampScale = 7;\n latScale = 8;\n longScale = 9;\n"
                         " heightScale = 10;\n"
                         " lineNumCoef = (1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0);\n"
                         " lineDenCoef = (1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0);\n"
                         " sampNumCoef = (1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0);\n"
                         " sampDenCoef = (1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0);\n"
                         "END_GROUP = IMAGE\nEND;\n"),
            "mem.txt:4: latOffset must lie in [-90, 90] (degrees), got 100");
  std::string why;
  EXPECT_FALSE(CheckRpcScalar(9, std::nan(""), &why));
  EXPECT_EQ(why, "must be finite (m), got nan");
}

// Elements nested without bound would overflow the stack when the tree is
// walked and freed: refused at the element that goes too deep.
TEST(RpcFileErrors, XmlNestedDeeperThanTheLimit) {
  std::string xml = "<isd>\n";
  for (int i = 0; i < 50000; ++i) xml += "<a>";
  EXPECT_EQ(ParseErrorOf(xml), "mem.txt:2: nesting deeper than 256 elements");
}

// DIMAP/DigitalGlobe image sizes are counts (a double outside int's range
// was cast to int: undefined).
TEST(RpcFileErrors, ImageSizeMustBeACount) {
  std::ifstream in(LocalRpc("synthetic_b_dg.xml"));
  std::ostringstream text;
  text << in.rdbuf();
  const std::string dg = text.str();
  const size_t at = dg.find("<NUMROWS>");
  ASSERT_NE(at, std::string::npos);
  const size_t end = dg.find("</NUMROWS>", at);
  const std::string bad = dg.substr(0, at) + "<NUMROWS>1e300" + dg.substr(end);
  const std::string error = ParseErrorOf(bad);
  EXPECT_NE(error.find("<NUMROWS>: expected a pixel count (an integer in [0, 1e9]), got 1e300"),
            std::string::npos)
      << error;
}

TEST(RpcFileErrors, RpbAndXml) {
  const std::string rpb = "SpecId = \"RPC00A\";\nBEGIN_GROUP = IMAGE\nlineOffset = 1;\n";
  EXPECT_EQ(ParseErrorOf(rpb), "mem.txt:1: SpecId RPC00A is not supported (RPC00B only)");
  EXPECT_EQ(ParseErrorOf("BEGIN_GROUP = IMAGE\n  lineOffset = 1;\n  sampOffset = x;\n"),
            "mem.txt:3: sampOffset: 'x' is not a number");
  EXPECT_EQ(ParseErrorOf("BEGIN_GROUP = IMAGE\n  lineOffset = 1;\n  sampOffset = 2\n"),
            "mem.txt:3: sampOffset: missing ';' at the end of the file");
  EXPECT_EQ(ParseErrorOf("BEGIN_GROUP = IMAGE;\nlineOffset = 1;\n"), "mem.txt: missing sampOffset");
  // BEGIN_GROUP ends at its line's end (no ';'), not swallowing lineOffset.
  EXPECT_EQ(ParseErrorOf("BEGIN_GROUP = IMAGE\nlineOffset = 1;\n"), "mem.txt: missing sampOffset");
  EXPECT_EQ(ParseErrorOf("<isd>\n  <IMD/>\n</isd>\n"),
            "mem.txt:1: DigitalGlobe/Maxar XML <isd> without an <RPB> block");
  EXPECT_EQ(ParseErrorOf("<isd>\n<RPB>\n<SPECID>RPC00A</SPECID>\n</RPB>\n</isd>"),
            "mem.txt:3: <SPECID> RPC00A is not supported (RPC00B only)");
  EXPECT_EQ(ParseErrorOf("<?xml version=\"1.0\"?>\n<Dimap_Document>\n<Rational_Function_Model>\n"
                         "<Global_RFM>\n<Direct_Model/>\n</Global_RFM>\n"
                         "</Rational_Function_Model>\n</Dimap_Document>\n"),
            "mem.txt:4: <Global_RFM> has no <Inverse_Model> (the ground -> image RPC)");
  EXPECT_EQ(ParseErrorOf("<Dimap_Document>\n<Metadata_Identification/>\n</Dimap_Document>"),
            "mem.txt:1: DIMAP document without a <Rational_Function_Model> (not an RPC DIMAP "
            "file)");
  EXPECT_EQ(ParseErrorOf("<isd>\n<RPB>\n"),
            "mem.txt:2: <RPB> is not closed before the end of the file");
  EXPECT_EQ(ParseErrorOf("<!-- a comment\n -->\n<isd a=\"x>y\">\n</isd>\n<isd/>"),
            "mem.txt:5: a second root element <isd>");
}

}  // namespace
}  // namespace uniat::io
