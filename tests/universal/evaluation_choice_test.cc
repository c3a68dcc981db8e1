// Table or direct evaluation (evaluation_choice.h): an exact one-segment form
// is always tabulated; a tolerance a table cannot meet within the auto limit
// goes direct; requested modes are obeyed; the choice's figures are filled.

#include "universal/evaluation_choice.h"

#include <memory>

#include <gtest/gtest.h>

#include "models/transforms/curvature_refraction_transform.h"
#include "models/taking/frame_model.h"
#include "models/transforms/map_projection_transform.h"
#include "models/pushbroom_chains.h"
#include "models/rotation.h"

namespace uniat::models {
namespace {

const Eigen::Vector4d kExtent(-5000.0, -3500.0, 5000.0, 3500.0);
const Eigen::Vector3d kEye(2000.0, 3000.0, 1500.0);

ImageChain Chain(std::vector<Stage<ObjectTransform>> U) {
  double q[4];
  QuaternionFromOmegaPhiKappa(0.02, -0.015, 0.5, q);
  ImageChain chain(std::move(U),
                   {std::make_shared<FrameModel>(),
                    {kEye[0], kEye[1], kEye[2], q[0], q[1], q[2], q[3], 10000.0, 1.5, -2.5}},
                   {});
  std::string error;
  EXPECT_TRUE(chain.Check(&error)) << error;
  return chain;
}

// 32× the earth's curvature and strong refraction: several segments at 1e-3 px.
ImageChain CurvRefChain() {
  return Chain({{std::shared_ptr<const ObjectTransform>(MakeCurvatureRefractionTransform()),
                 {kEye[0] + 800.0, kEye[1] - 600.0, 2e5, 1e-4}}});
}

Box Footprint(const ImageChain& chain) {
  Box box;
  EXPECT_TRUE(FootprintBox(chain, kExtent, 0.0, 300.0, Eigen::Vector3d(kEye[0], kEye[1], 0.0), &box));
  return box;
}

TEST(EvaluationChoice, ParsesAndNamesModes) {
  EvaluationMode mode = EvaluationMode::kTable;
  EXPECT_TRUE(ParseEvaluationMode("auto", &mode));
  EXPECT_EQ(mode, EvaluationMode::kAuto);
  EXPECT_TRUE(ParseEvaluationMode("direct", &mode));
  EXPECT_EQ(mode, EvaluationMode::kDirect);
  EXPECT_TRUE(ParseEvaluationMode("table", &mode));
  EXPECT_EQ(mode, EvaluationMode::kTable);
  EXPECT_FALSE(ParseEvaluationMode("Table", &mode));
  EXPECT_STREQ(EvaluationModeName(EvaluationMode::kDirect), "direct");
}

TEST(EvaluationChoice, ExactFormIsTabulatedWithOneSegment) {
  const ImageChain chain = Chain({});
  SegmentTable table;
  EvaluationChoice choice;
  std::string error;
  ASSERT_TRUE(ChooseEvaluation(chain, Footprint(chain), {}, 100, {}, &table, &choice, &error))
      << error;
  EXPECT_TRUE(choice.table);
  EXPECT_TRUE(choice.exact);
  EXPECT_FALSE(table.direct());
  EXPECT_EQ(table.num_segments(), 1);
  EXPECT_TRUE(IsExactTable(chain, table));
}

TEST(EvaluationChoice, RequestedModesAreObeyed) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  EvaluationChoiceOptions options;
  SegmentTable table;
  EvaluationChoice choice;
  std::string error;
  options.mode = EvaluationMode::kTable;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {}, 100, options, &table, &choice, &error)) << error;
  EXPECT_TRUE(choice.table);
  EXPECT_FALSE(choice.exact);
  EXPECT_GT(table.num_segments(), 1);
  EXPECT_EQ(choice.segments, table.num_segments());
  EXPECT_TRUE(choice.met_tolerance);
  EXPECT_LE(choice.max_error, options.table.tolerance);
  EXPECT_FALSE(IsExactTable(chain, table));

  options.mode = EvaluationMode::kDirect;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {}, 100, options, &table, &choice, &error)) << error;
  EXPECT_FALSE(choice.table);
  EXPECT_TRUE(table.direct());
  EXPECT_EQ(table.num_segments(), 0);
  Eigen::Vector2d xp;
  EXPECT_FALSE(table.ProjectIdeal(box.centre(), &xp)) << "a direct table holds no form";
  EXPECT_EQ(MeasureTableError(table, chain, box, 10, 1).count, 0);
}

