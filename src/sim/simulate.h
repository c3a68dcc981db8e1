// Synthetic blocks with known truth: `uniat simulate` and the adjustment's
// tests (truth -> noisy observations -> perturbed start values -> adjust ->
// compare with the truth).

#ifndef UNIAT_SIM_SIMULATE_H_
#define UNIAT_SIM_SIMULATE_H_

#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include "adjust/block.h"

namespace uniat::adjust {

// An aerial frame block: strips along X, a digital frame camera with Brown
// distortion, tie points over rolling terrain, ground control at the block's
// corners and edges, check points inside, GNSS projection-centre priors.
struct FrameBlockOptions {
  int strips = 3;
  int images_per_strip = 8;
  double forward_overlap = 0.6;
  double side_overlap = 0.3;
  double flying_height_m = 1500.0;  // above the mean terrain
  double terrain_min_m = 0.0, terrain_max_m = 200.0;
  double c_mm = 100.0;
  double pixel_mm = 0.006;
  int width_px = 11000, height_px = 7500;
  double xp_H_px = 12.0, yp_H_px = -8.0;
  double k1 = -3.0e-11, k2 = 1.5e-19, k3 = 0.0, p1 = 2.0e-8, p2 = -1.0e-8;  // px^-2, px^-4, px^-1
  double image_sigma_px = 0.5;
  int tie_points = 600;        // scattered over the block
  double control_sigma_m = 0.02;
  int check_points = 12;
  bool gnss = true;
  double gnss_sigma_m = 0.05;
  // Start values: truth perturbed by these σ.
  double start_position_sigma_m = 3.0;
  double start_angle_sigma_deg = 0.3;
  double start_point_sigma_m = 1.0;
  uint32_t seed = 1;
};

struct SimulatedBlock {
  Block block;  // start values, noisy observations, control, priors
  Block truth;  // the true values (same images, cameras, points, in order)
  std::string description;
};

SimulatedBlock SimulateFrameBlock(const FrameBlockOptions& options);

// The parts of a simulation, for blocks built on the frame block's layout
// (utm-block, two-media) or on their own (cylinder):

// The true cameras, images and points of a frame block (no observations).
Block FrameBlockTruth(const FrameBlockOptions& options, std::mt19937* random);

// How a truth is observed and its start values perturbed.
struct ObservationOptions {
  double image_sigma = 0.5;  // observed units
  double control_sigma_m = 0.02;
  bool gnss = true;  // priors on X0 Y0 Z0 of every image (taking models that have them)
  double gnss_sigma_m = 0.05;
  double start_position_sigma_m = 3.0;
  double start_angle_sigma_deg = 0.3;
  double start_point_sigma_m = 1.0;
};
ObservationOptions ObservationOptionsOf(const FrameBlockOptions& options);

// Projects every point of `truth` through every image's chain, keeps those
// inside the format and points seen at least twice, adds noise, perturbs
// start values (points; images' X0 Y0 Z0 and qw qx qy qz by name), draws
// control coordinates and GNSS priors. `accept(point, image)` (may be empty)
// may refuse an observation the geometry hides (the far side of a cylinder).
SimulatedBlock ObserveTruth(Block truth, const ObservationOptions& options, std::mt19937* random,
                            const std::function<bool(const ObjectPoint&, const Image&)>& accept = {});

}  // namespace uniat::adjust

#endif  // UNIAT_SIM_SIMULATE_H_
