#include "io/report.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "adjust/compare.h"
#include "io/atomic_file.h"
#include "universal/chain.h"
#include "models/rotation.h"
#include "models/rotation_convention.h"

namespace uniat::io {
namespace {

// The reader's warnings, then the adjustment's (start-value plausibility).
std::vector<std::string> AllWarnings(const Project& project, const adjust::AdjustResult& r) {
  std::vector<std::string> all = project.warnings;
  all.insert(all.end(), r.warnings.begin(), r.warnings.end());
  return all;
}

// "table (exact)", "table, 12 segments", "direct" or "rigorous".
std::string EvaluationText(const adjust::AdjustResult& r, size_t j) {
  if (j >= r.evaluation.size() || (r.segments[j] == 0 && r.evaluation[j].reason.empty())) {
    return "rigorous";
  }
  const models::EvaluationChoice& c = r.evaluation[j];
  if (!c.table) return "direct";
  if (c.exact) return "table (exact)";
  return "table, " + std::to_string(r.segments[j]) + (r.segments[j] == 1 ? " segment" : " segments");
}

std::string ObjectSystemText(const std::vector<models::Stage<models::ObjectTransform>>& U) {
  if (U.empty()) return "cartesian (identity)";
  std::string out;
  for (size_t i = 0; i < U.size(); ++i) out += (i ? " ∘ " : "") + U[U.size() - 1 - i].model->name();
  return out;
}

const std::vector<models::Stage<models::ObjectTransform>>& BlockObjectSystem(
    const adjust::Block& block) {
  static const std::vector<models::Stage<models::ObjectTransform>> kNone;
  return block.images.empty() ? kNone : block.images[0].chain.U();
}

std::string AngleName(AngleUnit unit) {
  return unit == AngleUnit::kDeg ? "deg" : unit == AngleUnit::kGon ? "gon" : "rad";
}

// The rotation angles (file unit, the project's convention) of an image's
// taking model, or false if it has no quaternion.
bool ImageAngles(const adjust::Image& image, AngleUnit unit, models::RotationConvention convention,
                 double* opk) {
  const auto& F = image.chain.F();
  const int qw = F.model->ParamIndex("qw");
  if (qw < 0) return false;
  models::AnglesFromQuaternion(convention, &F.params[qw], opk);
  for (int i = 0; i < 3; ++i) opk[i] /= RadiansPer(unit);
  return true;
}

// An image parameter as the files give it: angles (unit "rad") in the
// project's angle unit, the unit named.
struct ImageParamForFiles {
  adjust::ParamEstimate estimate;
  std::string unit;
};

// The image parameters for the reports: for an image without a row in
// images.txt (no rotation of its own: a pushbroom), its adjusted centre
// first (the taking model's centre parameters, in X̄ as the files give
// centres, σ in metres along x as for images.txt); then the free
// image-scope parameters beyond centre and rotation (AdjustResult).
std::vector<ImageParamForFiles> ImageParamsForFiles(const Project& project,
                                                    const adjust::Block& block,
                                                    const adjust::AdjustResult& r) {
  std::vector<ImageParamForFiles> out;
  const std::string xbar_unit = "object system";
  for (size_t j = 0; j < block.images.size() && j < r.image_position_sigma.size(); ++j) {
    const adjust::Image& image = block.images[j];
    double opk[3];
    if (ImageAngles(image, project.angle_unit, project.rotation, opk)) continue;  // it has its row
    const Eigen::Vector3d centre = adjust::ObjectCentre(image);
    std::array<int, 3> index;
    if (!centre.allFinite() ||
        !CentreParams(*image.chain.F().model, image.chain.F().params, &index)) {
      continue;
    }
    for (int a = 0; a < 3; ++a) {
      const models::ParamInfo& info = image.chain.F().model->params_info()[index[a]];
      const double sigma = r.image_position_sigma[j][a];
      out.push_back({{image.id, info.name, centre[a], sigma, sigma > 0.0},
                     models::CentresAreCartesian(image.chain.U()) ? info.unit : xbar_unit});
    }
  }
  for (const adjust::ParamEstimate& p : r.image_params) {
    ImageParamForFiles e{p, ""};
    const int j = block.FindImage(p.block);
    const int q = j < 0 ? -1 : block.images[j].chain.F().model->ParamIndex(p.name);
    if (q >= 0) {
      e.unit = block.images[j].chain.F().model->params_info()[q].unit;
      if (e.unit == "rad") {
        e.estimate.value /= RadiansPer(project.angle_unit);
        e.estimate.sigma /= RadiansPer(project.angle_unit);
        e.unit = AngleName(project.angle_unit);
      }
    }
    out.push_back(e);
  }
  return out;
}

const char* KindName(adjust::PointKind kind) {
  return kind == adjust::PointKind::kControl ? "control"
         : kind == adjust::PointKind::kCheck ? "check"
                                             : "tie";
}

// Whether an image's model is valid only in a domain (an RPC's validity box).
bool HasValidityDomainImage(const adjust::Block& block) {
  for (const auto& image : block.images) {
    if (image.chain.F().model->has_validity_domain()) return true;
  }
  return false;
}

// The bias terms of each image whose model has them (TakingModel::
// bias_params: an RPC's six), by name; their σ are not in AdjustResult,
// which reports σ only for centres and rotations.
nlohmann::json BiasJson(const adjust::Block& block) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& image : block.images) {
    const auto& F = image.chain.F();
    const std::vector<int> bias = F.model->bias_params();
    if (bias.empty()) continue;
    nlohmann::json row = {{"image", image.id}};
    for (const int q : bias) row[F.model->params_info()[q].name] = F.params[q];
    out.push_back(row);
  }
  return out;
}

}  // namespace

