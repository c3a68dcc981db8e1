// A convergent close-range block with known truth, for any frame-like taking
// model: rings of cameras around an object, all aimed at it, imaging points
// on the object, the ground and a surrounding cylindrical wall (wide-angle
// and fisheye cameras see all three; narrow ones mostly the object).
//
// Generic over the taking model F by its parameter names: each image sets
// X0 Y0 Z0 (m) and qw qx qy qz (R_object_from_image, which maps image
// vectors to object; the camera looks along −z'), the camera parameters come
// from `camera_truth` by name, everything else keeps F's defaults. Object
// system: X̄ = x (no U), metres, Z up, the object's centre above the origin.
//
// Datum: control points (σ `control_sigma_m`) on the wall and the ground;
// check points on the object. Start values: the truth perturbed by the σ
// below; camera parameters start at `camera_start` (by name).

#ifndef UNIAT_SIM_SIMULATE_CONVERGENT_H_
#define UNIAT_SIM_SIMULATE_CONVERGENT_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/simulate.h"
#include "models/model.h"

namespace uniat::adjust {

struct ConvergentBlockOptions {
  // Camera rings: one per height (m), `images_per_ring` cameras each, at
  // `ring_radius_m` from the Z axis, aimed at `target` (m) within
  // `aim_jitter_deg` (σ). Every other image is rolled by 90° about its axis
  // (camera self-calibration needs rolled images).
  std::vector<double> ring_heights_m = {2.0, 3.5};
  int images_per_ring = 8;
  double ring_radius_m = 3.5;
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, 0.5);
  double aim_jitter_deg = 2.0;
  // Points: uniformly in the object box (centre, half sizes), on the
  // ground disc Z = 0 (radius), on the wall cylinder (radius, height).
  Eigen::Vector3d object_centre = Eigen::Vector3d(0.0, 0.0, 0.5);
  Eigen::Vector3d object_half_size = Eigen::Vector3d(0.6, 0.6, 0.5);
  int object_points = 120;
  double ground_radius_m = 6.0;
  int ground_points = 150;
  double wall_radius_m = 7.0, wall_height_m = 3.0;
  int wall_points = 200;
  double control_sigma_m = 0.001;  // 8 on the wall, 4 on the ground
  int check_points = 6;            // object points used as checks
  // The camera: observed unit, image format, parameters by name.
  std::string camera_id = "cam";
  std::string unit = "px";
  Eigen::Vector4d extent = Eigen::Vector4d(-800.0, -600.0, 800.0, 600.0);
  std::map<std::string, double> camera_truth;
  std::map<std::string, double> camera_start;  // missing names start at the truth
  std::vector<std::string> free_camera_params;  // the project's "free" list
  double image_sigma = 0.3;                      // observed units
  // Start values: truth perturbed by these σ.
  double start_position_sigma_m = 0.05;
  double start_angle_sigma_deg = 1.0;
  double start_point_sigma_m = 0.05;
  uint32_t seed = 1;
};

// False (with *error) if F lacks X0 Y0 Z0 qw qx qy qz or a camera parameter
// named in the options. Points seen by fewer than two images are dropped.
bool SimulateConvergentBlock(const ConvergentBlockOptions& options,
                             std::shared_ptr<const models::TakingModel> F, SimulatedBlock* sim,
                             std::string* error);

}  // namespace uniat::adjust

#endif  // UNIAT_SIM_SIMULATE_CONVERGENT_H_
