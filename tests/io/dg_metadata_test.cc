// DigitalGlobe/Maxar metadata (io/dg_metadata.h) and the sampled-ephemeris
// pushbroom built from it (models/taking/line_scanner/pushbroom_ephemeris_model.h), on the real
// file ../shared/data/rpc/rpc_WV3.xml (read from there, skipped where absent):
// the reader's blocks, the rigorous model against the IMD's corner
// coordinates and against the same file's RPB (RPC00B) over an image grid at
// three heights; the map-projected rpc_WV2.xml (no EPH/ATT/GEO) refused with
// a message; malformed files (tests/data/dg) with file:line errors.

#include "io/dg_metadata.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <GeographicLib/Geocentric.hpp>
#include <gtest/gtest.h>

#include "io/read_error.h"
#include "io/rpc_file.h"
#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using models::PushbroomEphemerisModel;

std::string SharedRpc(const std::string& name) {
#ifdef UNIAT_SHARED_DATA_DIR
  return std::string(UNIAT_SHARED_DATA_DIR) + "/rpc/" + name;
#else
  return "";
#endif
}

std::string TestData(const std::string& name) {
  return std::string(UNIAT_TEST_DATA_DIR) + "/dg/" + name;
}

#define SKIP_IF_ABSENT(path)                                                        \
  if ((path).empty() || !std::filesystem::exists(path)) {                           \
    GTEST_SKIP() << "shared data absent: " << (path) << " (../shared/data/rpc)";    \
  }

Eigen::Vector3d Ecef(double lat, double lon, double h) {
  Eigen::Vector3d x;
  GeographicLib::Geocentric::WGS84().Forward(lat, lon, h, x[0], x[1], x[2]);
  return x;
}

const double kZero[PushbroomEphemerisModel::kNumParams] = {};

// ---------------------------------------------------------------------------
// Hand-written files (tests/data/dg).

TEST(DgMetadata, ReadsTheMinimalFile) {
  const DgMetadata dg = ReadDgMetadata(TestData("minimal.xml"));
  EXPECT_EQ(dg.num_rows, 100);
  EXPECT_EQ(dg.num_columns, 200);
  EXPECT_EQ(dg.satellite_id, "TEST");
  EXPECT_EQ(dg.corner_band, "BAND_P");
  EXPECT_DOUBLE_EQ(dg.corners[1].lon_deg, 10.1);  // UR
  EXPECT_DOUBLE_EQ(dg.corners[3].lat_deg, 44.9);  // LL
  EXPECT_TRUE(dg.corners[2].has_height);
  ASSERT_EQ(dg.tlc.size(), 2u);
  EXPECT_DOUBLE_EQ(dg.tlc[1][0], 1000.0);
  EXPECT_NEAR(dg.tlc[1][1], 0.1, 1e-15);
  EXPECT_NEAR(dg.eph_start_s, -0.01, 1e-12);  // from FIRSTLINETIME
  ASSERT_EQ(dg.positions_m.size(), 4u);
  EXPECT_DOUBLE_EQ(dg.positions_m[1][2], 4800100.0);
  EXPECT_DOUBLE_EQ(dg.velocities_m_s[3][0], -5000.0);
  ASSERT_EQ(dg.quaternions.size(), 4u);
  EXPECT_DOUBLE_EQ(dg.quaternions[0][3], 1.0);  // q4, the scalar
  EXPECT_DOUBLE_EQ(dg.principal_distance_mm, 1000.0);
  EXPECT_DOUBLE_EQ(dg.perspective_centre_m[2], 0.3);
  EXPECT_DOUBLE_EQ(dg.detector_origin_y_mm, 1.0);
  EXPECT_DOUBLE_EQ(dg.detector_pitch_mm, 0.01);
  ASSERT_EQ(dg.tiles.size(), 1u);
  EXPECT_EQ(dg.tiles[0].filename, "tile_R1C1.TIF");
  EXPECT_EQ(dg.tiles[0].lr_col, 199);
  // The model accepts it; the quaternion goes to Eigen as (w = q4, x, y, z).
  const models::SampledEphemeris e = SampledEphemerisFromDg(dg);
  EXPECT_DOUBLE_EQ(e.body_to_ecef[0].w(), 1.0);
  std::string error;
  EXPECT_NE(PushbroomEphemerisModel::Create(e, &error), nullptr) << error;
}

