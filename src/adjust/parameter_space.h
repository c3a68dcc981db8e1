// The adjustment's parameter blocks and how each image's chain reads them.
//
// Every parameter of every chain stage has a scope (models/model.h
// ParamScope): per image (exterior orientation), per camera (interior
// orientation, distortion: shared by the camera's images) or per block (the
// object system). All parameters of one scope owner, over all stages, form
// ONE Ceres parameter block (an image's exterior orientation, a camera's
// calibration; a camera with one image joins that image's block, as a BAL
// camera is one block): few, larger blocks keep Ceres' Schur elimination
// cheap. A unit-quaternion run (qw qx qy qz) inside a block is corrected by a
// rotation vector (ParameterBlock::ApplyCorrections). A correction parameter named like a taking parameter of the same
// camera (Brown's xp_H, yp_H) is the same parameter.
//
// ColumnMap: for each column of an image's chain parameter Jacobian
// (ImageChain::ParamNames order), the block it lives in and its index there.
// CopyToChains writes the block values into the chains (what the solver's
// evaluation callback does before every new evaluation point).

#ifndef UNIAT_ADJUST_PARAMETER_SPACE_H_
#define UNIAT_ADJUST_PARAMETER_SPACE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "adjust/block.h"

namespace uniat::adjust {

struct ParameterBlock {
  std::string name;                      // e.g. "image 101", "camera dmc"
  std::vector<std::string> param_names;  // e.g. X0 Y0 Z0 qw qx qy qz; c xp_H yp_H k1 k2 k3 p1 p2
  std::vector<double> values;
  std::vector<bool> free;
  // Each parameter's own scope: a camera with a single image has its
  // calibration in that image's block (scope kImage, entries kCamera).
  std::vector<models::ParamScope> param_scopes;
  // Offsets of unit-quaternion runs [o, o+4) in the block (free or fixed
  // as a whole, named "rotation" in free/fixed lists).
  std::vector<int> quaternion_offsets;
  models::ParamScope scope = models::ParamScope::kImage;
  int owner = -1;  // image or camera index (-1 for block scope)

  bool AnyFree() const;
  bool AllFree() const;
  // Degrees of freedom: free scalars, and 3 per free quaternion run.
  int TangentSize() const;
  // Index of the quaternion run containing parameter i, or -1.
  int QuaternionAt(int i) const;

  // The solver's unknowns are corrections δ to the start values (the
  // classical adjustment of corrections to approximations): free scalars
  // p_i = p0_i + s_i·δ_k, free quaternions q = exp(δ_k..k+2)·q0 (a rotation
  // vector about the object axes, singular only at |δ| = π, far beyond any
  // correction), fixed entries p_i = p0_i. δ is a plain Euclidean Ceres
  // block of TangentSize(), so Ceres applies no manifold per residual.
  std::vector<double> reference;  // p0, the values when corrections start
  std::vector<double> delta;      // δ (Ceres' memory)
  std::vector<double> scale;      // s per entry
  std::vector<int> tangent_index;  // per entry: its δ index (a quaternion run: the run's first), or -1
  std::vector<Eigen::Matrix<double, 4, 3>> quaternion_jacobian;  // per run: ∂q/∂δ at the current δ
  // reference = values, δ = 0, with scales s (1 where absent).
  void StartCorrections(const std::vector<double>& scales);
  // values (and the quaternion Jacobians) from reference and δ.
  void ApplyCorrections();
  // ∂values/∂δ (entries × TangentSize()) at the current δ.
  Eigen::MatrixXd CorrectionJacobian() const;
  // The quaternion of run r at corrections `d` (4 values at the run's δ).
  Eigen::Vector4d QuaternionAtCorrection(int run, const double* d) const;
};

struct ColumnMap {
  std::vector<int> block;  // per chain column: parameter block id
  std::vector<int> index;  // per chain column: index within that block
};

class ParameterSpace {
 public:
  // The blocks of `block`, with values from the chains and freedom from the
  // models' defaults and the project's free/fixed lists. Returns false
  // (with *error) if two images of a camera disagree on a camera parameter.
  static bool Build(const Block& block, ParameterSpace* space, std::string* error);

  std::vector<ParameterBlock>& blocks() { return blocks_; }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  const ColumnMap& columns(int image) const { return columns_[image]; }
  // Distinct blocks image `image` reads, in first-use order.
  const std::vector<int>& image_blocks(int image) const { return image_blocks_[image]; }
  // The block and index of taking-model parameter `name` of image `image`,
  // or false.
  bool FindFParam(const Block& block, int image, const std::string& name, int* block_id,
                  int* index) const;

  // ApplyCorrections on every block that started them.
  void ApplyCorrections();
  // Writes block values into the chain stage parameters of every image whose
  // values changed (and refreshes them); returns which images changed.
  std::vector<bool> CopyToChains(Block* block) const;

  int num_free_params() const;

 private:
  std::vector<ParameterBlock> blocks_;
  std::vector<ColumnMap> columns_;
  std::vector<std::vector<int>> image_blocks_;
};

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_PARAMETER_SPACE_H_
