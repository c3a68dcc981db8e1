// The plugin loader (models/plugin.h) with real shared libraries: the
// example fisheye plugin (plugins/fisheye) and the broken ones of
// tests/plugins. The fisheye model, loaded through the loader and made by
// the registry, is checked against an independent evaluation of its formula
// and its generated derivatives against central differences.

#include "models/plugin.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "models/model_checks.h"
#include "models/registry.h"
#include "models/rotation.h"

namespace uniat::models {
namespace {

void ExpectOneLine(const std::string& message) {
  EXPECT_FALSE(message.empty());
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

bool Has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// A registry with the built-ins, as `uniat` has.
ModelRegistry Builtins() {
  ModelRegistry r;
  RegisterBuiltinModels(&r);
  return r;
}

// The registry's fisheye model, loaded once for the value tests.
std::unique_ptr<TakingModel> Fisheye() {
  static ModelRegistry* registry = [] {
    auto* r = new ModelRegistry(Builtins());
    std::string error;
    EXPECT_TRUE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, r, &error)) << error;
    return r;
  }();
  return registry->MakeTakingModel("fisheye");
}

// X0 Y0 Z0, q (omega phi kappa in rad), c xp_H yp_H.
std::vector<double> FisheyeParams(double omega, double phi, double kappa) {
  std::vector<double> p = {10.0, -4.0, 1.5, 1, 0, 0, 0, 550.0, 3.5, -2.25};
  QuaternionFromOmegaPhiKappa(omega, phi, kappa, &p[3]);
  return p;
}

// The equidistant projection written out independently: θ = acos(−d3/|d|),
// x' = x'_H + c·θ·(d1, d2)/ρ.
Eigen::Vector2d Equidistant(const std::vector<double>& p, const Eigen::Vector3d& x) {
  double R[9];
  RotationFromQuaternion(&p[3], R);
  const Eigen::Matrix3d Rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
  const Eigen::Vector3d d = Rm.transpose() * (x - Eigen::Vector3d(p[0], p[1], p[2]));
  const double theta = std::acos(-d[2] / d.norm());
  const double rho = std::hypot(d[0], d[1]);
  return Eigen::Vector2d(p[8], p[9]) + p[7] * theta / rho * Eigen::Vector2d(d[0], d[1]);
}

TEST(LoadPlugin, RegistersTheFisheyeModel) {
  ModelRegistry registry = Builtins();
  std::string error;
  LoadedPlugin loaded;
  ASSERT_TRUE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, &registry, &error, &loaded)) << error;
  EXPECT_EQ(loaded.models, std::vector<std::string>{"F fisheye"});
  auto F = registry.MakeTakingModel("fisheye");
  ASSERT_NE(F, nullptr);
  EXPECT_EQ(F->name(), "fisheye");
  EXPECT_EQ(F->num_params(), 10);
  const char* names[10] = {"X0", "Y0", "Z0", "qw", "qx", "qy", "qz", "c", "xp_H", "yp_H"};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(F->ParamIndex(names[i]), i) << names[i];
  EXPECT_EQ(F->params_info()[7].scope, ParamScope::kCamera);
  EXPECT_EQ(F->params_info()[0].scope, ParamScope::kDefault);  // F: per image
  EXPECT_EQ(F->quaternion_offsets(), std::vector<int>{3});
  // The built-ins are still there.
  EXPECT_NE(registry.MakeTakingModel("frame"), nullptr);
}

TEST(LoadPlugin, SameLibraryTwiceIsANoOp) {
  ModelRegistry registry = Builtins();
  std::string error;
  ASSERT_TRUE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, &registry, &error)) << error;
  LoadedPlugin again;
  EXPECT_TRUE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, &registry, &error, &again)) << error;
  EXPECT_TRUE(again.models.empty());
  // Another registry gets its own registration.
  ModelRegistry other = Builtins();
  EXPECT_TRUE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, &other, &error)) << error;
  EXPECT_NE(other.MakeTakingModel("fisheye"), nullptr);
}

TEST(LoadPlugin, MissingLibrary) {
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin("/no/such/dir/libnothing.so", &registry, &error));
  EXPECT_EQ(error, "plugin /no/such/dir/libnothing.so: cannot open the library (No such file or directory)");
  EXPECT_FALSE(LoadPlugin("", &registry, &error));
  EXPECT_EQ(error, "plugin '': empty path");
}

TEST(LoadPlugin, FileThatIsNotALibrary) {
  const std::string path = ::testing::TempDir() + "/not_a_library.so";
  std::ofstream(path) << "plain text\n";
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin(path, &registry, &error));
  EXPECT_EQ(error.rfind("plugin " + path + ": cannot load the library: ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

TEST(LoadPlugin, LibraryWithoutEitherFunction) {
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_NO_VERSION_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_NO_VERSION_PLUGIN +
                       ": not a uniat plugin (no uniat_plugin_interface_version(); define the "
                       "entry points with UNIAT_PLUGIN, see docs/PLUGINS.md)");
}

TEST(LoadPlugin, LibraryWithoutTheEntryPoint) {
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_NO_ENTRY_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_NO_ENTRY_PLUGIN +
                       ": not a uniat plugin (no entry point uniat_plugin_register; define it "
                       "with UNIAT_PLUGIN, see docs/PLUGINS.md)");
}

