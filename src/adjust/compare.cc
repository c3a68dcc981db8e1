#include "adjust/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace uniat::adjust {
namespace {

// Accumulates |form − rigorous| at one object point; false if the rigorous
// chain is undefined there (the point is not compared).
bool Accumulate(const models::SegmentTable& table, const models::ImageChain& chain,
                const Eigen::Vector3d& X, double* max_diff, double* sum2) {
  Eigen::Vector2d rigorous;
  if (!chain.Project(X, &rigorous)) return false;
  Eigen::Vector2d xp, form;
  double diff = std::numeric_limits<double>::infinity();
  if (table.ProjectIdeal(X, &xp) && chain.Correct(xp, &form)) diff = (form - rigorous).norm();
  *max_diff = std::max(*max_diff, diff);
  *sum2 += diff * diff;
  return true;
}

ImageComparison CompareImage(const Block& block, int i, const CompareOptions& options) {
  const Image& image = block.images[i];
  const Camera& camera = block.cameras[image.camera];
  ImageComparison c;
  c.image_id = image.id;
  c.unit = camera.unit;
  c.tolerance = block.ToleranceFor(image);
  models::SegmentTable table;
  models::Box box;
  bool from_points = false;
  if (!ImageObjectBox(block, i, &box, &from_points, &c.error)) return c;
  models::SegmentTableOptions table_options = block.table_options;
  table_options.tolerance = c.tolerance;
  if (!models::SegmentTable::Build(image.chain, box, table_options, &table, &c.error)) {
    c.error = "image " + image.id + ": " + c.error;
    return c;
  }
  c.segments = table.num_segments();
  c.build_max_error = table.stats().max_error;
  c.met_tolerance = table.stats().met_tolerance;

  double max_diff = 0.0, sum2 = 0.0;
  int n = 0;
  const Eigen::Vector4d& e = camera.extent;
  for (const ObjectPoint& p : block.points) {
    Eigen::Vector2d xp;
    if (!image.chain.Project(p.Xbar, &xp)) continue;
    if (xp[0] < e[0] || xp[0] > e[2] || xp[1] < e[1] || xp[1] > e[3]) continue;
    if (Accumulate(table, image.chain, p.Xbar, &max_diff, &sum2)) {
      ++c.num_points;
      ++n;
    }
  }
  const int g = std::max(2, options.grid_per_axis);
  const double heights[3] = {block.height_min, 0.5 * (block.height_min + block.height_max),
                             block.height_max};
  for (double h : heights) {
    for (int a = 0; a < g; ++a) {
      for (int b = 0; b < g; ++b) {
        const Eigen::Vector2d target(e[0] + (e[2] - e[0]) * a / (g - 1.0),
                                     e[1] + (e[3] - e[1]) * b / (g - 1.0));
        Eigen::Vector3d X;
        if (!models::ImageToObjectAtHeight(image.chain, target, h, box.centre(), &X)) continue;
        if (Accumulate(table, image.chain, X, &max_diff, &sum2)) {
          ++c.num_grid;
          ++n;
        }
      }
    }
  }
  c.max_diff = max_diff;
  c.rms_diff = n > 0 ? std::sqrt(sum2 / n) : 0.0;
  if (n == 0) c.error = "image " + image.id + ": no point to compare";
  return c;
}

}  // namespace

std::vector<ImageComparison> CompareUniversalRigorous(
    const Block& block, const CompareOptions& options,
    const std::function<void(const ImageComparison&)>& progress) {
  std::vector<ImageComparison> out;
  for (int i = 0; i < static_cast<int>(block.images.size()); ++i) {
    out.push_back(CompareImage(block, i, options));
    if (progress) progress(out.back());
  }
  return out;
}

ObjectSystemDifference CompareObjectSystems(
    const Block& block, const std::vector<models::Stage<models::ObjectTransform>>& reference) {
  ObjectSystemDifference d;
  std::vector<int> first_image(block.points.size(), -1);
  for (const Observation& o : block.observations) {
    if (first_image[o.point] < 0) first_image[o.point] = o.image;
  }
  std::vector<Eigen::Vector3d> x, x_ref;
  for (size_t i = 0; i < block.points.size(); ++i) {
    const int j = first_image[i] >= 0 ? first_image[i] : (block.images.empty() ? -1 : 0);
    if (j < 0) continue;
    Eigen::Vector3d a, b;
    if (!block.images[j].chain.ApplyU(block.points[i].Xbar, &a)) continue;
    if (!models::CentreToCartesian(reference, block.points[i].Xbar, &b)) continue;
    x.push_back(a);
    x_ref.push_back(b);
  }
  d.points = static_cast<int>(x.size());
  if (d.points < 4) {
    d.error = "fewer than 4 points to compare the object systems at";
    return d;
  }
  Eigen::Matrix3Xd A(3, d.points), B(3, d.points);
  for (int k = 0; k < d.points; ++k) {
    A.col(k) = x[k];
    B.col(k) = x_ref[k];
  }
  // Centre first: Umeyama on coordinates of ~1e6 m would lose digits.
  const Eigen::Vector3d ca = A.rowwise().mean(), cb = B.rowwise().mean();
  const Eigen::Matrix3Xd A0 = A.colwise() - ca, B0 = B.colwise() - cb;
  const Eigen::Matrix4d T = Eigen::umeyama(A0, B0, true);
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  d.scale = std::cbrt(sR.determinant());
  double h2 = 0.0, v2 = 0.0;
  for (int k = 0; k < d.points; ++k) {
    const Eigen::Vector3d e = sR * A0.col(k) + T.topRightCorner<3, 1>() - B0.col(k);
    const double h = e.head<2>().norm(), v = std::abs(e[2]);
    h2 += h * h;
    v2 += v * v;
    d.max_horizontal = std::max(d.max_horizontal, h);
    d.max_vertical = std::max(d.max_vertical, v);
  }
  d.rms_horizontal = std::sqrt(h2 / d.points);
  d.rms_vertical = std::sqrt(v2 / d.points);
  return d;
}

}  // namespace uniat::adjust