TEST(DgMetadata, SecondsBetweenUtcTimes) {
  double s;
  ASSERT_TRUE(DgSecondsBetween("2012-02-12T05:33:35.330080Z", "2012-02-12T05:33:43.088646Z", &s));
  EXPECT_NEAR(s, 7.758566, 1e-9);
  ASSERT_TRUE(DgSecondsBetween("2019-12-31T23:59:59.5Z", "2020-01-01T00:00:00.25Z", &s));
  EXPECT_NEAR(s, 0.75, 1e-12);
  ASSERT_TRUE(DgSecondsBetween("2020-02-28T00:00:00Z", "2020-03-01T00:00:00Z", &s));
  EXPECT_DOUBLE_EQ(s, 2 * 86400.0);  // leap year
  EXPECT_FALSE(DgSecondsBetween("2020-01-01T00:00:00Z", "yesterday", &s));
  EXPECT_FALSE(DgSecondsBetween("2020-01-01T25:00:00Z", "2020-01-01T00:00:00Z", &s));
}

// The error names the file and the line.
void ExpectError(const std::string& file, const std::string& where_and_what) {
  const std::string path = TestData(file);
  try {
    SampledEphemerisFromDg(ReadDgMetadata(path));
    ADD_FAILURE() << file << " was accepted";
  } catch (const ReadError& e) {
    EXPECT_EQ(std::string(e.what()).find(path + where_and_what), 0u)
        << e.what() << "\n  expected: " << path << where_and_what;
  }
}

TEST(DgMetadata, MalformedFilesNameFileAndLine) {
  ExpectError("bad_ephem_row.xml", ":40: <EPHEMLIST>: expected 13 numbers, got 12");
  ExpectError("bad_quaternion.xml", ":52: <ATTLIST>: value 5 'x' is not a finite number");
  ExpectError("bad_time.xml", ":30: <FIRSTLINETIME>: '2020-13-01T00:00:10.000000Z' is not a UTC time");
  ExpectError("unclosed.xml", ":93: end tag </isd> does not match <IMD> of line 4");
  ExpectError("missing_eph.xml", ":3: <isd> has no <EPH> block (ephemeris)");
  ExpectError("bad_numpoints.xml", ":47: <NUMPOINTS> is 5 but 4 <ATTLIST> given");
  ExpectError("bad_pitch.xml", ":89: <DETPITCH> must be > 0");
  ExpectError("distortion.xml", ": GEO optical distortion POLYORDER 2 is not supported");
  try {
    ReadDgMetadata(TestData("no_such_file.xml"));
    ADD_FAILURE() << "missing file accepted";
  } catch (const ReadError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file.xml: cannot open the file"),
              std::string::npos);
  }
  // A missing element names its parent's line.
  try {
    ParseDgMetadata("<isd>\n<IMD>\n<NUMROWS>5</NUMROWS>\n</IMD>\n</isd>\n", "mem.xml");
    ADD_FAILURE() << "accepted";
  } catch (const ReadError& e) {
    EXPECT_EQ(std::string(e.what()), "mem.xml:2: <IMD> has no <NUMCOLUMNS>");
  }
  try {
    ParseDgMetadata("<Dimap_Document>\n</Dimap_Document>\n", "mem.xml");
    ADD_FAILURE() << "accepted";
  } catch (const ReadError& e) {
    EXPECT_NE(std::string(e.what()).find("mem.xml:1: not DigitalGlobe/Maxar metadata"), std::string::npos)
        << e.what();
  }
}

