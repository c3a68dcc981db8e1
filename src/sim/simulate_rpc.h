// `uniat simulate rpc-pair`: the pushbroom pair of simulate_satellite.h
// delivered as RPC00B rational polynomials fitted to it, with a known
// image-space bias (Grodecki & Dial) that the adjustment must recover.
//
// Fit (FitRpc, terrain-independent): a grid of nE × nN × nh ground points
// over the scene (UTM E, N within ±fit_half_size of the centre, heights
// terrain_min..terrain_max) -> lat lon h by the "utm-geodetic" U ->
// target (line, sample) px. Offsets/scales: the grid's centre and half
// range in lat, lon, h and in line, sample. Line and sample are solved
// separately from the linearised equations in the normalised r = (x − OFF)/SCALE
//   Σ a_i T_i − r Σ_{i>=1} b_i T_i = r          (b_1 = 1; T the 20 RPC00B terms)
// by least squares with Tikhonov regularisation λ·|(a, b)|², then
// reweighted by 1/D² (D = Σ b_i T_i of the previous pass) `reweight` times.
// The fit error is measured at a check grid between the fit grid's nodes.
//
// The delivery (SimulateRpcPair): image k's true projection is the
// pushbroom truth p_k(X̄). Its bias (line_a0, line_a_sample, line_a_line,
// sample_b0, sample_b_sample, sample_b_line) = β_k, x' = M r + a with
// M = I + [[a_line, a_sample], [b_line, b_sample]], a = (a0, b0). The
// file's RPC is fitted to M⁻¹(p_k − a): the truth shifted by −bias, so
// file RPC + β_k reproduces the truth to the fit error. The observations
// are recomputed through the RPC model with β_k exactly + N(0, σ) noise
// (the same points, images and noise level as the pushbroom pair); GCPs,
// check points and start values are the pushbroom pair's. U =
// "utm-geodetic" (points in UTM E N h, ellipsoidal). The block's images
// start with bias 0; `truth` holds β_k.

#ifndef UNIAT_SIM_SIMULATE_RPC_H_
#define UNIAT_SIM_SIMULATE_RPC_H_

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "sim/simulate.h"
#include "sim/simulate_satellite.h"

namespace uniat::adjust {

struct RpcFitOptions {
  int grid_horizontal = 15;  // nE = nN
  int grid_height = 7;       // nh
  double tikhonov = 1e-12;   // λ, relative to the normal equations' mean diagonal
  int reweight = 2;          // passes reweighted by 1/D²
};

struct RpcFitResult {
  std::vector<double> params;  // the 96 "rpc" parameters, bias zero
  double max_error_px = 0.0;   // at the check grid, over line and sample
  double rms_error_px = 0.0;
  int check_points = 0;
};

// Fits an RPC00B to `target` (X̄ = UTM E N h -> (line, sample) px, false
// where it fails) over E in centre_E ± half_size, N likewise, h in
// [h_min, h_max]. `utm_geodetic_params`: the "utm-geodetic" U's
// parameters (zone, north). Returns false (error set) if the target
// fails at a grid node or the normal equations are singular.
bool FitRpc(const std::function<bool(const Eigen::Vector3d&, Eigen::Vector2d*)>& target,
            const std::vector<double>& utm_geodetic_params, double centre_E, double centre_N,
            double half_size, double h_min, double h_max, const RpcFitOptions& options,
            RpcFitResult* result, std::string* error);

struct RpcPairOptions {
  PushbroomPairOptions pushbroom;  // the scene (its defaults but fewer GCPs and tie points)
  RpcFitOptions fit;
  double fit_half_size_m = 28000.0;  // the fit domain (covers the points at ±26 km)
  // β per image: line_a0 (px), line_a_sample, line_a_line, sample_b0 (px),
  // sample_b_sample, sample_b_line (model order).
  std::array<std::array<double, 6>, 2> bias = {{{4.0, 2.0e-5, -1.5e-5, -3.0, 1.0e-5, 2.5e-5},
                                               {-2.5, -1.0e-5, 2.0e-5, 1.5, -2.0e-5, 1.0e-5}}};
  bool affine = true;  // camera "rpc-affine" (all six free), else "rpc" (shifts only)
  uint32_t noise_seed = 0;  // the observations' noise; 0: pushbroom.seed + 1000
  RpcPairOptions() {
    pushbroom.control_points = 5;
    pushbroom.tie_points = 150;
  }
};

struct SimulatedRpcPair {
  SimulatedBlock sim;              // block: bias 0; truth: bias β
  std::vector<RpcFitResult> fits;  // per image, the file RPC's fit
};

// Throws std::runtime_error if a fit fails.
SimulatedRpcPair SimulateRpcPair(const RpcPairOptions& options);

}  // namespace uniat::adjust

#endif  // UNIAT_SIM_SIMULATE_RPC_H_
