// One test over every registered model (as COLMAP runs TestModel over every
// camera model): each U, F and G the registry makes is evaluated at an
// example configuration below and must
//   - describe every parameter (a unique name, a unit, a description) and
//     have defaults its own CheckParams accepts or refuses with a reason;
//   - give the same value from Apply/Project and Evaluate;
//   - give analytic first and second derivatives equal to the generated
//     (Jet) ones, EvaluateAutodiff;
//   - give first derivatives equal to central differences of its own value
//     path, w.r.t. the input, every continuous parameter and the viewpoint;
//   - where a transform has an inverse, round-trip through it.
// A model registered without an example here fails the test: a new model
// gets an example (and so these checks) with its registration.

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "models/registry.h"
#include "test_util.h"

namespace uniat::models {
namespace {

// A configuration of one model: parameter values beyond the defaults, and
// the input (X̄ for U, x for F, x' for G). A U example may instead give the
// point in its output system (`x_out`): X̄ is then U⁻¹(x_out).
struct Example {
  std::map<std::string, double> params;
  Eigen::Vector3d input = Eigen::Vector3d::Zero();
  bool input_is_output = false;                  // U only: `input` is x, X̄ = U⁻¹(x)
  Eigen::Vector3d eye = Eigen::Vector3d(0.0, 0.0, 0.0);  // U with uses_eye()
};

constexpr double kDeg = M_PI / 180.0;

const std::map<std::string, Example>& TransformExamples() {
  static const std::map<std::string, Example> examples = {
      {"identity", {{}, {10.0, -20.0, 5.0}}},
      {"helmert",
       {{{"xT", 10.0}, {"yT", -5.0}, {"zT", 2.0}, {"m", 1.0001}, {"Omega", 0.01}, {"Phi", -0.02},
         {"Kappa", 0.3}},
        {100.0, 200.0, 50.0}}},
      {"curvature-refraction",
       {{{"xA", 0.0}, {"yA", 0.0}, {"R", 6.371e6}, {"k", 0.13}},
        {800.0, -600.0, 100.0},
        false,
        {50.0, 20.0, 1500.0}}},
      {"two-media",
       {{{"z_w", 0.0}, {"n_a", 1.0}, {"n_b", 1.34}}, {5.0, 3.0, -4.0}, false, {1.0, -2.0, 100.0}}},
      {"two-media-interface",
       {{{"z_w", 0.0}, {"n_a", 1.0}, {"n_b", 1.34}}, {5.0, 3.0, -4.0}, false, {1.0, -2.0, 100.0}}},
      {"two-media-one-step",
       {{{"z_w", 0.0}, {"n_a", 1.0}, {"n_b", 1.34}}, {5.0, 3.0, -4.0}, false, {1.0, -2.0, 100.0}}},
      {"cylinder",
       {{{"Cx", 1.0}, {"Cy", -2.0}, {"Cz", 0.5}, {"rho", 10.0}, {"Omega", 0.05}, {"Phi", 0.02},
         {"Kappa", 0.1}},
        {3.0, 2.0, 0.5}}},
      {"utm",
       {{{"zone", 32.0}, {"north", 1.0}, {"lat0", 45.8 * kDeg}, {"lon0", 9.2 * kDeg}, {"h0", 200.0}},
        {1500.0, -2500.0, 300.0},
        true}},
      {"utm-geodetic", {{{"zone", 32.0}, {"north", 1.0}}, {515000.0, 5072000.0, 300.0}}},
      {"transverse-mercator",
       {{{"lon_cm", 12.0 * kDeg}, {"k0", 0.9996}, {"false_easting", 500000.0},
         {"false_northing", 0.0}, {"lat_origin", 0.0}, {"lat0", 45.8 * kDeg},
         {"lon0", 12.1 * kDeg}, {"h0", 100.0}},
        {1500.0, -2500.0, 300.0},
        true}},
      {"transverse-mercator-geodetic",
       {{{"lon_cm", 12.0 * kDeg}, {"k0", 0.9996}, {"false_easting", 500000.0},
         {"false_northing", 0.0}, {"lat_origin", 0.0}},
        {507000.0, 5072000.0, 300.0}}},
      {"geodetic",
       {{{"lat0", 45.8 * kDeg}, {"lon0", 11.5 * kDeg}, {"h0", 100.0}}, {45.81, 11.52, 350.0}}},
      {"geocentric",
       {{{"lat0", 45.8 * kDeg}, {"lon0", 11.5 * kDeg}, {"h0", 100.0}},
        {1500.0, -2500.0, 300.0},
        true}},
  };
  return examples;
}

const std::map<std::string, Example>& TakingExamples() {
  // An RPC whose line follows latitude and sample longitude, with small
  // cross and second-order terms and non-trivial denominators and bias.
  const std::map<std::string, double> rpc = {
      {"line_a0", 0.5},          {"line_a_sample", 1e-5},   {"line_a_line", -2e-5},
      {"sample_b0", -0.3},       {"sample_b_sample", 3e-5}, {"sample_b_line", 1e-5},
      {"LINE_OFF", 5000.0},      {"SAMP_OFF", 4000.0},      {"LAT_OFF", 45.0},
      {"LONG_OFF", 11.0},        {"HEIGHT_OFF", 300.0},     {"LINE_SCALE", 5000.0},
      {"SAMP_SCALE", 4000.0},    {"LAT_SCALE", 0.05},       {"LONG_SCALE", 0.07},
      {"HEIGHT_SCALE", 500.0},   {"LINE_NUM_COEFF_1", 0.01}, {"LINE_NUM_COEFF_2", 0.02},
      {"LINE_NUM_COEFF_3", -1.0}, {"LINE_NUM_COEFF_4", 0.03}, {"LINE_NUM_COEFF_5", 0.004},
      {"LINE_NUM_COEFF_8", 0.002}, {"LINE_DEN_COEFF_1", 1.0}, {"LINE_DEN_COEFF_2", 0.001},
      {"LINE_DEN_COEFF_4", -0.002}, {"SAMP_NUM_COEFF_1", -0.02}, {"SAMP_NUM_COEFF_2", 1.0},
      {"SAMP_NUM_COEFF_3", 0.01}, {"SAMP_NUM_COEFF_4", 0.02}, {"SAMP_NUM_COEFF_9", 0.003},
      {"SAMP_DEN_COEFF_1", 1.0},  {"SAMP_DEN_COEFF_3", 0.002}};
  const Eigen::Vector3d rpc_x(45.01, 11.02, 350.0);  // lat deg, lon deg, h m
  static const std::map<std::string, Example> examples = {
      {"frame",
       {{{"X0", 1.0}, {"Y0", -2.0}, {"Z0", 3.0}, {"qw", 0.99}, {"qx", 0.05}, {"qy", -0.08},
         {"qz", 0.1}, {"c", 0.1}, {"xp_H", 0.001}, {"yp_H", -0.002}},
        {1.5, -1.0, -7.0}}},
      {"polynomial-1",
       {{{"x_off", 1.0}, {"x_scale", 10.0}, {"y_scale", 8.0}, {"z_scale", 2.0}, {"a_000", 0.1},
         {"a_001", 0.2}, {"b_100", -0.1}},
        {3.0, 4.0, 0.5}}},
      {"polynomial-2",
       {{{"x_scale", 10.0}, {"y_scale", 8.0}, {"z_scale", 2.0}, {"a_200", 0.1}, {"a_110", -0.05},
         {"b_011", -0.2}, {"b_002", 0.03}},
        {3.0, 4.0, 0.5}}},
      {"polynomial-3",
       {{{"x_scale", 10.0}, {"y_scale", 8.0}, {"z_scale", 2.0}, {"a_200", 0.1}, {"a_110", -0.05},
         {"b_011", -0.2}},
        {3.0, 4.0, 0.5}}},
      {"rpc", {rpc, rpc_x}},
      {"rpc-affine", {rpc, rpc_x}},
      // 700 km up, flying along x at 7 km/s, slightly rolled and turning.
      {"pushbroom",
       {{{"C0z", 7.0e5}, {"C1x", 7000.0}, {"C1z", -1.0}, {"C2x", -0.5}, {"omega0", 0.01},
         {"omega1", 1e-4}, {"phi0", -0.005}, {"kappa0", 0.02}, {"kappa1", -2e-5}, {"c", 1.0},
         {"p", 1e-5}, {"dt", 1e-3}, {"l_c", 3000.0}, {"s_c", 3000.0}},
        {1200.0, 2500.0, 100.0}}},
      // At the ascending node at t = 0 (ECEF (r, 0, 0)), looking down.
      {"circular-orbit-pushbroom",
       {{{"omega0", 0.002}, {"phi0", -0.001}, {"kappa1", 1e-6}}, {6378137.0, 1500.0, 2500.0}}},
  };
  return examples;
}

const std::map<std::string, Example>& CorrectionExamples() {
  static const std::map<std::string, Example> examples = {
      {"affine",
       {{{"a0", 1.0}, {"a1", 1.001}, {"a2", 0.002}, {"b0", -2.0}, {"b1", -0.001}, {"b2", 0.999}},
        {3.0, -4.0, 0.0}}},
      {"brown",
       {{{"xp_H", 0.1}, {"yp_H", -0.2}, {"k1", 1e-3}, {"k2", -1e-5}, {"k3", 1e-7}, {"p1", 1e-4},
         {"p2", -2e-4}},
        {3.0, -4.0, 0.0}}},
      {"brown-backward",
       {{{"k1", 1e-3}, {"k2", -1e-5}, {"k3", 1e-7}, {"p1", 1e-4}, {"p2", -2e-4}, {"aspect", 2e-4},
         {"skew", -1e-4}},
        {3.0, -4.0, 0.0}}},
  };
  return examples;
}

// The model's parameters: defaults with the example's values set by name.
std::vector<double> ExampleParams(const Model& model, const Example& example) {
  std::vector<double> p = model.DefaultParams();
  for (const auto& [name, value] : example.params) {
    const int q = model.ParamIndex(name);
    EXPECT_GE(q, 0) << model.name() << " has no parameter '" << name << "'";
    if (q >= 0) p[q] = value;
  }
  return p;
}

void ExpectParamsDescribed(const Model& model) {
  std::set<std::string> names;
  for (const ParamInfo& info : model.params_info()) {
    EXPECT_FALSE(info.name.empty()) << model.name();
    EXPECT_TRUE(names.insert(info.name).second) << model.name() << ": '" << info.name << "' twice";
    EXPECT_FALSE(info.unit.empty()) << model.name() << " " << info.name << ": no unit";
    EXPECT_FALSE(info.description.empty()) << model.name() << " " << info.name << ": no description";
    EXPECT_TRUE(std::isfinite(info.default_value)) << model.name() << " " << info.name;
  }
  EXPECT_FALSE(model.description().empty()) << model.name();
  std::string why;
  const std::vector<double> defaults = model.DefaultParams();
  if (!model.CheckParams(defaults.data(), &why)) {
    EXPECT_FALSE(why.empty()) << model.name() << ": defaults refused without a reason";
  }
}

// Central differences of value(p) (rows) w.r.t. one coordinate of `v`, with
// step h; false where the value path refuses a side (an integer parameter
// such as a UTM zone has no derivative to check).
template <class Value>
bool CentralColumn(const Value& value, std::vector<double> v, int q, double h,
                   Eigen::VectorXd* column) {
  const double v0 = v[q];
  Eigen::VectorXd plus, minus;
  v[q] = v0 + h;
  if (!value(v, &plus)) return false;
  v[q] = v0 - h;
  if (!value(v, &minus)) return false;
  *column = (plus - minus) / (2.0 * h);
  return true;
}

// A step of similar relative effect for every coordinate: relative to the
// value (a detector pitch of 1e-5 m gets 1e-11 m), absolute where it is 0.
double StepFor(double value) { return value != 0.0 ? 1e-6 * std::abs(value) : 1e-6; }

// Each column of `J` against central differences of `value`; the
// tolerance is relative to the column's size, the value's size and the
// step's cancellation noise. Columns whose value path refuses a side are
// left to the Jet comparison.
template <class Value>
void ExpectColumnsMatchDifferences(const std::string& what, const Eigen::MatrixXd& J,
                                   const Value& value, const std::vector<double>& at,
                                   double value_scale) {
  for (int q = 0; q < static_cast<int>(at.size()); ++q) {
    const double h = StepFor(at[q]);
    Eigen::VectorXd fd;
    if (!CentralColumn(value, at, q, h, &fd)) continue;
    const double scale = std::max(J.col(q).cwiseAbs().maxCoeff(), fd.cwiseAbs().maxCoeff());
    const double tol = 2e-5 * scale + 1e-12 * value_scale / h;
    EXPECT_LE((J.col(q) - fd).cwiseAbs().maxCoeff(), tol)
        << what << " column " << q << ": analytic " << J.col(q).transpose() << ", differences "
        << fd.transpose();
  }
}

// Analytic against Jets, relative to each matrix's size.
template <class A, class B>
void ExpectSame(const std::string& what, const A& analytic, const B& jets) {
  const double scale = std::max(1e-300, Eigen::MatrixXd(jets).cwiseAbs().maxCoeff());
  EXPECT_LE((Eigen::MatrixXd(analytic) - Eigen::MatrixXd(jets)).cwiseAbs().maxCoeff(),
            1e-9 * scale + 1e-300)
      << what << " analytic vs generated";
}

void CheckTransform(const ObjectTransform& U, const Example& example) {
  SCOPED_TRACE("U " + U.name());
  ExpectParamsDescribed(U);
  const std::vector<double> p = ExampleParams(U, example);
  std::string why;
  ASSERT_TRUE(U.CheckParams(p.data(), &why)) << why;
  const double* eye = example.eye.data();
  Eigen::Vector3d Xbar = example.input;
  if (example.input_is_output) {
    ASSERT_TRUE(U.Inverse(p.data(), eye, example.input, &Xbar)) << "no inverse at the example";
  }
  TransformDerivatives a, g;
  ASSERT_TRUE(U.Evaluate(p.data(), eye, Xbar, Order::kSecond, &a));
  ASSERT_TRUE(U.EvaluateAutodiff(p.data(), eye, Xbar, Order::kSecond, &g));
  Eigen::Vector3d x;
  ASSERT_TRUE(U.Apply(p.data(), eye, Xbar, &x));
  EXPECT_LE((a.x - x).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, x.cwiseAbs().maxCoeff()));
  ExpectSame("U_X", a.U_X, g.U_X);
  for (int m = 0; m < 3; ++m) ExpectSame("U_XX", a.U_XX[m], g.U_XX[m]);
  if (U.num_params() > 0) ExpectSame("U_p", a.U_p, g.U_p);
  ExpectSame("U_eye", a.U_eye, g.U_eye);
  const double scale = x.cwiseAbs().maxCoeff();
  auto of_X = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector3d y;
    if (!U.Apply(p.data(), eye, Eigen::Vector3d(v[0], v[1], v[2]), &y)) return false;
    *out = y;
    return true;
  };
  ExpectColumnsMatchDifferences("U_X", a.U_X, of_X, {Xbar[0], Xbar[1], Xbar[2]}, scale);
  auto of_p = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector3d y;
    if (!U.Apply(v.data(), eye, Xbar, &y)) return false;
    *out = y;
    return true;
  };
  if (U.num_params() > 0) ExpectColumnsMatchDifferences("U_p", Eigen::MatrixXd(a.U_p), of_p, p, scale);
  if (U.uses_eye()) {
    auto of_eye = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
      Eigen::Vector3d y;
      if (!U.Apply(p.data(), v.data(), Xbar, &y)) return false;
      *out = y;
      return true;
    };
    ExpectColumnsMatchDifferences("U_eye", a.U_eye, of_eye, {eye[0], eye[1], eye[2]}, scale);
  }
  Eigen::Vector3d back;
  if (U.Inverse(p.data(), eye, x, &back)) {
    EXPECT_LE((back - Xbar).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, Xbar.cwiseAbs().maxCoeff()))
        << "U⁻¹(U(X̄)) = " << back.transpose() << ", X̄ = " << Xbar.transpose();
  }
}

