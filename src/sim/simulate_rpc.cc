#include "sim/simulate_rpc.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "models/transforms/map_projection_transform.h"
#include "models/taking/rpc_model.h"

namespace uniat::adjust {
namespace {

using RK = models::RpcKernel;
constexpr int kTerms = RK::kNumTerms;

struct Sample {
  Eigen::Vector3d x;   // lat deg, lon deg, h m
  Eigen::Vector2d xp;  // line, sample px
};

// Samples the target on an n × n × nh grid; `half_step` shifts the nodes by
// half a step (and uses one node fewer per axis): the check grid.
bool SampleGrid(const std::function<bool(const Eigen::Vector3d&, Eigen::Vector2d*)>& target,
                const models::ObjectTransform& U, const std::vector<double>& Up, double cE,
                double cN, double a, double h_min, double h_max, int n, int nh, bool half_step,
                std::vector<Sample>* out, std::string* error) {
  const int m = half_step ? n - 1 : n, mh = half_step ? std::max(nh - 1, 1) : nh;
  const double step = 2.0 * a / (n - 1), step_h = nh > 1 ? (h_max - h_min) / (nh - 1) : 0.0;
  const double off = half_step ? 0.5 : 0.0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      for (int k = 0; k < mh; ++k) {
        const Eigen::Vector3d Xbar(cE - a + (i + off) * step, cN - a + (j + off) * step,
                                   h_min + (k + (nh > 1 ? off : 0.0)) * step_h);
        Sample s;
        if (!U.Apply(Up.data(), nullptr, Xbar, &s.x) || !target(Xbar, &s.xp)) {
          std::ostringstream e;
          e.precision(10);
          e << "RPC fit: the target fails at grid node E " << Xbar[0] << " N " << Xbar[1]
            << " h " << Xbar[2];
          *error = e.str();
          return false;
        }
        out->push_back(s);
      }
    }
  }
  return true;
}

// One ratio r = Σ a_i T_i / Σ b_i T_i (b_0 = 1) fitted to normalised values.
bool FitRatio(const std::vector<std::array<double, kTerms>>& T, const std::vector<double>& r,
              const RpcFitOptions& o, double* num, double* den) {
  const int n = static_cast<int>(T.size());
  constexpr int kUnknowns = 2 * kTerms - 1;  // a_0..a_19, b_1..b_19
  std::vector<double> w(n, 1.0);
  for (int pass = 0; pass <= o.reweight; ++pass) {
    Eigen::MatrixXd A(n, kUnknowns);
    Eigen::VectorXd y(n);
    for (int k = 0; k < n; ++k) {
      const double sw = std::sqrt(w[k]);
      for (int i = 0; i < kTerms; ++i) A(k, i) = sw * T[k][i];
      for (int i = 1; i < kTerms; ++i) A(k, kTerms + i - 1) = -sw * r[k] * T[k][i];
      y[k] = sw * r[k];
    }
    Eigen::MatrixXd N = A.transpose() * A;
    const double lambda = o.tikhonov * N.diagonal().mean();
    N.diagonal().array() += lambda;
    const Eigen::VectorXd solution = N.ldlt().solve(A.transpose() * y);
    if (!solution.allFinite()) return false;
    for (int i = 0; i < kTerms; ++i) num[i] = solution[i];
    den[0] = 1.0;
    for (int i = 1; i < kTerms; ++i) den[i] = solution[kTerms + i - 1];
    for (int k = 0; k < n; ++k) {
      double D = 0.0;
      for (int i = 0; i < kTerms; ++i) D += den[i] * T[k][i];
      if (D == 0.0) return false;
      w[k] = 1.0 / (D * D);
    }
  }
  return true;
}

}  // namespace

