// adjust/parameter_space.h: the adjustment's parameter blocks.
//
// On a small simulated frame block (one camera "cam", frame F + Brown G, U
// identity) the space must hold, per image, one position block (X0 Y0 Z0)
// and one rotation block (qw qx qy qz, quaternion), and per camera one frame
// interior block (c xp_H yp_H) shared by all its images and one Brown block
// without xp_H/yp_H: Brown's distortion centre is the frame's principal point
// (the same slots). Freedom follows the models' ParamInfo defaults and the
// camera's / image's ParamFreedom ("rotation" names the quaternion run).
// CopyToChains writes the blocks back into the chains, refreshing and
// reporting exactly the images whose values changed; disagreeing camera
// parameters make Build fail with a message naming the image and parameter.

#include "adjust/parameter_space.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "adjust/simulate.h"
#include "models/helmert_transform.h"

namespace uniat::adjust {
namespace {

// Chain columns of frame + Brown (ImageChain::ParamNames order, U empty).
constexpr int kX0 = 0, kQw = 3, kC = 7, kXpH = 8, kYpH = 9;  // frame
constexpr int kBrown = 10;  // brown: xp_H yp_H k1 k2 k3 p1 p2 from here
constexpr int kNumColumns = 17;

// Small enough to build in milliseconds; 2 strips x 3 images.
SimulatedBlock SmallSim() {
  FrameBlockOptions o;
  o.strips = 2;
  o.images_per_strip = 3;
  o.tie_points = 60;
  o.check_points = 2;
  o.seed = 3;
  return SimulateFrameBlock(o);
}

int FindBlock(const ParameterSpace& s, const std::string& name) {
  for (int b = 0; b < static_cast<int>(s.blocks().size()); ++b) {
    if (s.blocks()[b].name == name) return b;
  }
  return -1;
}

std::string Names(const ParameterSpace& s) {
  std::string out;
  for (const auto& b : s.blocks()) out += "'" + b.name + "' ";
  return out;
}

ParameterSpace BuildOrDie(const Block& block) {
  ParameterSpace space;
  std::string error;
  EXPECT_TRUE(ParameterSpace::Build(block, &space, &error)) << error;
  return space;
}

TEST(ParameterSpace, OnePositionAndOneQuaternionBlockPerImageAndSharedCameraBlocks) {
  const SimulatedBlock sim = SmallSim();
  const Block& block = sim.block;
  ASSERT_EQ(block.images.size(), 6u);
  ASSERT_EQ(block.images[0].chain.num_params(), kNumColumns);
  const ParameterSpace space = BuildOrDie(block);
  const int n = static_cast<int>(block.images.size());
  // 2 per image + frame interior + Brown for the one camera.
  ASSERT_EQ(static_cast<int>(space.blocks().size()), 2 * n + 2) << Names(space);

  const int interior = FindBlock(space, "camera cam frame");
  const int brown = FindBlock(space, "camera cam brown");
  ASSERT_GE(interior, 0) << Names(space);
  ASSERT_GE(brown, 0) << Names(space);
  const ParameterBlock& ib = space.blocks()[interior];
  EXPECT_EQ(ib.param_names, (std::vector<std::string>{"c", "xp_H", "yp_H"}));
  EXPECT_FALSE(ib.quaternion);
  EXPECT_EQ(ib.scope, models::ParamScope::kCamera);
  EXPECT_EQ(ib.owner, 0);
  const ParameterBlock& bb = space.blocks()[brown];
  // xp_H / yp_H are the frame's; the Brown block holds only the distortion terms.
  EXPECT_EQ(bb.param_names, (std::vector<std::string>{"k1", "k2", "k3", "p1", "p2"}));
  EXPECT_EQ(bb.scope, models::ParamScope::kCamera);
  const auto& g0 = block.images[0].chain.G()[0].params;
  EXPECT_EQ(bb.values, (std::vector<double>{g0[2], g0[3], g0[4], g0[5], g0[6]}));

  for (int j = 0; j < n; ++j) {
    const Image& image = block.images[j];
    const int pos = FindBlock(space, "image " + image.id + " frame");
    const int rot = FindBlock(space, "image " + image.id + " frame rotation");
    ASSERT_GE(pos, 0) << image.id << ": " << Names(space);
    ASSERT_GE(rot, 0) << image.id << ": " << Names(space);
    const ParameterBlock& pb = space.blocks()[pos];
    const ParameterBlock& rb = space.blocks()[rot];
    EXPECT_EQ(pb.param_names, (std::vector<std::string>{"X0", "Y0", "Z0"}));
    EXPECT_FALSE(pb.quaternion);
    EXPECT_EQ(pb.scope, models::ParamScope::kImage);
    EXPECT_EQ(pb.owner, j);
    EXPECT_EQ(rb.param_names, (std::vector<std::string>{"qw", "qx", "qy", "qz"}));
    EXPECT_TRUE(rb.quaternion);
    EXPECT_EQ(rb.owner, j);
    // Values are the chain's, exactly (copied, not recomputed).
    const auto& f = image.chain.F().params;
    EXPECT_EQ(pb.values, (std::vector<double>{f[0], f[1], f[2]}));
    EXPECT_EQ(rb.values, (std::vector<double>{f[3], f[4], f[5], f[6]}));
    EXPECT_EQ(space.blocks()[interior].values, (std::vector<double>{f[7], f[8], f[9]}));
    // The image reads its two blocks and the camera's two, in first-use order.
    EXPECT_EQ(space.image_blocks(j), (std::vector<int>{pos, rot, interior, brown}));
  }
}

TEST(ParameterSpace, ColumnMapTiesBrownCentreToTheFramePrincipalPoint) {
  const SimulatedBlock sim = SmallSim();
  const ParameterSpace space = BuildOrDie(sim.block);
  const int interior = FindBlock(space, "camera cam frame");
  const int brown = FindBlock(space, "camera cam brown");
  for (int j = 0; j < static_cast<int>(sim.block.images.size()); ++j) {
    const ColumnMap& map = space.columns(j);
    ASSERT_EQ(map.block.size(), static_cast<size_t>(kNumColumns));
    ASSERT_EQ(map.index.size(), static_cast<size_t>(kNumColumns));
    const int pos = FindBlock(space, "image " + sim.block.images[j].id + " frame");
    const int rot = FindBlock(space, "image " + sim.block.images[j].id + " frame rotation");
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(map.block[kX0 + a], pos);
      EXPECT_EQ(map.index[kX0 + a], a);
    }
    for (int a = 0; a < 4; ++a) {
      EXPECT_EQ(map.block[kQw + a], rot);
      EXPECT_EQ(map.index[kQw + a], a);
    }
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(map.block[kC + a], interior);
      EXPECT_EQ(map.index[kC + a], a);
    }
    // brown.xp_H, brown.yp_H -> the frame's xp_H, yp_H slots.
    EXPECT_EQ(map.block[kBrown + 0], interior) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 0], kXpH - kC);
    EXPECT_EQ(map.block[kBrown + 1], interior) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 1], kYpH - kC);
    for (int a = 0; a < 5; ++a) {
      EXPECT_EQ(map.block[kBrown + 2 + a], brown);
      EXPECT_EQ(map.index[kBrown + 2 + a], a);
    }
    int b = -1, i = -1;
    ASSERT_TRUE(space.FindFParam(sim.block, j, "c", &b, &i));
    EXPECT_EQ(b, interior);
    EXPECT_EQ(i, 0);
    ASSERT_TRUE(space.FindFParam(sim.block, j, "Z0", &b, &i));
    EXPECT_EQ(b, pos);
    EXPECT_EQ(i, 2);
    EXPECT_FALSE(space.FindFParam(sim.block, j, "k1", &b, &i));  // a G parameter
  }
}

