// Projection and residual benchmarks of the universal chain
// x'_k = G(F(U(X̄))) (../shared/DESIGN.md "Where a table pays").
//
// Setup (the same for every benchmark): a digital frame camera in px,
// c = 16666.67 px, format ±5500 × ±3750 px, projection centre ~1500 m above
// terrain of heights 0..250 m, small tilts; a few thousand object points
// inside the image's footprint (rejection-sampled with a fixed seed: the
// footprint box from models::FootprintBox, kept if they project into the
// format). Two chains see the same points X̄ at the same image positions:
//
//   frame      U = none,    F = frame,  G = none
//   hb         U = helmert, F = frame,  G = brown
//
// For `hb` the Helmert (x = x_T + m R X̄) is non-trivial and the camera is the
// plain one carried through it (X0' = U(X0), R' = R_H R), so F∘U of the hb
// chain equals F of the frame chain to rounding; Brown then adds ~10 px.
//
// 1  projections per second (value only, X̄ -> x'_k):
//    1a FrameKernel::Project<double> (baseline)   1b ImageChain::Project (frame)
//    1c SegmentTable::ProjectIdeal + Correct      1d ImageChain::Project (hb)
//    1e SegmentTable::ProjectIdeal + Correct (hb)
// 2  what the solver pays: CostFunction::Evaluate with every Jacobian:
//    2a Ceres autodiff collinearity (baseline)    2b UniversalResidual (frame)
//    2c RigorousChainResidual (frame)             2d UniversalResidual (hb)
//    2e RigorousChainResidual (hb)
// 3  breakdown of the residuals into the calls they make (diagnostics).
// 4  reference points, bench-only: the baseline's autodiff with Ceres'
//    quaternion rotation, and frame residuals with analytic Jacobians and no
//    chain (on FrameModel::ProjectWithJacobians, and in straight scalar code).
// 5  the two goals measured paired: baseline and candidate alternate over
//    chunks of points inside one benchmark (counters base_ns, cand_ns, ratio).
//
// Every benchmark iteration runs over all points; items = points. Unless
// given on the command line, each benchmark runs 5 repetitions of 0.1 s in
// random order (--benchmark_enable_random_interleaving); the console shows
// their medians, the JSON file (--benchmark_out) every repetition. After the
// runs a Markdown summary goes to stdout: ns per item (best and median
// repetition), ratios baseline time / candidate time, and the two goals of
// the issue checked (from section 5):
//   1c within 1.5× of 1a;   2b at least 3× faster than 2a.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include "adjust/rigorous_frame_residual.h"
#include "adjust/universal_residual.h"
#include "models/corrections/brown_correction.h"
#include "universal/chain.h"
#include "models/taking/frame_model.h"
#include "models/transforms/helmert_transform.h"
#include "models/model.h"
#include "models/registry.h"
#include "models/rotation.h"
#include "universal/segment_table.h"
#include "universal/taylor_form.h"

namespace {

using namespace uniat;

// ---------------------------------------------------------------------------
// The setup.

constexpr double kFocal = 16666.67;            // c (px)
constexpr double kHalfWidth = 5500.0;          // format ±5500 px in x'
constexpr double kHalfHeight = 3750.0;         // format ±3750 px in y'
constexpr double kHeightMin = 0.0, kHeightMax = 250.0;  // terrain (m)
constexpr int kNumPoints = 4096;
constexpr uint32_t kSeed = 20240611;
constexpr double kSigma = 0.3;                 // observation noise (px)

struct Setup {
  std::vector<Eigen::Vector3d> points;   // X̄ (the same for both chains)
  models::ImageChain frame;              // U none, F frame
  models::ImageChain hb;                 // U helmert, F frame, G brown
  models::SegmentTable frame_table, hb_table;
  models::Box frame_box, hb_box;
  std::vector<Eigen::Vector2d> frame_obs, hb_obs;  // noisy x'_k
  Eigen::Matrix2d sqrt_info = Eigen::Matrix2d::Identity() / kSigma;
  // Sanity numbers for the summary.
  double frame_table_max_diff = 0.0;  // |table − rigorous| over the points (px)
  double hb_table_max_diff = 0.0;
  double hb_vs_frame_ideal_max_diff = 0.0;  // F∘U(hb) − F(frame) (px)
  double brown_max_shift = 0.0;             // |G(x') − x'| (px)
};

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "projection_benchmark setup: %s\n", what.c_str());
  std::exit(1);
}

std::vector<double> FrameParams(const Eigen::Vector3d& X0, const double* R, double c,
                                double xp_H, double yp_H) {
  double q[4];
  models::QuaternionFromRotation(R, q);
  return {X0[0], X0[1], X0[2], q[0], q[1], q[2], q[3], c, xp_H, yp_H};
}

bool InFormat(const Eigen::Vector2d& xp) {
  return std::abs(xp[0]) <= kHalfWidth && std::abs(xp[1]) <= kHalfHeight;
}

void BuildTable(const models::ImageChain& chain, const Eigen::Vector3d& start,
                models::SegmentTable* table, models::Box* box, const char* what) {
  const Eigen::Vector4d extent(-kHalfWidth, -kHalfHeight, kHalfWidth, kHalfHeight);
  if (!models::FootprintBox(chain, extent, kHeightMin, kHeightMax, start, box)) {
    Fail(std::string(what) + ": FootprintBox failed");
  }
  models::SegmentTableOptions options;
  options.tolerance = 1e-3;  // px
  std::string error;
  if (!models::SegmentTable::Build(chain, *box, options, table, &error)) {
    Fail(std::string(what) + ": SegmentTable::Build: " + error);
  }
}

