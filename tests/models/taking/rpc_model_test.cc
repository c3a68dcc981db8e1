// RPC00B taking model with image-space bias (rpc_model.h): the analytic
// RpcModel against rpc00b.json (all cases, README tolerances), against the
// Jet-generated reference (tight, all 96 parameter columns, non-zero bias)
// and against central differences (loose); the bias algebra, the validity
// box, the antimeridian wrap and the failure paths.

#include "models/taking/rpc_model.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "universal/chain.h"
#include "models/transforms/identity_transform.h"
#include "models/model_checks.h"
#include "models/registry.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;
using RK = RpcKernel;

const char* const kScalarNames[10] = {"LINE_OFF",   "SAMP_OFF",   "LAT_OFF",  "LONG_OFF",
                                      "HEIGHT_OFF", "LINE_SCALE", "SAMP_SCALE", "LAT_SCALE",
                                      "LONG_SCALE", "HEIGHT_SCALE"};
const char* const kBlockNames[4] = {"LINE_NUM_COEFF", "LINE_DEN_COEFF", "SAMP_NUM_COEFF",
                                    "SAMP_DEN_COEFF"};

// The model's 96 parameters for a case: its bias (file param_order) and its
// named coefficient set.
std::vector<double> CaseParams(const Json& file, const Json& c) {
  std::vector<double> p;
  for (const Json& name : file["param_order"]) p.push_back(c["params"][name.get<std::string>()]);
  const Json& set = file["rpc_sets"][c["params"]["rpc"].get<std::string>()];
  for (const char* n : kScalarNames) p.push_back(set[n].get<double>());
  for (const char* b : kBlockNames) {
    EXPECT_EQ(set[b].size(), 20u);
    for (const Json& v : set[b]) p.push_back(v.get<double>());
  }
  return p;
}

// A bias of realistic size (px, and 1e-5 px/px affine terms).
void SetBias(std::vector<double>* p) {
  (*p)[RK::kLineA0] = 3.25;
  (*p)[RK::kLineASample] = 2e-5;
  (*p)[RK::kLineALine] = -3e-5;
  (*p)[RK::kSampleB0] = -1.5;
  (*p)[RK::kSampleBSample] = 4e-5;
  (*p)[RK::kSampleBLine] = 1e-5;
}

TEST(RpcModel, Description) {
  const RpcModel rpc;
  EXPECT_EQ(rpc.name(), "rpc");
  ASSERT_EQ(rpc.num_params(), 96);
  ASSERT_EQ(rpc.num_params(), kMaxModelParams);
  const Json file = testing::LoadVectors("rpc00b.json");
  ASSERT_EQ(file["param_order"].size(), 6u);
  for (int q = 0; q < 6; ++q) {
    EXPECT_EQ(rpc.params_info()[q].name, file["param_order"][q].get<std::string>());
  }
  EXPECT_EQ(file["output_names"], Json({"line", "sample"}));
  EXPECT_EQ(file["point_names"], Json({"lat_deg", "lon_deg", "h_m"}));
  EXPECT_EQ(rpc.params_info()[RK::kLineOff].name, "LINE_OFF");
  EXPECT_EQ(rpc.params_info()[RK::kHeightScale].name, "HEIGHT_SCALE");
  EXPECT_EQ(rpc.params_info()[RK::kLineNum].name, "LINE_NUM_COEFF_1");
  EXPECT_EQ(rpc.params_info()[RK::kSampDen + 19].name, "SAMP_DEN_COEFF_20");
  // "rpc": only the shifts free; "rpc-affine": all six; the RPC numbers never.
  const RpcModel affine(true);
  EXPECT_EQ(affine.name(), "rpc-affine");
  for (int q = 0; q < 96; ++q) {
    const bool shift = q == RK::kLineA0 || q == RK::kSampleB0;
    EXPECT_EQ(rpc.params_info()[q].adjustable, shift) << rpc.params_info()[q].name;
    EXPECT_EQ(affine.params_info()[q].adjustable, q < 6) << affine.params_info()[q].name;
    EXPECT_EQ(rpc.params_info()[q].scope, ParamScope::kImage);
  }
  // Defaults are a valid (if empty) RPC: unit scales and denominators 1.
  const std::vector<double> d = rpc.DefaultParams();
  std::string error;
  EXPECT_TRUE(rpc.CheckParams(d.data(), &error)) << error;
  EXPECT_TRUE(rpc.quaternion_offsets().empty());
}

TEST(RpcModel, Registered) {
  for (const char* name : {"rpc", "rpc-affine"}) {
    const auto F = DefaultRegistry().MakeTakingModel(name);
    ASSERT_NE(F, nullptr) << name;
    EXPECT_EQ(F->name(), name);
    EXPECT_EQ(F->num_params(), 96);
  }
}

