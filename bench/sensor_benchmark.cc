// Satellite sensors (issue 5; ../shared/DESIGN.md "Where a table pays"):
// ground -> image projections through the rigorous model vs through its
// segment table at 1e-3 px, for
//   pushbroom  the SPOT-like nadir geometry of the reference vectors
//              (tests/data/pushbroom.json, case spot_nadir_00: 6000 × 6000
//              px, 830 km, polynomial orbit and attitude) — Newton on the
//              scan time vs the table, in the plain second-order form and in
//              the ratio form (PushbroomModel(true): ξ = the detector-frame
//              depth at the scan time), over its footprint at 0..3000 m;
//   rpc        an RPC00B image (tests/data/rpc/synthetic_a_RPC.TXT, the
//              reference vectors' set), direct vs a table, over its validity
//              box.
// Table errors are measured at 4000 points the builder never sampled; times
// are the best of 5 repetitions, points in the order the solver evaluates
// them (by segment).
// What the solver pays per observation on the pushbroom (ratio form):
// residual and Jacobians w.r.t. the point and all 26 parameters, through the
// table (x' from the form, the parameter Jacobian at the tabulated scan time:
// no Newton), through the model directly (Newton, analytic derivatives) and
// through the rigorous residual (Jets through Newton). And the adjustment of
// the pushbroom pair (sim/simulate_satellite.h) end to end, universal vs
// rigorous residual, as shipped (300 tie points) and with 3000 tie points.
// A Markdown summary follows the runs.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include "adjust/adjustment.h"
#include "sim/simulate_satellite.h"
#include "adjust/universal_residual.h"
#include "io/rpc_file.h"
#include "universal/chain.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/registry.h"
#include "universal/segment_table.h"

namespace uniat {
namespace {

struct Case {
  std::string name, what;
  models::ImageChain chain;
  models::Box box;
  models::SegmentTable table;
  models::TableErrorSample error;
  std::vector<Eigen::Vector3d> points;
};

std::vector<Eigen::Vector3d> PointsIn(const models::Box& box, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d X;
    for (int a = 0; a < 3; ++a) X[a] = box.lo[a] + u(rng) * (box.hi[a] - box.lo[a]);
    out.push_back(X);
  }
  return out;
}

Case Build(const std::string& name, const std::string& what, models::ImageChain chain,
           const models::Box& box) {
  Case c;
  c.name = name;
  c.what = what;
  c.chain = std::move(chain);
  c.box = box;
  models::SegmentTableOptions options;
  options.tolerance = 1e-3;
  std::string error;
  if (!models::SegmentTable::Build(c.chain, box, options, &c.table, &error)) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), error.c_str());
    std::exit(1);
  }
  c.error = models::MeasureTableError(c.table, c.chain, box, 4000, 4242);
  // Timing points: inside the box where the model projects, in the order
  // the solver evaluates them (its residual blocks are sorted by image and
  // segment, adjustment.cc).
  for (const Eigen::Vector3d& X : PointsIn(box, 8192, 7)) {
    Eigen::Vector2d xp;
    if (c.chain.Project(X, &xp)) c.points.push_back(X);
    if (c.points.size() == 4096) break;
  }
  std::stable_sort(c.points.begin(), c.points.end(),
                   [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                     return c.table.FindIndex(a) < c.table.FindIndex(b);
                   });
  return c;
}