Setup MakeSetup() {
  Setup s;
  models::ModelRegistry& registry = models::DefaultRegistry();
  std::shared_ptr<const models::TakingModel> frame_model = registry.MakeTakingModel("frame");
  std::shared_ptr<const models::ObjectTransform> helmert = registry.MakeTransform("helmert");
  std::shared_ptr<const models::ImageCorrection> brown = registry.MakeCorrection("brown");
  if (!frame_model || !helmert || !brown) Fail("registry lacks frame, helmert or brown");

  // The camera: ~1500 m above mid-terrain, small tilts, some κ.
  const Eigen::Vector3d X0(1000.0, 2000.0, 1625.0);
  const double omega = 0.012, phi = -0.018, kappa = 0.35;
  const double xp_H = 12.3, yp_H = -7.8;
  double R[9];
  models::RotationFromOmegaPhiKappa(omega, phi, kappa, R);
  const std::vector<double> frame_params = FrameParams(X0, R, kFocal, xp_H, yp_H);
  s.frame = models::ImageChain({}, {frame_model, frame_params}, {});

  // The Helmert: x = x_T + m R_H X̄, non-trivial; the camera carried through it.
  const std::vector<double> helmert_params = {3521.4, -1873.9, 412.6, 1.0004, 0.021, -0.013, 0.7};
  double RH[9];
  models::RotationFromOmegaPhiKappa(helmert_params[4], helmert_params[5], helmert_params[6], RH);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> RHm(RH), Rm(R);
  const Eigen::Vector3d X0_hb =
      Eigen::Vector3d(helmert_params[0], helmert_params[1], helmert_params[2]) +
      helmert_params[3] * RHm * X0;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_hb = RHm * Rm;
  const std::vector<double> hb_frame_params = FrameParams(X0_hb, R_hb.data(), kFocal, xp_H, yp_H);
  // Brown in px: ~10 px radial at the corner (r ≈ 6650 px), ~1 px decentering.
  const std::vector<double> brown_params = {xp_H, yp_H, 3.5e-11, -2.0e-19, 0.0, 2.0e-8, -1.0e-8};
  s.hb = models::ImageChain({{helmert, helmert_params}}, {frame_model, hb_frame_params},
                            {{brown, brown_params}});
  std::string error;
  if (!s.frame.Check(&error)) Fail("frame chain: " + error);
  if (!s.hb.Check(&error)) Fail("hb chain: " + error);

  const Eigen::Vector3d start(X0[0], X0[1], 0.5 * (kHeightMin + kHeightMax));
  BuildTable(s.frame, start, &s.frame_table, &s.frame_box, "frame");
  BuildTable(s.hb, start, &s.hb_table, &s.hb_box, "hb");

  // Points: uniform in the footprint box, kept if they project into the format.
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> ux(s.frame_box.lo[0], s.frame_box.hi[0]);
  std::uniform_real_distribution<double> uy(s.frame_box.lo[1], s.frame_box.hi[1]);
  std::uniform_real_distribution<double> uz(kHeightMin, kHeightMax);
  for (int tries = 0; static_cast<int>(s.points.size()) < kNumPoints; ++tries) {
    if (tries > 100 * kNumPoints) Fail("cannot place points in the footprint");
    const double x = ux(rng), y = uy(rng), z = uz(rng);
    const Eigen::Vector3d X(x, y, z);
    Eigen::Vector2d xp;
    if (s.frame.Project(X, &xp) && InFormat(xp)) s.points.push_back(X);
  }

  std::normal_distribution<double> noise(0.0, kSigma);
  for (const Eigen::Vector3d& X : s.points) {
    Eigen::Vector2d a, b, ta, tb, hb_ideal;
    if (!s.frame.Project(X, &a) || !s.hb.Project(X, &b) || !s.hb.ProjectIdeal(X, &hb_ideal)) {
      Fail("rigorous projection failed");
    }
    Eigen::Vector2d t_ideal;
    if (!s.frame_table.ProjectIdeal(X, &ta) || !s.hb_table.ProjectIdeal(X, &t_ideal) ||
        !s.hb.Correct(t_ideal, &tb)) {
      Fail("table projection failed");
    }
    s.frame_table_max_diff = std::max(s.frame_table_max_diff, (ta - a).norm());
    s.hb_table_max_diff = std::max(s.hb_table_max_diff, (tb - b).norm());
    s.hb_vs_frame_ideal_max_diff = std::max(s.hb_vs_frame_ideal_max_diff, (hb_ideal - a).norm());
    s.brown_max_shift = std::max(s.brown_max_shift, (b - hb_ideal).norm());
    s.frame_obs.push_back(a + Eigen::Vector2d(noise(rng), noise(rng)));
    s.hb_obs.push_back(b + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  return s;
}

Setup& GetSetup() {
  static Setup setup = MakeSetup();
  return setup;
}

void SetItems(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(GetSetup().points.size()));
}

// ---------------------------------------------------------------------------
// 1. Projections (value only).

void BM_1a_Collinearity(benchmark::State& state) {
  const Setup& s = GetSetup();
  const double* p = s.frame.F().params.data();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      Eigen::Vector2d xp;
      bool ok = models::FrameKernel::Project<double>(p, X.data(), xp.data());
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xp);
    }
  }
  SetItems(state);
}

void ChainProject(benchmark::State& state, const models::ImageChain& chain) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      Eigen::Vector2d xpk;
      bool ok = chain.Project(X, &xpk);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xpk);
    }
  }
  SetItems(state);
}

void TableProject(benchmark::State& state, const models::ImageChain& chain,
                  const models::SegmentTable& table) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      Eigen::Vector2d xp, xpk;
      bool ok = table.ProjectIdeal(X, &xp) && chain.Correct(xp, &xpk);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xpk);
    }
  }
  SetItems(state);
}

void BM_1b_ChainFrame(benchmark::State& state) { ChainProject(state, GetSetup().frame); }
void BM_1c_TableFrame(benchmark::State& state) {
  TableProject(state, GetSetup().frame, GetSetup().frame_table);
}
void BM_1d_ChainHB(benchmark::State& state) { ChainProject(state, GetSetup().hb); }
void BM_1e_TableHB(benchmark::State& state) {
  TableProject(state, GetSetup().hb, GetSetup().hb_table);
}

// ---------------------------------------------------------------------------
// 2. Residuals with every Jacobian.

// One cost function per observation (as the problem holds them), with its
// parameter pointers; one set of Jacobian buffers reused.
struct ResidualSet {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<const double*>> params;
  std::vector<std::vector<double>> jacobian_storage;
  std::vector<double*> jacobians;
};

void AllocateJacobians(ResidualSet* set) {
  const ceres::CostFunction& cost = *set->costs.front();
  for (int32_t size : cost.parameter_block_sizes()) {
    set->jacobian_storage.emplace_back(cost.num_residuals() * size);
  }
  for (auto& j : set->jacobian_storage) set->jacobians.push_back(j.data());
}

ResidualSet MakeAutodiffSet() {
  Setup& s = GetSetup();
  ResidualSet set;
  for (size_t i = 0; i < s.points.size(); ++i) {
    set.costs.emplace_back(adjust::CreateRigorousFrameResidual(s.frame_obs[i], s.sqrt_info));
    set.params.push_back({s.points[i].data(), s.frame.F().params.data()});
  }
  AllocateJacobians(&set);
  return set;
}

