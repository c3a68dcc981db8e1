#include "universal/segment_table.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>

namespace uniat::models {

void Box::Extend(const Eigen::Vector3d& X) {
  lo = lo.cwiseMin(X);
  hi = hi.cwiseMax(X);
}

Box Box::Empty() {
  Box b;
  b.lo.setConstant(std::numeric_limits<double>::infinity());
  b.hi.setConstant(-std::numeric_limits<double>::infinity());
  return b;
}

bool SegmentTableOptions::Check(std::string* error) const {
  if (!(tolerance > 0.0 && std::isfinite(tolerance))) {
    *error = "segment tolerance must be positive and finite";
    return false;
  }
  if (!(verify_scale >= 1.0 && verify_scale <= 4.0)) {
    *error = "segment verify_scale must lie in [1, 4]";
    return false;
  }
  if (random_samples < 0 || max_segments < 1) {
    *error = "segment random_samples must be >= 0 and max_segments >= 1";
    return false;
  }
  if (!(min_segment_size > 0.0)) {
    *error = "segment min_segment_size must be positive";
    return false;
  }
  return true;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The most a halving of a box can divide the second-order form's error by
// (its remainder is of third order in the box size).
constexpr double kErrorRatioPerHalving = 8.0;

// |G(form(X̄)) − G(F(U(X̄)))| at one point; kInf where the form refuses a
// point the chain accepts; NaN where the chain itself is undefined.
double PointError(const TaylorSegment& segment, const ImageChain& chain,
                  const Eigen::Vector3d& X) {
  Eigen::Vector2d rigorous;
  if (!chain.Project(X, &rigorous)) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d xp, form;
  if (!segment.Evaluate(X, &xp) || !chain.Correct(xp, &form)) return kInf;
  const double e = (form - rigorous).norm();
  return std::isfinite(e) ? e : kInf;
}

struct SampleResult {
  double max_error = 0.0;
  int evaluations = 0;
  int skipped = 0;
};

// The box a segment is verified over: `box` scaled about its centre, but not
// across the chain's kink plane (the form on the far side is another
// segment's).
Box VerificationBox(const ImageChain& chain, const Box& box, double scale) {
  Box v;
  const Eigen::Vector3d half = 0.5 * scale * box.size();
  v.lo = box.centre() - half;
  v.hi = box.centre() + half;
  int axis;
  double plane;
  if (chain.KinkPlane(&axis, &plane)) {
    if (box.lo[axis] >= plane) v.lo[axis] = std::max(v.lo[axis], plane);
    if (box.hi[axis] <= plane) v.hi[axis] = std::min(v.hi[axis], plane);
  }
  return v;
}

SampleResult SampleError(const TaylorSegment& segment, const ImageChain& chain, const Box& box,
                         const SegmentTableOptions& options, std::mt19937* rng) {
  SampleResult result;
  const Box verify = VerificationBox(chain, box, options.verify_scale);
  const Eigen::Vector3d c = verify.centre();
  const Eigen::Vector3d half = 0.5 * verify.size();
  auto sample = [&](const Eigen::Vector3d& X) {
    ++result.evaluations;
    const double e = PointError(segment, chain, X);
    if (std::isnan(e)) {
      ++result.skipped;
    } else {
      result.max_error = std::max(result.max_error, e);
    }
  };
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      for (int k = -1; k <= 1; ++k) {
        sample(c + Eigen::Vector3d(i * half[0], j * half[1], k * half[2]));
      }
    }
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < options.random_samples; ++n) {
    const double a = u(*rng), b = u(*rng), d = u(*rng);
    sample(c + Eigen::Vector3d(a * half[0], b * half[1], d * half[2]));
  }
  if (result.skipped == result.evaluations) result.max_error = kInf;
  return result;
}

// The 27 points of the 3×3×3 grid of a segment's verification box (corners,
// edge and face midpoints, centre): the build's deterministic samples.
GridPoints VerificationGrid(const ImageChain& chain, const Box& box,
                            const SegmentTableOptions& options) {
  const Box verify = VerificationBox(chain, box, options.verify_scale);
  const Eigen::Vector3d c = verify.centre();
  const Eigen::Vector3d half = 0.5 * verify.size();
  GridPoints out;
  int n = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      for (int k = -1; k <= 1; ++k) {
        out[n++] = c + Eigen::Vector3d(i * half[0], j * half[1], k * half[2]);
      }
    }
  }
  return out;
}