TEST(RpcModel, ReferenceVectors) {
  const RpcModel rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  ASSERT_EQ(file["cases"].size(), 36u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = CaseParams(file, c);
    const Eigen::Vector3d x = JsonVector(c["point"]);
    for (const bool autodiff : {false, true}) {
      SCOPED_TRACE(autodiff ? "EvaluateAutodiff" : "Evaluate");
      TakingDerivatives d;
      ASSERT_TRUE(autodiff ? rpc.EvaluateAutodiff(p.data(), x, Order::kSecond, &d)
                           : rpc.Evaluate(p.data(), x, Order::kSecond, &d));
      // README: RPC values to 1e-9 px absolute, Jacobians 1e-7, Hessians 1e-6.
      EXPECT_TRUE(VectorNear(d.xp, JsonVector(c["value"]), 0.0, 1e-9));
      EXPECT_TRUE(MatrixNear(d.F_x, JsonMatrix(c["jacobian"]), 1e-7));
      EXPECT_TRUE(HessianNear(d.F_xx, JsonHessian(c["hessian"]), 1e-6));
      const Eigen::MatrixXd Jp = JsonMatrix(c["jacobian_params"]);
      const Eigen::MatrixXd ours = Eigen::MatrixXd(d.F_p).leftCols(6);
      EXPECT_TRUE(MatrixNear(ours, Jp, 1e-7));
      EXPECT_TRUE(testing::ColumnsNear(ours, Jp, 1e-7));
      EXPECT_FALSE(d.has_ratio);
      for (int k = 0; k < 2; ++k) EXPECT_TRUE(d.R_F[k] == d.F_xx[k]);
    }
    Eigen::Vector2d xp;
    ASSERT_TRUE(rpc.Project(p.data(), x, &xp));
    EXPECT_TRUE(VectorNear(xp, JsonVector(c["value"]), 0.0, 1e-9));
  }
}

// Analytic vs Jets, all 96 columns, at a non-zero bias and at points over
// the validity box (and a little beyond it).
TEST(RpcModel, AnalyticMatchesGenerated) {
  const RpcModel rpc(true);
  const Json file = testing::LoadVectors("rpc00b.json");
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.1, 1.1);
  for (const std::string set : {"real_voxelglobe", "synthetic_a", "synthetic_b"}) {
    SCOPED_TRACE(set);
    Json c = file["cases"][0];
    c["params"]["rpc"] = set;
    std::vector<double> p = CaseParams(file, c);
    SetBias(&p);
    for (int n = 0; n < 20; ++n) {
      const Eigen::Vector3d x(p[RK::kLatOff] + u(rng) * p[RK::kLatScale],
                              p[RK::kLongOff] + u(rng) * p[RK::kLongScale],
                              p[RK::kHeightOff] + u(rng) * p[RK::kHeightScale]);
      TakingDerivatives a, g;
      ASSERT_TRUE(rpc.Evaluate(p.data(), x, Order::kSecond, &a));
      ASSERT_TRUE(rpc.EvaluateAutodiff(p.data(), x, Order::kSecond, &g));
      EXPECT_TRUE(VectorNear(a.xp, g.xp, 1e-14, 1e-10));
      EXPECT_TRUE(MatrixNear(a.F_x, g.F_x, 1e-12));
      EXPECT_TRUE(HessianNear(a.F_xx, g.F_xx, 1e-11));
      ASSERT_EQ(a.F_p.cols(), 96);
      ASSERT_EQ(g.F_p.cols(), 96);
      EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-12));
      EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(a.F_p), Eigen::MatrixXd(g.F_p), 1e-11));
      // kFirst gives the same first derivatives.
      TakingDerivatives f;
      ASSERT_TRUE(rpc.Evaluate(p.data(), x, Order::kFirst, &f));
      EXPECT_TRUE(f.F_x == a.F_x);
    }
  }
}

// The validity box through the interface (reports ask the model, not its
// class): inside within the margin, outside naming the worst coordinate.
TEST(RpcModel, ValidityDomainAndBiasTermsThroughTheInterface) {
  const RpcModel rpc(true);
  const TakingModel& F = rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  const std::vector<double> p = CaseParams(file, file["cases"][0]);
  EXPECT_TRUE(F.has_validity_domain());
  std::string where;
  const Eigen::Vector3d centre(p[RK::kLatOff], p[RK::kLongOff], p[RK::kHeightOff]);
  EXPECT_TRUE(F.InValidityDomain(p.data(), centre, 0.0, &where));
  EXPECT_TRUE(where.empty());
  // |L| = 1.25 (L is the normalised longitude): outside, inside with a 30 % margin.
  const Eigen::Vector3d east = centre + Eigen::Vector3d(0.0, 1.25 * p[RK::kLongScale], 0.0);
  EXPECT_FALSE(F.InValidityDomain(p.data(), east, 0.0, &where));
  EXPECT_EQ(where, "RPC validity box (|L| = 1.250)");
  EXPECT_TRUE(F.InValidityDomain(p.data(), east, 0.3, &where));
  const std::vector<int> bias = F.bias_params();
  ASSERT_EQ(bias.size(), static_cast<size_t>(RK::kNumBiasParams));
  EXPECT_EQ(F.params_info()[bias[0]].name, "line_a0");
  EXPECT_EQ(F.params_info()[bias[5]].name, "sample_b_line");
}