// `universal`: UniversalResidual through `table`, else RigorousChainResidual.
ResidualSet MakeChainSet(models::ImageChain* chain, const models::SegmentTable* table,
                         const std::vector<Eigen::Vector2d>& obs, bool universal) {
  Setup& s = GetSetup();
  ResidualSet set;
  const std::vector<double*> blocks = adjust::ChainParameterBlocks(chain);
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (universal) {
      set.costs.emplace_back(new adjust::UniversalResidual(chain, table, obs[i], s.sqrt_info));
    } else {
      set.costs.emplace_back(new adjust::RigorousChainResidual(chain, obs[i], s.sqrt_info));
    }
    std::vector<const double*> p = {s.points[i].data()};
    p.insert(p.end(), blocks.begin(), blocks.end());
    set.params.push_back(p);
  }
  AllocateJacobians(&set);
  return set;
}

enum class Jacobians { kAll, kPointOnly, kNone };

void EvaluateResiduals(benchmark::State& state, const ResidualSet& set,
                       Jacobians which = Jacobians::kAll) {
  std::vector<double*> jacobians = set.jacobians;
  if (which == Jacobians::kPointOnly) {
    for (size_t b = 1; b < jacobians.size(); ++b) jacobians[b] = nullptr;
  }
  double** jac = which == Jacobians::kNone ? nullptr : jacobians.data();
  int64_t failures = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < set.costs.size(); ++i) {
      double r[2];
      const bool ok = set.costs[i]->Evaluate(set.params[i].data(), r, jac);
      failures += !ok;
      benchmark::DoNotOptimize(r);
      benchmark::ClobberMemory();
    }
  }
  if (failures > 0) state.SkipWithError("a residual evaluation failed");
  SetItems(state);
}

void BM_2a_AutodiffCollinearity(benchmark::State& state) {
  static const ResidualSet set = MakeAutodiffSet();
  EvaluateResiduals(state, set);
}
void BM_2b_UniversalFrame(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().frame, &GetSetup().frame_table, GetSetup().frame_obs, true);
  EvaluateResiduals(state, set);
}
void BM_2c_RigorousChainFrame(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().frame, nullptr, GetSetup().frame_obs, false);
  EvaluateResiduals(state, set);
}
void BM_2d_UniversalHB(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().hb, &GetSetup().hb_table, GetSetup().hb_obs, true);
  EvaluateResiduals(state, set);
}
void BM_2e_RigorousChainHB(benchmark::State& state) {
  static const ResidualSet set = MakeChainSet(&GetSetup().hb, nullptr, GetSetup().hb_obs, false);
  EvaluateResiduals(state, set);
}

// ---------------------------------------------------------------------------
// 3. Breakdown: the calls the universal residual makes, one at a time.

void BM_3_UniversalFrameValueOnly(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().frame, &GetSetup().frame_table, GetSetup().frame_obs, true);
  EvaluateResiduals(state, set, Jacobians::kNone);
}
void BM_3_UniversalFramePointJacobianOnly(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().frame, &GetSetup().frame_table, GetSetup().frame_obs, true);
  EvaluateResiduals(state, set, Jacobians::kPointOnly);
}
void BM_3_UniversalHBPointJacobianOnly(benchmark::State& state) {
  static const ResidualSet set =
      MakeChainSet(&GetSetup().hb, &GetSetup().hb_table, GetSetup().hb_obs, true);
  EvaluateResiduals(state, set, Jacobians::kPointOnly);
}

// TaylorSegment::EvaluateWithJacobian after SegmentTable::Find.
void FormWithJacobian(benchmark::State& state, const models::SegmentTable& table) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      Eigen::Vector2d xp;
      Eigen::Matrix<double, 2, 3> J;
      bool ok = table.Find(X).EvaluateWithJacobian(X, &xp, &J);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xp);
      benchmark::DoNotOptimize(J);
    }
  }
  SetItems(state);
}
void BM_3_FormWithJacobianFrame(benchmark::State& state) {
  FormWithJacobian(state, GetSetup().frame_table);
}

// ImageChain::EvaluateCorrection with the G parameter Jacobian (as the
// universal residual calls it), at the table's x'.
void EvaluateCorrection(benchmark::State& state, const models::ImageChain& chain) {
  const Setup& s = GetSetup();
  std::vector<Eigen::Vector2d> xp(s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) chain.ProjectIdeal(s.points[i], &xp[i]);
  for (auto _ : state) {
    for (const Eigen::Vector2d& x : xp) {
      Eigen::Vector2d xpk;
      Eigen::Matrix2d G_xp;
      models::ChainParamJacobian<2> G_p;
      bool ok = chain.EvaluateCorrection(x, &xpk, &G_xp, &G_p);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xpk);
      benchmark::DoNotOptimize(G_xp);
      benchmark::DoNotOptimize(G_p);
    }
  }
  SetItems(state);
}
void BM_3_EvaluateCorrectionFrame(benchmark::State& state) {
  EvaluateCorrection(state, GetSetup().frame);
}
void BM_3_EvaluateCorrectionHB(benchmark::State& state) { EvaluateCorrection(state, GetSetup().hb); }

// ImageChain::EvaluateIdeal(kFirst) into a fresh IdealDerivatives (as the
// universal residual calls it for the parameter Jacobian).
void EvaluateIdealFirst(benchmark::State& state, const models::ImageChain& chain) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      models::IdealDerivatives d;
      bool ok = chain.EvaluateIdeal(X, models::Order::kFirst, &d);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(d);
    }
  }
  SetItems(state);
}
void BM_3_EvaluateIdealFirstFrame(benchmark::State& state) {
  EvaluateIdealFirst(state, GetSetup().frame);
}
void BM_3_EvaluateIdealFirstHB(benchmark::State& state) { EvaluateIdealFirst(state, GetSetup().hb); }

// Constructing the derivative structs alone (they zero-initialise their
// fixed-size members on construction).
void BM_3_ConstructIdealDerivatives(benchmark::State& state) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (size_t i = 0; i < s.points.size(); ++i) {
      models::IdealDerivatives d;
      benchmark::DoNotOptimize(d);
    }
  }
  SetItems(state);
}
void BM_3_ConstructTakingAndTransformDerivatives(benchmark::State& state) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    for (size_t i = 0; i < s.points.size(); ++i) {
      models::TakingDerivatives fd;
      models::TransformDerivatives ud;
      benchmark::DoNotOptimize(fd);
      benchmark::DoNotOptimize(ud);
    }
  }
  SetItems(state);
}

// The closed-form frame core: x', F_x, F_p (FrameModel::ProjectWithJacobians).
void BM_3_FrameProjectWithJacobians(benchmark::State& state) {
  const Setup& s = GetSetup();
  const double* p = s.frame.F().params.data();
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      double xp[2], F_x[6], F_p[20];
      bool ok = models::FrameModel::ProjectWithJacobians(p, X.data(), xp, F_x, F_p);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xp);
      benchmark::DoNotOptimize(F_x);
      benchmark::DoNotOptimize(F_p);
    }
  }
  SetItems(state);
}

