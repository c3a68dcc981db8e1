// adjust/plausibility.h: start values that make the block meaningless are
// refused with the observation's file:line, doubtful ones warned, and a state
// that went non-finite is named; on the simulated frame block, whose start
// values are plausible, nothing is said.

#include "adjust/plausibility.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "adjust/adjustment.h"
#include "sim/simulate.h"

namespace uniat::adjust {
namespace {

Block SmallBlock() {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 4;
  o.seed = 3;
  Block block = SimulateFrameBlock(o).block;
  block.observation_file = "obs.txt";
  for (size_t k = 0; k < block.observations.size(); ++k) block.observations[k].line = 2 + k;
  return block;
}

TEST(CheckStartValues, APlausibleBlockPassesWithoutWarnings) {
  const Block block = SmallBlock();
  std::vector<std::string> warnings;
  std::string error;
  EXPECT_TRUE(CheckStartValues(block, &warnings, &error)) << error;
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

TEST(CheckStartValues, PointsAboveTheCamerasAreRefusedWithFileAndLine) {
  Block block = SmallBlock();
  for (ObjectPoint& p : block.points) p.Xbar[2] += 3200.0;
  std::vector<std::string> warnings;
  std::string error;
  EXPECT_FALSE(CheckStartValues(block, &warnings, &error));
  EXPECT_EQ(error.rfind("obs.txt:", 0), 0u) << error;
  EXPECT_NE(error.find("lies behind it at the start values"), std::string::npos) << error;
}

TEST(CheckStartValues, OnePointBehindItsImagesIsAWarningNotARefusal) {
  Block block = SmallBlock();
  block.points[block.observations[0].point].Xbar[2] += 3200.0;
  std::vector<std::string> warnings;
  std::string error;
  EXPECT_TRUE(CheckStartValues(block, &warnings, &error)) << error;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("lies behind every image that observes it"), std::string::npos)
      << warnings[0];
}

TEST(CheckStartValues, AbsurdValuesAreRefused) {
  std::vector<std::string> warnings;
  std::string error;
  {
    Block block = SmallBlock();
    block.observations[3].xp[0] = 1e300;
    EXPECT_FALSE(CheckStartValues(block, &warnings, &error));
    EXPECT_EQ(error.rfind("obs.txt:5: ", 0), 0u) << error;
  }
  {
    Block block = SmallBlock();
    block.observations[3].xp[0] = 1e150;
    block.observations[3].sigma.setConstant(1e-300);
    EXPECT_FALSE(CheckStartValues(block, &warnings, &error));
    EXPECT_EQ(error.rfind("obs.txt:5: ", 0), 0u) << error;
  }
  {
    Block block = SmallBlock();
    block.points[0].Xbar[0] = 1e300;
    EXPECT_FALSE(CheckStartValues(block, &warnings, &error));
    EXPECT_NE(error.find("beyond 1e9"), std::string::npos) << error;
  }
  {
    Block block = SmallBlock();
    std::vector<double>& p = block.images[1].chain.mutable_F_params();
    p.back() = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(CheckStartValues(block, &warnings, &error));
    EXPECT_NE(error.find("is not finite"), std::string::npos) << error;
  }
}

TEST(FirstNonFinite, NamesTheParameterThePointOrNothing) {
  Block block = SmallBlock();
  EXPECT_EQ(FirstNonFinite(block), "");
  block.points[2].Xbar[1] = std::nan("");
  EXPECT_EQ(FirstNonFinite(block), "point " + block.points[2].id + ": its coordinates went non-finite");
  block.images[0].chain.mutable_F_params()[0] = std::nan("");
  EXPECT_EQ(FirstNonFinite(block).rfind("image " + block.images[0].id + ": parameter ", 0), 0u)
      << FirstNonFinite(block);
}

TEST(Adjust, RefusesPointsBehindTheCamerasBeforeSolving) {
  Block block = SmallBlock();
  for (ObjectPoint& p : block.points) p.Xbar[2] += 3200.0;
  AdjustOptions options;
  options.progress = false;
  AdjustResult result;
  std::string error;
  EXPECT_FALSE(Adjust(options, &block, &result, &error));
  EXPECT_NE(error.find("lies behind it at the start values"), std::string::npos) << error;
}

}  // namespace
}  // namespace uniat::adjust