TEST(ParameterSpace, FreedomFollowsParamInfoDefaults) {
  const SimulatedBlock sim = SmallSim();
  const ParameterSpace space = BuildOrDie(sim.block);
  for (const ParameterBlock& b : space.blocks()) {
    ASSERT_EQ(b.free.size(), b.values.size()) << b.name;
    if (b.scope == models::ParamScope::kImage) {
      // Frame: X0 Y0 Z0 and the quaternion are adjustable by default.
      EXPECT_TRUE(b.AllFree()) << b.name;
    } else {
      // Frame c xp_H yp_H and all Brown terms are fixed by default.
      EXPECT_FALSE(b.AnyFree()) << b.name;
    }
  }
  // 6 images x (3 position + 3 rotation: 4 quaternion entries minus the norm).
  EXPECT_EQ(space.num_free_params(), 6 * 6);
}

TEST(ParameterSpace, CameraAndImageFreedomOverrideTheDefaults) {
  SimulatedBlock sim = SmallSim();
  Block& block = sim.block;
  // Free c and the principal point (named by the frame; Brown's tied
  // centre follows) and k1; fix Z0 of image 0 and the rotation of image 1.
  block.cameras[0].freedom.free = {"c", "xp_H", "k1", "p2"};
  block.cameras[0].freedom.fixed = {"p2"};  // fixed wins over free
  block.images[0].freedom.fixed = {"Z0"};
  block.images[1].freedom.fixed = {"rotation"};
  block.images[2].freedom.fixed = {"qw"};  // not a name for the quaternion run
  const ParameterSpace space = BuildOrDie(block);
  const auto& bs = space.blocks();
  const ParameterBlock& ib = bs[FindBlock(space, "camera cam frame")];
  EXPECT_EQ(ib.free, (std::vector<bool>{true, true, false}));  // c, xp_H, yp_H
  const ParameterBlock& bb = bs[FindBlock(space, "camera cam brown")];
  EXPECT_EQ(bb.free, (std::vector<bool>{true, false, false, false, false}));  // k1 only
  const std::string id0 = block.images[0].id, id1 = block.images[1].id, id2 = block.images[2].id;
  EXPECT_EQ(bs[FindBlock(space, "image " + id0 + " frame")].free,
            (std::vector<bool>{true, true, false}));
  EXPECT_TRUE(bs[FindBlock(space, "image " + id0 + " frame rotation")].AllFree());
  EXPECT_TRUE(bs[FindBlock(space, "image " + id1 + " frame")].AllFree());
  const ParameterBlock& r1 = bs[FindBlock(space, "image " + id1 + " frame rotation")];
  EXPECT_FALSE(r1.AnyFree()) << "\"rotation\" fixes qw qx qy qz";
  EXPECT_TRUE(bs[FindBlock(space, "image " + id2 + " frame rotation")].AllFree())
      << "\"qw\" is not how the quaternion run is named";
  // 36 defaults − Z0 of image 0 − 3 rotation of image 1 + c + xp_H + k1.
  EXPECT_EQ(space.num_free_params(), 36 - 1 - 3 + 3);
}