// The generated (Jet) evaluations of the hb chain's U and G stages alone.
void BM_3_HelmertEvaluateFirst(benchmark::State& state) {
  const Setup& s = GetSetup();
  const auto& stage = s.hb.U()[0];
  models::TransformDerivatives ud;
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      bool ok = stage.model->Evaluate(stage.params.data(), nullptr, X, models::Order::kFirst, &ud);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(ud);
    }
  }
  SetItems(state);
}
void BM_3_BrownEvaluateFirst(benchmark::State& state) {
  const Setup& s = GetSetup();
  const auto& stage = s.hb.G()[0];
  std::vector<Eigen::Vector2d> xp(s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) s.hb.ProjectIdeal(s.points[i], &xp[i]);
  models::CorrectionDerivatives gd;
  for (auto _ : state) {
    for (const Eigen::Vector2d& x : xp) {
      bool ok = stage.model->Evaluate(stage.params.data(), x, models::Order::kFirst, &gd);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(gd);
    }
  }
  SetItems(state);
}

// Value-only U and G of the hb chain (ImageChain::Project's stages).
void BM_3_HelmertApply(benchmark::State& state) {
  const Setup& s = GetSetup();
  const auto& stage = s.hb.U()[0];
  for (auto _ : state) {
    for (const Eigen::Vector3d& X : s.points) {
      Eigen::Vector3d x;
      bool ok = stage.model->Apply(stage.params.data(), nullptr, X, &x);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(x);
    }
  }
  SetItems(state);
}
void BM_3_BrownApply(benchmark::State& state) {
  const Setup& s = GetSetup();
  const auto& stage = s.hb.G()[0];
  std::vector<Eigen::Vector2d> xp(s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) s.hb.ProjectIdeal(s.points[i], &xp[i]);
  for (auto _ : state) {
    for (const Eigen::Vector2d& x : xp) {
      Eigen::Vector2d xpk;
      bool ok = stage.model->Apply(stage.params.data(), x, &xpk);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xpk);
    }
  }
  SetItems(state);
}

// ---------------------------------------------------------------------------
// 4. Reference points (bench-only experiments, not part of src): what a frame
// residual with analytic derivatives costs without the generic chain around
// it. Blocks as the baseline's: x (3) | frame parameters (10).

// x', F_x (2×3) and F_p (2×10), row-major, of collinearity in straight scalar
// code: the quantities of FrameModel::ProjectWithJacobians (checked against
// it in CheckScalarFrameJacobians). R = M(q)/|q|², d = Rᵀ(x − X0) = h/|q|² with
// h = Mᵀ Δ; along q the term −2 d qᵀ of ∂d/∂q drops out of A·∂d/∂q since A·d = 0.
bool ScalarFrameJacobians(const double* p, const double* X, double* xp, double* Fx, double* Fp) {
  const double w = p[3], a = p[4], b = p[5], e = p[6];
  // R = M/|q|²; |q|² cancels in x' and in every derivative below.
  const double M[9] = {w * w + a * a - b * b - e * e, 2 * (a * b - w * e), 2 * (a * e + w * b),
                       2 * (a * b + w * e), w * w - a * a + b * b - e * e, 2 * (b * e - w * a),
                       2 * (a * e - w * b), 2 * (b * e + w * a), w * w - a * a - b * b + e * e};
  const double D[3] = {X[0] - p[0], X[1] - p[1], X[2] - p[2]};
  double h[3];
  for (int i = 0; i < 3; ++i) h[i] = M[i] * D[0] + M[3 + i] * D[1] + M[6 + i] * D[2];
  if (h[2] == 0.0) return false;
  const double c = p[7], iz = 1.0 / h[2];
  const double u0 = h[0] * iz, u1 = h[1] * iz;  // d1/ξ, d2/ξ (|q|² cancels)
  xp[0] = p[8] - c * u0;
  xp[1] = p[9] - c * u1;
  if (Fx == nullptr) return true;
  const double ci = c * iz;  // c/h3 = (c/ξ)/|q|²
  // F_x(0, j) = (c/ξ)(u0 R(j,3) − R(j,1)) with R = M/|q|², ξ = h3/|q|²:
  // (c/h3)(u0 M(j,3) − M(j,1)).
  for (int j = 0; j < 3; ++j) {
    Fx[j] = ci * (u0 * M[3 * j + 2] - M[3 * j]);
    Fx[3 + j] = ci * (u1 * M[3 * j + 2] - M[3 * j + 1]);
  }
  // ∂h/∂q: column w = 2wΔ − 2u×Δ; columns u = −2Δuᵀ + 2(u·Δ)I + 2uΔᵀ + 2w[Δ]×.
  const double u[3] = {a, b, e};
  const double uD = a * D[0] + b * D[1] + e * D[2];
  const double uxD[3] = {b * D[2] - e * D[1], e * D[0] - a * D[2], a * D[1] - b * D[0]};
  const double Dx[9] = {0, -D[2], D[1], D[2], 0, -D[0], -D[1], D[0], 0};
  double dh[3][4];
  for (int i = 0; i < 3; ++i) {
    dh[i][0] = 2 * w * D[i] - 2 * uxD[i];
    for (int j = 0; j < 3; ++j) {
      dh[i][1 + j] = -2 * D[i] * u[j] + 2 * u[i] * D[j] + 2 * w * Dx[3 * i + j];
    }
    dh[i][1 + i] += 2 * uD;
  }
  // A·∂d/∂q with A = ∂x'/∂d, d = h/|q|²: (c/h3)(u_k ∂h3 − ∂h_k).
  for (int j = 0; j < 3; ++j) {
    Fp[j] = -Fx[j];
    Fp[10 + j] = -Fx[3 + j];
  }
  for (int j = 0; j < 4; ++j) {
    Fp[3 + j] = ci * (u0 * dh[2][j] - dh[0][j]);
    Fp[13 + j] = ci * (u1 * dh[2][j] - dh[1][j]);
  }
  Fp[7] = -u0;
  Fp[17] = -u1;
  Fp[8] = 1.0;
  Fp[9] = 0.0;
  Fp[18] = 0.0;
  Fp[19] = 1.0;
  return true;
}

using FrameJacobiansFn = bool (*)(const double*, const double*, double*, double*, double*);

