// adjust/compare.h: the universal form (segment tables) against the rigorous
// chain, per image, over the block's points and a grid over the format at
// three heights — `uniat compare`.

#include "adjust/compare.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/project.h"
#include "io_test_util.h"

namespace uniat::adjust {
namespace {

io::Project DemoWith(const nlohmann::json& edit) {
  nlohmann::json j = testing::DemoProjectJson();
  j.merge_patch(edit);
  return io::ParseProject(j.dump(1), testing::DemoProjectPath());
}

TEST(CompareUniversalRigorous, DemoBlockIsWithinTolerance) {
  const io::Project project = io::ReadProject(testing::DemoProjectPath());
  std::vector<std::string> told;
  CompareOptions options;
  ASSERT_EQ(options.grid_per_axis, 11);
  const std::vector<ImageComparison> results = CompareUniversalRigorous(
      project.block, options, [&](const ImageComparison& c) { told.push_back(c.image_id); });
  ASSERT_EQ(results.size(), 18u);
  ASSERT_EQ(told.size(), 18u);  // progress after each image, in order
  for (size_t i = 0; i < results.size(); ++i) {
    const ImageComparison& c = results[i];
    EXPECT_EQ(c.image_id, project.block.images[i].id);
    EXPECT_EQ(told[i], c.image_id);
    EXPECT_TRUE(c.error.empty()) << c.error;
    EXPECT_TRUE(c.ok()) << c.image_id << ": max diff " << c.max_diff << " > " << c.tolerance;
    EXPECT_TRUE(c.met_tolerance) << c.image_id;
    EXPECT_EQ(c.unit, "px");
    EXPECT_EQ(c.tolerance, 1e-3);
    EXPECT_GE(c.segments, 1);
    EXPECT_GT(c.num_points, 0);
    EXPECT_GT(c.num_grid, 0);
    EXPECT_LE(c.build_max_error, c.tolerance);
    EXPECT_LE(c.rms_diff, c.max_diff);
    EXPECT_GT(c.max_diff, 0.0);  // curvature + refraction: the form is not exact
  }
}

TEST(CompareUniversalRigorous, EveryGridPointOfANadirImageIsCompared) {
  // 11 × 11 targets over the format at 3 heights: all lie in the image and on
  // the height range, so every one of them must map to object space. (An odd
  // grid contains the principal point x'_k = (0, 0).)
  const io::Project project = io::ReadProject(testing::DemoProjectPath());
  const std::vector<ImageComparison> results =
      CompareUniversalRigorous(project.block, CompareOptions{}, nullptr);
  for (const ImageComparison& c : results) {
    EXPECT_EQ(c.num_grid, 3 * 11 * 11) << "image " << c.image_id;
  }
  CompareOptions even;
  even.grid_per_axis = 4;
  for (const ImageComparison& c :
       CompareUniversalRigorous(project.block, even, nullptr)) {
    EXPECT_EQ(c.num_grid, 3 * 4 * 4) << "image " << c.image_id;
  }
}

TEST(CompareUniversalRigorous, NumPointsCountsThePointsInTheFormat) {
  const io::Project project = io::ReadProject(testing::DemoProjectPath());
  const Block& b = project.block;
  const std::vector<ImageComparison> results = CompareUniversalRigorous(b, {}, nullptr);
  for (size_t i = 0; i < b.images.size(); ++i) {
    int n = 0;
    const Eigen::Vector4d& e = b.cameras[0].extent;
    for (const ObjectPoint& p : b.points) {
      Eigen::Vector2d xp;
      if (b.images[i].chain.Project(p.Xbar, &xp) && xp[0] >= e[0] && xp[0] <= e[2] &&
          xp[1] >= e[1] && xp[1] <= e[3]) {
        ++n;
      }
    }
    EXPECT_EQ(results[i].num_points, n) << b.images[i].id;
  }
}

TEST(CompareUniversalRigorous, CartesianFrameBlockIsExactWithOneSegment) {
  // No object_system: U = identity, a frame image is the rigid solution (R = 0)
  // and one segment is exact everywhere; G (Brown) is applied exactly after it.
  nlohmann::json edit;
  edit["object_system"] = nullptr;  // merge_patch: remove
  const io::Project project = DemoWith(edit);
  ASSERT_TRUE(project.block.images[0].chain.U().empty());
  const std::vector<ImageComparison> results =
      CompareUniversalRigorous(project.block, {}, nullptr);
  ASSERT_EQ(results.size(), 18u);
  for (const ImageComparison& c : results) {
    EXPECT_TRUE(c.ok()) << c.image_id << " " << c.error;
    EXPECT_EQ(c.segments, 1) << c.image_id;
    // Rounding only: |x'| <= 7000 px, dX̄ <= 1 km: well below 1e-6 px.
    EXPECT_LT(c.max_diff, 1e-6) << c.image_id;
    EXPECT_GT(c.num_points, 0);
  }
}

TEST(CompareUniversalRigorous, AbsurdToleranceIsReportedNotOk) {
  // 1e-9 px cannot be met by a second-order form of curvature + refraction in
  // 4 segments: the builder gives up and compare says so.
  nlohmann::json edit;
  edit["segments"] = {{"tolerance", 1e-9}, {"max_segments", 4}};
  const io::Project project = DemoWith(edit);
  const std::vector<ImageComparison> results =
      CompareUniversalRigorous(project.block, {}, nullptr);
  int not_ok = 0;
  for (const ImageComparison& c : results) {
    EXPECT_EQ(c.tolerance, 1e-9);
    EXPECT_LE(c.segments, 4);
    if (!c.ok()) {
      ++not_ok;
      EXPECT_FALSE(c.met_tolerance) << c.image_id;
      EXPECT_GT(c.max_diff, c.tolerance);
    }
  }
  EXPECT_GT(not_ok, 0);
}

TEST(CompareUniversalRigorous, ImageWithoutFootprintCarriesTheError) {
  io::Project project = io::ReadProject(testing::DemoProjectPath());
  project.block.images.resize(1);  // image 101 only
  project.block.height_max = project.block.images[0].chain.eye()[2];  // U undefined there
  const std::vector<ImageComparison> results =
      CompareUniversalRigorous(project.block, {}, nullptr);
  ASSERT_FALSE(results.empty());
  EXPECT_FALSE(results[0].ok());
  EXPECT_NE(results[0].error.find("image 101"), std::string::npos) << results[0].error;
}

}  // namespace
}  // namespace uniat::adjust

#include "sim/simulate_object_systems.h"

namespace uniat::adjust {
namespace {

// A convergent close-range image: its format's edges miss the planes of the
// third coordinate, and the comparison runs over its observed points' box.
TEST(CompareUniversalRigorous, ConvergentImageIsComparedOverItsObservedPoints) {
  Block block = SimulateCylinderBlock(CylinderBlockOptions()).block;
  block.images.resize(2);
  std::vector<Observation> kept;
  for (const Observation& o : block.observations) {
    if (o.image < 2) kept.push_back(o);
  }
  block.observations = kept;
  const std::vector<ImageComparison> results = CompareUniversalRigorous(block, {}, {});
  ASSERT_EQ(results.size(), 2u);
  for (const ImageComparison& c : results) {
    EXPECT_TRUE(c.error.empty()) << c.error;
    EXPECT_GT(c.segments, 0);
    EXPECT_GT(c.num_points, 0);
  }
}

}  // namespace
}  // namespace uniat::adjust
