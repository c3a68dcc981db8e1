// `uniat segments`: per image, the segment table the builder makes at the
// block's tolerance, its segments (count, sizes, memory), its error against
// the rigorous chain at points it never sampled, and the evaluation the
// adjustment would choose — table or direct (universal/evaluation_choice.h,
// ../shared/DESIGN.md "Where a table pays").

#ifndef UNIAT_ADJUST_SEGMENTS_H_
#define UNIAT_ADJUST_SEGMENTS_H_

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "adjust/block.h"
#include "universal/evaluation_choice.h"

namespace uniat::adjust {

struct ImageSegments {
  std::string image_id;
  std::string unit;        // observed unit of errors and tolerance
  double tolerance = 0.0;  // observed units
  models::Box box;         // the object-space box tabulated (footprint × heights)
  bool box_from_points = false;  // the format missed the height planes: the observed points' box
  models::EvaluationChoice choice;  // what the adjustment would do, and why
  // The candidate table (if one could be formed):
  int segments = 0;
  Eigen::Vector3d smallest_segment = Eigen::Vector3d::Zero();  // box sides (object units)
  Eigen::Vector3d largest_segment = Eigen::Vector3d::Zero();
  size_t memory_bytes = 0;
  models::TableErrorSample unsampled;  // vs the rigorous chain at random points of the box
  std::string error;                   // why the image could not be described

  bool ok() const { return error.empty(); }
};

struct SegmentsOptions {
  std::string image_id;     // empty: every image
  int unsampled_points = 2000;
};

// Describes the images; `progress` (may be empty) is told after each one.
// False (with *error) only if options.image_id names no image.
bool DescribeSegments(const Block& block, const SegmentsOptions& options,
                      const std::function<void(const ImageSegments&)>& progress,
                      std::vector<ImageSegments>* out, std::string* error);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_SEGMENTS_H_