// minimal.xml with the one occurrence of `from` replaced by `to`; the error
// of parsing it ("" if none).
std::string MinimalErrorWith(const std::string& from, const std::string& to) {
  std::ifstream in(TestData("minimal.xml"));
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return "";
  s.replace(at, from.size(), to);
  try {
    ParseDgMetadata(s, "mem.xml");
  } catch (const ReadError& e) {
    return e.what();
  }
  return "";
}

// Issue 11: physical checks on what the metadata can be bounded by.
TEST(DgMetadata, ValuesOutsidePhysicalRangesNameTheirLine) {
  EXPECT_EQ(MinimalErrorWith("<ULLAT>45.0</ULLAT>", "<ULLAT>145.0</ULLAT>"),
            "mem.xml:10: <ULLAT> must lie in [-90, 90] degrees, got 145.0");
  EXPECT_EQ(MinimalErrorWith("<ULLON>10.0</ULLON>", "<ULLON>-200</ULLON>"),
            "mem.xml:9: <ULLON> must lie in [-180, 360] degrees, got -200");
  EXPECT_EQ(MinimalErrorWith("1 4500000 800000 4800000 -5000", "1 4500 800 4800 -5000")
                .rfind("mem.xml:39: <EPHEMLIST>: the position (ECEF m) is 6.", 0),
            0u);
  EXPECT_EQ(MinimalErrorWith("1 4500000 800000 4800000 -5000 0 5000", "1 4500000 800000 4800000 -5e5 0 5000")
                .rfind("mem.xml:39: <EPHEMLIST>: the velocity is ", 0),
            0u);
  // A count is an integer (a double cast to size_t was undefined for 1e300).
  EXPECT_EQ(MinimalErrorWith("<NUMTLC>2</NUMTLC>", "<NUMTLC>1e300</NUMTLC>"),
            "mem.xml:25: <NUMTLC>: expected an integer, got 1e300");
  EXPECT_EQ(MinimalErrorWith("<NUMTLC>2</NUMTLC>", "<NUMTLC>2</NUMTLC>"), "");
}

// The element tree is freed recursively: nesting is bounded.
TEST(DgMetadata, NestingDeeperThanTheLimitIsRefused) {
  std::string xml = "<isd>\n";
  for (int i = 0; i < 50000; ++i) xml += "<a>";
  try {
    ParseDgMetadata(xml, "mem.xml");
    ADD_FAILURE() << "accepted";
  } catch (const ReadError& e) {
    EXPECT_EQ(std::string(e.what()), "mem.xml:2: nesting deeper than 256 elements");
  }
}

// ---------------------------------------------------------------------------
// The real files.

struct Wv3 {
  DgMetadata dg;
  std::unique_ptr<PushbroomEphemerisModel> model;
};

Wv3 LoadWv3(const std::string& path, bool aberration = true, bool refraction = true) {
  Wv3 w;
  w.dg = ReadDgMetadata(path);
  models::SampledEphemeris e = SampledEphemerisFromDg(w.dg);
  e.velocity_aberration = aberration;
  e.atmospheric_refraction = refraction;
  std::string error;
  w.model = PushbroomEphemerisModel::Create(e, &error);
  EXPECT_NE(w.model, nullptr) << error;
  return w;
}

// Corner pixels (0,0), (0,W−1), (H−1,W−1), (H−1,0) in the IMD's order UL UR LR LL.
std::array<Eigen::Vector2d, 4> CornerPixels(const DgMetadata& dg) {
  const double H = dg.num_rows - 1.0, W = dg.num_columns - 1.0;
  return {Eigen::Vector2d(0, 0), Eigen::Vector2d(0, W), Eigen::Vector2d(H, W),
          Eigen::Vector2d(H, 0)};
}

