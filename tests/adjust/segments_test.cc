// `uniat segments` (segments.h): per image the candidate table, its error at
// points it never sampled, and the evaluation the adjustment would choose.

#include "adjust/segments.h"

#include <memory>

#include <gtest/gtest.h>

#include "sim/simulate.h"
#include "sim/simulate_object_systems.h"
#include "models/transforms/curvature_refraction_transform.h"

namespace uniat::adjust {
namespace {

FrameBlockOptions SmallBlock() {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 3;
  o.tie_points = 80;
  o.check_points = 2;
  o.seed = 5;
  return o;
}

TEST(Segments, CartesianFrameImagesAreOneExactSegment) {
  const SimulatedBlock sim = SimulateFrameBlock(SmallBlock());
  std::vector<ImageSegments> out;
  std::string error;
  int told = 0;
  ASSERT_TRUE(DescribeSegments(sim.block, {}, [&](const ImageSegments&) { ++told; }, &out, &error))
      << error;
  ASSERT_EQ(out.size(), sim.block.images.size());
  EXPECT_EQ(told, static_cast<int>(out.size()));
  for (const ImageSegments& s : out) {
    ASSERT_TRUE(s.ok()) << s.error;
    EXPECT_TRUE(s.choice.table && s.choice.exact) << s.choice.reason;
    EXPECT_EQ(s.segments, 1);
    EXPECT_EQ(s.smallest_segment, s.largest_segment);
    EXPECT_GT(s.unsampled.count, 1000);
    EXPECT_LT(s.unsampled.max_error, 1e-8) << "exact form";
    EXPECT_EQ(s.unit, "px");
  }
}

TEST(Segments, CurvatureRefractionTableMeetsItsToleranceAtUnsampledPoints) {
  SimulatedBlock sim = SimulateFrameBlock(SmallBlock());
  std::shared_ptr<const models::ObjectTransform> U = models::MakeCurvatureRefractionTransform();
  const Eigen::Vector3d centre = sim.block.points[0].Xbar;
  for (Image& image : sim.block.images) {
    // 10× the earth's curvature: several segments per image.
    image.chain = models::ImageChain({{U, {centre[0], centre[1], 637100.0, 1e-4}}},
                                     image.chain.F(), image.chain.G());
  }
  sim.block.evaluation_mode = models::EvaluationMode::kTable;
  SegmentsOptions options;
  options.image_id = sim.block.images[1].id;
  std::vector<ImageSegments> out;
  std::string error;
  ASSERT_TRUE(DescribeSegments(sim.block, options, {}, &out, &error)) << error;
  ASSERT_EQ(out.size(), 1u);
  const ImageSegments& s = out[0];
  ASSERT_TRUE(s.ok()) << s.error;
  EXPECT_EQ(s.image_id, sim.block.images[1].id);
  EXPECT_TRUE(s.choice.table);
  EXPECT_GT(s.segments, 1);
  EXPECT_LE(s.largest_segment.maxCoeff(), s.box.size().maxCoeff());
  EXPECT_LE(s.smallest_segment.maxCoeff(), s.largest_segment.maxCoeff());
  EXPECT_GT(s.memory_bytes, 0u);
  EXPECT_LE(s.unsampled.max_error, s.tolerance);

  sim.block.evaluation_mode = models::EvaluationMode::kDirect;
  ASSERT_TRUE(DescribeSegments(sim.block, options, {}, &out, &error)) << error;
  EXPECT_FALSE(out[0].choice.table);
  EXPECT_EQ(out[0].segments, 0) << "direct requested: no candidate table is built";
}

// Close range: a convergent camera's format edges need not meet the planes
// of the third coordinate (here d, the offset from a cylinder's surface);
// the box of its observed points stands in for its footprint, as in the
// adjustment.
TEST(Segments, ConvergentImagesFallBackToTheBoxOfTheirPoints) {
  const SimulatedBlock sim = SimulateCylinderBlock(CylinderBlockOptions());
  SegmentsOptions options;
  options.image_id = sim.block.images[5].id;
  std::vector<ImageSegments> out;
  std::string error;
  ASSERT_TRUE(DescribeSegments(sim.block, options, {}, &out, &error)) << error;
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].ok()) << out[0].error;
  EXPECT_TRUE(out[0].box_from_points);
  int inside = 0;
  for (const Observation& o : sim.block.observations) {
    if (o.image != 5) continue;
    EXPECT_TRUE(out[0].box.Contains(sim.block.points[o.point].Xbar)) << sim.block.points[o.point].id;
    ++inside;
  }
  EXPECT_GE(inside, 4);
  EXPECT_GT(out[0].segments, 0);
}

TEST(Segments, UnknownImageIsRefused) {
  const SimulatedBlock sim = SimulateFrameBlock(SmallBlock());
  SegmentsOptions options;
  options.image_id = "nope";
  std::vector<ImageSegments> out;
  std::string error;
  EXPECT_FALSE(DescribeSegments(sim.block, options, {}, &out, &error));
  EXPECT_EQ(error, "no image 'nope'");
}

}  // namespace
}  // namespace uniat::adjust
