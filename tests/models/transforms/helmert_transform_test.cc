// Helmert U (helmert_transform.h): x = x_T + m·R(Ω, Φ, Κ)·X̄, against
// helmert.json and central differences.

#include "models/transforms/helmert_transform.h"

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

TEST(HelmertTransform, Description) {
  const auto U = MakeHelmertTransform();
  EXPECT_EQ(U->name(), "helmert");
  EXPECT_TRUE(U->is_affine());
  EXPECT_FALSE(U->uses_eye());
  ASSERT_EQ(U->num_params(), 7);
  const char* names[] = {"xT", "yT", "zT", "m", "Omega", "Phi", "Kappa"};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(U->params_info()[i].name, names[i]);
  // The defaults are the identity.
  const std::vector<double> p = U->DefaultParams();
  Eigen::Vector3d x;
  ASSERT_TRUE(U->Apply(p.data(), nullptr, Eigen::Vector3d(1.5, -2.0, 3.25), &x));
  EXPECT_EQ(x, Eigen::Vector3d(1.5, -2.0, 3.25));
}

TEST(HelmertTransform, ReferenceVectors) {
  const auto U = MakeHelmertTransform();
  const Json file = testing::LoadVectors("helmert.json");
  ASSERT_EQ(file["param_order"], Json({"xT", "yT", "zT", "m", "Omega", "Phi", "Kappa"}));
  ASSERT_GE(file["cases"].size(), 20u);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = JsonParams(file, c);
    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
    // README tolerances: values 1e-9 relative (per coordinate, each a
    // coordinate in its own right), Jacobians 1e-7 row-wise.
    EXPECT_TRUE(VectorNear(d.x, JsonVector(c["value"]), 1e-9));
    EXPECT_TRUE(MatrixNear(d.U_X, JsonMatrix(c["jacobian"]), 1e-7));
    // The Hessian is zero analytically and the file says exactly 0: so must we.
    EXPECT_TRUE(HessianNear(d.U_XX, JsonHessian(c["hessian"]), 1e-6, 0.0));
    const Eigen::MatrixXd J_p = JsonMatrix(c["jacobian_params"]);
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(d.U_p), J_p, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(Eigen::MatrixXd(d.U_p), J_p, 1e-7));  // small columns too
    Eigen::Vector3d x;
    ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
    EXPECT_TRUE(VectorNear(x, JsonVector(c["value"]), 1e-9));
  }
}

TEST(HelmertTransform, GeneratedMatchesCentralDifferences) {
  const auto U = MakeHelmertTransform();
  const Json file = testing::LoadVectors("helmert.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    // Affine in X̄ and in x_T, smooth in m and the angles: with h = 1e-5
    // (angles, scale) truncation is ~1e-10 relative, so 1e-7 holds; the
    // Hessian must come out as exact zeros against differences of a constant U_X.
    testing::FiniteDifferenceSteps h;
    h.input = 1.0;
    h.params.resize(7);
    h.params << 1.0, 1.0, 1.0, 1e-5, 1e-5, 1e-5, 1e-5;
    testing::ExpectTransformMatchesCentralDifferences(*U, JsonParams(file, c),
                                                      Eigen::Vector3d::Zero(),
                                                      JsonVector(c["point"]), h, {1e-7, 1e-7});
  }
}

TEST(HelmertTransform, InverseRoundTrips) {
  const auto U = MakeHelmertTransform();
  const Json file = testing::LoadVectors("helmert.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = JsonParams(file, c);
    const Eigen::Vector3d X = JsonVector(c["point"]);
    Eigen::Vector3d back, x;
    // The file's value (exact to rounding) back to its point: rounding of x
    // (~|x_T|·1e-16) over m, well within 1e-9 of the coordinates.
    ASSERT_TRUE(U->Inverse(p.data(), nullptr, JsonVector(c["value"]), &back));
    const double scale = X.norm() + Eigen::Vector3d(p[0], p[1], p[2]).norm() / p[3];
    EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-13 * scale));
    // And X̄ → x → X̄ through Apply.
    ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
    ASSERT_TRUE(U->Inverse(p.data(), nullptr, x, &back));
    EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-13 * scale));
  }
  // The identity inverts exactly; a zero scale has no inverse.
  std::vector<double> p = U->DefaultParams();
  Eigen::Vector3d back;
  ASSERT_TRUE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(1.5, -2.0, 3.25), &back));
  EXPECT_EQ(back, Eigen::Vector3d(1.5, -2.0, 3.25));
  p[3] = 0.0;
  EXPECT_FALSE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(1.5, -2.0, 3.25), &back));
}

}  // namespace
}  // namespace uniat::models