// r = S(x'_obs − F(x)) with J_x = −S F_x, J_p = −S F_p from `fn`.
class AnalyticFrameResidual final : public ceres::SizedCostFunction<2, 3, 10> {
 public:
  AnalyticFrameResidual(FrameJacobiansFn fn, const Eigen::Vector2d& obs, const Eigen::Matrix2d& S)
      : fn_(fn), obs_(obs), S_(S) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double xp[2];
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> Fx;
    Eigen::Matrix<double, 2, 10, Eigen::RowMajor> Fp;
    const bool want = jacobians != nullptr;
    if (!fn_(parameters[1], parameters[0], xp, want ? Fx.data() : nullptr,
             want ? Fp.data() : nullptr)) {
      return false;
    }
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = S_ * (obs_ - Eigen::Vector2d(xp[0], xp[1]));
    if (!want) return true;
    if (jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = -S_ * Fx;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 10, Eigen::RowMajor>> J(jacobians[1]);
      J = -S_ * Fp;
    }
    return true;
  }

 private:
  FrameJacobiansFn fn_;
  Eigen::Vector2d obs_;
  Eigen::Matrix2d S_;
};

// Largest relative difference of the scalar closed form from src's, over the points.
double CheckScalarFrameJacobians() {
  const Setup& s = GetSetup();
  const double* p = s.frame.F().params.data();
  double worst = 0.0;
  for (const Eigen::Vector3d& X : s.points) {
    double xa[2], xb[2], Fxa[6], Fxb[6], Fpa[20], Fpb[20];
    models::FrameModel::ProjectWithJacobians(p, X.data(), xa, Fxa, Fpa);
    ScalarFrameJacobians(p, X.data(), xb, Fxb, Fpb);
    auto rel = [](const double* u, const double* v, int n) {
      double scale = 0.0, diff = 0.0;
      for (int i = 0; i < n; ++i) {
        scale = std::max(scale, std::abs(u[i]));
        diff = std::max(diff, std::abs(u[i] - v[i]));
      }
      return diff / scale;
    };
    worst = std::max({worst, rel(xa, xb, 2), rel(Fxa, Fxb, 6), rel(Fpa, Fpb, 10),
                      rel(Fpa + 10, Fpb + 10, 10)});
  }
  return worst;
}

ceres::CostFunction* NewAnalyticScalarResidual(const Eigen::Vector2d& obs,
                                               const Eigen::Matrix2d& S) {
  return new AnalyticFrameResidual(&ScalarFrameJacobians, obs, S);
}

ResidualSet MakeAnalyticSet(FrameJacobiansFn fn) {
  Setup& s = GetSetup();
  ResidualSet set;
  for (size_t i = 0; i < s.points.size(); ++i) {
    set.costs.emplace_back(new AnalyticFrameResidual(fn, s.frame_obs[i], s.sqrt_info));
    set.params.push_back({s.points[i].data(), s.frame.F().params.data()});
  }
  AllocateJacobians(&set);
  return set;
}

// The baseline's residual by autodiff again, but rotating with Ceres'
// QuaternionRotatePoint (by the conjugate: Rᵀ Δ) instead of building R(q)/|q|²
// entry by entry (FrameKernel::ImageVector): how much of the baseline's cost
// is that formulation.
struct CeresRotateFrameFunctor {
  template <typename T>
  bool operator()(const T* x, const T* f, T* r) const {
    const T q_conj[4] = {f[3], -f[4], -f[5], -f[6]};
    const T D[3] = {x[0] - f[0], x[1] - f[1], x[2] - f[2]};
    T d[3];
    ceres::QuaternionRotatePoint(q_conj, D, d);
    if (d[2] == T(0.0)) return false;
    const T ex = T(obs[0]) - (f[8] - f[7] * d[0] / d[2]);
    const T ey = T(obs[1]) - (f[9] - f[7] * d[1] / d[2]);
    r[0] = S(0, 0) * ex + S(0, 1) * ey;
    r[1] = S(1, 0) * ex + S(1, 1) * ey;
    return true;
  }
  Eigen::Vector2d obs;
  Eigen::Matrix2d S;
};

ceres::CostFunction* NewCeresRotateResidual(const Eigen::Vector2d& obs, const Eigen::Matrix2d& S) {
  return new ceres::AutoDiffCostFunction<CeresRotateFrameFunctor, 2, 3, 10>(
      new CeresRotateFrameFunctor{obs, S});
}

// Largest relative difference of residual and Jacobians of two frame residual
// factories (blocks 3 | 10) over the first points.
double CompareFrameResiduals(ceres::CostFunction* (*a)(const Eigen::Vector2d&,
                                                       const Eigen::Matrix2d&),
                             ceres::CostFunction* (*b)(const Eigen::Vector2d&,
                                                       const Eigen::Matrix2d&)) {
  const Setup& s = GetSetup();
  double worst = 0.0;
  for (size_t i = 0; i < std::min<size_t>(s.points.size(), 256); ++i) {
    std::unique_ptr<ceres::CostFunction> ca(a(s.frame_obs[i], s.sqrt_info));
    std::unique_ptr<ceres::CostFunction> cb(b(s.frame_obs[i], s.sqrt_info));
    const double* params[2] = {s.points[i].data(), s.frame.F().params.data()};
    double ra[2], rb[2], ja0[6], jb0[6], ja1[20], jb1[20];
    double* ja[2] = {ja0, ja1};
    double* jb[2] = {jb0, jb1};
    if (!ca->Evaluate(params, ra, ja) || !cb->Evaluate(params, rb, jb)) return INFINITY;
    auto rel = [](const double* u, const double* v, int n) {
      double scale = 0.0, diff = 0.0;
      for (int k = 0; k < n; ++k) {
        scale = std::max(scale, std::abs(u[k]));
        diff = std::max(diff, std::abs(u[k] - v[k]));
      }
      return diff / scale;
    };
    worst = std::max({worst, rel(ra, rb, 2), rel(ja0, jb0, 6), rel(ja1, jb1, 20)});
  }
  return worst;
}

ceres::CostFunction* NewAnalyticScalarResidual(const Eigen::Vector2d& obs,
                                               const Eigen::Matrix2d& S);

void BM_4_AutodiffCeresRotate(benchmark::State& state) {
  static const ResidualSet set = [] {
    Setup& s = GetSetup();
    ResidualSet r;
    for (size_t i = 0; i < s.points.size(); ++i) {
      r.costs.emplace_back(NewCeresRotateResidual(s.frame_obs[i], s.sqrt_info));
      r.params.push_back({s.points[i].data(), s.frame.F().params.data()});
    }
    AllocateJacobians(&r);
    return r;
  }();
  EvaluateResiduals(state, set);
}

void BM_4_AnalyticResidualSrcClosedForm(benchmark::State& state) {
  static const ResidualSet set = MakeAnalyticSet(&models::FrameModel::ProjectWithJacobians);
  EvaluateResiduals(state, set);
}
void BM_4_AnalyticResidualScalar(benchmark::State& state) {
  static const ResidualSet set = MakeAnalyticSet(&ScalarFrameJacobians);
  EvaluateResiduals(state, set);
}

