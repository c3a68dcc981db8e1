// The composite reference vectors (chain_frame_identity.json,
// chain_frame_curvref.json) as ImageChains: U = curvature-refraction or none,
// F = frame (ω φ κ converted to the quaternion), G = none.
//
// Parameter columns: the chain's J_p holds U's parameters, then F's 10
// (quaternion); the files' param_order is F's 9 (ω φ κ) then U's xA yA R k.
// X0 Y0 Z0 are a total derivative in both (the chain adds U's dependence on
// the eye into the F columns).

#ifndef UNIAT_TESTS_MODELS_CHAIN_VECTORS_H_
#define UNIAT_TESTS_MODELS_CHAIN_VECTORS_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "universal/chain.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/taking/frame_model.h"
#include "test_util.h"

namespace uniat::testing {

struct VectorChain {
  models::ImageChain chain;
  std::vector<double> opk;       // X0 Y0 Z0 ω φ κ c xH yH
  Eigen::Matrix<double, 10, 9> T;  // ∂(frame params)/∂(opk)
  int num_U = 0;                 // U's parameters (0 or 4)
};

inline VectorChain MakeVectorChain(const Json& file, const Json& c) {
  const std::vector<double> all = JsonParams(file, c);
  VectorChain v;
  v.opk.assign(all.begin(), all.begin() + 9);
  v.T = FrameParamsJacobianOpk(v.opk);
  std::vector<models::Stage<models::ObjectTransform>> U;
  if (all.size() == 13) {
    U.push_back({std::shared_ptr<const models::ObjectTransform>(
                     models::MakeCurvatureRefractionTransform()),
                 std::vector<double>(all.begin() + 9, all.end())});
    v.num_U = 4;
  } else {
    EXPECT_EQ(all.size(), 9u);
  }
  v.chain = models::ImageChain(
      std::move(U), {std::make_shared<models::FrameModel>(), FrameParamsFromOpk(v.opk)}, {});
  std::string error;
  EXPECT_TRUE(v.chain.Check(&error)) << error;
  return v;
}

// The chain's J_p (U columns, then F's 10) in the file's order (F's 9, then U's).
inline Eigen::MatrixXd FileOrderParamJacobian(const VectorChain& v, const Eigen::MatrixXd& J_p) {
  Eigen::MatrixXd out(J_p.rows(), 9 + v.num_U);
  out.leftCols(9) = J_p.middleCols(v.chain.F_offset(), 10) * v.T;
  if (v.num_U > 0) out.rightCols(v.num_U) = J_p.middleCols(v.chain.U_offset(0), v.num_U);
  return out;
}

inline void ExpectVectorParamOrder(const Json& file, bool with_U) {
  Json expected = {"X0", "Y0", "Z0", "omega", "phi", "kappa", "c", "xH", "yH"};
  if (with_U) {
    for (const char* n : {"xA", "yA", "R", "k"}) expected.push_back(n);
  }
  ASSERT_EQ(file["param_order"], expected);
}

}  // namespace uniat::testing

#endif  // UNIAT_TESTS_MODELS_CHAIN_VECTORS_H_
