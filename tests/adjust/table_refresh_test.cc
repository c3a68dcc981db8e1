// The segment tables during the adjustment, against the chains themselves:
// every table answers F∘U of its image's chain (the chain at the current
// corrections) at the observed points, after the start and after the solver
// moves the parameters; a refresh is counted where only coefficients move, a
// build where the table is re-sampled.

#include "adjust/table_refresh.h"

#include <gtest/gtest.h>

#include "sim/simulate.h"

namespace uniat::adjust {
namespace {

FrameBlockOptions SmallBlock(uint32_t seed) {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 4;
  o.tie_points = 200;
  o.check_points = 0;
  o.seed = seed;
  return o;
}

struct TestBlock {
  SimulatedBlock sim;
  ParameterSpace space;
  explicit TestBlock(uint32_t seed) : sim(SimulateFrameBlock(SmallBlock(seed))) {
    std::string error;
    EXPECT_TRUE(ParameterSpace::Build(sim.block, &space, &error)) << error;
    for (ParameterBlock& pb : space.blocks()) pb.StartCorrections({});
  }
};

// Largest |table − chain| of x' = F(U(X̄)) over image j's observed points.
double LargestTableError(const Block& block, const TableRefresh& tables, int j) {
  double worst = 0.0;
  for (int p : tables.image(j).observed) {
    Eigen::Vector2d from_table, from_chain;
    EXPECT_TRUE(tables.table(j).ProjectIdeal(block.points[p].Xbar, &from_table));
    EXPECT_TRUE(block.images[j].chain.ProjectIdeal(block.points[p].Xbar, &from_chain));
    worst = std::max(worst, (from_table - from_chain).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(TableRefresh, InitialiseBuildsOneTablePerImageOverItsObservedPoints) {
  TestBlock s(1);
  TableRefresh tables(&s.sim.block, &s.space, /*universal=*/true);
  std::string error;
  ASSERT_TRUE(tables.Initialise(&error)) << error;
  const int n = static_cast<int>(s.sim.block.images.size());
  EXPECT_EQ(tables.builds(), n);
  EXPECT_EQ(tables.refreshes(), 0);
  std::vector<int> observed(n, 0);
  for (const Observation& o : s.sim.block.observations) ++observed[o.image];
  for (int j = 0; j < n; ++j) {
    const ImageTableState& state = tables.image(j);
    EXPECT_EQ(static_cast<int>(state.observed.size()), observed[j]);
    EXPECT_TRUE(state.chosen);
    for (int p : state.observed) EXPECT_TRUE(state.box.Contains(s.sim.block.points[p].Xbar));
    if (!tables.table(j).direct()) {
      EXPECT_LE(LargestTableError(s.sim.block, tables, j), tables.table(j).tolerance()) << j;
    }
  }
}

// A correction to one image's parameters reaches its chain and its table,
// and no other image's; the same point again does nothing.
TEST(TableRefresh, AMovedImageGetsItsTableUpdatedAndNoOtherDoes) {
  TestBlock s(2);
  s.sim.block.evaluation_mode = models::EvaluationMode::kTable;
  TableRefresh tables(&s.sim.block, &s.space, /*universal=*/true);
  std::string error;
  ASSERT_TRUE(tables.Initialise(&error)) << error;
  const int builds = tables.builds();
  const int b = s.space.image_blocks(0)[0];
  ParameterBlock& pb = s.space.blocks()[b];
  ASSERT_FALSE(pb.delta.empty());
  for (double& d : pb.delta) d += 0.5;  // scales 1: half a metre on the centre
  const int t = pb.tangent_index[pb.quaternion_offsets[0]];
  for (int k = 0; k < 3; ++k) pb.delta[t + k] = 1e-3;
  const std::vector<double> before = s.sim.block.images[0].chain.F().params;
  tables.PrepareForEvaluation(false, /*new_evaluation_point=*/true);
  EXPECT_NE(s.sim.block.images[0].chain.F().params, before);
  EXPECT_EQ(tables.builds() + tables.refreshes(), builds + 1);
  EXPECT_LE(LargestTableError(s.sim.block, tables, 0), tables.table(0).tolerance());
  const int after = tables.builds() + tables.refreshes();
  tables.PrepareForEvaluation(false, /*new_evaluation_point=*/false);
  tables.PrepareForEvaluation(false, /*new_evaluation_point=*/true);
  EXPECT_EQ(tables.builds() + tables.refreshes(), after);
}

// A point that leaves a (non-exact) table's box gets the table rebuilt over
// the new box; an exact table is refreshed whatever the points do.
TEST(TableRefresh, APointLeavingTheBoxRebuildsANonExactTable) {
  TestBlock s(3);
  s.sim.block.evaluation_mode = models::EvaluationMode::kTable;
  TableRefresh tables(&s.sim.block, &s.space, /*universal=*/true);
  std::string error;
  ASSERT_TRUE(tables.Initialise(&error)) << error;
  const int p = tables.image(1).observed.front();
  s.sim.block.points[p].Xbar += 10.0 * tables.image(1).box.size();
  const int builds = tables.builds();
  tables.PrepareForEvaluation(false, true);
  if (tables.image(1).exact || tables.table(1).direct()) {
    EXPECT_EQ(tables.builds(), builds);
  } else {
    EXPECT_GT(tables.builds(), builds);
    EXPECT_TRUE(tables.image(1).box.Contains(s.sim.block.points[p].Xbar));
  }
}

TEST(TableRefresh, TheRigorousResidualBuildsNoTable) {
  TestBlock s(4);
  TableRefresh tables(&s.sim.block, &s.space, /*universal=*/false);
  std::string error;
  ASSERT_TRUE(tables.Initialise(&error)) << error;
  EXPECT_EQ(tables.builds(), 0);
  s.space.blocks()[s.space.image_blocks(0)[0]].delta[0] += 1.0;
  const std::vector<double> before = s.sim.block.images[0].chain.F().params;
  tables.PrepareForEvaluation(false, true);
  EXPECT_NE(s.sim.block.images[0].chain.F().params, before);
  EXPECT_EQ(tables.builds() + tables.refreshes(), 0);
}

TEST(TableRefresh, AnImageWithoutObservationsOrFormatHasNoTable) {
  TestBlock s(5);
  Block& block = s.sim.block;
  for (Camera& c : block.cameras) c.has_extent = false;
  block.observations.erase(
      std::remove_if(block.observations.begin(), block.observations.end(),
                     [](const Observation& o) { return o.image == 2; }),
      block.observations.end());
  TableRefresh tables(&block, &s.space, /*universal=*/true);
  std::string error;
  EXPECT_FALSE(tables.Initialise(&error));
  EXPECT_NE(error.find("image " + block.images[2].id + ": no observed point"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace uniat::adjust
