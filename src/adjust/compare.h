// `uniat compare`: for every image, the universal form (its segment table)
// against the rigorous chain, over the block's points the image sees and a
// grid over its format at the bottom, middle and top of the height range.

#ifndef UNIAT_ADJUST_COMPARE_H_
#define UNIAT_ADJUST_COMPARE_H_

#include <functional>
#include <string>
#include <vector>

#include "adjust/block.h"

namespace uniat::adjust {

struct ImageComparison {
  std::string image_id;
  std::string unit;           // observed unit of the differences
  double tolerance = 0.0;     // the table tolerance (observed units)
  int segments = 0;           // segments of the table
  double build_max_error = 0.0;  // max error the builder sampled
  bool met_tolerance = false;    // the builder's verdict
  int num_points = 0;         // block points inside the image format
  int num_grid = 0;           // grid points over the footprint
  double max_diff = 0.0;      // max |x'_k(table) − x'_k(rigorous)| over both sets
  double rms_diff = 0.0;
  std::string error;          // why the image could not be compared, if it could not

  bool ok() const { return error.empty() && max_diff <= tolerance; }
};

struct CompareOptions {
  int grid_per_axis = 11;  // grid over the format: n × n per height level
};

// Compares every image; `progress` (may be empty) is told after each image.
std::vector<ImageComparison> CompareUniversalRigorous(
    const Block& block, const CompareOptions& options,
    const std::function<void(const ImageComparison&)>& progress);

// How far the block's object system U differs from a reference one (the
// rigorous map projection of the grid the coordinates are in): at every
// object point, x = U(X̄) (viewpoint-dependent U at the first image that
// observes the point) against x_ref = U_ref(X̄), after the similarity
// transform that fits them best (a datum: control absorbs it). Horizontal
// and vertical are the reference system's axes 1-2 and 3.
struct ObjectSystemDifference {
  int points = 0;
  double rms_horizontal = 0.0, max_horizontal = 0.0;  // object units (m)
  double rms_vertical = 0.0, max_vertical = 0.0;
  double scale = 1.0;  // of the fitted similarity
  std::string error;   // why it could not be computed
};
ObjectSystemDifference CompareObjectSystems(
    const Block& block, const std::vector<models::Stage<models::ObjectTransform>>& reference);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_COMPARE_H_