TEST(LoadPlugin, InterfaceVersionMismatchIsRefusedBeforeTheEntryPoint) {
  // The library's entry point aborts: reaching it fails the test.
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_WRONG_VERSION_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_WRONG_VERSION_PLUGIN +
                       ": built for plugin interface version " +
                       std::to_string(kPluginInterfaceVersion + 1) + ", this uniat has version " +
                       std::to_string(kPluginInterfaceVersion) +
                       " (rebuild the plugin against this uniat's installed headers)");
}

TEST(LoadPlugin, DuplicateModelNameRegistersNothing) {
  ModelRegistry registry = Builtins();
  const auto corrections_before = registry.CorrectionNames();
  std::string error;
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_DUPLICATE_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_DUPLICATE_PLUGIN +
                       ": a taking model (F) named 'frame' is already registered");
  EXPECT_EQ(registry.CorrectionNames(), corrections_before);  // no "test-new"
  EXPECT_FALSE(Has(registry.CorrectionNames(), "test-new"));
  // The built-in frame is untouched (the plugin's factory makes nullptr).
  EXPECT_NE(registry.MakeTakingModel("frame"), nullptr);
}

TEST(LoadPlugin, TwoPluginsWithTheSameModel) {
  // The fisheye twice under different files would collide; the same file
  // is recognised. Here: a registry that has a "fisheye" already.
  ModelRegistry registry = Builtins();
  std::string error;
  ASSERT_TRUE(registry.AddTakingModel(
      "fisheye", [] { return std::unique_ptr<TakingModel>(); }, &error));
  EXPECT_FALSE(LoadPlugin(UNIAT_FISHEYE_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_FISHEYE_PLUGIN +
                       ": a taking model (F) named 'fisheye' is already registered");
}

TEST(LoadPlugin, FailingEntryPointRegistersNothing) {
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_FAILING_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_FAILING_PLUGIN +
                       ": registering its models failed: calibration file not found");
  EXPECT_FALSE(Has(registry.CorrectionNames(), "test-partial"));
  EXPECT_FALSE(LoadPlugin(UNIAT_TEST_THROWING_PLUGIN, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_THROWING_PLUGIN +
                       ": the entry point threw: calibration file not found");
  EXPECT_FALSE(Has(registry.CorrectionNames(), "test-partial"));
}

TEST(LoadPluginDirectories, LoadsEverySharedLibraryOfEachDirectory) {
  ModelRegistry registry = Builtins();
  std::string error;
  std::vector<LoadedPlugin> loaded;
  // Empty entries are ignored; the fisheye directory holds one library.
  ASSERT_TRUE(LoadPluginDirectories(std::string("::") + UNIAT_FISHEYE_PLUGIN_DIR + ":", &registry,
                                    &error, &loaded))
      << error;
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].path, std::string(UNIAT_FISHEYE_PLUGIN_DIR) + "/libuniat_fisheye.so");
  EXPECT_NE(registry.MakeTakingModel("fisheye"), nullptr);
  EXPECT_TRUE(LoadPluginDirectories("", &registry, &error));
}

TEST(LoadPluginDirectories, StopsAtTheFirstBadLibrary) {
  // tests/plugins' libraries in name order: libuniat_test_duplicate.so first.
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPluginDirectories(UNIAT_TEST_PLUGIN_DIR, &registry, &error));
  EXPECT_EQ(error, std::string("plugin ") + UNIAT_TEST_PLUGIN_DIR +
                       "/libuniat_test_duplicate.so: a taking model (F) named 'frame' is already "
                       "registered");
}

TEST(LoadPluginDirectories, MissingDirectory) {
  ModelRegistry registry = Builtins();
  std::string error;
  EXPECT_FALSE(LoadPluginDirectories("/no/such/plugins", &registry, &error));
  EXPECT_EQ(error,
            "plugin directory /no/such/plugins (UNIAT_PLUGIN_PATH): cannot open (No such file or "
            "directory)");
}

// ---------------------------------------------------------------------------
// The fisheye model through the registry.

