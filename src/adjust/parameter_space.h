// The adjustment's parameter blocks and how each image's chain reads them.
//
// Every parameter of every chain stage has a scope (models/model.h
// ParamScope): per image (exterior orientation), per camera (interior
// orientation, distortion: shared by the camera's images) or per block (the
// object system). All parameters of one scope owner, over all stages, form
// ONE Ceres parameter block (an image's exterior orientation, a camera's
// calibration; a camera with one image joins that image's block, as a BAL
// camera is one block): few, larger blocks keep Ceres' Schur elimination
// cheap. A
// unit-quaternion run (qw qx qy qz) inside a block moves on the quaternion
// manifold. A correction parameter named like a taking parameter of the same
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