TEST(ParameterSpace, CopyToChainsWritesBlocksAndReportsTheChangedImages) {
  SimulatedBlock sim = SmallSim();
  Block& block = sim.block;
  ParameterSpace space = BuildOrDie(block);
  const int n = static_cast<int>(block.images.size());
  // Nothing changed yet: no image is reported, no value moves.
  const Block before = block;
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(n, false));
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(block.images[j].chain.F().params, before.images[j].chain.F().params);
  }

  // One image's position: only that image changes, and its chain is
  // refreshed (the eye U would see is the new projection centre).
  const int pos = FindBlock(space, "image " + block.images[2].id + " frame");
  space.blocks()[pos].values = {500100.0, 5400200.0, 1700.0};
  std::vector<bool> expected(n, false);
  expected[2] = true;
  EXPECT_EQ(space.CopyToChains(&block), expected);
  const auto& f2 = block.images[2].chain.F().params;
  EXPECT_EQ(f2[0], 500100.0);
  EXPECT_EQ(f2[1], 5400200.0);
  EXPECT_EQ(f2[2], 1700.0);
  EXPECT_EQ(block.images[2].chain.eye(), Eigen::Vector3d(500100.0, 5400200.0, 1700.0));
  EXPECT_EQ(block.images[1].chain.F().params, before.images[1].chain.F().params);
  // A second copy without edits reports nothing.
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(n, false));

  // The camera's principal point: every image changes, in F and in Brown's
  // tied centre alike; and a Brown term reaches every image's G.
  const int interior = FindBlock(space, "camera cam frame");
  const int brown = FindBlock(space, "camera cam brown");
  space.blocks()[interior].values[1] = 20.5;  // xp_H
  space.blocks()[brown].values[0] = -4.0e-11;  // k1
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(n, true));
  for (int j = 0; j < n; ++j) {
    const auto& chain = block.images[j].chain;
    EXPECT_EQ(chain.F().params[kXpH], 20.5) << j;
    EXPECT_EQ(chain.G()[0].params[0], 20.5) << j << ": Brown's centre is the principal point";
    EXPECT_EQ(chain.G()[0].params[2], -4.0e-11) << j;
    EXPECT_EQ(chain.F().params[kC], before.images[j].chain.F().params[kC]) << j;
  }
}