std::map<std::string, Case>& Cases() {
  static std::map<std::string, Case>* cases = [] {
    auto* out = new std::map<std::string, Case>;
    // Pushbroom: the first SPOT nadir case of the reference vectors.
    std::ifstream in(std::string(UNIAT_TEST_DATA_DIR) + "/pushbroom.json");
    const nlohmann::json vectors = nlohmann::json::parse(in);
    const nlohmann::json& params = vectors["cases"][0]["params"];
    for (bool ratio : {false, true}) {
      auto F = std::make_shared<models::PushbroomModel>(ratio);
      std::vector<double> p;
      for (const auto& info : F->params_info()) p.push_back(params.at(info.name).get<double>());
      models::ImageChain chain({}, {F, p}, {});
      models::Box box;
      const Eigen::Vector4d extent(0.0, 0.0, 5999.0, 5999.0);  // (line, sample)
      if (!models::FootprintBox(chain, extent, 0.0, 3000.0, Eigen::Vector3d(0, 0, 1000), &box)) {
        std::fprintf(stderr, "pushbroom: no footprint\n");
        std::exit(1);
      }
      const std::string name = ratio ? "pushbroom_ratio" : "pushbroom_plain";
      (*out)[name] = Build(name, ratio ? "pushbroom, ratio form" : "pushbroom, plain form",
                           std::move(chain), box);
    }
    // RPC00B.
    const io::RpcFile rpc = io::ReadRpcFile(std::string(UNIAT_TEST_DATA_DIR) +
                                            "/rpc/synthetic_a_RPC.TXT");
    std::shared_ptr<const models::TakingModel> F = models::DefaultRegistry().MakeTakingModel("rpc");
    const std::vector<double> p = io::RpcModelParams(rpc);
    models::ImageChain chain({}, {F, p}, {});
    // The validity box (lat, lon in degrees; h in m), 0.9 of it.
    const int lat = F->ParamIndex("LAT_OFF"), lon = F->ParamIndex("LONG_OFF"),
              h = F->ParamIndex("HEIGHT_OFF");
    const int lat_s = F->ParamIndex("LAT_SCALE"), lon_s = F->ParamIndex("LONG_SCALE"),
              h_s = F->ParamIndex("HEIGHT_SCALE");
    models::Box box;
    box.lo = Eigen::Vector3d(p[lat] - 0.9 * p[lat_s], p[lon] - 0.9 * p[lon_s], p[h] - 0.9 * p[h_s]);
    box.hi = Eigen::Vector3d(p[lat] + 0.9 * p[lat_s], p[lon] + 0.9 * p[lon_s], p[h] + 0.9 * p[h_s]);
    (*out)["rpc"] = Build("rpc", "RPC00B", std::move(chain), box);
    return out;
  }();
  return *cases;
}

void Project(benchmark::State& state, const std::string& name, bool table) {
  const Case& c = Cases().at(name);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : c.points) {
      Eigen::Vector2d xp;
      if (table) {
        c.table.ProjectIdeal(X, &xp);
      } else {
        c.chain.Project(X, &xp);
      }
      sum += xp;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.points.size()));
}

const char* kNames[] = {"pushbroom_plain", "pushbroom_ratio", "rpc"};

// Per observation: the residual and its Jacobians (X̄ and the 26 pushbroom
// parameters) of the ratio-form pushbroom at the timing points.
enum class ResidualPath { kTable, kDirect, kRigorous };

void Residual(benchmark::State& state, ResidualPath path) {
  const Case& c = Cases().at("pushbroom_ratio");
  static const models::SegmentTable direct = models::SegmentTable::Direct(c.box);
  std::vector<std::unique_ptr<ceres::CostFunction>> residuals;
  for (const Eigen::Vector3d& X : c.points) {
    Eigen::Vector2d xp;
    c.chain.Project(X, &xp);
    const Eigen::Vector2d obs = xp + Eigen::Vector2d(0.3, -0.2);
    if (path == ResidualPath::kRigorous) {
      residuals.emplace_back(new adjust::RigorousChainResidual(&c.chain, obs,
                                                               Eigen::Matrix2d::Identity()));
    } else {
      residuals.emplace_back(new adjust::UniversalResidual(
          &c.chain, path == ResidualPath::kTable ? &c.table : &direct, obs,
          Eigen::Matrix2d::Identity()));
    }
  }
  double r[2], J_X[6], J_F[2 * models::PushbroomKernel::kNumParams];
  double* jacobians[2] = {J_X, J_F};
  double sum = 0.0;
  for (auto _ : state) {
    for (size_t k = 0; k < c.points.size(); ++k) {
      const double* blocks[2] = {c.points[k].data(), c.chain.F().params.data()};
      residuals[k]->Evaluate(blocks, r, jacobians);
      sum += r[0] + J_F[12];
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.points.size()));
}