TEST(Fisheye, ValuesMatchTheEquidistantFormula) {
  auto F = Fisheye();
  ASSERT_NE(F, nullptr);
  const std::vector<double> p = FisheyeParams(0.3, -0.2, 1.1);
  double R[9];
  RotationFromQuaternion(&p[3], R);
  const Eigen::Matrix3d Rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
  const Eigen::Vector3d X0(p[0], p[1], p[2]);
  // On the optical axis −z': the principal point.
  Eigen::Vector2d xp;
  ASSERT_TRUE(F->Project(p.data(), X0 + Rm * Eigen::Vector3d(0, 0, -5), &xp));
  EXPECT_NEAR(xp[0], 3.5, 1e-12);
  EXPECT_NEAR(xp[1], -2.25, 1e-12);
  // 90° off the axis, along +x': r = c·π/2 (the frame camera cannot see it).
  ASSERT_TRUE(F->Project(p.data(), X0 + Rm * Eigen::Vector3d(7, 0, 0), &xp));
  EXPECT_NEAR(xp[0], 3.5 + 550.0 * M_PI / 2, 1e-9);
  EXPECT_NEAR(xp[1], -2.25, 1e-9);
  // 135°, along −y': behind the principal plane.
  ASSERT_TRUE(F->Project(p.data(), X0 + Rm * Eigen::Vector3d(0, -2, 2), &xp));
  EXPECT_NEAR(xp[0], 3.5, 1e-9);
  EXPECT_NEAR(xp[1], -2.25 - 550.0 * 0.75 * M_PI, 1e-9);
  // Everywhere else against the independent formula, near the axis too
  // (where the kernel switches to its series).
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 2, -3), Eigen::Vector3d(-4, 1, -0.5),
                                   Eigen::Vector3d(3, -3, 1), Eigen::Vector3d(1e-3, 2e-3, -4),
                                   Eigen::Vector3d(4.1e-2, 0, -4), Eigen::Vector3d(3.9e-2, 0, -4)}) {
    const Eigen::Vector3d x = X0 + Rm * d;
    ASSERT_TRUE(F->Project(p.data(), x, &xp));
    EXPECT_LT((xp - Equidistant(p, x)).norm(), 1e-9) << d.transpose();
  }
  // Undefined only on the backward axis.
  EXPECT_FALSE(F->Project(p.data(), X0 + Rm * Eigen::Vector3d(0, 0, 5), &xp));
  EXPECT_TRUE(F->InFront(p.data(), X0 + Rm * Eigen::Vector3d(1, 0, 1)));
  EXPECT_FALSE(F->InFront(p.data(), X0 + Rm * Eigen::Vector3d(0.01, 0, 1)));
}

TEST(Fisheye, GeneratedDerivativesMatchCentralDifferences) {
  auto F = Fisheye();
  ASSERT_NE(F, nullptr);
  const std::vector<double> p = FisheyeParams(0.3, -0.2, 1.1);
  double R[9];
  RotationFromQuaternion(&p[3], R);
  const Eigen::Matrix3d Rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
  const Eigen::Vector3d X0(p[0], p[1], p[2]);
  // Image-space directions from near the axis (the series) to 120°.
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(1, 2, -3), Eigen::Vector3d(-4, 1, -0.5), Eigen::Vector3d(3, -3, 1),
        Eigen::Vector3d(0.5, -0.2, -6), Eigen::Vector3d(2e-2, 1e-2, -4)}) {
    SCOPED_TRACE(::testing::Message() << "d = " << d.transpose());
    const double distance = d.norm();
    testing::FiniteDifferenceSteps h;
    h.input = 1e-4 * distance;
    h.params.resize(10);
    h.params << h.input, h.input, h.input, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4 * p[7], 1e-3, 1e-3;
    testing::ExpectTakingModelMatchesCentralDifferences(*F, p, X0 + Rm * d, h, {1e-6, 1e-5});
  }
}

TEST(Fisheye, NotARatioAndItsFormIsTheTaylorForm) {
  auto F = Fisheye();
  const std::vector<double> p = FisheyeParams(0.1, 0.2, -0.4);
  TakingDerivatives d;
  ASSERT_TRUE(F->Evaluate(p.data(), Eigen::Vector3d(12, -3, 0.5), Order::kSecond, &d));
  EXPECT_FALSE(d.has_ratio);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(d.R_F[k], d.F_xx[k]);  // model.h: R_F = F_xx
  // Projection centre: X0 Y0 Z0, identity Jacobian columns.
  Eigen::Vector3d eye;
  ParamJacobian<3> eye_p;
  ASSERT_TRUE(F->ProjectionCentre(p.data(), &eye, &eye_p));
  EXPECT_EQ(eye, Eigen::Vector3d(10.0, -4.0, 1.5));
  EXPECT_EQ(Eigen::MatrixXd(eye_p.leftCols(3)), Eigen::MatrixXd::Identity(3, 3));
  std::vector<double> moved = p;
  ASSERT_TRUE(F->SetProjectionCentre(moved.data(), Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(moved[0], 1.0);
  EXPECT_EQ(moved[2], 3.0);
}

TEST(Fisheye, CheckParams) {
  auto F = Fisheye();
  std::vector<double> p = FisheyeParams(0, 0, 0);
  std::string error;
  EXPECT_TRUE(F->CheckParams(p.data(), &error));
  p[7] = 0.0;
  EXPECT_FALSE(F->CheckParams(p.data(), &error));
  ExpectOneLine(error);
  p = FisheyeParams(0, 0, 0);
  p[3] = p[4] = p[5] = p[6] = 0.0;
  EXPECT_FALSE(F->CheckParams(p.data(), &error));
  EXPECT_EQ(error, "the rotation quaternion must not be zero");
}

}  // namespace
}  // namespace uniat::models
