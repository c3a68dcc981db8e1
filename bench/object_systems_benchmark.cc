// Object systems (issue 4; ../shared/DESIGN.md "Where a table pays"):
// projections per second through the rigorous chain vs the evaluation the
// builder chooses (and vs a forced table), for frame ∘ map projection (UTM),
// frame ∘ curvature-refraction, frame ∘ two-media and frame ∘ cylinder, each
// on one image of its synthetic block (simulate_object_systems.h; the
// curvature-refraction block is the frame block with the paper's U at the
// block centre, R = 6371 km, k = 1.6e-5), over the points that image
// observes; and the adjustment time of each block with the universal vs the
// rigorous residual (covariance off, one thread).
//
// After the runs a Markdown summary goes to stdout: ns per projection,
// rigorous / chosen ratios, segments, and the adjustment ratios.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "adjust/adjustment.h"
#include "sim/simulate.h"
#include "sim/simulate_object_systems.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "universal/evaluation_choice.h"

namespace uniat {
namespace {

struct Case {
  std::string name;
  adjust::SimulatedBlock sim;
  int image = 0;
  std::vector<Eigen::Vector3d> points;  // observed by `image`
  models::SegmentTable chosen, table;   // the builder's choice; a table at the tolerance
  models::EvaluationChoice choice, table_choice;
};

adjust::SimulatedBlock CurvatureRefractionBlock() {
  adjust::FrameBlockOptions o;
  o.seed = 42;
  adjust::SimulatedBlock sim = adjust::SimulateFrameBlock(o);
  std::shared_ptr<const models::ObjectTransform> U = models::MakeCurvatureRefractionTransform();
  const Eigen::Vector3d centre = sim.block.points[0].Xbar;
  for (adjust::Block* b : {&sim.block, &sim.truth}) {
    for (adjust::Image& image : b->images) {
      image.chain = models::ImageChain({{U, {centre[0], centre[1], 6371000.0, 1.6e-5}}},
                                       image.chain.F(), image.chain.G());
    }
  }
  return sim;
}

std::map<std::string, Case>& Cases() {
  static std::map<std::string, Case>* cases = [] {
    auto* out = new std::map<std::string, Case>;
    const std::vector<std::pair<std::string, adjust::SimulatedBlock>> blocks = {
        {"utm", adjust::SimulateUtmBlock(adjust::UtmBlockOptions())},
        {"curvref", CurvatureRefractionBlock()},
        {"twomedia", adjust::SimulateTwoMediaBlock(adjust::TwoMediaBlockOptions())},
        {"cylinder", adjust::SimulateCylinderBlock(adjust::CylinderBlockOptions())}};
    for (const auto& [name, sim] : blocks) {
      Case c;
      c.name = name;
      c.sim = sim;
      const adjust::Block& b = c.sim.block;
      std::vector<int> count(b.images.size(), 0);
      for (const auto& o : b.observations) ++count[o.image];
      c.image = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
      for (const auto& o : b.observations) {
        if (o.image == c.image) c.points.push_back(b.points[o.point].Xbar);
      }
      models::Box box;
      std::string error;
      if (!adjust::ImageFootprint(b, c.image, &box, &error)) {
        // A convergent close-range image: its observed points' box, as the
        // adjustment's tables take it.
        box = models::Box::Empty();
        for (const Eigen::Vector3d& X : c.points) box.Extend(X);
        const Eigen::Vector3d margin = 0.05 * box.size();
        box.lo -= margin;
        box.hi += margin;
      }
      models::EvaluationChoiceOptions options;
      options.table = b.table_options;
      options.table.tolerance = b.ToleranceFor(b.images[c.image]);
      const models::ImageChain& chain = b.images[c.image].chain;
      const int n = static_cast<int>(c.points.size());
      models::ChooseEvaluation(chain, box, c.points, n, options, &c.chosen, &c.choice, &error);
      options.mode = models::EvaluationMode::kTable;
      models::ChooseEvaluation(chain, box, c.points, n, options, &c.table, &c.table_choice, &error);
      (*out)[name] = std::move(c);
    }
    return out;
  }();
  return *cases;
}

void Project(benchmark::State& state, const std::string& name, int how) {
  const Case& c = Cases().at(name);
  const models::ImageChain& chain = c.sim.block.images[c.image].chain;
  const models::SegmentTable& table = how == 1 ? c.chosen : c.table;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : c.points) {
      Eigen::Vector2d xp, xpk;
      if (how == 0 || table.direct()) {
        chain.Project(X, &xpk);
      } else {
        table.ProjectIdeal(X, &xp);
        chain.Correct(xp, &xpk);
      }
      sum += xpk;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.points.size()));
}