TEST(RpcModel, MatchesCentralDifferences) {
  const RpcModel rpc(true);
  const Json file = testing::LoadVectors("rpc00b.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    std::vector<double> p = CaseParams(file, c);
    SetBias(&p);
    // Degrees and metres share one input step: 1e-4 is ~1e-3 of LAT_SCALE
    // (truncation ~1e-8 relative) and well above cancellation for h.
    testing::FiniteDifferenceSteps h;
    h.input = 1e-4;
    h.params.resize(96);
    h.params.head(6) << 1e-3, 1e-7, 1e-7, 1e-3, 1e-7, 1e-7;
    h.params.segment(6, 10) << 1e-3, 1e-3, 1e-6, 1e-6, 1e-2, 1e-3, 1e-3, 1e-7, 1e-7, 1e-2;
    h.params.tail(80).setConstant(1e-6);
    testing::ExpectTakingModelMatchesCentralDifferences(rpc, p, JsonVector(c["point"]), h,
                                                        {1e-6, 1e-5});
  }
}

// x' = M (line_r, sample_r) + (a0, b0) with the RPC values of the vectors.
TEST(RpcModel, BiasIsAppliedToTheRpcCoordinates) {
  const RpcModel rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  for (const Json& c : file["cases"]) {
    std::vector<double> p = CaseParams(file, c);
    SetBias(&p);
    const Eigen::Vector2d r = JsonVector(c["value"]);
    const Eigen::Vector2d expected(
        r[0] + 3.25 + 2e-5 * r[1] - 3e-5 * r[0],
        r[1] - 1.5 + 4e-5 * r[1] + 1e-5 * r[0]);
    Eigen::Vector2d xp;
    ASSERT_TRUE(rpc.Project(p.data(), JsonVector(c["point"]), &xp));
    EXPECT_TRUE(VectorNear(xp, expected, 0.0, 1e-9)) << c["id"];
  }
}

TEST(RpcModel, OffsetPointGivesTheConstantTermRatio) {
  const RpcModel rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  const std::vector<double> p = CaseParams(file, file["cases"][0]);
  const Eigen::Vector3d x(p[RK::kLatOff], p[RK::kLongOff], p[RK::kHeightOff]);
  EXPECT_TRUE(RpcModel::Normalised(p.data(), x).isZero(0.0));
  Eigen::Vector2d xp;
  ASSERT_TRUE(rpc.Project(p.data(), x, &xp));
  EXPECT_EQ(xp[0], p[RK::kLineNum] / p[RK::kLineDen] * p[RK::kLineScale] + p[RK::kLineOff]);
  EXPECT_EQ(xp[1], p[RK::kSampNum] / p[RK::kSampDen] * p[RK::kSampScale] + p[RK::kSampOff]);
}