bool FitRpc(const std::function<bool(const Eigen::Vector3d&, Eigen::Vector2d*)>& target,
            const std::vector<double>& Up, double cE, double cN, double a, double h_min,
            double h_max, const RpcFitOptions& o, RpcFitResult* result, std::string* error) {
  const std::unique_ptr<models::ObjectTransform> U = models::MakeUtmGeodeticTransform();
  std::vector<Sample> grid, check;
  if (o.grid_horizontal < 4 || o.grid_height < 2) {
    *error = "RPC fit: the grid needs at least 4 × 4 × 2 nodes";
    return false;
  }
  if (!SampleGrid(target, *U, Up, cE, cN, a, h_min, h_max, o.grid_horizontal, o.grid_height,
                  false, &grid, error) ||
      !SampleGrid(target, *U, Up, cE, cN, a, h_min, h_max, o.grid_horizontal, o.grid_height,
                  true, &check, error)) {
    return false;
  }
  // Offsets and scales: centre and half range of the grid.
  Eigen::Vector3d lo = grid[0].x, hi = grid[0].x;
  Eigen::Vector2d lo2 = grid[0].xp, hi2 = grid[0].xp;
  for (const Sample& s : grid) {
    lo = lo.cwiseMin(s.x);
    hi = hi.cwiseMax(s.x);
    lo2 = lo2.cwiseMin(s.xp);
    hi2 = hi2.cwiseMax(s.xp);
  }
  std::vector<double>& p = result->params;
  p.assign(RK::kNumParams, 0.0);
  p[RK::kLineOff] = 0.5 * (lo2[0] + hi2[0]);
  p[RK::kSampOff] = 0.5 * (lo2[1] + hi2[1]);
  p[RK::kLatOff] = 0.5 * (lo[0] + hi[0]);
  p[RK::kLongOff] = 0.5 * (lo[1] + hi[1]);
  p[RK::kHeightOff] = 0.5 * (lo[2] + hi[2]);
  p[RK::kLineScale] = 0.5 * (hi2[0] - lo2[0]);
  p[RK::kSampScale] = 0.5 * (hi2[1] - lo2[1]);
  p[RK::kLatScale] = 0.5 * (hi[0] - lo[0]);
  p[RK::kLongScale] = 0.5 * (hi[1] - lo[1]);
  p[RK::kHeightScale] = 0.5 * (hi[2] - lo[2]);
  for (int q = RK::kLineScale; q <= RK::kHeightScale; ++q) {
    if (!(p[q] > 0.0)) {
      *error = "RPC fit: the grid is degenerate (a zero range)";
      return false;
    }
  }
  std::vector<std::array<double, kTerms>> T(grid.size());
  std::vector<double> r_line(grid.size()), r_sample(grid.size());
  for (size_t k = 0; k < grid.size(); ++k) {
    double PLH[3];
    RK::Normalise(p.data(), grid[k].x.data(), PLH);
    RK::Terms(PLH, T[k].data());
    r_line[k] = (grid[k].xp[0] - p[RK::kLineOff]) / p[RK::kLineScale];
    r_sample[k] = (grid[k].xp[1] - p[RK::kSampOff]) / p[RK::kSampScale];
  }
  if (!FitRatio(T, r_line, o, &p[RK::kLineNum], &p[RK::kLineDen]) ||
      !FitRatio(T, r_sample, o, &p[RK::kSampNum], &p[RK::kSampDen])) {
    *error = "RPC fit: singular normal equations";
    return false;
  }
  double max_error = 0.0, sum2 = 0.0;
  for (const Sample& s : check) {
    Eigen::Vector2d xp;
    if (!RK::Project(p.data(), s.x.data(), xp.data())) {
      *error = "RPC fit: a denominator vanishes at a check node";
      return false;
    }
    const Eigen::Vector2d e = xp - s.xp;
    max_error = std::max(max_error, e.cwiseAbs().maxCoeff());
    sum2 += e.squaredNorm();
  }
  result->max_error_px = max_error;
  result->rms_error_px = std::sqrt(sum2 / (2.0 * check.size()));
  result->check_points = static_cast<int>(check.size());
  return true;
}