// The pushbroom pair, as shipped (300 tie points) and with 3000.
std::map<std::string, adjust::SimulatedBlock>& Pairs() {
  static std::map<std::string, adjust::SimulatedBlock>* pairs = [] {
    auto* out = new std::map<std::string, adjust::SimulatedBlock>;
    adjust::PushbroomPairOptions o;
    (*out)["pair_300"] = adjust::SimulatePushbroomPair(o);
    o.tie_points = 3000;
    (*out)["pair_3000"] = adjust::SimulatePushbroomPair(o);
    return out;
  }();
  return *pairs;
}
const char* kPairs[] = {"pair_300", "pair_3000"};
std::map<std::string, std::string>& PairChoices() {
  static std::map<std::string, std::string> choices;
  return choices;
}
std::map<std::string, int>& PairTableSegments() {
  static std::map<std::string, int> segments;
  return segments;
}

void AdjustPair(benchmark::State& state, const std::string& name, adjust::ResidualKind kind,
                models::EvaluationMode mode = models::EvaluationMode::kAuto) {
  const adjust::SimulatedBlock& sim = Pairs().at(name);
  adjust::AdjustOptions options;
  options.progress = false;
  options.num_threads = 1;
  options.compute_covariance = false;
  options.residual = kind;
  for (auto _ : state) {
    adjust::Block block = sim.block;
    block.evaluation_mode = mode;
    adjust::AdjustResult result;
    std::string error;
    if (!adjust::Adjust(options, &block, &result, &error)) state.SkipWithError(error.c_str());
    state.counters["iterations"] = static_cast<double>(result.summary.iterations.size());
    if (kind == adjust::ResidualKind::kUniversal && !result.evaluation.empty()) {
      const models::EvaluationChoice& e = result.evaluation[0];
      if (mode == models::EvaluationMode::kAuto) {
        PairChoices()[name] = (e.table ? "table, " + std::to_string(e.segments) + " segments"
                                       : std::string("direct")) +
                              " (" + e.reason + ")";
      } else {
        PairTableSegments()[name] = e.segments;
      }
    }
  }
}

class Collector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const auto items = r.counters.find("items_per_second");
      const double ns = items == r.counters.end() || items->second.value <= 0
                            ? r.GetAdjustedRealTime()  // adjustments: ms per run
                            : 1e9 / items->second.value;
      const std::string name = r.run_name.function_name;
      if (!best_.count(name) || ns < best_[name]) best_[name] = ns;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double Best(const std::string& name) const {
    auto it = best_.find(name);
    return it == best_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> best_;
};

