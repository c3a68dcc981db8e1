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
// Table errors are measured at 4000 points the builder never sampled. A
// Markdown summary follows the runs.

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include "io/rpc_file.h"
#include "models/chain.h"
#include "models/pushbroom_model.h"
#include "models/registry.h"
#include "models/segment_table.h"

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
  // Timing points: inside the box where the model projects.
  for (const Eigen::Vector3d& X : PointsIn(box, 8192, 7)) {
    Eigen::Vector2d xp;
    if (c.chain.Project(X, &xp)) c.points.push_back(X);
    if (c.points.size() == 4096) break;
  }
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

class Collector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const auto items = r.counters.find("items_per_second");
      if (items == r.counters.end() || items->second.value <= 0) continue;
      const double ns = 1e9 / items->second.value;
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
                                 [n](benchmark::State& s) { uniat::Project(s, n, false); });
    benchmark::RegisterBenchmark(("table/" + n).c_str(),
                                 [n](benchmark::State& s) { uniat::Project(s, n, true); });
  }
  benchmark::Initialize(&argc, argv);
  uniat::Collector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  uniat::PrintSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
