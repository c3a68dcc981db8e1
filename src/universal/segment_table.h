// Segment tables: the object space an image sees (its footprint × the height
// range of the block) covered by Taylor segments (taylor_form.h), split
// adaptively until the form's error against the rigorous chain is below a
// tolerance in observed image units — the paper's "maximally admissible
// dx, dy, dz" (../shared/DESIGN.md "The universal Taylor form", "Where a
// table pays").
//
// The table covers F∘U; G is applied exactly after it (it is cheap and often
// adjusted). Errors are measured after G, in observed units.
//
// Splitting: a box whose sampled error exceeds the tolerance is halved along
// its longest axis (footprints are far wider than the height range). Samples:
// the 27 points of a 3×3×3 grid (corners, edge and face midpoints, centre)
// and random interior points, over the box enlarged by `verify_scale` about
// its centre, so that trial points a little past a face stay in tolerance.
// The form's error is of third order in the box size, so a halving divides
// it by about 8 at most: children of a box that erred by more than 8× the
// tolerance are split again without being formed and sampled (their bound,
// the parent's error / 8, still exceeds it; 3-25 % of a build's chain
// evaluations). Lookup descends the binary split tree: O(log n).
// A box across the chain's
// kink plane (ObjectTransform::KinkPlane, the water surface of two-media) is
// split there first, and a segment is verified on its own side only: no
// segment straddles the kink.

#ifndef UNIAT_UNIVERSAL_SEGMENT_TABLE_H_
#define UNIAT_UNIVERSAL_SEGMENT_TABLE_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "universal/chain.h"
#include "universal/taylor_form.h"

namespace uniat::models {

// The 27 points of a box's 3×3×3 grid.
using GridPoints = std::array<Eigen::Vector3d, 27>;

// An axis-aligned box in object space X̄.
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre() const { return 0.5 * (lo + hi); }
  Eigen::Vector3d size() const { return hi - lo; }
  bool Contains(const Eigen::Vector3d& X) const {
    return (X.array() >= lo.array()).all() && (X.array() <= hi.array()).all();
  }
  void Extend(const Eigen::Vector3d& X);
  static Box Empty();
  bool IsEmpty() const { return (hi.array() < lo.array()).any(); }
};

struct SegmentTableOptions {
  // Largest admissible |x'_k(form) − x'_k(rigorous)| (observed image units):
  // 0.001 px for digital cameras, 1e-4 mm (0.1 µm) for metric film cameras.
  double tolerance = 1e-3;
  // Verification box = segment box scaled about its centre by this factor.
  double verify_scale = 1.25;
  // Random interior samples per segment, besides the 27 grid points.
  int random_samples = 16;
  // Give up (and report the tolerance as not met) beyond this many segments:
  // about 0.5 MB of segments, past which lookups leave the cache.
  int max_segments = 4096;
  // Do not split boxes whose longest side is shorter than this (object units).
  double min_segment_size = 1e-3;
  uint32_t seed = 1;

  bool Check(std::string* error) const;
};

// What building a table found.
struct SegmentTableStats {
  int num_segments = 0;
  double max_error = 0.0;        // largest sampled error of an accepted segment
  bool met_tolerance = false;    // every segment within tolerance
  int rigorous_evaluations = 0;  // chain evaluations spent on sampling
  int depth = 0;                 // depth of the split tree
  int skipped_samples = 0;       // samples where the rigorous chain is undefined
};

class SegmentTable {
 public:
  // Builds the table of `chain` over `box`. Returns false (with *error) only
  // if no segment could be formed at all; a table that could not meet the
  // tolerance within the limits is returned with stats().met_tolerance false.
  static bool Build(const ImageChain& chain, const Box& box, const SegmentTableOptions& options,
                    SegmentTable* table, std::string* error);

  // The segment that covers X̄ (points outside the box get the nearest
  // leaf along the split tree).
  const TaylorSegment& Find(const Eigen::Vector3d& Xbar) const {
    return segments_[FindIndex(Xbar)];
  }
  int FindIndex(const Eigen::Vector3d& Xbar) const {
    int node = 0;
    while (nodes_[node].axis >= 0) {
      const Node& n = nodes_[node];
      node = Xbar[n.axis] < n.split ? n.child : n.child + 1;
    }
    return nodes_[node].child;
  }