void PrintSummary(const Collector& r) {
  std::printf("\n## sensor_benchmark summary\n\n"
              "| model | segments at 1e-3 px | max error, unsampled (px) | rigorous ns | table ns "
              "| rigorous / table |\n|---|---:|---:|---:|---:|---:|\n");
  for (const char* name : kNames) {
    const Case& c = Cases().at(name);
    const double rig = r.Best(std::string("rigorous/") + name);
    const double tab = r.Best(std::string("table/") + name);
    std::printf("| %s | %d%s | %.2g | %.0f | %.1f | %.1f |\n", c.what.c_str(),
                c.table.num_segments(), c.table.stats().met_tolerance ? "" : " (not met)",
                c.error.max_error, rig, tab, tab > 0 ? rig / tab : 0.0);
  }
  const double table = r.Best("residual/table"), direct = r.Best("residual/direct"),
               rigorous = r.Best("residual/rigorous");
  std::printf("\nPer observation, pushbroom ratio form (%d segments), residual + Jacobians "
              "(point and 26 parameters):\n\n| residual | ns/observation | rigorous / this |\n"
              "|---|---:|---:|\n",
              Cases().at("pushbroom_ratio").table.num_segments());
  std::printf("| rigorous (Jets through Newton) | %.0f | 1.00 |\n", rigorous);
  std::printf("| universal, direct (Newton, analytic) | %.0f | %.2f |\n", direct,
              direct > 0 ? rigorous / direct : 0.0);
  std::printf("| universal, table (scan time from the table) | %.0f | %.2f |\n", table,
              table > 0 ? rigorous / table : 0.0);
  std::printf("\nPushbroom pair adjusted end to end (one thread, no covariance):\n\n"
              "| block | observations | rigorous ms | universal (auto) ms | rigorous / auto | "
              "universal (table) ms | rigorous / table | table segments (first image) | "
              "evaluation chosen by auto |\n|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (const char* name : kPairs) {
    const double u = r.Best(std::string("adjust_universal/") + name);
    const double t = r.Best(std::string("adjust_universal_table/") + name);
    const double g = r.Best(std::string("adjust_rigorous/") + name);
    std::printf("| %s | %zu | %.1f | %.1f | %.2f | %.1f | %.2f | %d | %s |\n", name,
                Pairs().at(name).block.observations.size(), g, u, u > 0 ? g / u : 0.0, t,
                t > 0 ? g / t : 0.0, PairTableSegments()[name], PairChoices()[name].c_str());
  }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) > 0) {
    std::printf("\nLoad average at the end: %.2f %.2f %.2f (on %ld cores).\n", load[0], load[1],
                load[2], sysconf(_SC_NPROCESSORS_ONLN));
  }
}

}  // namespace
}  // namespace uniat

int main(int argc, char** argv) {
  uniat::Cases();
  for (const char* name : uniat::kNames) {
    const std::string n = name;
    benchmark::RegisterBenchmark(("rigorous/" + n).c_str(),
                                 [n](benchmark::State& s) { uniat::Project(s, n, false); })
        ->Repetitions(5);
    benchmark::RegisterBenchmark(("table/" + n).c_str(),
                                 [n](benchmark::State& s) { uniat::Project(s, n, true); })
        ->Repetitions(5);
  }
  const std::pair<const char*, uniat::ResidualPath> paths[] = {
      {"residual/table", uniat::ResidualPath::kTable},
      {"residual/direct", uniat::ResidualPath::kDirect},
      {"residual/rigorous", uniat::ResidualPath::kRigorous}};
  for (const auto& [name, path] : paths) {
    const uniat::ResidualPath p = path;
    benchmark::RegisterBenchmark(name, [p](benchmark::State& s) { uniat::Residual(s, p); })
        ->Repetitions(5);
  }
  uniat::Pairs();
  for (const char* name : uniat::kPairs) {
    const std::string n = name;
    for (const auto kind : {uniat::adjust::ResidualKind::kUniversal,
                            uniat::adjust::ResidualKind::kRigorous}) {
      const std::string prefix =
          kind == uniat::adjust::ResidualKind::kUniversal ? "adjust_universal/" : "adjust_rigorous/";
      benchmark::RegisterBenchmark((prefix + n).c_str(),
                                   [n, kind](benchmark::State& s) { uniat::AdjustPair(s, n, kind); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(3);
    }
    benchmark::RegisterBenchmark(("adjust_universal_table/" + n).c_str(),
                                 [n](benchmark::State& s) {
                                   uniat::AdjustPair(s, n, uniat::adjust::ResidualKind::kUniversal,
                                                     uniat::models::EvaluationMode::kTable);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(3);
  }
  benchmark::Initialize(&argc, argv);
  uniat::Collector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  uniat::PrintSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
