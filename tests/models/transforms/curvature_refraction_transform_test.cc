// Earth curvature + refraction U (curvature_refraction_transform.h), the
// paper's sec. 4.2, against curvref.json and central differences.

#include "models/transforms/curvature_refraction_transform.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "models/model_checks.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonParams;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;

// curvref.json's parameters are U's four (xA yA R k) followed by the
// viewpoint X0 Y0 Z0.
struct CurvrefCase {
  std::vector<double> params;  // xA yA R k
  Eigen::Vector3d eye;
};

CurvrefCase Split(const Json& file, const Json& c) {
  const std::vector<double> all = JsonParams(file, c);
  return {std::vector<double>(all.begin(), all.begin() + 4),
          Eigen::Vector3d(all[4], all[5], all[6])};
}

TEST(CurvatureRefractionTransform, Description) {
  const auto U = MakeCurvatureRefractionTransform();
  EXPECT_EQ(U->name(), "curvature-refraction");
  EXPECT_FALSE(U->is_affine());
  EXPECT_TRUE(U->uses_eye());
  ASSERT_EQ(U->num_params(), 4);
  const char* names[] = {"xA", "yA", "R", "k"};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(U->params_info()[i].name, names[i]);
  EXPECT_EQ(U->DefaultParams()[2], 6371000.0);
}

TEST(CurvatureRefractionTransform, ReferenceVectors) {
  const auto U = MakeCurvatureRefractionTransform();
  const Json file = testing::LoadVectors("curvref.json");
  ASSERT_EQ(file["param_order"], Json({"xA", "yA", "R", "k", "X0", "Y0", "Z0"}));
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const CurvrefCase cr = Split(file, c);
    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(cr.params.data(), cr.eye.data(), X, Order::kSecond, &d));
    // README: values 1e-9 relative (per coordinate: z is ~300 m beside
    // coordinates of 4e6 m, and z is where the model acts), Jacobians 1e-7
    // and Hessians 1e-6 row-wise.
    EXPECT_TRUE(VectorNear(d.x, JsonVector(c["value"]), 1e-9));
    EXPECT_TRUE(MatrixNear(d.U_X, JsonMatrix(c["jacobian"]), 1e-7));
    EXPECT_TRUE(HessianNear(d.U_XX, JsonHessian(c["hessian"]), 1e-6));
    const Eigen::MatrixXd Jp = JsonMatrix(c["jacobian_params"]);
    // Row-wise over the whole file row (U params and viewpoint together).
    Eigen::MatrixXd ours(3, 7);
    ours << Eigen::MatrixXd(d.U_p), d.U_eye;
    EXPECT_TRUE(MatrixNear(ours, Jp, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(ours, Jp, 1e-7));
    Eigen::Vector3d x;
    ASSERT_TRUE(U->Apply(cr.params.data(), cr.eye.data(), X, &x));
    EXPECT_TRUE(VectorNear(x, JsonVector(c["value"]), 1e-9));
  }
}

TEST(CurvatureRefractionTransform, GeneratedMatchesCentralDifferences) {
  const auto U = MakeCurvatureRefractionTransform();
  const Json file = testing::LoadVectors("curvref.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const CurvrefCase cr = Split(file, c);
    // z is a quadratic in X, Y plus a rational function of Z − Z0 (|Z − Z0| of
    // hundreds of m or more): with h = 0.5 m (X̄, eye), 1e3 m (R ~ 6.4e6) and
    // 1e-7 (k ~ 1e-5, z linear in k) truncation stays below 1e-8 relative.
    testing::FiniteDifferenceSteps h;
    h.input = 0.5;
    h.eye = 0.5;
    h.params.resize(4);
    h.params << 0.5, 0.5, 1e3, 1e-7;
    testing::ExpectTransformMatchesCentralDifferences(*U, cr.params, cr.eye, JsonVector(c["point"]),
                                                      h, {1e-6, 1e-5});
  }
}

