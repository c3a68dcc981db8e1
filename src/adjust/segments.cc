#include "adjust/segments.h"

#include <algorithm>
#include <map>

#include "adjust/adjustment.h"

namespace uniat::adjust {
namespace {

ImageSegments Describe(const Block& block, int i, const SegmentsOptions& options,
                       const std::vector<std::vector<Eigen::Vector3d>>& observed, bool u_fixed,
                       const models::EvaluationChoice* timed_like) {
  const Image& image = block.images[i];
  ImageSegments s;
  s.image_id = image.id;
  s.unit = block.cameras[image.camera].unit;
  s.tolerance = block.ToleranceFor(image);
  // The footprint, or for close-range and wide-angle images the box of the
  // observed points, as the adjustment tabulates it.
  if (!ImageObjectBox(block, i, &s.box, &s.box_from_points, &s.error)) return s;
  models::EvaluationChoiceOptions choice_options;
  choice_options.mode = block.evaluation_mode;
  choice_options.table = block.table_options;
  choice_options.table.tolerance = s.tolerance;
  choice_options.u_fixed = u_fixed;
  choice_options.timed_like = timed_like;  // as Adjust: one timing per kind of image
  models::SegmentTable chosen, candidate;
  const std::vector<Eigen::Vector3d>& points = observed[i];
  if (!models::ChooseEvaluation(image.chain, s.box, points, static_cast<int>(points.size()),
                                choice_options, &chosen, &s.choice, &s.error)) {
    s.error = "image " + image.id + ": " + s.error;
    return s;
  }
  // The table at the tolerance, whatever the choice (within max_segments).
  std::string ignored;
  if (block.evaluation_mode != models::EvaluationMode::kDirect &&
      !models::SegmentTable::Build(image.chain, s.box, choice_options.table, &candidate,
                                   &ignored)) {
    candidate = models::SegmentTable();
  }
  s.segments = candidate.num_segments();
  if (s.segments > 0) {
    double smallest = 1e300, largest = -1.0;
    for (int k = 0; k < candidate.num_segments(); ++k) {
      const Eigen::Vector3d size = candidate.segment_box(k).size();
      if (size.maxCoeff() < smallest) {
        smallest = size.maxCoeff();
        s.smallest_segment = size;
      }
      if (size.maxCoeff() > largest) {
        largest = size.maxCoeff();
        s.largest_segment = size;
      }
    }
    s.memory_bytes = candidate.memory_bytes();
    s.unsampled = models::MeasureTableError(candidate, image.chain, s.box, options.unsampled_points,
                                            block.table_options.seed + 7919u);
  }
  return s;
}

}  // namespace

bool DescribeSegments(const Block& block, const SegmentsOptions& options,
                      const std::function<void(const ImageSegments&)>& progress,
                      std::vector<ImageSegments>* out, std::string* error) {
  int only = -1;
  if (!options.image_id.empty()) {
    only = block.FindImage(options.image_id);
    if (only < 0) {
      *error = "no image '" + options.image_id + "'";
      return false;
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> observed(block.images.size());
  for (const Observation& o : block.observations) {
    observed[o.image].push_back(block.points[o.point].Xbar);
  }
  // Where the parameters cannot be laid out (Adjust will say why), the
  // tables are still described, timed as if U were free.
  std::vector<bool> u_fixed;
  std::string layout_error;
  UFixedPerImage(block, &u_fixed, &layout_error);
  out->clear();
  std::map<std::string, size_t> timed;  // EvaluationKind -> the first of its kind in *out
  for (int i = 0; i < static_cast<int>(block.images.size()); ++i) {
    if (only >= 0 && i != only) continue;
    const std::string kind = EvaluationKind(block, i, u_fixed[i]);
    const auto like = timed.find(kind);
    out->push_back(Describe(block, i, options, observed, u_fixed[i],
                            like == timed.end() ? nullptr : &(*out)[like->second].choice));
    timed.emplace(kind, out->size() - 1);
    if (progress) progress(out->back());
  }
  return true;
}

}  // namespace uniat::adjust
