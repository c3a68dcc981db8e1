// DigitalGlobe/Maxar image metadata (the .XML of a Basic / 1B product, root
// <isd>): the blocks the rigorous sensor model needs, and their conversion to
// models::SampledEphemeris (models/taking/line_scanner/pushbroom_ephemeris_model.h).
//
// Blocks and conventions (as the files use them; checked against the same
// file's IMD corners and RPB by tests/io/dg_metadata_test.cc):
//   IMD  NUMROWS, NUMCOLUMNS; the corners ULLON ULLAT ULHAE, UR.., LR.., LL..
//        (deg, m) of the first BAND_* block; IMAGE: SATID, FIRSTLINETIME
//        (UTC), AVGLINERATE (lines/s), TLCTIME and TLCLISTList (pairs
//        "line seconds-since-TLCTIME"; absent or one pair: AVGLINERATE).
//   EPH  STARTTIME, TIMEINTERVAL (s), EPHEMLISTList: "index X Y Z VX VY VZ
//        + 6 covariances" (ECEF m, m/s; index k at STARTTIME + (k−1)·interval).
//   ATT  STARTTIME, TIMEINTERVAL, ATTLISTList: "index q1 q2 q3 q4 + 10
//        covariances", the quaternion scalar-LAST (q4 the scalar), rotating
//        body → ECEF vectors.
//   GEO  PRINCIPAL_DISTANCE/PD (mm), PERSPECTIVE_CENTER CX CY CZ (m, body
//        frame), CAMERA_ATTITUDE QCS1..QCS4 (camera → body, scalar last),
//        OPTICAL_DISTORTION/POLYORDER (0 is the only order supported by the
//        model), DETECTOR_MOUNTING/BAND_*/DETECTOR_ARRAY: DETORIGINX,
//        DETORIGINY (mm), DETROTANGLE (deg), DETPITCH (mm): sample s lies at
//        (DETORIGINX + s·p·sin θ, DETORIGINY − s·p·cos θ) in the focal plane.
//   TIL  tiles: FILENAME and UL/LR row and column offsets (informative).
// Times are seconds from the IMD's FIRSTLINETIME (τ of the model), and line
// ℓ (0 = the centre of the first row) is scanned at τ(ℓ) from the TLC list.
//
// Errors: ReadError "file:line: what" (a missing element names its parent's
// line; a row with the wrong count or a non-number names its own line).

#ifndef UNIAT_IO_DG_METADATA_H_
#define UNIAT_IO_DG_METADATA_H_

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"

namespace uniat::io {

struct DgCorner {
  double lat_deg = 0.0, lon_deg = 0.0;
  double height_m = 0.0;  // ..HAE (ellipsoidal), 0 where the file has none
  bool has_height = false;
};

struct DgTile {
  std::string filename;
  int ul_row = 0, ul_col = 0, lr_row = 0, lr_col = 0;
};

struct DgMetadata {
  std::string source;        // the path read
  std::string satellite_id;  // IMD/IMAGE/SATID
  std::string image_descriptor;
  std::string first_line_time_utc;  // the time origin τ = 0
  int num_rows = 0, num_columns = 0;
  double line_rate_hz = 0.0;           // AVGLINERATE
  std::vector<Eigen::Vector2d> tlc;    // (line, τ s) knots of the TLC list
  std::string corner_band;             // the BAND_* block the corners come from
  std::array<DgCorner, 4> corners;     // UL, UR, LR, LL
  // EPH
  double eph_start_s = 0.0, eph_interval_s = 0.0;  // τ of the first sample
  std::vector<Eigen::Vector3d> positions_m, velocities_m_s;
  // ATT: (q1, q2, q3, q4), q4 the scalar, body → ECEF
  double att_start_s = 0.0, att_interval_s = 0.0;
  std::vector<Eigen::Vector4d> quaternions;
  // GEO
  double principal_distance_mm = 0.0;
  Eigen::Vector3d perspective_centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector4d camera_attitude = Eigen::Vector4d(0, 0, 0, 1);  // QCS1..4
  int optical_polyorder = 0;
  double detector_origin_x_mm = 0.0, detector_origin_y_mm = 0.0;
  double detector_rotation_deg = 0.0, detector_pitch_mm = 0.0;
  // TIL
  std::vector<DgTile> tiles;
};

// Reads the file. Throws ReadError.
DgMetadata ReadDgMetadata(const std::string& path);
// The same from text in memory; `path` names it in errors.
DgMetadata ParseDgMetadata(const std::string& text, const std::string& path);

// The model's data (velocity aberration on). Throws ReadError (file-level)
// where the model cannot represent the file (optical distortion).
models::SampledEphemeris SampledEphemerisFromDg(const DgMetadata& dg);

// Seconds from `reference` to `time`, both "YYYY-MM-DDThh:mm:ss.ffffffZ".
// False if either does not parse.
bool DgSecondsBetween(const std::string& reference, const std::string& time, double* seconds);

}  // namespace uniat::io

#endif  // UNIAT_IO_DG_METADATA_H_
