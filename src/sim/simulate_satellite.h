// Synthetic satellite blocks with known truth (`uniat simulate pushbroom-pair`):
//
//   pushbroom-pair  an across-track stereo pair of a SPOT-like linear-array
//                   scanner (models/taking/line_scanner/pushbroom_model.h) at ±27° roll from
//                   830 km, both images over the same ~60 km scene, in UTM
//                   with ellipsoidal heights and U = "utm" (local
//                   east-north-up at the scene centre, as utm-block).
//
// The truth is physical in that ENU system x: a circular orbit of radius
// r = R + H about the earth centre (0, 0, −R) (R the Gaussian radius at the
// scene centre; earth rotation ignored), written as its cubic Taylor
// polynomial in the scan time t (s):
//   C(t) = C0 + v·ŷ t − (v²/2r)·r̂ t² − (v³/6r²)·ŷ t³     (v = √(GM/r), north-bound)
// and an attitude that follows the orbit (rotation about the orbit normal
// at v/r) with the detector line across track, rolled so that image line
// ℓ_c looks at the scene centre; ω(t) φ(t) κ(t) are the quadratic through
// t = −T, 0, T of that attitude. Terrain: ellipsoidal heights 0–1500 m over
// UTM E, N; x = U(X̄) exactly.
//
// Ephemeris and attitude noise = the start values of the adjustable
// coefficients (the model's defaults: C0, C1, ω0 φ0 κ0, ω1 φ1 κ1) drawn
// about the truth with the σ below; C2, C3, ω2 φ2 κ2 and the camera are
// exact (fixed). With frame_images > 0 the same ground is also seen by a
// small aerial frame block (mixed block, adjusted with no special case).

#ifndef UNIAT_SIM_SIMULATE_SATELLITE_H_
#define UNIAT_SIM_SIMULATE_SATELLITE_H_

#include <cstdint>

#include "sim/simulate.h"

namespace uniat::adjust {

struct PushbroomPairOptions {
  // Sensor (SPOT HRV-like): focal length, detector pitch, line period.
  double altitude_m = 830000.0;
  double roll_deg = 27.0;  // image 1 at −roll (looking east), image 2 at +roll
  int lines = 6000, samples = 6000;
  double c_m = 1.082, p_m = 13.0e-6, dt_s = 1.504e-3;
  // Scene: UTM zone, centre, terrain (ellipsoidal heights).
  int zone = 33;
  bool north = true;
  double centre_easting_m = 680000.0, centre_northing_m = 5320000.0;
  double terrain_min_m = 0.0, terrain_max_m = 1500.0;
  double half_size_m = 26000.0;  // tie points within ±this of the centre (E and N)
  int tie_points = 300;
  int control_points = 8;  // a ring at ±0.85·half_size
  int check_points = 10;
  double image_sigma_px = 0.3;
  double control_sigma_m = 0.5;
  // Start values (σ about the truth): orbit determination at ~10 m and
  // ~5 cm/s, a star-tracker attitude at ~1e-5 rad (2″, ~8 m on the ground
  // from 830 km, the same as the position error) with a drift of 5e-7 rad/s;
  // tie points as a forward intersection of the raw orientation gives them.
  double start_position_sigma_m = 10.0;
  double start_velocity_sigma_mps = 0.05;
  double start_angle_sigma_rad = 1.0e-5;
  double start_rate_sigma_radps = 5.0e-7;
  double start_point_sigma_m = 20.0;
  // How the ephemeris enters the adjustment. ephemeris_priors: the start
  // values are observations of the 12 adjustable coefficients with the σ
  // above (ParamPrior; a satellite adjustment weights its ephemeris: without
  // it C0 and the attitude angles are nearly collinear over a 4° field of
  // view, σ(C0) reaches kilometres and the solver crawls; a project file
  // carries them in its "priors" table, as `uniat simulate` writes them).
  // fix_ephemeris: C0 and C1 are fixed at their (noisy) start values and the
  // attitude offsets and rates absorb the position error.
  bool ephemeris_priors = true;
  bool fix_ephemeris = false;
  // Mixed block: this many aerial frame images (two strips over the scene
  // centre, 60/30 % overlap, 100 mm / 6 µm camera at frame_height_m above
  // the terrain, GNSS centres at 5 cm, no control of their own), with frame_tie_points more tie points and
  // frame_check_points more check points under them. 0: the pair alone.
  int frame_images = 0;
  double frame_height_m = 3000.0;
  int frame_tie_points = 60;
  int frame_check_points = 6;
  uint32_t seed = 17;
};

SimulatedBlock SimulatePushbroomPair(const PushbroomPairOptions& options);

}  // namespace uniat::adjust

#endif  // UNIAT_SIM_SIMULATE_SATELLITE_H_