SimulatedRpcPair SimulateRpcPair(const RpcPairOptions& o) {
  const PushbroomPairOptions& pb = o.pushbroom;
  SimulatedBlock pushbroom = SimulatePushbroomPair(pb);
  if (pushbroom.truth.images.size() != 2) {
    throw std::runtime_error("rpc-pair: expected the pushbroom pair's two images");
  }
  std::shared_ptr<const models::ObjectTransform> U = models::MakeUtmGeodeticTransform();
  std::vector<double> Up = U->DefaultParams();
  Up[U->ParamIndex("zone")] = pb.zone;
  Up[U->ParamIndex("north")] = pb.north ? 1.0 : 0.0;
  auto F = std::make_shared<models::RpcModel>(o.affine);

  SimulatedRpcPair out;
  SimulatedBlock& sim = out.sim;
  Camera sat;
  sat.id = "sat";
  sat.unit = "px";
  sat.extent = pushbroom.truth.cameras[0].extent;
  sim.truth.cameras = {sat};
  sim.block.cameras = {sat};
  for (int k = 0; k < 2; ++k) {
    const models::ImageChain& truth_chain = pushbroom.truth.images[k].chain;
    const std::array<double, 6>& b = o.bias[k];
    // The file: M⁻¹(p_k − a).
    Eigen::Matrix2d M;
    M << 1.0 + b[2], b[1], b[5], 1.0 + b[4];
    const Eigen::Matrix2d M_inv = M.inverse();
    const Eigen::Vector2d shift(b[0], b[3]);
    auto target = [&](const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp) {
      Eigen::Vector2d p;
      if (!truth_chain.Project(Xbar, &p)) return false;
      *xp = M_inv * (p - shift);
      return true;
    };
    RpcFitResult fit;
    std::string error;
    if (!FitRpc(target, Up, pb.centre_easting_m, pb.centre_northing_m, o.fit_half_size_m,
                pb.terrain_min_m, pb.terrain_max_m, o.fit, &fit, &error)) {
      throw std::runtime_error("rpc-pair: image " + pushbroom.truth.images[k].id + ": " + error);
    }
    std::vector<double> truth_params = fit.params;
    for (int i = 0; i < RK::kNumBiasParams; ++i) truth_params[i] = b[i];
    Image image;
    image.id = pushbroom.truth.images[k].id;
    image.camera = 0;
    image.chain = models::ImageChain({{U, Up}}, {F, truth_params}, {});
    sim.truth.images.push_back(image);
    image.chain = models::ImageChain({{U, Up}}, {F, fit.params}, {});  // start: bias 0
    sim.block.images.push_back(image);
    out.fits.push_back(fit);
  }
  sim.truth.points = pushbroom.truth.points;
  sim.block.points = pushbroom.block.points;
  for (Block* block : {&sim.truth, &sim.block}) {
    block->height_min = pushbroom.block.height_min;
    block->height_max = pushbroom.block.height_max;
  }
  // Observations of the same points through the RPC + β, exactly, + noise.
  std::mt19937 rng(o.noise_seed != 0 ? o.noise_seed : pb.seed + 1000u);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (const Observation& obs : pushbroom.block.observations) {
    Observation o2 = obs;
    Eigen::Vector2d xp;
    if (!sim.truth.images[obs.image].chain.Project(sim.truth.points[obs.point].Xbar, &xp)) {
      throw std::runtime_error("rpc-pair: the RPC fails at point " +
                               sim.truth.points[obs.point].id);
    }
    o2.xp = xp + pb.image_sigma_px * Eigen::Vector2d(gauss(rng), gauss(rng));
    o2.sigma = Eigen::Vector2d::Constant(pb.image_sigma_px);
    sim.block.observations.push_back(o2);
  }

  std::ostringstream d;
  d.precision(6);
  d << "rpc-pair: the pushbroom pair (+/-" << pb.roll_deg << " deg from " << pb.altitude_m / 1000.0
    << " km, " << pb.lines << " x " << pb.samples << " px, UTM zone " << pb.zone
    << (pb.north ? "N" : "S") << ", heights " << pb.terrain_min_m << "-" << pb.terrain_max_m
    << " m) delivered as RPC00B fitted on a " << o.fit.grid_horizontal << "x"
    << o.fit.grid_horizontal << "x" << o.fit.grid_height << " grid over +/-" << o.fit_half_size_m
    << " m (fit error max " << std::max(out.fits[0].max_error_px, out.fits[1].max_error_px)
    << " px), shifted by -bias; bias (line_a0 line_a_sample line_a_line sample_b0 sample_b_sample "
       "sample_b_line)";
  for (int k = 0; k < 2; ++k) {
    d << " " << sim.truth.images[k].id << " (";
    for (int i = 0; i < 6; ++i) d << (i ? " " : "") << o.bias[k][i];
    d << ")";
  }
  d << "; " << (o.affine ? "rpc-affine" : "rpc") << ", sigma = " << pb.image_sigma_px << " px, "
    << pb.control_points << " GCPs (" << pb.control_sigma_m << " m), " << pb.check_points
    << " check points, " << pb.tie_points << " tie points, seed " << pb.seed;
  sim.description = d.str();
  return out;
}

}  // namespace uniat::adjust