void CheckTakingModel(const TakingModel& F, const Example& example) {
  SCOPED_TRACE("F " + F.name());
  ExpectParamsDescribed(F);
  const std::vector<double> p = ExampleParams(F, example);
  std::string why;
  ASSERT_TRUE(F.CheckParams(p.data(), &why)) << why;
  const Eigen::Vector3d& x = example.input;
  EXPECT_TRUE(F.InFront(p.data(), x));
  TakingDerivatives a, g;
  ASSERT_TRUE(F.Evaluate(p.data(), x, Order::kSecond, &a));
  ASSERT_TRUE(F.EvaluateAutodiff(p.data(), x, Order::kSecond, &g));
  Eigen::Vector2d xp;
  ASSERT_TRUE(F.Project(p.data(), x, &xp));
  EXPECT_LE((a.xp - xp).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, xp.cwiseAbs().maxCoeff()));
  ExpectSame("F_x", a.F_x, g.F_x);
  for (int k = 0; k < 2; ++k) ExpectSame("F_xx", a.F_xx[k], g.F_xx[k]);
  ExpectSame("F_p", a.F_p, g.F_p);
  EXPECT_EQ(a.has_ratio, g.has_ratio);  // (τ is the analytic path's: Jets need not report it)
  const double scale = xp.cwiseAbs().maxCoeff();
  auto of_x = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector2d y;
    if (!F.Project(p.data(), Eigen::Vector3d(v[0], v[1], v[2]), &y)) return false;
    *out = y;
    return true;
  };
  ExpectColumnsMatchDifferences("F_x", a.F_x, of_x, {x[0], x[1], x[2]}, scale);
  auto of_p = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector2d y;
    if (!F.Project(v.data(), x, &y)) return false;
    *out = y;
    return true;
  };
  ExpectColumnsMatchDifferences("F_p", Eigen::MatrixXd(a.F_p), of_p, p, scale);
  if (a.has_tau) {
    // At the solved τ, EvaluateAtTau is Evaluate.
    TakingDerivatives t;
    ASSERT_TRUE(F.EvaluateAtTau(p.data(), x, a.tau, Order::kFirst, &t));
    EXPECT_LE((t.xp - a.xp).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, scale));
    ExpectSame("F_p at τ", t.F_p, a.F_p);
  }
}