// Points outside the validity domain of an image's model
// (TakingModel::InValidityDomain), one line per observation.
std::vector<std::string> RpcValidityWarnings(const adjust::Block& block, double margin) {
  std::vector<std::string> out;
  for (const adjust::Observation& o : block.observations) {
    const adjust::Image& image = block.images[o.image];
    const models::TakingModel& F = *image.chain.F().model;
    if (!F.has_validity_domain()) continue;
    const adjust::ObjectPoint& point = block.points[o.point];
    Eigen::Vector3d x;  // F's input
    if (!models::CentreToCartesian(image.chain.U(), point.Xbar, &x)) continue;
    std::string where;
    if (F.InValidityDomain(image.chain.F().params.data(), x, margin, &where)) continue;
    out.push_back("point " + point.id + " lies outside image " + image.id + "'s " + where +
                  ": extrapolated");
  }
  return out;
}

// How far the block's object system is from the reference (null without one).
nlohmann::json ReferenceJson(const Project& project) {
  if (project.reference_object_system.empty()) return nullptr;
  const adjust::ObjectSystemDifference d =
      adjust::CompareObjectSystems(project.block, project.reference_object_system);
  return {{"reference", ObjectSystemText(project.reference_object_system)},
          {"points", d.points},
          {"rms_horizontal", d.rms_horizontal},
          {"max_horizontal", d.max_horizontal},
          {"rms_vertical", d.rms_vertical},
          {"max_vertical", d.max_vertical},
          {"scale", d.scale},
          {"error", d.error}};
}

// The image corrections G of a camera (from its first image): each model's
// name and whether it corrects the ideal point (forward) or the
// observation (backward).
std::vector<std::pair<std::string, bool>> CameraCorrections(const adjust::Block& block,
                                                            const std::string& camera_id) {
  const int c = block.FindCamera(camera_id);
  for (const adjust::Image& image : block.images) {
    if (image.camera != c) continue;
    std::vector<std::pair<std::string, bool>> out;
    for (const auto& g : image.chain.G()) {
      out.push_back({g.model->name(), g.model->corrects_observation()});
    }
    return out;
  }
  return {};
}

std::string CorrectionsText(const adjust::Block& block, const std::string& camera_id) {
  std::string text;
  for (const auto& [name, backward] : CameraCorrections(block, camera_id)) {
    text += (text.empty() ? "" : ", ") + name +
            (backward ? " (backward: corrects the observation)" : " (forward)");
  }
  return text.empty() ? "none" : text;
}

// The distance observations (scale bars): measured, adjusted, v, v/σ.
nlohmann::json DistancesJson(const adjust::Block& block, const adjust::AdjustResult& r) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < block.distances.size() && k < r.distances.size(); ++k) {
    const adjust::DistanceObservation& d = block.distances[k];
    out.push_back({{"point1", block.points[d.point1].id},
                   {"point2", block.points[d.point2].id},
                   {"distance", d.distance},
                   {"sigma", d.sigma},
                   {"adjusted", r.distances[k].adjusted},
                   {"v", r.distances[k].v},
                   {"normalized", r.distances[k].normalized}});
  }
  return out;
}

std::vector<PointGeometry> PointRayGeometry(const adjust::Block& block, const adjust::AdjustResult& r) {
  std::vector<std::vector<Eigen::Vector3d>> rays(block.points.size());
  std::vector<Eigen::Vector3d> centre(block.images.size());
  for (size_t j = 0; j < block.images.size(); ++j) centre[j] = adjust::ObjectCentre(block.images[j]);
  for (size_t k = 0; k < block.observations.size(); ++k) {
    if (k >= r.observations.size() || !r.observations[k].valid) continue;
    const adjust::Observation& o = block.observations[k];
    const Eigen::Vector3d d = centre[o.image] - block.points[o.point].Xbar;
    rays[o.point].push_back(d.allFinite() && d.norm() > 0.0 ? d.normalized() : Eigen::Vector3d::Zero());
  }
  std::vector<PointGeometry> out(block.points.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    out[i].rays = static_cast<int>(rays[i].size());
    double min_cos = 1.0;
    for (size_t a = 0; a < rays[i].size(); ++a) {
      for (size_t b = a + 1; b < rays[i].size(); ++b) {
        if (rays[i][a].isZero() || rays[i][b].isZero()) continue;
        min_cos = std::min(min_cos, rays[i][a].dot(rays[i][b]));
      }
    }
    out[i].max_angle = std::acos(std::max(-1.0, std::min(1.0, min_cos)));
  }
  return out;
}

