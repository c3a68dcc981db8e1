// adjust/block.h: tolerances per unit, the object-space box an image sees,
// its segment table, and the projector of `uniat project` (table inside the
// verified box, rigorous chain outside it).
//
// Runs on the demo block (data/synthetic/frame-demo: 18 frame images, 240
// points, curvature + refraction U, Brown G, heights 0..250 m).

#include "adjust/block.h"

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "io/project.h"
#include "io_test_util.h"

namespace uniat::adjust {
namespace {

TEST(DefaultTolerance, PerUnit) {
  EXPECT_EQ(DefaultTolerance("px"), 1e-3);
  EXPECT_EQ(DefaultTolerance("mm"), 1e-4);  // 0.1 µm
  EXPECT_EQ(DefaultTolerance("um"), 0.1);   // 0.1 µm
}

class DemoBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    project_ = std::make_unique<io::Project>(io::ReadProject(testing::DemoProjectPath()));
  }
  static void TearDownTestSuite() { project_.reset(); }
  static const Block& block() { return project_->block; }

  // Whether block point p projects rigorously into image i's format.
  static bool Sees(const Block& b, int i, const ObjectPoint& p) {
    Eigen::Vector2d xp;
    const Eigen::Vector4d& e = b.cameras[b.images[i].camera].extent;
    return b.images[i].chain.Project(p.Xbar, &xp) && xp[0] >= e[0] && xp[0] <= e[2] &&
           xp[1] >= e[1] && xp[1] <= e[3];
  }

  static std::unique_ptr<io::Project> project_;
};
std::unique_ptr<io::Project> DemoBlock::project_;

TEST_F(DemoBlock, FindAndToleranceFor) {
  const Block& b = block();
  EXPECT_EQ(b.FindImage("101"), 0);
  EXPECT_EQ(b.FindImage("306"), 17);
  EXPECT_EQ(b.FindImage("999"), -1);
  EXPECT_EQ(b.FindCamera("dmc"), 0);
  EXPECT_EQ(b.FindCamera("DMC"), -1);
  EXPECT_EQ(b.ToleranceFor(b.images[0]), 1e-3);  // px camera, no project tolerance
  Block copy = b;
  copy.table_options.tolerance = 0.02;
  EXPECT_EQ(copy.ToleranceFor(copy.images[0]), 0.02);
  copy.cameras[0].unit = "mm";
  copy.table_options.tolerance = 0.0;
  EXPECT_EQ(copy.ToleranceFor(copy.images[0]), 1e-4);
}

// Images of one camera with the same models are of one kind (they share
// the table choice's timings); another camera, another stage or the other U
// shortcut make another kind.
TEST_F(DemoBlock, EvaluationKindFollowsCameraModelsAndShortcut) {
  Block b = block();
  ASSERT_GE(b.images.size(), 2u);
  EXPECT_EQ(EvaluationKind(b, 0, true), EvaluationKind(b, 1, true));
  EXPECT_NE(EvaluationKind(b, 0, true), EvaluationKind(b, 0, false));
  b.cameras.push_back(b.cameras[0]);
  b.images[1].camera = static_cast<int>(b.cameras.size()) - 1;
  EXPECT_NE(EvaluationKind(b, 0, true), EvaluationKind(b, 1, true));
  b.images[1].camera = b.images[0].camera;
  models::ImageChain& chain = b.images[1].chain;
  chain = models::ImageChain({}, chain.F(), {});
  ASSERT_FALSE(b.images[0].chain.G().empty()) << "the demo block's camera has Brown";
  EXPECT_NE(EvaluationKind(b, 0, true), EvaluationKind(b, 1, true)) << "G dropped";
}