TEST(DgMetadataSharedData, ReadsWv3) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  const DgMetadata dg = ReadDgMetadata(path);
  EXPECT_EQ(dg.num_rows, 23969);
  EXPECT_EQ(dg.num_columns, 35180);
  EXPECT_EQ(dg.satellite_id, "WV01");  // the file holds a WorldView-1 stereo 1B image
  EXPECT_EQ(dg.positions_m.size(), 761u);
  EXPECT_EQ(dg.quaternions.size(), 761u);
  EXPECT_NEAR(dg.eph_start_s, -7.758566, 1e-9);
  EXPECT_DOUBLE_EQ(dg.eph_interval_s, 0.02);
  EXPECT_NEAR(dg.att_start_s, -7.758566, 1e-9);
  EXPECT_DOUBLE_EQ(dg.line_rate_hz, 24000.0);
  ASSERT_EQ(dg.tlc.size(), 2u);
  EXPECT_NEAR((dg.tlc[1][0] - dg.tlc[0][0]) / (dg.tlc[1][1] - dg.tlc[0][1]), 24000.0, 1e-6);
  EXPECT_DOUBLE_EQ(dg.principal_distance_mm, 7949.165);
  EXPECT_DOUBLE_EQ(dg.detector_pitch_mm, 0.008);
  EXPECT_DOUBLE_EQ(dg.detector_origin_x_mm, 0.05372);
  EXPECT_DOUBLE_EQ(dg.corners[0].lon_deg, 80.89465);
  EXPECT_DOUBLE_EQ(dg.corners[2].height_m, 50.91);
  for (const Eigen::Vector4d& q : dg.quaternions) EXPECT_NEAR(q.norm(), 1.0, 1e-9);
  ASSERT_EQ(dg.tiles.size(), 1u);
  EXPECT_EQ(dg.tiles[0].lr_row, 23968);
}

TEST(DgMetadataSharedData, Wv2IsMapProjectedWithoutASensorModel) {
  // rpc_WV2.xml is an OR2A (map-projected) product: IMD, TIL and RPB but no
  // EPH/ATT/GEO. The reader says so (its RPB is read by io/rpc_file.h).
  const std::string path = SharedRpc("rpc_WV2.xml");
  SKIP_IF_ABSENT(path);
  try {
    ReadDgMetadata(path);
    ADD_FAILURE() << "rpc_WV2.xml accepted";
  } catch (const ReadError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2: <isd> has no <EPH> block (ephemeris); "
                                                "IMAGEDESCRIPTOR StereoOR2A"),
              std::string::npos)
        << e.what();
  }
}

// Ground -> image of the IMD corners (at their own heights ..HAE) and image
// -> ground of the corner pixels (at the same heights).
TEST(DgMetadataSharedData, CornersFitTheImd) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  const Wv3 w = LoadWv3(path);
  ASSERT_NE(w.model, nullptr);
  const auto pixels = CornerPixels(w.dg);
  double worst_px = 0.0, worst_m = 0.0;
  for (int k = 0; k < 4; ++k) {
    const DgCorner& c = w.dg.corners[k];
    ASSERT_TRUE(c.has_height);
    Eigen::Vector2d ls;
    ASSERT_TRUE(w.model->Project(kZero, Ecef(c.lat_deg, c.lon_deg, c.height_m), &ls));
    worst_px = std::max(worst_px, (ls - pixels[k]).norm());
    Eigen::Vector3d x;
    ASSERT_TRUE(w.model->ImageToGround(kZero, pixels[k][0], pixels[k][1], c.height_m, &x));
    worst_m = std::max(worst_m, (x - Ecef(c.lat_deg, c.lon_deg, c.height_m)).norm());
  }
  RecordProperty("corner_error_px", std::to_string(worst_px));
  RecordProperty("corner_error_m", std::to_string(worst_m));
  std::printf("IMD corners: worst %.3f px, image -> ground %.3f m\n", worst_px, worst_m);
  // Measured 0.038 px and 0.024 m; the IMD gives the corners to 1e-8 deg (1 mm).
  EXPECT_LT(worst_px, 0.1);
  EXPECT_LT(worst_m, 0.06);
}