void DistancesMarkdown(const adjust::Block& block, const adjust::AdjustResult& r,
                       std::ostream& md) {
  if (block.distances.empty()) return;
  md << "\n## Distances\n\nv = measured − adjusted (object units).\n\n"
        "| point 1 | point 2 | measured | σ | adjusted | v | v/σ |\n"
        "|---|---|---:|---:|---:|---:|---:|\n";
  for (size_t k = 0; k < block.distances.size() && k < r.distances.size(); ++k) {
    const adjust::DistanceObservation& d = block.distances[k];
    md << "| " << block.points[d.point1].id << " | " << block.points[d.point2].id << " | "
       << std::setprecision(10) << d.distance << " | " << std::setprecision(4) << d.sigma << " | "
       << std::setprecision(10) << r.distances[k].adjusted << " | " << std::setprecision(4)
       << r.distances[k].v << " | " << r.distances[k].normalized << " |\n";
  }
}

namespace {

nlohmann::json CheckPointsJson(const adjust::Block& block, const adjust::AdjustResult& r) {
  using nlohmann::json;
  json list = json::array();
  double sum3 = 0.0;
  for (const adjust::ObjectPoint& p : block.points) {
    if (p.kind != adjust::PointKind::kCheck) continue;
    const Eigen::Vector3d e = p.Xbar - p.reference;
    list.push_back({{"id", p.id}, {"dx", e[0]}, {"dy", e[1]}, {"dz", e[2]}});
  }
  const adjust::CheckPointStats& c = r.check_points;
  sum3 = c.rmse_x * c.rmse_x + c.rmse_y * c.rmse_y + c.rmse_z * c.rmse_z;
  return json{{"count", c.count},       {"rmse_x", c.rmse_x}, {"rmse_y", c.rmse_y},
              {"rmse_z", c.rmse_z},     {"rmse_3d", std::sqrt(sum3)},
              {"points", list}};
}

nlohmann::json ReliabilityJson(const adjust::Block& block, const adjust::AdjustResult& r) {
  using nlohmann::json;
  const adjust::ReliabilitySummary& rs = r.reliability;
  if (!rs.computed) return json{{"computed", false}};
  json snooped = json::array();
  for (int k : rs.snooped) {
    const adjust::Observation& o = block.observations[k];
    const adjust::ObservationResult& v = r.observations[k];
    snooped.push_back({{"image", block.images[o.image].id}, {"point", block.points[o.point].id},
                       {"w_x", v.w[0]}, {"w_y", v.w[1]}, {"r_x", v.r[0]}, {"r_y", v.r[1]}});
  }
  json removed = json::array();
  for (const adjust::AdjustResult::Removal& m : r.snooping_removed) {
    removed.push_back({{"image", m.image}, {"point", m.point}, {"abs_w", m.w}});
  }
  json components = json::array();
  for (const adjust::AdjustResult::VarianceComponent& g : r.variance_components) {
    components.push_back({{"group", g.group}, {"observations", g.observations}, {"vPv", g.vPv},
                          {"redundancy", g.redundancy},
                          {"redundancy_share", r.redundancy > 0 ? g.redundancy / r.redundancy : 0.0},
                          {"sigma_factor", g.sigma_factor}});
  }
  return json{{"computed", true},
              {"removed", removed},
              {"variance_components", components},
              {"variance_component_iterations", r.variance_component_iterations},
              {"alpha0", rs.alpha0},
              {"beta0", rs.beta0},
              {"critical_w", rs.critical_w},
              {"delta0", rs.delta0},
              {"global_test",
               {{"chi2", rs.chi2}, {"dof", r.redundancy}, {"alpha", rs.alpha_global},
                {"critical", rs.chi2_critical}, {"passed", rs.global_test_passed}}},
              {"sum_redundancy_numbers", rs.sum_redundancy},
              {"flagged", rs.flagged},
              {"snooped", snooped},
              {"max_abs_w", rs.max_abs_w},
              {"min_redundancy_number", rs.min_redundancy_number},
              {"mdb_max", rs.mdb_max},
              {"external_max", rs.external_max},
              {"seconds", rs.seconds}};
}

}  // namespace