TEST_F(DemoBlock, FootprintContainsThePointsTheImageSees) {
  const Block& b = block();
  int total_seen = 0;
  for (int i = 0; i < static_cast<int>(b.images.size()); ++i) {
    models::Box box;
    std::string error;
    ASSERT_TRUE(ImageFootprint(b, i, &box, &error)) << error;
    EXPECT_EQ(box.lo[2], b.height_min);
    EXPECT_EQ(box.hi[2], b.height_max);
    // 11000 × 7500 px at c = 16667 px from 1375..1625 m above ground: about
    // 1070 × 730 m at the bottom of the range; rotations of a few degrees.
    EXPECT_GT(box.size()[0], 1000.0);
    EXPECT_LT(box.size()[0], 1250.0);
    EXPECT_GT(box.size()[1], 680.0);
    EXPECT_LT(box.size()[1], 900.0);
    int seen = 0, inside = 0;
    for (const ObjectPoint& p : b.points) {
      if (box.Contains(p.Xbar)) ++inside;
      if (!Sees(b, i, p)) continue;
      ++seen;
      EXPECT_TRUE(box.Contains(p.Xbar)) << "image " << b.images[i].id << " sees point " << p.id
                                        << " outside its footprint box";
    }
    EXPECT_GT(seen, 5) << "image " << b.images[i].id;
    EXPECT_LT(inside, static_cast<int>(b.points.size()) / 2)  // a footprint, not the block
        << "image " << b.images[i].id;
    total_seen += seen;
  }
  EXPECT_GT(total_seen, 240);  // overlap: points are seen by several images
}

TEST_F(DemoBlock, FootprintWithoutPointsStartsFromTheProjectionCentre) {
  Block b = block();
  b.points.clear();
  models::Box box, reference;
  std::string error;
  ASSERT_TRUE(ImageFootprint(b, 4, &box, &error)) << error;
  ASSERT_TRUE(ImageFootprint(block(), 4, &reference, &error)) << error;
  // The same box from another Newton start (the inverse converges to 1e-13 of
  // the coordinates; 1 mm is generous).
  EXPECT_LT((box.lo - reference.lo).norm(), 1e-3);
  EXPECT_LT((box.hi - reference.hi).norm(), 1e-3);
}

TEST_F(DemoBlock, BuildImageTableMeetsTheTolerance) {
  const Block& b = block();
  for (int i : {0, 8, 17}) {
    models::SegmentTable table;
    models::Box box;
    std::string error;
    ASSERT_TRUE(BuildImageTable(b, i, &table, &box, &error)) << error;
    EXPECT_GE(table.num_segments(), 1);
    EXPECT_TRUE(table.stats().met_tolerance) << "image " << b.images[i].id;
    EXPECT_LE(table.stats().max_error, b.ToleranceFor(b.images[i]));
    EXPECT_EQ(table.tolerance(), 1e-3);
    EXPECT_TRUE(table.box().lo.isApprox(box.lo) && table.box().hi.isApprox(box.hi));
  }
}

TEST_F(DemoBlock, UniversalProjectorAgreesWithRigorousWithinTheTableTolerance) {
  const Block& b = block();
  for (int i = 0; i < static_cast<int>(b.images.size()); ++i) {
    ImageProjector universal, rigorous;
    std::string error;
    ASSERT_TRUE(ImageProjector::Create(b, i, /*rigorous=*/false, &universal, &error)) << error;
    ASSERT_TRUE(ImageProjector::Create(b, i, /*rigorous=*/true, &rigorous, &error)) << error;
    EXPECT_FALSE(universal.rigorous());
    EXPECT_TRUE(rigorous.rigorous());
    EXPECT_GE(universal.table().num_segments(), 1);
    const double tolerance = b.ToleranceFor(b.images[i]);
    int compared = 0, differing = 0;
    for (const ObjectPoint& p : b.points) {
      if (!Sees(b, i, p)) continue;
      Eigen::Vector2d u, r, chain;
      ASSERT_TRUE(universal.Project(p.Xbar, &u)) << p.id;
      ASSERT_TRUE(rigorous.Project(p.Xbar, &r)) << p.id;
      ASSERT_TRUE(b.images[i].chain.Project(p.Xbar, &chain));
      EXPECT_EQ(r, chain);  // the rigorous projector is the chain itself
      // The table's admissible error (0.001 px) holds at the block's points.
      EXPECT_LE((u - r).norm(), tolerance) << "image " << b.images[i].id << " point " << p.id;
      if (u != r) ++differing;
      ++compared;
    }
    EXPECT_GT(compared, 5);
    // The table is really used: with curvature + refraction it is not
    // bit-identical to the chain.
    EXPECT_GT(differing, 0);
    EXPECT_EQ(universal.outside_count(), 0) << "the points it sees lie in its box";
    EXPECT_EQ(rigorous.outside_count(), 0);
  }
}