// ---------------------------------------------------------------------------
// 5. The goals, measured paired: baseline and candidate alternate over chunks
// of the points within one benchmark (in ABBA order), so that both see the
// same state of a shared machine; counters: base_ns and cand_ns per point and
// ratio = t_base/t_cand of their accumulated times.

template <class RunA, class RunB>
void Paired(benchmark::State& state, size_t chunk, const RunA& run_base, const RunB& run_cand) {
  using Clock = std::chrono::steady_clock;
  const size_t n = GetSetup().points.size();
  double t_base = 0.0, t_cand = 0.0;
  bool flip = false;
  auto timed = [](const auto& run, size_t begin, size_t end) {
    const Clock::time_point t0 = Clock::now();
    run(begin, end);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (auto _ : state) {
    for (size_t begin = 0; begin < n; begin += chunk) {
      const size_t end = std::min(n, begin + chunk);
      if (flip) {
        t_cand += timed(run_cand, begin, end);
        t_base += timed(run_base, begin, end);
      } else {
        t_base += timed(run_base, begin, end);
        t_cand += timed(run_cand, begin, end);
      }
      flip = !flip;
    }
  }
  const double items = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.counters["base_ns"] = t_base * 1e9 / items;
  state.counters["cand_ns"] = t_cand * 1e9 / items;
  state.counters["ratio"] = t_base / t_cand;
}

// 1a (baseline) against 1c.
void BM_5_PairedCollinearityVsTable(benchmark::State& state) {
  const Setup& s = GetSetup();
  const double* p = s.frame.F().params.data();
  auto kernel = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      Eigen::Vector2d xp;
      bool ok = models::FrameKernel::Project<double>(p, s.points[i].data(), xp.data());
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xp);
    }
  };
  auto table = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      Eigen::Vector2d xp, xpk;
      bool ok = s.frame_table.ProjectIdeal(s.points[i], &xp) && s.frame.Correct(xp, &xpk);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(xpk);
    }
  };
  Paired(state, 1024, kernel, table);
}

// 2a (baseline) against 2b.
void BM_5_PairedAutodiffVsUniversal(benchmark::State& state) {
  static const ResidualSet autodiff = MakeAutodiffSet();
  static const ResidualSet universal =
      MakeChainSet(&GetSetup().frame, &GetSetup().frame_table, GetSetup().frame_obs, true);
  auto evaluate = [](const ResidualSet& set) {
    return [&set](size_t begin, size_t end) {
      double* const* jacobians = set.jacobians.data();
      for (size_t i = begin; i < end; ++i) {
        double r[2];
        bool ok = set.costs[i]->Evaluate(set.params[i].data(), r,
                                         const_cast<double**>(jacobians));
        benchmark::DoNotOptimize(ok);
        benchmark::DoNotOptimize(r);
        benchmark::ClobberMemory();
      }
    };
  };
  Paired(state, 256, evaluate(autodiff), evaluate(universal));
}

// ---------------------------------------------------------------------------
// The registry of what runs, and the summary.

struct Entry {
  const char* name;
  void (*fn)(benchmark::State&);
  const char* what;
};

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = {
      {"1a_collinearity_kernel", BM_1a_Collinearity,
       "FrameKernel::Project<double> (baseline)"},
      {"1b_chain_frame", BM_1b_ChainFrame, "ImageChain::Project, U none, F frame"},
      {"1c_table_frame", BM_1c_TableFrame, "SegmentTable::ProjectIdeal + Correct (frame)"},
      {"1d_chain_frame_helmert_brown", BM_1d_ChainHB,
       "ImageChain::Project, U helmert, F frame, G brown"},
      {"1e_table_frame_helmert_brown", BM_1e_TableHB,
       "SegmentTable::ProjectIdeal + Correct (helmert, brown)"},
      {"2a_autodiff_collinearity", BM_2a_AutodiffCollinearity,
       "CreateRigorousFrameResidual (Ceres autodiff, baseline)"},
      {"2b_universal_frame", BM_2b_UniversalFrame, "UniversalResidual, frame table"},
      {"2c_rigorous_chain_frame", BM_2c_RigorousChainFrame, "RigorousChainResidual, frame"},
      {"2d_universal_frame_helmert_brown", BM_2d_UniversalHB,
       "UniversalResidual, helmert + frame table + brown"},
      {"2e_rigorous_chain_frame_helmert_brown", BM_2e_RigorousChainHB,
       "RigorousChainResidual, helmert + frame + brown"},
      {"3_universal_frame_value_only", BM_3_UniversalFrameValueOnly,
       "UniversalResidual (frame), no Jacobians"},
      {"3_universal_frame_point_jacobian_only", BM_3_UniversalFramePointJacobianOnly,
       "UniversalResidual (frame), only the X̄ Jacobian"},
      {"3_universal_hb_point_jacobian_only", BM_3_UniversalHBPointJacobianOnly,
       "UniversalResidual (hb), only the X̄ Jacobian"},
      {"3_form_with_jacobian_frame", BM_3_FormWithJacobianFrame,
       "SegmentTable::Find + TaylorSegment::EvaluateWithJacobian"},
      {"3_evaluate_correction_frame", BM_3_EvaluateCorrectionFrame,
       "ImageChain::EvaluateCorrection with G_p (no G)"},
      {"3_evaluate_correction_hb", BM_3_EvaluateCorrectionHB,
       "ImageChain::EvaluateCorrection with G_p (brown)"},
      {"3_evaluate_ideal_first_frame", BM_3_EvaluateIdealFirstFrame,
       "ImageChain::EvaluateIdeal(kFirst), frame"},
      {"3_evaluate_ideal_first_hb", BM_3_EvaluateIdealFirstHB,
       "ImageChain::EvaluateIdeal(kFirst), helmert + frame"},
      {"3_construct_ideal_derivatives", BM_3_ConstructIdealDerivatives,
       "IdealDerivatives constructor alone"},
      {"3_construct_taking_transform_derivatives", BM_3_ConstructTakingAndTransformDerivatives,
       "TakingDerivatives + TransformDerivatives constructors"},
      {"3_frame_project_with_jacobians", BM_3_FrameProjectWithJacobians,
       "FrameModel::ProjectWithJacobians (closed form x', F_x, F_p)"},
      {"3_helmert_evaluate_first", BM_3_HelmertEvaluateFirst,
       "GeneratedTransform<Helmert>::Evaluate(kFirst) (Jets)"},
      {"3_brown_evaluate_first", BM_3_BrownEvaluateFirst,
       "GeneratedCorrection<Brown>::Evaluate(kFirst) (Jets)"},
      {"3_helmert_apply", BM_3_HelmertApply, "GeneratedTransform<Helmert>::Apply (value)"},
      {"3_brown_apply", BM_3_BrownApply, "GeneratedCorrection<Brown>::Apply (value)"},
      {"4_autodiff_collinearity_ceres_rotate", BM_4_AutodiffCeresRotate,
       "bench-only autodiff, ceres::QuaternionRotatePoint instead of R(q)"},
      {"4_analytic_residual_src_closed_form", BM_4_AnalyticResidualSrcClosedForm,
       "bench-only residual on FrameModel::ProjectWithJacobians"},
      {"4_analytic_residual_scalar", BM_4_AnalyticResidualScalar,
       "bench-only residual, straight scalar collinearity Jacobians"},
      {"5_paired_1a_vs_1c", BM_5_PairedCollinearityVsTable,
       "1a and 1c alternating over chunks of 1024 points"},
      {"5_paired_2a_vs_2b", BM_5_PairedAutodiffVsUniversal,
       "2a and 2b alternating over chunks of 256 points"},
  };
  return entries;
}