void CheckCorrection(const ImageCorrection& G, const Example& example) {
  SCOPED_TRACE("G " + G.name());
  ExpectParamsDescribed(G);
  const std::vector<double> p = ExampleParams(G, example);
  std::string why;
  ASSERT_TRUE(G.CheckParams(p.data(), &why)) << why;
  const Eigen::Vector2d xp = example.input.head<2>();
  CorrectionDerivatives a, g;
  ASSERT_TRUE(G.Evaluate(p.data(), xp, Order::kSecond, &a));
  ASSERT_TRUE(G.EvaluateAutodiff(p.data(), xp, Order::kSecond, &g));
  Eigen::Vector2d xpk;
  ASSERT_TRUE(G.Apply(p.data(), xp, &xpk));
  EXPECT_LE((a.xpk - xpk).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, xpk.cwiseAbs().maxCoeff()));
  ExpectSame("G_xp", a.G_xp, g.G_xp);
  for (int k = 0; k < 2; ++k) ExpectSame("G_xpxp", a.G_xpxp[k], g.G_xpxp[k]);
  ExpectSame("G_p", a.G_p, g.G_p);
  const double scale = xpk.cwiseAbs().maxCoeff();
  auto of_xp = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector2d y;
    if (!G.Apply(p.data(), Eigen::Vector2d(v[0], v[1]), &y)) return false;
    *out = y;
    return true;
  };
  ExpectColumnsMatchDifferences("G_xp", a.G_xp, of_xp, {xp[0], xp[1]}, scale);
  auto of_p = [&](const std::vector<double>& v, Eigen::VectorXd* out) {
    Eigen::Vector2d y;
    if (!G.Apply(v.data(), xp, &y)) return false;
    *out = y;
    return true;
  };
  ExpectColumnsMatchDifferences("G_p", Eigen::MatrixXd(a.G_p), of_p, p, scale);
}