void Adjust(benchmark::State& state, const std::string& name, adjust::ResidualKind kind) {
  const Case& c = Cases().at(name);
  adjust::AdjustOptions options;
  options.progress = false;
  options.num_threads = 1;
  options.compute_covariance = false;
  options.residual = kind;
  for (auto _ : state) {
    adjust::Block block = c.sim.block;
    adjust::AdjustResult result;
    std::string error;
    if (!adjust::Adjust(options, &block, &result, &error)) state.SkipWithError(error.c_str());
    state.counters["iterations"] = static_cast<double>(result.summary.iterations.size());
  }
}

const char* kNames[] = {"utm", "curvref", "twomedia", "cylinder"};

void Register() {
  for (const char* name : kNames) {
    const std::string n = name;
    benchmark::RegisterBenchmark(("project_rigorous/" + n).c_str(),
                                 [n](benchmark::State& s) { Project(s, n, 0); });
    benchmark::RegisterBenchmark(("project_chosen/" + n).c_str(),
                                 [n](benchmark::State& s) { Project(s, n, 1); });
    benchmark::RegisterBenchmark(("project_table/" + n).c_str(),
                                 [n](benchmark::State& s) { Project(s, n, 2); });
  }
  for (const char* name : kNames) {
    const std::string n = name;
    benchmark::RegisterBenchmark(("adjust_universal/" + n).c_str(),
                                 [n](benchmark::State& s) {
                                   Adjust(s, n, adjust::ResidualKind::kUniversal);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(3);
    benchmark::RegisterBenchmark(("adjust_rigorous/" + n).c_str(),
                                 [n](benchmark::State& s) {
                                   Adjust(s, n, adjust::ResidualKind::kRigorous);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(3);
  }
}

// Keeps the fastest real time per benchmark (ns per item for projections,
// ms per run for adjustments).
class Collector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      double t = r.GetAdjustedRealTime();  // in the run's unit
      const auto items = r.counters.find("items_per_second");
      if (items != r.counters.end() && items->second.value > 0) t = 1e9 / items->second.value;
      const std::string name = r.run_name.function_name;
      if (!best_.count(name) || t < best_[name]) best_[name] = t;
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
  std::printf("\n## object_systems_benchmark summary\n\n");
  std::printf("| chain | image | points | chosen | segments (table at tol.) | table max error "
              "| rigorous ns | chosen ns | table ns | rigorous/chosen | rigorous/table |\n"
              "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const char* name : kNames) {
    const Case& c = Cases().at(name);
    const double rig = r.Best(std::string("project_rigorous/") + name);
    const double cho = r.Best(std::string("project_chosen/") + name);
    const double tab = r.Best(std::string("project_table/") + name);
    std::printf("| frame∘%s | %s | %zu | %s | %d%s | %.2g | %.0f | %.0f | %.0f | %.1f | %.1f |\n",
                name, c.sim.block.images[c.image].id.c_str(), c.points.size(),
                c.choice.table ? "table" : "direct", c.table.num_segments(),
                c.table_choice.met_tolerance ? "" : " (tolerance not met)", c.table_choice.max_error,
                rig, cho, tab, cho > 0 ? rig / cho : 0.0, tab > 0 ? rig / tab : 0.0);
  }
  std::printf("\n| block | images | observations | universal ms | rigorous ms | rigorous/universal |\n"
              "|---|---:|---:|---:|---:|---:|\n");
  for (const char* name : kNames) {
    const Case& c = Cases().at(name);
    const double u = r.Best(std::string("adjust_universal/") + name);
    const double g = r.Best(std::string("adjust_rigorous/") + name);
    std::printf("| %s | %zu | %zu | %.0f | %.0f | %.2f |\n", name, c.sim.block.images.size(),
                c.sim.block.observations.size(), u, g, u > 0 ? g / u : 0.0);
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
  uniat::Cases();  // simulate and build before timing
  uniat::Register();
  benchmark::Initialize(&argc, argv);
  uniat::Collector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  uniat::PrintSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