TEST(ParameterSpace, ImagesOfACameraThatDisagreeOnACameraParameterFail) {
  {
    SimulatedBlock sim = SmallSim();
    sim.block.images[3].chain.mutable_F_params()[kC] += 1.0;
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("image " + sim.block.images[3].id), std::string::npos) << error;
    EXPECT_NE(error.find("parameter c "), std::string::npos) << error;
    EXPECT_NE(error.find("camera cam frame"), std::string::npos) << error;
  }
  {
    SimulatedBlock sim = SmallSim();
    sim.block.images[4].chain.mutable_G_params(0)[2] *= 2.0;  // k1
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("image " + sim.block.images[4].id), std::string::npos) << error;
    EXPECT_NE(error.find("parameter k1 "), std::string::npos) << error;
  }
  {
    // Brown's centre differing from the image's own principal point is
    // the same disagreement (they are one parameter).
    SimulatedBlock sim = SmallSim();
    sim.block.images[0].chain.mutable_G_params(0)[1] += 0.5;  // brown yp_H
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("parameter yp_H "), std::string::npos) << error;
  }
  {
    // Rounding-level differences (1e-15 relative) are the same value: the
    // comparison allows 1e-12 relative.
    SimulatedBlock sim = SmallSim();
    sim.block.images[5].chain.mutable_F_params()[kC] *= 1.0 + 1e-15;
    ParameterSpace space;
    std::string error;
    EXPECT_TRUE(ParameterSpace::Build(sim.block, &space, &error)) << error;
  }
}

// The agreement test must be relative to the parameter's own size: Brown's
// k2 (1.5e-19 px^-4) doubled moves a corner point of the 11000 x 7500 px
// format by ~2 px (k2 r^5, r ~ 6660 px), yet it is far below any absolute
// threshold of order 1e-12.
TEST(ParameterSpace, DisagreementOfTinyValuedParametersIsDetected) {
  SimulatedBlock sim = SmallSim();
  const double k2 = sim.block.images[4].chain.G()[0].params[3];
  ASSERT_GT(k2, 0.0);
  ASSERT_LT(k2, 1e-12);
  sim.block.images[4].chain.mutable_G_params(0)[3] = 2.0 * k2;
  ParameterSpace space;
  std::string error;
  EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error))
      << "image " << sim.block.images[4].id << " has k2 = " << 2.0 * k2 << ", the others " << k2;
  EXPECT_NE(error.find("parameter k2 "), std::string::npos) << error;
}

TEST(ParameterSpace, ObjectSystemParametersFormOneBlockScopeBlock) {
  SimulatedBlock sim = SmallSim();
  Block& block = sim.block;
  std::shared_ptr<const models::ObjectTransform> helmert = models::MakeHelmertTransform();
  const std::vector<double> u = {1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0};
  for (Image& image : block.images) {
    image.chain = models::ImageChain({{helmert, u}}, image.chain.F(), image.chain.G());
  }
  block.object_system_freedom = {ParamFreedom{{"m", "Kappa"}, {}}};
  const ParameterSpace space = BuildOrDie(block);
  const int obj = FindBlock(space, "object system helmert");
  ASSERT_GE(obj, 0) << Names(space);
  const ParameterBlock& ob = space.blocks()[obj];
  EXPECT_EQ(ob.scope, models::ParamScope::kBlock);
  EXPECT_EQ(ob.owner, -1);
  EXPECT_EQ(ob.values, u);
  EXPECT_EQ(ob.free, (std::vector<bool>{false, false, false, true, false, false, true}));
  EXPECT_EQ(static_cast<int>(space.blocks().size()), 2 * 6 + 3);
  for (int j = 0; j < 6; ++j) {
    for (int a = 0; a < 7; ++a) {
      EXPECT_EQ(space.columns(j).block[a], obj);  // U columns come first
      EXPECT_EQ(space.columns(j).index[a], a);
    }
    EXPECT_EQ(space.image_blocks(j).front(), obj);
  }
  EXPECT_EQ(space.num_free_params(), 36 + 2);
}

}  // namespace
}  // namespace uniat::adjust