TEST(EveryModel, EveryTransform) {
  const ModelRegistry& registry = DefaultRegistry();
  for (const std::string& name : registry.TransformNames()) {
    const auto it = TransformExamples().find(name);
    if (it == TransformExamples().end()) {
      ADD_FAILURE() << "U '" << name << "' is registered but has no example in every_model_test.cc";
      continue;
    }
    CheckTransform(*registry.MakeTransform(name), it->second);
  }
}

TEST(EveryModel, EveryTakingModel) {
  const ModelRegistry& registry = DefaultRegistry();
  for (const std::string& name : registry.TakingModelNames()) {
    const auto it = TakingExamples().find(name);
    if (it == TakingExamples().end()) {
      ADD_FAILURE() << "F '" << name << "' is registered but has no example in every_model_test.cc";
      continue;
    }
    CheckTakingModel(*registry.MakeTakingModel(name), it->second);
  }
}

TEST(EveryModel, EveryCorrection) {
  const ModelRegistry& registry = DefaultRegistry();
  for (const std::string& name : registry.CorrectionNames()) {
    const auto it = CorrectionExamples().find(name);
    if (it == CorrectionExamples().end()) {
      ADD_FAILURE() << "G '" << name << "' is registered but has no example in every_model_test.cc";
      continue;
    }
    CheckCorrection(*registry.MakeCorrection(name), it->second);
  }
}

}  // namespace
}  // namespace uniat::models
