// Synthetic blocks in object systems other than a cartesian one
// (`uniat simulate utm-block | two-media`), each with its truth:
//
//   utm-block  an aerial frame block of ~10 km in UTM with ellipsoidal
//              heights: the truth is physical (straight rays in the local
//              east-north-up system at the block centre), the files give
//              UTM E, N and h, and U = "utm" maps them back rigorously.
//              Adjusting it as if UTM were cartesian shows earth curvature
//              as a systematic height error.
//   two-media  a drone block over a shallow pond (depth 1–10 m, n = 1.34):
//              bottom points seen through the water surface, land around it
//              with the control; U = "two-media" (the virtual-point form).

#ifndef UNIAT_SIM_SIMULATE_OBJECT_SYSTEMS_H_
#define UNIAT_SIM_SIMULATE_OBJECT_SYSTEMS_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sim/simulate.h"

namespace uniat::adjust {

struct UtmBlockOptions {
  FrameBlockOptions frame;  // layout, camera, noise (defaults below)
  int zone = 33;
  bool north = true;
  // Block centre in UTM (m): 180 km east of the central meridian, where the
  // grid scale is ~1 (so what identity gets wrong is earth curvature, not the
  // grid scale), at ~48° N.
  double centre_easting_m = 680000.0;
  double centre_northing_m = 5320000.0;
  UtmBlockOptions();
};
SimulatedBlock SimulateUtmBlock(const UtmBlockOptions& options);

struct TwoMediaBlockOptions {
  FrameBlockOptions frame;  // a drone camera over the pond (defaults below)
  double water_level_m = 100.0;  // z_w
  double refractive_index = 1.34;  // n_b (air: n_a = 1)
  double depth_min_m = 1.0, depth_max_m = 10.0;
  TwoMediaBlockOptions();
};
SimulatedBlock SimulateTwoMediaBlock(const TwoMediaBlockOptions& options);

// cylinder: a convergent close-range block around a tank (vertical-ish
// axis, radius 5 m, 10 m high): rings of cameras looking at the axis, targets
// on the surface given in developed coordinates (s, h, d); U = "cylinder"
// with its axis, radius and zero azimuth free (started off the truth), the
// first image fixed (the cartesian datum), control in developed coordinates.
struct CylinderBlockOptions {
  Eigen::Vector3d axis_point_m = Eigen::Vector3d(100.0, 200.0, 50.0);
  double radius_m = 5.0;
  double omega_deg = 0.5, phi_deg = -0.3, kappa_deg = 20.0;  // axis frame E
  double height_m = 10.0;
  std::vector<double> ring_heights_m = {1.5, 5.0, 8.5};  // along the axis
  int images_per_ring = 16;
  double ring_radius_m = 12.0;  // camera distance from the axis
  double c_px = 4000.0;
  int width_px = 6000, height_px = 4000;
  double image_sigma_px = 0.3;
  int surface_points = 500;
  int control_points = 8;
  int check_points = 10;
  double control_sigma_m = 0.001;
  double max_incidence_deg = 70.0;  // a target seen more obliquely is not measured
  // Start values of the free cylinder parameters: truth + these offsets.
  double start_axis_offset_m = 0.03, start_radius_offset_m = 0.02, start_angle_offset_deg = 0.2;
  uint32_t seed = 13;
};
SimulatedBlock SimulateCylinderBlock(const CylinderBlockOptions& options);

}  // namespace uniat::adjust

#endif  // UNIAT_SIM_SIMULATE_OBJECT_SYSTEMS_H_