// U(X̄) at those points (NaN where U is undefined).
GridPoints UAtGrid(const ImageChain& chain, const GridPoints& Xbar) {
  GridPoints out;
  for (size_t n = 0; n < Xbar.size(); ++n) {
    if (!chain.ApplyU(Xbar[n], &out[n])) {
      out[n].setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

// |form − chain| at the grid of a segment's verification box, the check of
// a refresh after the solver moved the parameters (the build also sampled
// random interior points). `x` (may be null) holds U(X̄) at the grid points
// for U as it is: the chain's value there is then G∘F alone.
SampleResult SampleGrid(const TaylorSegment& segment, const ImageChain& chain, const Box& box,
                        const SegmentTableOptions& options, const GridPoints* x) {
  SampleResult result;
  const GridPoints Xbar = VerificationGrid(chain, box, options);
  for (size_t n = 0; n < Xbar.size(); ++n) {
    ++result.evaluations;
    double e;
    if (x != nullptr) {
      Eigen::Vector2d ideal, rigorous, xp, form;
      if (!(*x)[n].allFinite() ||
          !chain.F().model->Project(chain.F().params.data(), (*x)[n], &ideal) ||
          !chain.Correct(ideal, &rigorous)) {
        e = std::numeric_limits<double>::quiet_NaN();
      } else if (!segment.Evaluate(Xbar[n], &xp) || !chain.Correct(xp, &form)) {
        e = kInf;
      } else {
        e = (form - rigorous).norm();
        if (!std::isfinite(e)) e = kInf;
      }
    } else {
      e = PointError(segment, chain, Xbar[n]);
    }
    if (std::isnan(e)) {
      ++result.skipped;
    } else {
      result.max_error = std::max(result.max_error, e);
    }
  }
  if (result.skipped == result.evaluations) result.max_error = kInf;
  return result;
}

// The parameters of U's stages, and whether none of them takes a viewpoint.
std::vector<std::vector<double>> ObjectSystemParams(const ImageChain& chain, bool* viewpoint_free) {
  std::vector<std::vector<double>> out;
  *viewpoint_free = true;
  for (const auto& stage : chain.U()) {
    out.push_back(stage.params);
    if (stage.model->uses_eye()) *viewpoint_free = false;
  }
  return out;
}

// A segment for a box: at its centre, or at an inner point where the chain
// is defined.
bool BuildSegmentInBox(const ImageChain& chain, const Box& box, TaylorSegment* segment) {
  if (TaylorSegment::Build(chain, box.centre(), segment)) return true;
  for (int corner = 0; corner < 8; ++corner) {
    Eigen::Vector3d X;
    for (int a = 0; a < 3; ++a) {
      const double t = (corner >> a) & 1 ? 0.75 : 0.25;
      X[a] = box.lo[a] + t * (box.hi[a] - box.lo[a]);
    }
    if (TaylorSegment::Build(chain, X, segment)) return true;
  }
  return false;
}

}  // namespace

bool SegmentTable::Build(const ImageChain& chain, const Box& box,
                         const SegmentTableOptions& options, SegmentTable* table,
                         std::string* error) {
  if (!options.Check(error)) return false;
  if (box.IsEmpty() || !box.lo.allFinite() || !box.hi.allFinite()) {
    *error = "segment table box is empty or not finite";
    return false;
  }
  SegmentTable t;
  t.box_ = box;
  t.tolerance_ = options.tolerance;
  bool viewpoint_free;
  t.U_params_ = ObjectSystemParams(chain, &viewpoint_free);
  t.nodes_.push_back(Node{});
  struct Pending {
    int node;
    Box box;
    int depth;
    // A lower bound of this box's error from its parent's sampled error
    // (0: none known).
    double error_bound = 0.0;
  };
  std::deque<Pending> queue = {{0, box, 0, 0.0}};
  int leaves = 1;  // leaves of the tree so far (pending or accepted)
  bool all_met = true;
  int valid_segments = 0;
  std::mt19937 rng(options.seed);
  int kink_axis = 0;
  double kink_value = 0.0;
  const bool has_kink = chain.KinkPlane(&kink_axis, &kink_value);
  while (!queue.empty()) {
    Pending p = queue.front();
    queue.pop_front();
    // Splits p's box at `value` along `axis`; the children inherit `bound`
    // as their error bound.
    const auto split_box = [&](int axis, double value, double bound) {
      const int first = static_cast<int>(t.nodes_.size());
      t.nodes_[p.node].axis = axis;
      t.nodes_[p.node].split = value;
      t.nodes_[p.node].child = first;
      t.nodes_.push_back(Node{});
      t.nodes_.push_back(Node{});
      Box lower = p.box, upper = p.box;
      lower.hi[axis] = value;
      upper.lo[axis] = value;
      queue.push_back({first, lower, p.depth + 1, bound});
      queue.push_back({first + 1, upper, p.depth + 1, bound});
      ++leaves;
    };
    // A box across the kink plane is split there before anything else.
    if (has_kink && p.box.lo[kink_axis] < kink_value && kink_value < p.box.hi[kink_axis]) {
      split_box(kink_axis, kink_value, p.error_bound);
      continue;
    }
    const Eigen::Vector3d size = p.box.size();
    int axis = 0;
    size.maxCoeff(&axis);
    const bool can_split = size[axis] > options.min_segment_size && leaves < options.max_segments;
    const double middle = 0.5 * (p.box.lo[axis] + p.box.hi[axis]);
    // The form's error is of third order in the box size, so halving a box
    // divides it by about 8 at most (asymptotically; the worst a wrong bound
    // does is split a box once more than needed): a box whose bound exceeds
    // the tolerance is split without being formed and sampled. Over a
    // footprint this saves the sampling of the upper levels (3-25 % of the
    // build's chain evaluations).
    if (can_split && p.error_bound > options.tolerance) {
      split_box(axis, middle, p.error_bound / kErrorRatioPerHalving);
      continue;
    }
    TaylorSegment segment;
    double err = kInf;
    if (BuildSegmentInBox(chain, p.box, &segment)) {
      const SampleResult s = SampleError(segment, chain, p.box, options, &rng);
      err = s.max_error;
      t.stats_.rigorous_evaluations += s.evaluations;
      t.stats_.skipped_samples += s.skipped;
      if (s.skipped == s.evaluations) err = 0.0;  // nothing to project here
    } else {
      segment.valid = false;
    }
    if (segment.valid && (err <= options.tolerance || !can_split)) {
      if (err > options.tolerance) all_met = false;
      t.stats_.max_error = std::max(t.stats_.max_error, err);
      t.nodes_[p.node].axis = -1;
      t.nodes_[p.node].child = static_cast<int>(t.segments_.size());
      t.segments_.push_back(segment);
      t.segment_boxes_.push_back(p.box);
      t.segment_errors_.push_back(err);
      t.stats_.depth = std::max(t.stats_.depth, p.depth);
      ++valid_segments;
      continue;
    }
    if (!can_split) {
      // The chain is undefined throughout this box: a hole the form refuses.
      t.nodes_[p.node].axis = -1;
      t.nodes_[p.node].child = static_cast<int>(t.segments_.size());
      segment.valid = false;
      segment.Xbar0 = p.box.centre();
      t.segments_.push_back(segment);
      t.segment_boxes_.push_back(p.box);
      t.segment_errors_.push_back(0.0);
      continue;
    }
    // Only a sampled, finite error bounds the children's (a hole or a form
    // that refuses points says nothing about them).
    split_box(axis, middle,
              segment.valid && std::isfinite(err) ? err / kErrorRatioPerHalving : 0.0);
  }
  if (valid_segments == 0) {
    *error = "the chain is undefined everywhere in the segment table's box";
    return false;
  }
  t.stats_.num_segments = static_cast<int>(t.segments_.size());
  t.stats_.met_tolerance = all_met;
  *table = std::move(t);
  return true;
}

bool SegmentTable::ReplaceSegment(int i, const TaylorSegment& segment) {
  if (i < 0 || i >= num_segments() || segment.Xbar0 != segments_[i].Xbar0) return false;
  segments_[i] = segment;
  // Formed for parameters the table does not know: a refresh evaluates U.
  U_params_.clear();
  grid_x_.clear();
  return true;
}

bool SegmentTable::Refresh(const ImageChain& chain, const SegmentTableOptions& options,
                           bool reuse_U) {
  if (invalidated_) return false;  // it answers for nothing: build anew
  std::vector<TaylorSegment> fresh(segments_.size());
  double max_error = 0.0;
  int evaluations = 0;
  bool met = true;
  // Where U and its parameters are as they were (only F moved), each
  // segment is re-formed through its own U expansion and U(X̄) at the grid
  // points is kept: U is not evaluated.
  bool viewpoint_free;
  std::vector<std::vector<double>> U_params = ObjectSystemParams(chain, &viewpoint_free);
  const bool same_U = reuse_U && viewpoint_free && U_params == U_params_;
  std::vector<GridPoints> grid_x;
  if (same_U && grid_x_.size() == segments_.size()) {
    grid_x = grid_x_;
  } else if (viewpoint_free && !chain.U().empty()) {
    for (size_t i = 0; i < segments_.size(); ++i) {
      grid_x.push_back(UAtGrid(chain, VerificationGrid(chain, segment_boxes_[i], options)));
    }
  }
  for (size_t i = 0; i < segments_.size(); ++i) {
    if (!segments_[i].valid) {
      fresh[i] = segments_[i];  // a hole stays a hole
      continue;
    }
    if (!(same_U ? TaylorSegment::Reform(chain, segments_[i], &fresh[i])
                 : TaylorSegment::Build(chain, segments_[i].Xbar0, &fresh[i]))) {
      return false;
    }
    const SampleResult sample = SampleGrid(fresh[i], chain, segment_boxes_[i], options,
                                           grid_x.empty() ? nullptr : &grid_x[i]);
    evaluations += sample.evaluations;
    const double e = sample.skipped == sample.evaluations ? 0.0 : sample.max_error;
    // A segment the build could not split below the tolerance (at
    // max_segments or min_segment_size) may stay as good as it was built
    // (×1.5): otherwise such a table would be rebuilt at every evaluation.
    const double limit = i < segment_errors_.size() && segment_errors_[i] > tolerance_
                             ? 1.5 * segment_errors_[i]
                             : tolerance_;
    if (!(e <= limit)) return false;
    max_error = std::max(max_error, e);
    if (e > tolerance_) met = false;
  }
  // All or nothing: the table and what it keeps of U change together.
  segments_ = std::move(fresh);
  U_params_ = std::move(U_params);
  grid_x_ = std::move(grid_x);
  stats_.max_error = max_error;
  stats_.met_tolerance = met;
  stats_.rigorous_evaluations += evaluations;
  return true;
}

void SegmentTable::Invalidate() {
  invalidated_ = true;
  for (TaylorSegment& s : segments_) s.valid = false;
  stats_.met_tolerance = false;
}

SegmentTable SegmentTable::Direct(const Box& box) {
  SegmentTable t;
  t.box_ = box;
  t.direct_ = true;
  t.stats_.met_tolerance = true;  // the chain itself: exact
  return t;
}

size_t SegmentTable::memory_bytes() const {
  return segments_.size() * sizeof(TaylorSegment) + nodes_.size() * sizeof(Node) +
         grid_x_.size() * sizeof(GridPoints);
}

TableErrorSample MeasureTableError(const SegmentTable& table, const ImageChain& chain,
                                   const Box& box, int n, uint32_t seed) {
  TableErrorSample out;
  if (table.direct()) return out;  // the chain itself: no error, nothing sampled
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d X;
    for (int a = 0; a < 3; ++a) X[a] = box.lo[a] + u(rng) * (box.hi[a] - box.lo[a]);
    Eigen::Vector2d rigorous, xp, form;
    if (!chain.Project(X, &rigorous)) continue;
    double e = kInf;
    if (table.ProjectIdeal(X, &xp) && chain.Correct(xp, &form)) e = (form - rigorous).norm();
    out.max_error = std::max(out.max_error, e);
    sum2 += e * e;
    ++out.count;
  }
  out.rms_error = out.count > 0 ? std::sqrt(sum2 / out.count) : 0.0;
  return out;
}

bool FootprintBox(const ImageChain& chain, const Eigen::Vector4d& extent, double height_min,
                  double height_max, const Eigen::Vector3d& start, Box* box) {
  Box b = Box::Empty();
  const double xs[3] = {extent[0], 0.5 * (extent[0] + extent[2]), extent[2]};
  const double ys[3] = {extent[1], 0.5 * (extent[1] + extent[3]), extent[3]};
  for (double h : {height_min, height_max}) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i == 1 && j == 1) continue;
        Eigen::Vector3d X;
        if (!ImageToObjectAtHeight(chain, Eigen::Vector2d(xs[i], ys[j]), h, start, &X) ||
            !chain.InFront(X)) {
          return false;
        }
        b.Extend(X);
      }
    }
  }
  b.lo[2] = std::min(b.lo[2], height_min);
  b.hi[2] = std::max(b.hi[2], height_max);
  *box = b;
  return true;
}

}  // namespace uniat::models
