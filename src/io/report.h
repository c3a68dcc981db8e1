// The adjustment's outputs, each written atomically into the output folder:
//
//   report.md      for a person: summary, per-image and per-camera
//                  statistics, check points, flagged observations, solver
//   report.json    for programs: sigma0, iterations, initial_cost,
//                  final_cost (½Σr² of the whitened residuals, as Ceres
//                  reports them), rms_image_residual, check_points
//                  {count, rmse_x, rmse_y, rmse_z}, images [{id,
//                  observations, rms}], ...
//   images.txt     id X0 Y0 Z0 omega phi kappa σX0 σY0 σZ0 σω σφ σκ
//                  (angles in the project's unit)
//   points.txt     id X Y Z σX σY σZ kind rays max_angle (σ in the datum
//                  of the report; max_angle: largest intersection angle, deg)
//   residuals.txt  image point vx vy normalised flag r_x r_y w_x w_y
//                  (redundancy numbers, normalized residuals)
//   points_cartesian.txt  id x y z kind: the points as x = U(X̄), written
//                  when the object system is not cartesian (developed
//                  cylinder coordinates, UTM, ...)

#ifndef UNIAT_IO_REPORT_H_
#define UNIAT_IO_REPORT_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "adjust/adjustment.h"
#include "io/project.h"

namespace uniat::io {

// How far beyond the RPC validity box |P|, |L|, |H| <= 1 a point may lie
// before the report warns (models::RpcModel::InValidityBox's margin).
inline constexpr double kRpcValidityMargin = 0.1;

// One line per observation of a point outside its RPC image's validity box
// (normalised coordinates beyond ±(1 + margin)), at the points' current X̄:
// "point P12 lies outside image 105's RPC validity box (|H| = 1.230):
// extrapolated" (P latitude, L longitude, H height, the largest). Images of
// other taking models give none. report.md lists them (and counts them in
// its summary when the block has an RPC image); report.json has them as
// "rpc_validity_warnings".
std::vector<std::string> RpcValidityWarnings(const adjust::Block& block,
                                             double margin = kRpcValidityMargin);

// Wall times of a run beyond the adjustment's own (report.json "timing").
struct RunTiming {
  double read_s = 0.0;   // reading the project
  double write_s = 0.0;  // writing the output files before report.json
};

nlohmann::json ReportJson(const Project& project, const adjust::AdjustOptions& options,
                          const adjust::AdjustResult& result, const RunTiming& timing = {});
std::string ReportMarkdown(const Project& project, const adjust::AdjustOptions& options,
                           const adjust::AdjustResult& result);

// Creates `dir` if needed and writes all outputs; refuses to write over the
// project's own input files. Throws std::runtime_error. Returns the names of
// the files written (in `dir`).
std::vector<std::string> WriteAdjustmentOutputs(const std::string& dir, const Project& project,
                            const adjust::AdjustOptions& options,
                            const adjust::AdjustResult& result, double read_seconds = 0.0);

// Per point: the rays (image observations at the solution) and the largest
// angle between two of them (rad; 0 with fewer than two rays), from the
// images' projection centres in the object system X̄.
struct PointGeometry {
  int rays = 0;
  double max_angle = 0.0;
};
std::vector<PointGeometry> PointRayGeometry(const adjust::Block& block, const adjust::AdjustResult& result);

}  // namespace uniat::io

#endif  // UNIAT_IO_REPORT_H_