struct Timing {
  double real_ns = 0.0;  // best repetition, ns per item
  double cpu_ns = 0.0;   // CPU time of that repetition
  double median_ns = 0.0;
  double spread = 0.0;   // slowest / fastest repetition − 1
  int repetitions = 0;
};

// Counters of a paired benchmark (section 5), median over repetitions.
struct PairedTiming {
  double base_ns = 0.0, cand_ns = 0.0, ratio = 0.0;
  double ratio_min = 0.0, ratio_max = 0.0;
  int repetitions = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The console reporter, keeping ns per item of every repetition. With
// repetitions the console shows only their median, in registration order at
// the end of the run (interleaved repetitions finish in random order); the
// JSON file keeps every repetition and aggregate.
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CollectingReporter(OutputOptions options) : ConsoleReporter(options) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (median || single || run.error_occurred) shown_.push_back(run);
    }
    const double items = static_cast<double>(GetSetup().points.size());
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred || run.iterations <= 0) {
        continue;
      }
      const std::string name = run.benchmark_name();
      const double n = static_cast<double>(run.iterations) * items;
      samples_[name].push_back(
          {run.real_accumulated_time * 1e9 / n, run.cpu_accumulated_time * 1e9 / n});
      auto ratio = run.counters.find("ratio");
      if (ratio != run.counters.end()) {
        std::vector<double>* c = paired_samples_[name];
        c[0].push_back(run.counters.at("base_ns").value);
        c[1].push_back(run.counters.at("cand_ns").value);
        c[2].push_back(ratio->second.value);
      }
    }
  }

  void Finalize() override {
    std::stable_sort(shown_.begin(), shown_.end(), [](const Run& a, const Run& b) {
      return a.family_index < b.family_index;
    });
    if (!shown_.empty()) ConsoleReporter::ReportRuns(shown_);
    ConsoleReporter::Finalize();
  }

  // Best (fastest) repetition of a benchmark, or null if it did not run.
  const Timing* Find(const std::string& name) {
    auto it = samples_.find(name);
    if (it == samples_.end() || it->second.empty()) return nullptr;
    std::vector<std::pair<double, double>> v = it->second;
    std::sort(v.begin(), v.end());
    std::vector<double> real;
    for (const auto& x : v) real.push_back(x.first);
    Timing& t = timings_[name];
    t.real_ns = v.front().first;
    t.cpu_ns = v.front().second;
    t.median_ns = Median(real);
    t.spread = v.back().first / v.front().first - 1.0;
    t.repetitions = static_cast<int>(v.size());
    return &t;
  }

  bool FindPaired(const std::string& name, PairedTiming* p) const {
    auto it = paired_samples_.find(name);
    if (it == paired_samples_.end() || it->second[2].empty()) return false;
    const std::vector<double>* c = it->second;
    p->base_ns = Median(c[0]);
    p->cand_ns = Median(c[1]);
    p->ratio = Median(c[2]);
    p->ratio_min = *std::min_element(c[2].begin(), c[2].end());
    p->ratio_max = *std::max_element(c[2].begin(), c[2].end());
    p->repetitions = static_cast<int>(c[2].size());
    return true;
  }

 private:
  std::vector<Run> shown_;
  std::map<std::string, std::vector<std::pair<double, double>>> samples_;  // (real, cpu) ns/item
  std::map<std::string, std::vector<double>[3]> paired_samples_;  // base_ns, cand_ns, ratio
  std::map<std::string, Timing> timings_;
};

void PrintGroup(CollectingReporter& reporter, const char* title, const char* baseline,
                const std::vector<const char*>& names) {
  const Timing* base = reporter.Find(baseline);
  std::printf("\n### %s\n\n", title);
  std::printf("| benchmark | what | ns/item (best) | ns/item (median) | spread | M items/s | "
              "speedup vs %s (t_base/t) |\n",
              baseline);
  std::printf("|---|---|---:|---:|---:|---:|---:|\n");
  for (const char* name : names) {
    const Timing* t = reporter.Find(name);
    if (t == nullptr) continue;
    const char* what = "";
    for (const Entry& e : Entries()) {
      if (std::string(e.name) == name) what = e.what;
    }
    char ratio[32] = "n/a";
    if (base != nullptr) std::snprintf(ratio, sizeof ratio, "%.2f", base->real_ns / t->real_ns);
    std::printf("| %s | %s | %.1f | %.1f | %.0f%% | %.1f | %s |\n", name, what, t->real_ns,
                t->median_ns, 100.0 * t->spread, 1e3 / t->real_ns, ratio);
  }
}