// What each convention is worth: without the velocity aberration the corners
// miss by ~22 px, without the refraction by ~2 px; with the quaternion read
// as ECEF -> body the image does not see its corners at all.
TEST(DgMetadataSharedData, ConventionsAreNeeded) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  auto worst = [&](const Wv3& w) {
    const auto pixels = CornerPixels(w.dg);
    double e = 0.0;
    for (int k = 0; k < 4; ++k) {
      const DgCorner& c = w.dg.corners[k];
      Eigen::Vector2d ls;
      if (!w.model->Project(kZero, Ecef(c.lat_deg, c.lon_deg, c.height_m), &ls)) return 1e30;
      e = std::max(e, (ls - pixels[k]).norm());
    }
    return e;
  };
  const double no_aberration = worst(LoadWv3(path, false, true));
  const double no_refraction = worst(LoadWv3(path, true, false));
  std::printf("corners without aberration %.2f px, without refraction %.2f px\n", no_aberration,
              no_refraction);
  EXPECT_GT(no_aberration, 15.0);
  EXPECT_GT(no_refraction, 1.5);
  EXPECT_LT(no_refraction, 3.0);
  Wv3 conj;
  conj.dg = ReadDgMetadata(path);
  models::SampledEphemeris e = SampledEphemerisFromDg(conj.dg);
  for (Eigen::Quaterniond& q : e.body_to_ecef) q = q.conjugate();
  std::string error;
  conj.model = PushbroomEphemerisModel::Create(e, &error);
  ASSERT_NE(conj.model, nullptr) << error;
  EXPECT_GT(worst(conj), 1e4);
}

// The rigorous model against the file's own RPB: an 11 × 11 grid of image
// points at three heights of the RPB's validity range (HEIGHT_OFF and
// ±80 % of HEIGHT_SCALE), image -> ground rigorously, ground -> image by RPC.
TEST(DgMetadataSharedData, AgreesWithTheRpb) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  const Wv3 w = LoadWv3(path);
  ASSERT_NE(w.model, nullptr);
  const RpcFile rpc = ReadRpcFile(path);
  const std::vector<double> rp = RpcModelParams(rpc);
  models::RpcModel rpc_model;
  const int H = w.dg.num_rows, W = w.dg.num_columns;
  double max_l = 0.0, max_s = 0.0, sum2 = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int n = 0;
  for (double h : {rpc.height_off - 0.8 * rpc.height_scale, rpc.height_off,
                   rpc.height_off + 0.8 * rpc.height_scale}) {
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        const Eigen::Vector2d ls(i * (H - 1) / 10.0, j * (W - 1) / 10.0);
        Eigen::Vector3d X;
        ASSERT_TRUE(w.model->ImageToGround(kZero, ls[0], ls[1], h, &X));
        double lat, lon, hh;
        GeographicLib::Geocentric::WGS84().Reverse(X[0], X[1], X[2], lat, lon, hh);
        const Eigen::Vector3d geo(lat, lon, hh);
        EXPECT_TRUE(models::RpcModel::InValidityBox(rp.data(), geo, 0.05));
        Eigen::Vector2d r;
        ASSERT_TRUE(rpc_model.Project(rp.data(), geo, &r));
        const Eigen::Vector2d d = r - ls;
        mean += d;
        max_l = std::max(max_l, std::abs(d[0]));
        max_s = std::max(max_s, std::abs(d[1]));
        sum2 += d.squaredNorm();
        ++n;
      }
    }
  }
  mean /= n;
  const double rms = std::sqrt(sum2 / n);
  std::printf("RPB - rigorous over %d points: mean (%.3f, %.3f) px, max |line| %.3f, max |sample| "
              "%.3f, RMS %.3f px\n", n, mean[0], mean[1], max_l, max_s, rms);
  RecordProperty("rpb_max_line_px", std::to_string(max_l));
  RecordProperty("rpb_max_sample_px", std::to_string(max_s));
  RecordProperty("rpb_rms_px", std::to_string(rms));
  // Measured: max 0.084 (line) and 0.071 (sample), RMS 0.061 px (the RPB's
  // own fit, ERRRAND 0.12 m, is of this order).
  EXPECT_LT(max_l, 0.15);
  EXPECT_LT(max_s, 0.15);
  EXPECT_LT(rms, 0.1);
}