nlohmann::json ReportJson(const Project& project, const adjust::AdjustOptions& options,
                          const adjust::AdjustResult& r, const RunTiming& timing) {
  using nlohmann::json;
  const adjust::Block& block = project.block;
  json images = json::array();
  for (size_t j = 0; j < r.images.size(); ++j) {
    images.push_back({{"id", r.images[j].id},
                      {"observations", r.images[j].observations},
                      {"rms", r.images[j].rms},
                      {"rms_normalized", r.images[j].rms_normalized},
                      {"flagged", r.images[j].flagged},
                      {"segments", r.segments[j]},
                      {"evaluation", EvaluationText(r, j)},
                      {"evaluation_reason", j < r.evaluation.size() ? r.evaluation[j].reason : ""}});
  }
  json cameras = json::array();
  for (const auto& c : r.cameras) {
    json corrections = json::array();
    for (const auto& [name, backward] : CameraCorrections(block, c.id)) {
      corrections.push_back({{"model", name}, {"corrects", backward ? "observation" : "ideal point"}});
    }
    cameras.push_back({{"id", c.id}, {"images", c.images}, {"observations", c.observations},
                       {"rms", c.rms}, {"corrections", corrections}});
  }
  json params = json::array();
  for (const auto& p : r.camera_params) {
    params.push_back({{"block", p.block}, {"name", p.name}, {"value", p.value}, {"sigma", p.sigma}, {"free", p.free}});
  }
  json image_params = json::array();
  for (const ImageParamForFiles& e : ImageParamsForFiles(project, block, r)) {
    const adjust::ParamEstimate& p = e.estimate;
    image_params.push_back({{"image", p.block}, {"name", p.name}, {"value", p.value},
                            {"sigma", p.sigma}, {"unit", e.unit}});
  }
  json flagged = json::array();
  for (int k : r.flagged) {
    const auto& o = block.observations[k];
    flagged.push_back({{"image", block.images[o.image].id},
                       {"point", block.points[o.point].id},
                       {"vx", r.observations[k].v[0]},
                       {"vy", r.observations[k].v[1]},
                       {"normalized", r.observations[k].normalized.cwiseAbs().maxCoeff()}});
  }
  const auto& s = r.summary;
  const std::vector<std::string> validity = RpcValidityWarnings(block);
  return json{
      {"uniat_report", 1},
      {"project", project.path},
      {"residual", adjust::ToString(r.residual)},
      {"robustify", adjust::ToString(r.loss)},
      {"datum", r.datum},
      {"warnings", AllWarnings(project, r)},
      {"rpc_validity_warnings", validity},
      {"rpc_bias", BiasJson(block)},
      {"sigma0", r.sigma0},
      {"redundancy", r.redundancy},
      {"observations", r.num_observations},
      {"unknowns", r.num_unknowns},
      {"iterations", static_cast<int>(s.iterations.size()) - 1},
      {"initial_cost", s.initial_cost},
      {"final_cost", s.final_cost},
      {"termination", ceres::TerminationTypeToString(s.termination_type)},
      {"usable", r.IsSolutionUsable()},
      {"seconds", r.seconds},
      {"rms_image_residual", r.rms_image_residual},
      {"rms_observed_residual", r.rms_observed_residual},
      {"rms_observed_vector", r.rms_observed_vector},
      {"distances", DistancesJson(block, r)},
      {"unit", block.cameras.empty() ? "" : block.cameras[0].unit},
      {"rms_image_point_2d", std::sqrt(2.0) * r.rms_image_residual},
      {"check_points", CheckPointsJson(block, r)},
      {"reliability", ReliabilityJson(block, r)},
      {"timing",
       {{"read_s", timing.read_s},
        {"solve_s", r.seconds},
        {"precision_s", r.precision_seconds},
        {"reliability_s", r.reliability.seconds},
        {"write_s", timing.write_s}}},
      {"images", images},
      {"cameras", cameras},
      {"parameters", params},
      {"image_parameters", image_params},
      {"flagged", flagged},
      {"flag_threshold", options.flag_threshold},
      {"covariance", r.covariance_message},
      {"object_system", ObjectSystemText(BlockObjectSystem(block))},
      {"reference_object_system", ReferenceJson(project)},
      {"table_builds", r.table_builds},
      {"table_refreshes", r.table_refreshes},
      {"solver",
       {{"linear_solver", options.linear_solver},
        {"preconditioner", options.preconditioner},
        {"num_iterations", options.num_iterations},
        {"num_threads", s.num_threads_used}}},
  };
}