void PrintSummary(CollectingReporter& reporter) {
  const Setup& s = GetSetup();
  std::printf("\n## projection_benchmark summary\n\n");
  std::printf("Setup: %zu object points (seed %u) in the footprint of a px frame camera "
              "(c = %.2f px, format ±%.0f × ±%.0f px, heights %.0f..%.0f m).\n",
              s.points.size(), kSeed, kFocal, kHalfWidth, kHalfHeight, kHeightMin, kHeightMax);
  int repetitions = 0;
  for (const Entry& e : Entries()) {
    if (const Timing* t = reporter.Find(e.name)) repetitions = std::max(repetitions, t->repetitions);
  }
  std::printf("Times: real time per item (one item = one point), best and median of %d "
              "repetition(s); spread = slowest/fastest repetition − 1; ratios use the best.\n",
              repetitions);
  std::printf("Tables: frame %d segment(s), R %s, %zu bytes, max |table − rigorous| = %.2e px; "
              "frame+helmert+brown %d segment(s), R %s, max |table − rigorous| = %.2e px "
              "(tolerance %.0e px).\n",
              s.frame_table.num_segments(),
              s.frame_table.segment(0).has_R ? "kept" : "skipped", s.frame_table.memory_bytes(),
              s.frame_table_max_diff, s.hb_table.num_segments(),
              s.hb_table.segment(0).has_R ? "kept" : "skipped", s.hb_table_max_diff,
              s.frame_table.tolerance());
  std::printf("Chains: |F∘U(helmert chain) − F(frame chain)| ≤ %.2e px (same image positions); "
              "Brown shifts by up to %.2f px.\n",
              s.hb_vs_frame_ideal_max_diff, s.brown_max_shift);
  std::printf("Bench-only scalar collinearity Jacobians vs FrameModel::ProjectWithJacobians: "
              "max relative difference %.1e; residual + Jacobians of the bench-only residuals "
              "vs the baseline: ceres-rotate autodiff %.1e, scalar analytic %.1e.\n",
              CheckScalarFrameJacobians(),
              CompareFrameResiduals(&adjust::CreateRigorousFrameResidual, &NewCeresRotateResidual),
              CompareFrameResiduals(&adjust::CreateRigorousFrameResidual,
                                    &NewAnalyticScalarResidual));
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) > 0) {
    std::printf("Load average at the end: %.2f %.2f %.2f (on %ld cores).\n", load[0], load[1],
                load[2], sysconf(_SC_NPROCESSORS_ONLN));
  }

  PrintGroup(reporter, "1. Projections, value only (object -> observed image)",
             "1a_collinearity_kernel",
             {"1a_collinearity_kernel", "1b_chain_frame", "1c_table_frame",
              "1d_chain_frame_helmert_brown", "1e_table_frame_helmert_brown"});
  PrintGroup(reporter, "2. Residual + all Jacobians (point and parameters), frame",
             "2a_autodiff_collinearity",
             {"2a_autodiff_collinearity", "2b_universal_frame", "2c_rigorous_chain_frame"});
  PrintGroup(reporter, "2'. Residual + all Jacobians, frame + Helmert + Brown",
             "2e_rigorous_chain_frame_helmert_brown",
             {"2d_universal_frame_helmert_brown", "2e_rigorous_chain_frame_helmert_brown"});
  {
    std::vector<const char*> names;
    for (const Entry& e : Entries()) {
      if (e.name[0] == '3') names.push_back(e.name);
    }
    PrintGroup(reporter, "3. Breakdown (diagnostics; speedup column vs 2b)",
               "2b_universal_frame", names);
  }
  PrintGroup(reporter,
             "4. Reference points: frame residual with analytic Jacobians, no chain "
             "(bench-only experiments)",
             "2a_autodiff_collinearity",
             {"2a_autodiff_collinearity", "2b_universal_frame",
              "4_autodiff_collinearity_ceres_rotate", "4_analytic_residual_src_closed_form",
              "4_analytic_residual_scalar"});

  std::printf("\n### Goals\n\n");
  // Paired (section 5) where it ran: baseline and candidate alternate over the
  // same stretch of time; else the separate benchmarks' best repetitions.
  auto goal = [&](const char* label, const char* paired, const char* base, const char* cand,
                  bool slowdown, double limit) {
    PairedTiming p;
    double r = 0.0, tb = 0.0, tc = 0.0;
    std::string how;
    if (reporter.FindPaired(paired, &p)) {
      tb = p.base_ns;
      tc = p.cand_ns;
      r = slowdown ? 1.0 / p.ratio : p.ratio;
      const double lo = slowdown ? 1.0 / p.ratio_max : p.ratio_min;
      const double hi = slowdown ? 1.0 / p.ratio_min : p.ratio_max;
      char buf[160];
      std::snprintf(buf, sizeof buf, "paired (%s), median of %d, range %.2f..%.2f", paired,
                    p.repetitions, lo, hi);
      how = buf;
    } else {
      const Timing* b = reporter.Find(base);
      const Timing* c = reporter.Find(cand);
      if (b == nullptr || c == nullptr) {
        std::printf("- %s: not measured in this run\n", label);
        return;
      }
      tb = b->real_ns;
      tc = c->real_ns;
      r = slowdown ? tc / tb : tb / tc;
      how = "separate runs, best repetitions";
    }
    const bool met = slowdown ? r <= limit : r >= limit;
    std::printf("- %s: t(%s)/t(%s) = %.1f/%.1f ns = %.2f (goal %s %.2f; %s): %s\n", label,
                slowdown ? cand : base, slowdown ? base : cand, slowdown ? tc : tb,
                slowdown ? tb : tc, r, slowdown ? "<=" : ">=", limit, how.c_str(),
                met ? "MET" : "NOT MET");
  };
  goal("one-segment frame table within 1.5x of plain collinearity", "5_paired_1a_vs_1c",
       "1a_collinearity_kernel", "1c_table_frame", true, 1.5);
  goal("universal residual >= 3x faster than autodiff collinearity", "5_paired_2a_vs_2b",
       "2a_autodiff_collinearity", "2b_universal_frame", false, 3.0);
  if (const Timing* a = reporter.Find("2a_autodiff_collinearity")) {
    std::printf("- autodiff collinearity residual: %.1f ns here (prototype: ~250 ns)\n",
                a->real_ns);
  }
  std::fflush(stdout);
}

}  // namespace

// Defaults unless given on the command line: 5 short repetitions in random
// order, so that the ratios compare benchmarks measured across the same
// stretch of time (a shared 2-core machine drifts by 10-30 % over a run).
std::vector<std::string> DefaultFlags(int argc, char** argv) {
  const std::vector<std::pair<std::string, std::string>> defaults = {
      {"--benchmark_repetitions", "5"},
      {"--benchmark_min_time", "0.1"},
      {"--benchmark_enable_random_interleaving", "true"},
  };
  std::vector<std::string> added;
  for (const auto& [flag, value] : defaults) {
    bool given = false;
    for (int i = 1; i < argc; ++i) {
      given = given || std::string(argv[i]).rfind(flag, 0) == 0;
    }
    if (!given) added.push_back(flag + "=" + value);
  }
  return added;
}

int main(int argc, char** argv) {
  std::vector<std::string> added = DefaultFlags(argc, argv);
  std::vector<char*> args(argv, argv + argc);
  for (std::string& a : added) args.push_back(a.data());
  int num_args = static_cast<int>(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&num_args, args.data());
  if (benchmark::ReportUnrecognizedArguments(num_args, args.data())) return 1;
  GetSetup();  // build the chains, tables and points before timing anything
  for (const Entry& e : Entries()) benchmark::RegisterBenchmark(e.name, e.fn);

  const char* term = std::getenv("TERM");
  const bool color = isatty(STDOUT_FILENO) && term != nullptr && std::string(term) != "dumb";
  CollectingReporter reporter(color ? benchmark::ConsoleReporter::OO_ColorTabular
                                    : benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  PrintSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