TEST(CurvatureRefractionTransform, PlainCurvatureAndRefraction) {
  const auto U = MakeCurvatureRefractionTransform();
  // 1 km from the tangent point on a 6371 km sphere: the surface drops by
  // (1000 m)²/(2R) = 0.0784806 m.
  const std::vector<double> p = {0.0, 0.0, 6371000.0, 0.0};
  const Eigen::Vector3d eye(0.0, 0.0, 1000.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(U->Apply(p.data(), eye.data(), Eigen::Vector3d(1000.0, 0.0, 0.0), &x));
  EXPECT_NEAR(x[2], -1e6 / (2 * 6371000.0), 1e-15);
  EXPECT_EQ(x[0], 1000.0);
  EXPECT_EQ(x[1], 0.0);
  // Refraction alone, at the nadir: z = Z + (Z − Z0)·k.
  const std::vector<double> pk = {0.0, 0.0, 6371000.0, 1e-4};
  ASSERT_TRUE(U->Apply(pk.data(), eye.data(), Eigen::Vector3d(0.0, 0.0, 0.0), &x));
  EXPECT_NEAR(x[2], -1000.0 * 1e-4, 1e-16);
}

TEST(CurvatureRefractionTransform, UndefinedAtTheCameraHeight) {
  const auto U = MakeCurvatureRefractionTransform();
  const std::vector<double> p = {0.0, 0.0, 6371000.0, 1e-4};
  const Eigen::Vector3d eye(10.0, 20.0, 1500.0);
  Eigen::Vector3d x;
  TransformDerivatives d;
  EXPECT_FALSE(U->Apply(p.data(), eye.data(), Eigen::Vector3d(300.0, 0.0, 1500.0), &x));
  EXPECT_FALSE(U->Evaluate(p.data(), eye.data(), Eigen::Vector3d(300.0, 0.0, 1500.0),
                           Order::kSecond, &d));
  EXPECT_TRUE(U->Apply(p.data(), eye.data(), Eigen::Vector3d(300.0, 0.0, 1499.0), &x));
}

}  // namespace
}  // namespace uniat::models

namespace uniat::models {
namespace {

// The ARDC standard atmosphere: K = 2410·H/(H² − 6H + 250) − 2410·h²/((h² − 6h + 250)·H)
// µrad (H, h in km), by hand for H = 1.5 km, h = 0.1 km: 14.861 − 0.0644 = 14.797 µrad.
TEST(CurvatureRefractionTransform, StandardAtmosphereRefraction) {
  EXPECT_NEAR(StandardAtmosphereRefractionK(1500.0, 100.0), 14.7966e-6, 1e-9);
  EXPECT_NEAR(StandardAtmosphereRefractionK(1500.0, 0.0), 2410.0 * 1.5 / 243.25 * 1e-6, 1e-12);
  EXPECT_TRUE(std::isnan(StandardAtmosphereRefractionK(100.0, 200.0))) << "camera below terrain";
  EXPECT_TRUE(std::isnan(StandardAtmosphereRefractionK(-10.0, -20.0)));
}

// Block defaults: tangent point at the centre, the Gaussian radius at the
// latitude a reference grid gives, k = −K for the mean flying height; what
// the file gave stays.
TEST(CurvatureRefractionTransform, BlockDefaults) {
  const auto U = MakeCurvatureRefractionTransform();
  BlockSummary block;
  block.Xbar_centre = Eigen::Vector3d(680000.0, 5320000.0, 100.0);
  block.mean_centre_height = 1500.0;
  block.latitude_rad = 48.0 * M_PI / 180.0;
  std::vector<double> p = U->DefaultParams();
  U->SetBlockDefaults(block, {false, false, false, false}, p.data());
  EXPECT_EQ(p[0], 680000.0);
  EXPECT_EQ(p[1], 5320000.0);
  // WGS84 at 48°: M = 6 370 736.2 m, N = 6 389 960.0 m, √(MN) = 6 380 340.9 m.
  EXPECT_NEAR(p[2], 6380340.86, 0.01);
  EXPECT_NEAR(p[3], -14.7966e-6, 1e-9);
  std::vector<double> q = {1.0, 2.0, 6371000.0, 0.0};
  U->SetBlockDefaults(block, {true, true, true, true}, q.data());
  EXPECT_EQ(q, (std::vector<double>{1.0, 2.0, 6371000.0, 0.0}));
  // Without a latitude or centres: R and k keep their defaults.
  BlockSummary bare;
  bare.Xbar_centre = block.Xbar_centre;
  std::vector<double> r = U->DefaultParams();
  U->SetBlockDefaults(bare, {false, false, false, false}, r.data());
  EXPECT_EQ(r[2], 6371000.0);
  EXPECT_EQ(r[3], 0.0);
}

}  // namespace
}  // namespace uniat::models