namespace {

// The reliability section: the block's figures, the worst observations by
// |w|, and per image its smallest redundancy number and largest ∇0.
std::string ReliabilityMarkdown(const adjust::Block& block, const adjust::AdjustResult& r,
                                const std::string& unit) {
  std::ostringstream md;
  md << std::setprecision(4);
  const adjust::ReliabilitySummary& rs = r.reliability;
  md << "## Reliability\n\n";
  if (!rs.computed) {
    md << "Not computed (it needs the precision: " << r.covariance_message << ").\n\n";
    return md.str();
  }
  md << "| | |\n|---|---|\n"
     << "| global test of σ0 (χ², " << r.redundancy << " degrees of freedom, α " << rs.alpha_global
     << ") | vᵀPv " << rs.chi2 << (rs.global_test_passed ? " ≤ " : " > ") << rs.chi2_critical << ": "
     << (rs.global_test_passed ? "passed" : "rejected") << " |\n"
     << "| Σ redundancy numbers | " << rs.sum_redundancy << " (redundancy " << r.redundancy << ") |\n"
     << "| data snooping: α0, β0, critical |w|, δ0 | " << rs.alpha0 << ", " << rs.beta0 << ", "
     << rs.critical_w << ", " << rs.delta0 << " |\n"
     << "| observations above the critical |w| | " << rs.flagged << " |\n"
     << "| max |w| | " << rs.max_abs_w << " |\n"
     << "| smallest redundancy number | " << rs.min_redundancy_number << " |\n"
     << "| largest MDB ∇0 (of the controlled coordinates, r ≥ 0.001) | " << rs.mdb_max << " " << unit << " |\n"
     << "| largest external reliability δ̄0 | " << rs.external_max << " |\n\n";
  md << "### Variance components per observation group"
     << (r.variance_component_iterations > 0
             ? " (Förstner, iterated " + std::to_string(r.variance_component_iterations) + " times; "
               "σ̂ is the factor applied to the group's a-priori σ)"
             : " (σ̂ = sqrt(vᵀPv / Σr), one adjustment)")
     << "\n\n| group | observations | Σr | share of the redundancy | σ̂ |\n|---|---:|---:|---:|---:|\n";
  for (const adjust::AdjustResult::VarianceComponent& g : r.variance_components) {
    md << "| " << g.group << " | " << g.observations << " | " << g.redundancy << " | "
       << (r.redundancy > 0 ? g.redundancy / r.redundancy : 0.0) << " | " << g.sigma_factor << " |\n";
  }
  md << "\n";
  if (!r.snooping_removed.empty()) {
    md << "### Removed by iterated data snooping, in order\n\n| # | image | point | |w| |\n"
          "|---:|---|---|---:|\n";
    for (size_t q = 0; q < r.snooping_removed.size(); ++q) {
      const adjust::AdjustResult::Removal& m = r.snooping_removed[q];
      md << "| " << q + 1 << " | " << m.image << " | " << m.point << " | " << m.w << " |\n";
    }
    md << "\n";
  }
  // The largest |w| of an observation; NaN (an uncontrolled coordinate)
  // counts as none.
  const auto abs_w = [&](int k) {
    const Eigen::Vector2d& w = r.observations[k].w;
    return std::max(std::isnan(w[0]) ? -1.0 : std::abs(w[0]), std::isnan(w[1]) ? -1.0 : std::abs(w[1]));
  };
  std::vector<int> worst;
  for (size_t k = 0; k < r.observations.size(); ++k) {
    if (r.observations[k].valid && abs_w(static_cast<int>(k)) >= 0.0) worst.push_back(static_cast<int>(k));
  }
  const size_t shown = std::min<size_t>(10, worst.size());
  std::partial_sort(worst.begin(), worst.begin() + shown, worst.end(),
                    [&](int a, int b) { return abs_w(a) > abs_w(b); });
  md << "### Worst observations\n\n| image | point | w_x | w_y | r_x | r_y | ∇0_x | ∇0_y |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (size_t q = 0; q < shown; ++q) {
    const adjust::Observation& o = block.observations[worst[q]];
    const adjust::ObservationResult& v = r.observations[worst[q]];
    md << "| " << block.images[o.image].id << " | " << block.points[o.point].id << " | " << v.w[0]
       << " | " << v.w[1] << " | " << v.r[0] << " | " << v.r[1] << " | " << v.mdb[0] << " | "
       << v.mdb[1] << " |\n";
  }
  std::vector<double> min_r(block.images.size(), std::numeric_limits<double>::infinity());
  std::vector<double> max_mdb(block.images.size(), 0.0);
  for (size_t k = 0; k < r.observations.size(); ++k) {
    const adjust::ObservationResult& v = r.observations[k];
    if (!v.valid || !v.r.allFinite()) continue;
    const int j = block.observations[k].image;
    min_r[j] = std::min(min_r[j], v.r.minCoeff());
    for (int a = 0; a < 2; ++a) {
      if (std::isfinite(v.mdb[a])) max_mdb[j] = std::max(max_mdb[j], v.mdb[a]);
    }
  }
  md << "\n### Per image\n\n| image | smallest r | largest ∇0 (" << unit << ") |\n|---|---:|---:|\n";
  for (size_t j = 0; j < block.images.size(); ++j) {
    md << "| " << block.images[j].id << " | " << min_r[j] << " | " << max_mdb[j] << " |\n";
  }
  md << "\n";
  return md.str();
}