  // x' = F(U(X̄)) through the form.
  bool ProjectIdeal(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp) const {
    return !direct_ && Find(Xbar).Evaluate(Xbar, xp);
  }

  // Replaces segment i's coefficients (same box): for a chain whose form is
  // exact everywhere, the update after a parameter change. False if i is out
  // of range or the segment's centre moved.
  bool ReplaceSegment(int i, const TaylorSegment& segment);

  // Re-forms every segment at its centre for the chain's current parameters
  // (through the segment's own U expansion where only F's parameters moved,
  // U has no viewpoint and `reuse_U`) and re-checks its error at the 27
  // grid points of its verification box (U(X̄) there kept while U stays as
  // it is), keeping the split structure (so observations' segment indices
  // stay valid). False — the table unchanged — if a segment can no longer be
  // formed or now exceeds the tolerance (a segment the build could not bring
  // below it: 1.5× its error then), or the table was invalidated: build anew
  // then.
  bool Refresh(const ImageChain& chain, const SegmentTableOptions& options, bool reuse_U = true);

  // Makes every segment refuse every point (a table that could not be
  // rebuilt for the current parameters must not answer for them); Refresh
  // then fails, so that it is built anew.
  void Invalidate();

  // The "table" of a chain that is cheaper to evaluate than to tabulate
  // (../shared/DESIGN.md "Where a table pays"): no segments; whoever holds it
  // evaluates the chain itself. Find/FindIndex must not be called on it.
  static SegmentTable Direct(const Box& box);
  bool direct() const { return direct_; }

  int num_segments() const { return static_cast<int>(segments_.size()); }
  const TaylorSegment& segment(int i) const { return segments_[i]; }
  const Box& segment_box(int i) const { return segment_boxes_[i]; }
  const Box& box() const { return box_; }
  const SegmentTableStats& stats() const { return stats_; }
  double tolerance() const { return tolerance_; }
  // Approximate memory of the segments (bytes).
  size_t memory_bytes() const;

 private:
  struct Node {
    int axis = -1;     // split axis, or −1 for a leaf
    double split = 0;  // split coordinate
    int child = 0;     // first child node (second = child + 1), or a leaf's segment
  };
  std::vector<Node> nodes_;
  std::vector<TaylorSegment> segments_;
  std::vector<Box> segment_boxes_;
  std::vector<double> segment_errors_;  // each segment's sampled error at its build
  std::vector<std::vector<double>> U_params_;  // U's parameters the segments were formed with
  // Per segment, U(X̄) at its verification grid for those U parameters
  // (viewpoint-free U only; empty until the first refresh).
  std::vector<GridPoints> grid_x_;
  bool invalidated_ = false;
  Box box_;
  SegmentTableStats stats_;
  double tolerance_ = 0.0;
  bool direct_ = false;
};

// The error of a table against its chain at `n` uniformly random points of
// `box` (after G, observed units): points the table never sampled.
struct TableErrorSample {
  double max_error = 0.0;
  double rms_error = 0.0;
  int count = 0;
};
TableErrorSample MeasureTableError(const SegmentTable& table, const ImageChain& chain,
                                   const Box& box, int n, uint32_t seed);

// The object-space box an image sees: the image extent [xmin, ymin, xmax,
// ymax] (observed units) mapped through the inverse chain onto the planes
// X̄3 = height_min and X̄3 = height_max (corners and edge midpoints), starting
// Newton from `start`. False if the inverse fails at any of them or lands
// behind the sensor (the height range is not in view).
bool FootprintBox(const ImageChain& chain, const Eigen::Vector4d& extent, double height_min,
                  double height_max, const Eigen::Vector3d& start, Box* box);

}  // namespace uniat::models

#endif  // UNIAT_UNIVERSAL_SEGMENT_TABLE_H_