TEST(RpcModel, ValidityBox) {
  const Json file = testing::LoadVectors("rpc00b.json");
  const std::vector<double> p = CaseParams(file, file["cases"][0]);  // LAT_SCALE < 0
  auto at = [&](double P, double L, double H) {
    return Eigen::Vector3d(p[RK::kLatOff] + P * p[RK::kLatScale],
                           p[RK::kLongOff] + L * p[RK::kLongScale],
                           p[RK::kHeightOff] + H * p[RK::kHeightScale]);
  };
  EXPECT_TRUE(RpcModel::Normalised(p.data(), at(0.5, -0.25, 0.75))
                  .isApprox(Eigen::Vector3d(0.5, -0.25, 0.75), 1e-12));
  EXPECT_TRUE(RpcModel::InValidityBox(p.data(), at(0.0, 0.0, 0.0)));
  EXPECT_TRUE(RpcModel::InValidityBox(p.data(), at(-0.99, 0.99, -0.99)));
  EXPECT_FALSE(RpcModel::InValidityBox(p.data(), at(1.05, 0.0, 0.0)));
  EXPECT_FALSE(RpcModel::InValidityBox(p.data(), at(0.0, -1.05, 0.0)));
  EXPECT_FALSE(RpcModel::InValidityBox(p.data(), at(0.0, 0.0, 1.05)));
  EXPECT_TRUE(RpcModel::InValidityBox(p.data(), at(1.05, -1.05, 1.05), 0.1));
  EXPECT_FALSE(RpcModel::InValidityBox(p.data(), at(0.0, 0.0, -1.2), 0.1));
  // Each case states its normalised (P, L, H) to 3 decimals; every case is
  // inside the box with a 0.1 margin (held-out points reach 1.1 at most), and
  // the box test agrees with the stated coordinates.
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> q = CaseParams(file, c);
    const Eigen::Vector3d x = JsonVector(c["point"]);
    const std::string text = c["description"];
    Eigen::Vector3d stated;
    ASSERT_EQ(std::sscanf(text.c_str() + text.find("~ ("), "~ (%lf, %lf, %lf)", &stated[0],
                          &stated[1], &stated[2]),
              3);
    const Eigen::Vector3d u = RpcModel::Normalised(q.data(), x);
    EXPECT_TRUE(VectorNear(u, stated, 0.0, 5e-4 + 1e-12));
    EXPECT_TRUE(RpcModel::InValidityBox(q.data(), x, 0.1));
    EXPECT_EQ(RpcModel::InValidityBox(q.data(), x), u.cwiseAbs().maxCoeff() <= 1.0);
  }
}

TEST(RpcModel, LongitudeWrapsAtTheAntimeridian) {
  const RpcModel rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  std::vector<double> p = CaseParams(file, file["cases"][0]);
  p[RK::kLongOff] = 179.95;
  const Eigen::Vector3d east(p[RK::kLatOff], 180.02, p[RK::kHeightOff] + 10.0);
  const Eigen::Vector3d west(p[RK::kLatOff], 180.02 - 360.0, p[RK::kHeightOff] + 10.0);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(rpc.Project(p.data(), east, &a));
  ASSERT_TRUE(rpc.Project(p.data(), west, &b));
  EXPECT_TRUE(VectorNear(a, b, 0.0, 1e-6));
  EXPECT_NEAR(RpcModel::Normalised(p.data(), west)[1], 0.07 / p[RK::kLongScale], 1e-9);
}

TEST(RpcModel, FailsOnAZeroDenominator) {
  const RpcModel rpc;
  const Json file = testing::LoadVectors("rpc00b.json");
  std::vector<double> p = CaseParams(file, file["cases"][0]);
  for (int i = 0; i < 20; ++i) p[RK::kSampDen + i] = 0.0;
  const Eigen::Vector3d x = JsonVector(file["cases"][0]["point"]);
  Eigen::Vector2d xp;
  TakingDerivatives d;
  EXPECT_FALSE(rpc.Project(p.data(), x, &xp));
  for (Order o : {Order::kValue, Order::kFirst, Order::kSecond}) {
    EXPECT_FALSE(rpc.Evaluate(p.data(), x, o, &d));
    EXPECT_FALSE(rpc.EvaluateAutodiff(p.data(), x, o, &d));
  }
  std::string error;
  EXPECT_FALSE(rpc.CheckParams(p.data(), &error));
  EXPECT_NE(error.find("SAMP_DEN_COEFF_1"), std::string::npos) << error;
  std::vector<double> q = CaseParams(file, file["cases"][0]);
  q[RK::kLatScale] = 0.0;
  EXPECT_FALSE(rpc.CheckParams(q.data(), &error));
  EXPECT_NE(error.find("LAT_SCALE must not be zero"), std::string::npos) << error;
}

// No projection centre: a chain with a plain U works (eye 0, Check passes).
TEST(RpcModel, NoProjectionCentreInAChain) {
  auto rpc = std::make_shared<RpcModel>();
  const Json file = testing::LoadVectors("rpc00b.json");
  const Json& c = file["cases"][3];
  const std::vector<double> p = CaseParams(file, c);
  Eigen::Vector3d eye;
  EXPECT_FALSE(rpc->ProjectionCentre(p.data(), &eye, nullptr));
  EXPECT_FALSE(rpc->SetProjectionCentre(std::vector<double>(p).data(), eye));
  std::vector<Stage<ObjectTransform>> U;
  U.push_back({std::make_shared<IdentityTransform>(), {}});
  ImageChain chain(std::move(U), {rpc, p}, {});
  std::string error;
  EXPECT_TRUE(chain.Check(&error)) << error;
  EXPECT_TRUE(chain.eye().isZero(0.0));
  Eigen::Vector2d xp;
  ASSERT_TRUE(chain.ProjectIdeal(JsonVector(c["point"]), &xp));
  EXPECT_TRUE(VectorNear(xp, JsonVector(c["value"]), 0.0, 1e-9));
}

}  // namespace
}  // namespace uniat::models