TEST(EvaluationChoice, AutoGoesDirectWhereTheTableCannotMeetTheTolerance) {
  const ImageChain chain = CurvRefChain();
  EvaluationChoiceOptions options;
  options.table.tolerance = 1e-7;  // px: far below what 4 segments reach
  options.auto_max_segments = 4;
  SegmentTable table, candidate;
  EvaluationChoice choice;
  std::string error;
  ASSERT_TRUE(ChooseEvaluation(chain, Footprint(chain), {}, 100, options, &table, &choice, &error,
                               &candidate))
      << error;
  EXPECT_FALSE(choice.table);
  EXPECT_TRUE(table.direct());
  EXPECT_FALSE(choice.met_tolerance);
  EXPECT_NE(choice.reason.find("tolerance not met"), std::string::npos) << choice.reason;
  EXPECT_GT(candidate.num_segments(), 0) << "the candidate table is handed out";
  EXPECT_LE(candidate.num_segments(), 4);
}

// One observation: no table can pay for its build; the budget is one
// segment, which this chain's tolerance needs more than: direct, with only
// the chain timed.
TEST(EvaluationChoice, AutoBuildsOnlyWhatCouldPay) {
  const ImageChain chain = CurvRefChain();
  const Box box = Footprint(chain);
  EvaluationChoiceOptions options;
  SegmentTable table;
  EvaluationChoice choice;
  std::string error;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {box.centre()}, 1, options, &table, &choice, &error))
      << error;
  EXPECT_GT(choice.direct_ns, 0.0);
  EXPECT_EQ(choice.segments, 1) << "the budget of one observation";
  EXPECT_FALSE(choice.table) << choice.reason;
  EXPECT_TRUE(table.direct());
}

// A map projection (GeographicLib, ~0.5 µs) over an aerial image: one
// segment meets 1e-3 px, both are timed, and the table wins by far.
TEST(EvaluationChoice, AutoTabulatesAMapProjection) {
  double lat0, lon0;
  ASSERT_TRUE(UtmToGeodetic(33, true, 680000.0, 5320000.0, &lat0, &lon0));
  std::shared_ptr<const ObjectTransform> utm = MakeUtmTransform();
  double q[4];
  QuaternionFromOmegaPhiKappa(0.01, -0.02, 0.3, q);
  ImageChain chain({{utm, {33.0, 1.0, lat0, lon0, 0.0}}},
                   {std::make_shared<FrameModel>(),
                    {100.0, -50.0, 4800.0, q[0], q[1], q[2], q[3], 16666.7, 0.0, 0.0}},
                   {});
  std::string error;
  ASSERT_TRUE(chain.Check(&error)) << error;
  Box box;
  ASSERT_TRUE(FootprintBox(chain, Eigen::Vector4d(-5500, -3750, 5500, 3750), 200.0, 500.0,
                           Eigen::Vector3d(680000.0, 5320000.0, 300.0), &box));
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 100; ++i) {
    points.push_back(box.lo + (box.hi - box.lo).cwiseProduct(
                                  Eigen::Vector3d((i % 10 + 0.5) / 10, (i / 10 + 0.5) / 10, 0.5)));
  }
  SegmentTable table;
  EvaluationChoice choice;
  ASSERT_TRUE(ChooseEvaluation(chain, box, points, 100, {}, &table, &choice, &error)) << error;
  EXPECT_TRUE(choice.table) << choice.reason;
  EXPECT_FALSE(choice.exact);
  EXPECT_EQ(table.num_segments(), 1);
  EXPECT_GT(choice.table_ns, 0.0);
  // The choice is timed; under load only the order of the two costs is stable.
  EXPECT_GT(choice.direct_ns, choice.table_ns);
}