// The check points: RMSE and largest |Δ| per axis, the 3-D RMSE, and each
// point's Δ = adjusted − reference.
std::string CheckPointsMarkdown(const adjust::Block& block, const adjust::AdjustResult& r) {
  std::ostringstream md;
  md << std::setprecision(4);
  md << "## Check points\n\n";
  if (r.check_points.count == 0) {
    md << "No check points.\n\n";
  } else {
    md << "| count | RMSE X | RMSE Y | RMSE Z | max abs X | max abs Y | max abs Z |\n|---:|---:|---:|---:|---:|---:|---:|\n";
    md << "| " << r.check_points.count << " | " << r.check_points.rmse_x << " | " << r.check_points.rmse_y
       << " | " << r.check_points.rmse_z << " | " << r.check_points.max_abs_x << " | "
       << r.check_points.max_abs_y << " | " << r.check_points.max_abs_z << " |\n\n";
    const adjust::CheckPointStats& c = r.check_points;
    md << "3-D RMSE " << std::sqrt(c.rmse_x * c.rmse_x + c.rmse_y * c.rmse_y + c.rmse_z * c.rmse_z)
       << ".\n\n| check point | ΔX | ΔY | ΔZ |\n|---|---:|---:|---:|\n";
    for (const adjust::ObjectPoint& p : block.points) {
      if (p.kind != adjust::PointKind::kCheck) continue;
      const Eigen::Vector3d e = p.Xbar - p.reference;
      md << "| " << p.id << " | " << e[0] << " | " << e[1] << " | " << e[2] << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace

std::string ReportMarkdown(const Project& project, const adjust::AdjustOptions& options,
                           const adjust::AdjustResult& r) {
  const adjust::Block& block = project.block;
  const std::string unit = block.cameras.empty() ? "" : block.cameras[0].unit;
  std::ostringstream md;
  md << std::setprecision(4);
  md << "# uniat adjustment report\n\n";
  md << "Project: `" << project.path << "`\n\n";
  md << "## Summary\n\n";
  md << "| | |\n|---|---|\n";
  md << "| residual | " << adjust::ToString(r.residual) << " |\n";
  md << "| robust loss | " << adjust::ToString(r.loss)
     << (r.loss != adjust::LossKind::kNone ? " (scale " + std::to_string(options.loss_scale) + " σ)" : "")
     << " |\n";
  md << "| datum | " << r.datum << " |\n";
  md << "| images / points / image observations | " << block.images.size() << " / "
     << block.points.size() << " / " << block.observations.size() << " |\n";
  md << "| observation equations / unknowns / redundancy | " << r.num_observations << " / "
     << r.num_unknowns << " / " << r.redundancy << " |\n";
  md << "| σ0 (a posteriori) | " << r.sigma0 << " |\n";
  if (r.residual_space_corrected) {
    md << "| RMS image residual (corrected coordinates: backward lens model, residual at the observation) | "
       << r.rms_image_residual << " " << unit << " |\n";
    md << "| RMS image residual (observed coordinates: the lens model inverted by Newton to 1e-10) | "
       << r.rms_observed_residual << " " << unit << " |\n";
    md << "| RMS residual vector length, observed (PhotoModeler's overall RMS) | "
       << r.rms_observed_vector << " " << unit << " |\n";
  } else {
    md << "| RMS image residual | " << r.rms_image_residual << " " << unit << " per coordinate, "
       << std::sqrt(2.0) * r.rms_image_residual << " " << unit << " per image point (2-D) |\n";
  }
  md << "| initial → final cost (½Σr²) | " << r.summary.initial_cost << " → " << r.summary.final_cost << " |\n";
  md << "| iterations | " << static_cast<int>(r.summary.iterations.size()) - 1 << " ("
     << ceres::TerminationTypeToString(r.summary.termination_type) << ") |\n";
  md << "| time | solve " << r.seconds << " s, precision " << r.precision_seconds
     << " s, reliability " << r.reliability.seconds << " s |\n";
  md << "| precision | " << r.covariance_message << " |\n";
  const std::vector<std::string> validity = RpcValidityWarnings(block);
  if (HasValidityDomainImage(block)) {
    md << "| points outside an RPC validity box | " << validity.size() << " |\n";
  }
  md << "\n";
  md << "## Object system\n\n" << ObjectSystemText(BlockObjectSystem(block));
  if (!BlockObjectSystem(block).empty()) {
    md << " (adjusted parameters under \"Camera and object-system parameters\")";
  }
  md << ".\n\n";
  if (!project.reference_object_system.empty()) {
    const adjust::ObjectSystemDifference d =
        adjust::CompareObjectSystems(block, project.reference_object_system);
    if (!d.error.empty()) {
      md << "Against the reference " << ObjectSystemText(project.reference_object_system) << ": "
         << d.error << ".\n\n";
    } else {
      md << "Against the reference " << ObjectSystemText(project.reference_object_system)
         << " at the " << d.points
         << " object points, after the best-fitting similarity transform (scale " << std::setprecision(8)
         << d.scale << std::setprecision(4) << "): horizontal RMS " << d.rms_horizontal
         << " m, max " << d.max_horizontal << " m; vertical RMS " << d.rms_vertical << " m, max "
         << d.max_vertical << " m — what this object system gets wrong that control cannot "
         << "absorb.\n\n";
    }
  }
  if (!project.warnings.empty() || !r.warnings.empty()) {
    md << "## Warnings from reading the input and checking the start values\n\n";
    for (const std::string& w : AllWarnings(project, r)) md << "- " << w << "\n";
    md << "\n";
  }

  if (!validity.empty()) {
    md << "## Points outside an RPC validity box\n\n"
       << "Normalised coordinates beyond ±(1 + " << kRpcValidityMargin
       << "): the RPC is extrapolated there.\n\n";
    for (const std::string& w : validity) md << "- " << w << "\n";
    md << "\n";
  }
  md << CheckPointsMarkdown(block, r);

  md << "## Images\n\n| image | observations | RMS (" << unit
     << ") | RMS v/σ | flagged | evaluation | σX0 | σY0 | σZ0 | σω | σφ | σκ (" << AngleName(project.angle_unit)
     << ") |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (size_t j = 0; j < r.images.size(); ++j) {
    const auto& s = r.images[j];
    const Eigen::Vector3d sr = r.image_rotation_sigma[j] / RadiansPer(project.angle_unit);
    md << "| " << s.id << " | " << s.observations << " | " << s.rms << " | " << s.rms_normalized
       << " | " << s.flagged << " | " << EvaluationText(r, j) << " | " << r.image_position_sigma[j][0] << " | "
       << r.image_position_sigma[j][1] << " | " << r.image_position_sigma[j][2] << " | " << sr[0]
       << " | " << sr[1] << " | " << sr[2] << " |\n";
  }
  if (HasValidityDomainImage(block)) {
    md << "\n## RPC bias (image space, px)\n\n| image | line_a0 | line_a_sample | line_a_line | "
          "sample_b0 | sample_b_sample | sample_b_line |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& row : BiasJson(block)) {
      md << "| " << row["image"].get<std::string>();
      for (const char* n : {"line_a0", "line_a_sample", "line_a_line", "sample_b0",
                            "sample_b_sample", "sample_b_line"}) {
        md << " | " << row[n].get<double>();
      }
      md << " |\n";
    }
  }
  md << "\n## Cameras\n\n| camera | images | observations | RMS (" << unit
     << ") | image corrections |\n|---|---:|---:|---:|---|\n";
  for (const auto& c : r.cameras) {
    md << "| " << c.id << " | " << c.images << " | " << c.observations << " | " << c.rms << " | "
       << CorrectionsText(block, c.id) << " |\n";
  }
  md << "\n### Camera and object-system parameters\n\n| block | parameter | value | σ | |\n|---|---|---:|---:|---|\n";
  for (const auto& p : r.camera_params) {
    md << "| " << p.block << " | " << p.name << " | " << std::setprecision(10) << p.value
       << std::setprecision(4) << " | " << (p.free ? std::to_string(p.sigma) : "") << " | "
       << (p.free ? "adjusted" : "fixed") << " |\n";
  }
  const std::vector<ImageParamForFiles> image_params = ImageParamsForFiles(project, block, r);
  if (!image_params.empty()) {
    md << "\n### Image parameters beyond centre and rotation\n\n"
          "Centres of images without a rotation of their own (pushbroom) come first, in the "
          "object system as the files give centres.\n\n"
          "| image | parameter | value | σ | unit |\n|---|---|---:|---:|---|\n";
    for (const ImageParamForFiles& e : image_params) {
      const adjust::ParamEstimate& p = e.estimate;
      md << "| " << p.block << " | " << p.name << " | " << std::setprecision(10) << p.value
         << std::setprecision(4) << " | " << p.sigma << " | " << e.unit << " |\n";
    }
  }
  DistancesMarkdown(block, r, md);
  md << "\n" << ReliabilityMarkdown(block, r, unit);
  md << "## Flagged observations (|v/σ| > " << options.flag_threshold << ")\n\n";
  if (r.flagged.empty()) {
    md << "None.\n";
  } else {
    md << "| image | point | vx | vy | max |v/σ| |\n|---|---|---:|---:|---:|\n";
    for (int k : r.flagged) {
      const auto& o = block.observations[k];
      md << "| " << block.images[o.image].id << " | " << block.points[o.point].id << " | "
         << r.observations[k].v[0] << " | " << r.observations[k].v[1] << " | "
         << r.observations[k].normalized.cwiseAbs().maxCoeff() << " |\n";
    }
  }
  md << "\n## Solver\n\n```\n" << r.summary.FullReport() << "\n```\n";
  return md.str();
}

std::vector<std::string> WriteAdjustmentOutputs(const std::string& dir, const Project& project,
                            const adjust::AdjustOptions& options,
                            const adjust::AdjustResult& r, double read_seconds) {
  namespace fs = std::filesystem;
  const auto write_start = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the output folder");
  const char* outputs[6] = {"report.md",  "report.json",   "images.txt",
                            "points.txt", "residuals.txt", "points_cartesian.txt"};
  for (const char* name : outputs) {
    const fs::path out = fs::path(dir) / name;
    for (const std::string& input : project.input_files) {
      if (fs::exists(out) && fs::exists(input) && fs::equivalent(out, input, ec)) {
        throw std::runtime_error(out.string() + ": is an input of the project; choose another --out");
      }
    }
  }
  const adjust::Block& block = project.block;
  const std::string angle = AngleName(project.angle_unit);

  std::ostringstream images;
  images << std::setprecision(12);
  const std::array<std::string, 3> names = models::AngleNames(project.rotation);
  images << "# uniat adjusted orientations; angles in " << angle
         << (project.rotation == models::RotationConvention::kOmegaPhiKappa
                 ? std::string()
                 : ", rotation " + models::ToString(project.rotation))
         << "\n"
         << "# id X0 Y0 Z0 " << names[0] << " " << names[1] << " " << names[2]
         << " sigma_X0 sigma_Y0 sigma_Z0 sigma_omega sigma_phi sigma_kappa"
         << (project.rotation == models::RotationConvention::kOmegaPhiKappa
                 ? ""
                 : "   (the sigmas: of the omega-phi-kappa angles)")
         << "\n";
  int without_row = 0;
  for (size_t j = 0; j < block.images.size(); ++j) {
    const auto& image = block.images[j];
    double opk[3] = {std::nan(""), std::nan(""), std::nan("")};
    ImageAngles(image, project.angle_unit, project.rotation, opk);
    const Eigen::Vector3d sr = r.image_rotation_sigma[j] / RadiansPer(project.angle_unit);
    const Eigen::Vector3d centre = adjust::ObjectCentre(image);  // X̄, as files give it
    // A taking model without a centre or rotation of its own (RPC, pushbroom)
    // has no row here: its parameters are under "image_parameters".
    if (!centre.allFinite() || !std::isfinite(opk[0]) || !std::isfinite(opk[1]) ||
        !std::isfinite(opk[2])) {
      ++without_row;
      continue;
    }
    images << image.id << " " << centre[0] << " " << centre[1] << " "
           << centre[2] << " " << opk[0] << " " << opk[1] << " " << opk[2] << std::setprecision(6)
           << " " << r.image_position_sigma[j][0] << " " << r.image_position_sigma[j][1] << " "
           << r.image_position_sigma[j][2] << " " << sr[0] << " " << sr[1] << " " << sr[2]
           << std::setprecision(12) << "\n";
  }
  if (without_row > 0) {
    images << "# " << without_row
           << " image(s) whose taking model has no centre and rotation of its own (RPC, "
              "pushbroom): see image_parameters in report.json\n";
  }
  std::ostringstream points;
  points << std::setprecision(12);
  points << "# uniat adjusted object points (sigma in the datum: " << r.datum
         << "); rays: image observations; max_angle: largest intersection angle (deg)\n"
         << "# id X Y Z sigma_X sigma_Y sigma_Z kind rays max_angle\n";
  const std::vector<PointGeometry> geometry = PointRayGeometry(block, r);
  for (size_t i = 0; i < block.points.size(); ++i) {
    const auto& p = block.points[i];
    points << p.id << " " << p.Xbar[0] << " " << p.Xbar[1] << " " << p.Xbar[2] << std::setprecision(6)
           << " " << r.point_sigma[i][0] << " " << r.point_sigma[i][1] << " " << r.point_sigma[i][2]
           << " " << KindName(p.kind) << " " << geometry[i].rays << " "
           << geometry[i].max_angle * 180.0 / M_PI << std::setprecision(12) << "\n";
  }
  // In an object system other than cartesian (developed cylinder
  // coordinates, UTM): the points also in the cartesian system x = U(X̄) of
  // the adjusted U (its viewpoint-free stages).
  const auto& U = block.images.empty() ? std::vector<models::Stage<models::ObjectTransform>>{}
                                       : block.images[0].chain.U();
  const bool cartesian_too = !models::CentresAreCartesian(U);
  std::ostringstream cartesian;
  cartesian << std::setprecision(12);
  if (cartesian_too) {
    // (A geodetic-output U, utm-geodetic for an RPC block, gives lat lon in deg.)
    cartesian << "# uniat adjusted object points in the cartesian system x = U(X) (m; lat lon "
                 "in deg where U ends in geodetic coordinates)\n"
              << "# id x y z kind\n";
    for (const auto& p : block.points) {
      Eigen::Vector3d x;
      if (!models::CentreToCartesian(U, p.Xbar, &x)) x.setConstant(std::nan(""));
      cartesian << p.id << " " << x[0] << " " << x[1] << " " << x[2] << " " << KindName(p.kind)
                << "\n";
    }
  }
  std::ostringstream residuals;
  residuals << std::setprecision(6);
  residuals << "# uniat image residuals v = observed - adjusted (observed units)\n"
            << "# image point vx vy normalised flag r_x r_y w_x w_y   (normalised = max |v/sigma|; "
               "r: redundancy numbers, w = v/(sigma*sqrt(r)) with sigma a priori; nan without the "
               "precision)\n";
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const auto& o = block.observations[k];
    const auto& res = r.observations[k];
    if (!res.valid) continue;
    residuals << block.images[o.image].id << " " << block.points[o.point].id << " " << res.v[0] << " "
              << res.v[1] << " " << res.normalized.cwiseAbs().maxCoeff() << " " << (res.flagged ? 1 : 0)
              << " " << res.r[0] << " " << res.r[1] << " " << res.w[0] << " " << res.w[1] << "\n";
  }
  WriteFileAtomically((fs::path(dir) / "images.txt").string(), images.str());
  WriteFileAtomically((fs::path(dir) / "points.txt").string(), points.str());
  WriteFileAtomically((fs::path(dir) / "residuals.txt").string(), residuals.str());
  if (cartesian_too) {
    WriteFileAtomically((fs::path(dir) / "points_cartesian.txt").string(), cartesian.str());
  }
  WriteFileAtomically((fs::path(dir) / "report.md").string(), ReportMarkdown(project, options, r));
  RunTiming timing;
  timing.read_s = read_seconds;
  timing.write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  WriteFileAtomically((fs::path(dir) / "report.json").string(),
                      ReportJson(project, options, r, timing).dump(1) + "\n");
  std::vector<std::string> written = {"report.md", "report.json", "images.txt", "points.txt",
                                      "residuals.txt"};
  if (cartesian_too) written.push_back("points_cartesian.txt");
  return written;
}

}  // namespace uniat::io