TEST_F(DemoBlock, OutsideCountCountsPointsOutsideTheVerifiedBox) {
  const Block& b = block();
  const int i = 7;
  ImageProjector projector;
  std::string error;
  ASSERT_TRUE(ImageProjector::Create(b, i, false, &projector, &error)) << error;
  models::Box box;
  ASSERT_TRUE(ImageFootprint(b, i, &box, &error)) << error;
  const Eigen::Vector3d c = box.centre(), size = box.size();
  const double scale = b.table_options.verify_scale;  // 1.25: box × scale is verified
  ASSERT_EQ(scale, 1.25);
  Eigen::Vector2d xp, rigorous;

  ASSERT_TRUE(projector.Project(c, &xp));
  EXPECT_EQ(projector.outside_count(), 0);

  // Past the footprint box but inside the verified box (half-size 0.625): the
  // table still serves it, within its tolerance.
  const Eigen::Vector3d near(c[0] + 0.6 * size[0], c[1], c[2]);
  ASSERT_TRUE(projector.Project(near, &xp));
  EXPECT_EQ(projector.outside_count(), 0);
  ASSERT_TRUE(b.images[i].chain.Project(near, &rigorous));
  EXPECT_LE((xp - rigorous).norm(), b.ToleranceFor(b.images[i]));

  // Outside the verified box in x, in y, and above the height range: rigorous.
  const Eigen::Vector3d outside[3] = {{c[0] + 0.7 * size[0], c[1], c[2]},
                                      {c[0], c[1] - 0.7 * size[1], c[2]},
                                      {c[0], c[1], b.height_max + 0.7 * size[2]}};
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(projector.Project(outside[k], &xp));
    EXPECT_EQ(projector.outside_count(), k + 1);
    ASSERT_TRUE(b.images[i].chain.Project(outside[k], &rigorous));
    EXPECT_EQ(xp, rigorous);  // exactly the chain
  }
  // The count accumulates over calls; block points inside the box add nothing.
  for (const ObjectPoint& p : b.points) {
    if (box.Contains(p.Xbar)) projector.Project(p.Xbar, &xp);
  }
  EXPECT_EQ(projector.outside_count(), 3);
}

TEST_F(DemoBlock, ProjectorRefusesAPointWhereTheChainIsUndefined) {
  // Curvature + refraction is undefined at Z = Z0 (the image's height).
  const Block& b = block();
  ImageProjector projector;
  std::string error;
  ASSERT_TRUE(ImageProjector::Create(b, 0, false, &projector, &error)) << error;
  const Eigen::Vector3d eye = b.images[0].chain.eye();
  Eigen::Vector2d xp;
  EXPECT_FALSE(projector.Project(Eigen::Vector3d(eye[0] + 100, eye[1], eye[2]), &xp));
  EXPECT_EQ(projector.outside_count(), 1);
}

TEST_F(DemoBlock, HeightRangeReachingTheProjectionCentreHasNoFootprint) {
  // Curvature + refraction is undefined at Z = Z0: a height range up to the
  // image's own height cannot be mapped.
  Block b = block();
  b.height_min = 0.0;
  b.height_max = b.images[0].chain.eye()[2];
  models::Box box;
  std::string error;
  EXPECT_FALSE(ImageFootprint(b, 0, &box, &error));
  EXPECT_NE(error.find("image 101"), std::string::npos) << error;
  models::SegmentTable table;
  error.clear();
  EXPECT_FALSE(BuildImageTable(b, 0, &table, &box, &error));
  EXPECT_NE(error.find("image 101"), std::string::npos) << error;
  ImageProjector projector;
  EXPECT_FALSE(ImageProjector::Create(b, 0, false, &projector, &error));
  // The rigorous projector needs no table.
  EXPECT_TRUE(ImageProjector::Create(b, 0, true, &projector, &error));
}

TEST_F(DemoBlock, HeightRangeAboveANadirCameraIsNotSeen) {
  // Image 101 looks down from Z0 = 1625 m; heights 1700..1800 m lie behind
  // it (ξ > 0). The format maps onto them only through the backward
  // continuation of its rays, which is not what the image sees.
  Block b = block();
  b.height_min = 1700.0;
  b.height_max = 1800.0;
  models::Box box;
  std::string error;
  EXPECT_FALSE(ImageFootprint(b, 0, &box, &error))
      << "footprint behind the camera: lo " << box.lo.transpose() << " hi " << box.hi.transpose();
}

}  // namespace
}  // namespace uniat::adjust