// A pushbroom behind a map projection: Newton on the scan time and
// GeographicLib per evaluation. Its table (with the scan time, so that the
// residual's parameter Jacobian needs no Newton either) pays over many
// observations, not over a few: both halves of the cost, the build and a
// refresh are timed.
TEST(EvaluationChoice, PushbroomTablePaysOverManyObservations) {
  const ImageChain chain = testing::PushbroomUtmChain();
  const Box box = testing::PushbroomFootprint(chain);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 400; ++i) {
    points.push_back(box.lo + (box.hi - box.lo).cwiseProduct(Eigen::Vector3d(
                                  (i % 20 + 0.5) / 20, (i / 20 + 0.5) / 20, (i % 7 + 0.5) / 7)));
  }
  EvaluationChoiceOptions options;
  options.u_fixed = true;
  SegmentTable table;
  EvaluationChoice choice;
  std::string error;
  ASSERT_TRUE(ChooseEvaluation(chain, box, points, 1000000, options, &table, &choice, &error))
      << error;
  EXPECT_TRUE(choice.table) << choice.reason;
  EXPECT_TRUE(choice.met_tolerance);
  EXPECT_GT(choice.direct_ns, 0.0);
  EXPECT_GT(choice.direct_jacobian_ns, 0.0);
  EXPECT_GT(choice.table_jacobian_ns, 0.0);
  EXPECT_GT(choice.refresh_seconds, 0.0);
  EXPECT_GT(choice.direct_ns + choice.direct_jacobian_ns,
            2.0 * (choice.table_ns + choice.table_jacobian_ns))
      << choice.reason;
  ASSERT_FALSE(table.direct());
  EXPECT_TRUE(table.segment(0).has_tau);

  ASSERT_TRUE(ChooseEvaluation(chain, box, points, 20, options, &table, &choice, &error)) << error;
  EXPECT_FALSE(choice.table) << choice.reason;
  EXPECT_TRUE(table.direct());
}

// A chain of the same kind as one timed before takes its costs (exactly,
// without timing again); the refresh is scaled by the segment counts; the
// build is measured and the decision follows those costs.
TEST(EvaluationChoice, TimedLikeAnEarlierChainOfTheSameKind) {
  const ImageChain chain = testing::PushbroomUtmChain();
  const Box box = testing::PushbroomFootprint(chain);
  EvaluationChoiceOptions options;
  options.u_fixed = true;
  SegmentTable table;
  EvaluationChoice first, second;
  std::string error;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {}, 1000000, options, &table, &first, &error)) << error;
  ASSERT_TRUE(first.table) << first.reason;
  EvaluationChoice like = first;
  like.direct_ns = 1234.0;       // as if the earlier chain had cost this
  like.direct_jacobian_ns = 5678.0;
  like.table_ns = 11.0;
  like.table_jacobian_ns = 22.0;
  like.segments = 2 * first.segments;
  like.refresh_seconds = 2e-3;
  options.timed_like = &like;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {}, 1000000, options, &table, &second, &error))
      << error;
  EXPECT_EQ(second.direct_ns, 1234.0);
  EXPECT_EQ(second.direct_jacobian_ns, 5678.0);
  EXPECT_EQ(second.table_ns, 11.0);
  EXPECT_EQ(second.table_jacobian_ns, 22.0);
  EXPECT_DOUBLE_EQ(second.refresh_seconds, 1e-3);
  EXPECT_GT(second.build_seconds, 0.0);
  EXPECT_TRUE(second.table);
  // A chain that was cheap: the same table does not pay.
  like.direct_ns = 5.0;
  like.direct_jacobian_ns = 10.0;
  ASSERT_TRUE(ChooseEvaluation(chain, box, {}, 1000000, options, &table, &second, &error))
      << error;
  EXPECT_FALSE(second.table) << second.reason;
}

TEST(EvaluationChoice, RequiredTableOverAnEmptyBoxFails) {
  const ImageChain chain = CurvRefChain();
  EvaluationChoiceOptions options;
  options.mode = EvaluationMode::kTable;
  SegmentTable table;
  EvaluationChoice choice;
  std::string error;
  EXPECT_FALSE(ChooseEvaluation(chain, Box::Empty(), {}, 10, options, &table, &choice, &error));
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
}

}  // namespace
}  // namespace uniat::models