// On the real geometry: the analytic first derivatives against the Jet
// reference, and the cost of an evaluation.
TEST(DgMetadataSharedData, DerivativesAndTiming) {
  const std::string path = SharedRpc("rpc_WV3.xml");
  SKIP_IF_ABSENT(path);
  const Wv3 w = LoadWv3(path);
  ASSERT_NE(w.model, nullptr);
  const double p[PushbroomEphemerisModel::kNumParams] = {2.0, -1.0, 3.0, 1e-6, -2e-6,
                                                         1e-6, 1e-7, 0.0, -1e-7};
  std::vector<Eigen::Vector3d> points;
  for (double fl : {0.1, 0.5, 0.9}) {
    for (double fs : {0.1, 0.5, 0.9}) {
      Eigen::Vector3d x;
      ASSERT_TRUE(w.model->ImageToGround(p, fl * w.dg.num_rows, fs * w.dg.num_columns, 53.0, &x));
      points.push_back(x);
    }
  }
  for (const Eigen::Vector3d& x : points) {
    models::TakingDerivatives a, j;
    ASSERT_TRUE(w.model->Evaluate(p, x, models::Order::kFirst, &a));
    ASSERT_TRUE(w.model->EvaluateAutodiff(p, x, models::Order::kFirst, &j));
    EXPECT_LT((a.xp - j.xp).norm(), 1e-8);
    EXPECT_LT((a.F_x - j.F_x).norm(), 1e-9 * j.F_x.norm());
    EXPECT_LT((a.F_p - j.F_p).norm(), 1e-9 * j.F_p.norm());
    // Central differences in x (0.5 m).
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d xp = x, xm = x;
      xp[k] += 0.5;
      xm[k] -= 0.5;
      Eigen::Vector2d vp, vm;
      ASSERT_TRUE(w.model->Project(p, xp, &vp));
      ASSERT_TRUE(w.model->Project(p, xm, &vm));
      EXPECT_LT(((vp - vm) / 1.0 - a.F_x.col(k)).norm(), 1e-6 * a.F_x.norm());
    }
  }
  // Timing without drift rates (their default: fixed at 0).
  const double q[PushbroomEphemerisModel::kNumParams] = {2.0, -1.0, 3.0, 1e-6, -2e-6, 1e-6};
  auto time_ns = [&](models::Order order, bool autodiff) {
    models::TakingDerivatives d;
    const int reps = 2000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) {
      const Eigen::Vector3d& x = points[r % points.size()];
      const bool ok = autodiff ? w.model->EvaluateAutodiff(q, x, order, &d)
                               : w.model->Evaluate(q, x, order, &d);
      EXPECT_TRUE(ok);
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / reps;
  };
  Eigen::Vector2d ls;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < 2000; ++r) EXPECT_TRUE(w.model->Project(q, points[r % points.size()], &ls));
  const double project_ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / 2000;
  const double first_ns = time_ns(models::Order::kFirst, false);
  const double jet_first_ns = time_ns(models::Order::kFirst, true);
  const double second_ns = time_ns(models::Order::kSecond, false);
  std::printf("timing per point: Project %.0f ns, Evaluate kFirst %.0f ns (Jets %.0f ns), "
              "kSecond %.0f ns\n", project_ns, first_ns, jet_first_ns, second_ns);
  RecordProperty("evaluate_first_ns", std::to_string(first_ns));
}

}  // namespace
}  // namespace uniat::io
