// adjust/parameter_space.h: the adjustment's parameter blocks.
//
// On a small simulated frame block (one camera "cam", frame F + Brown G, U
// identity) the space must hold one block per scope owner over all chain
// stages: per image one block "image <id>" (X0 Y0 Z0 qw qx qy qz, the
// quaternion run at offset 3) and per camera one block "camera <id>" (c xp_H
// yp_H k1 k2 k3 p1 p2) shared by all its images: Brown's distortion centre is
// the frame's principal point (the same slots of that block). Object-system
// (U) parameters form one block "object system". Freedom follows the
// models' ParamInfo defaults and the camera's / image's ParamFreedom
// ("rotation" names the quaternion run, which is free or fixed as a whole
// and counts 3 degrees of freedom). CopyToChains writes the blocks back into
// the chains, refreshing and reporting exactly the images whose values
// changed; disagreeing shared parameters make Build fail with a message
// naming the image, the parameter and the shared block.

#include "adjust/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/simulate.h"
#include "models/transforms/helmert_transform.h"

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

const std::vector<std::string> kImageNames = {"X0", "Y0", "Z0", "qw", "qx", "qy", "qz"};
const std::vector<std::string> kCameraNames = {"c", "xp_H", "yp_H", "k1", "k2", "k3", "p1", "p2"};

TEST(ParameterSpace, OneBlockPerImageAndOneSharedCameraBlock) {
  const SimulatedBlock sim = SmallSim();
  const Block& block = sim.block;
  ASSERT_EQ(block.images.size(), 6u);
  ASSERT_EQ(block.cameras.size(), 1u);
  ASSERT_EQ(block.images[0].chain.num_params(), kNumColumns);
  const ParameterSpace space = BuildOrDie(block);
  const int n = static_cast<int>(block.images.size());
  // One per image + one for the one camera.
  ASSERT_EQ(static_cast<int>(space.blocks().size()), n + 1) << Names(space);

  const int camera = FindBlock(space, "camera cam");
  ASSERT_GE(camera, 0) << Names(space);
  const ParameterBlock& cb = space.blocks()[camera];
  // Frame interior, then Brown's own terms: Brown's xp_H / yp_H are the
  // frame's and get no slots of their own.
  EXPECT_EQ(cb.param_names, kCameraNames);
  EXPECT_EQ(cb.free.size(), cb.param_names.size());
  EXPECT_TRUE(cb.quaternion_offsets.empty());
  for (int i = 0; i < static_cast<int>(cb.param_names.size()); ++i) {
    EXPECT_EQ(cb.QuaternionAt(i), -1) << cb.param_names[i];
  }
  EXPECT_EQ(cb.scope, models::ParamScope::kCamera);
  EXPECT_EQ(cb.param_scopes, std::vector<models::ParamScope>(8, models::ParamScope::kCamera));
  EXPECT_EQ(cb.owner, 0);
  // Values are the chain's, exactly (copied, not recomputed).
  const auto& f0 = block.images[0].chain.F().params;
  const auto& g0 = block.images[0].chain.G()[0].params;
  // The simulation's Brown centre is the principal point (else Build fails).
  ASSERT_EQ(g0[0], f0[kXpH]);
  ASSERT_EQ(g0[1], f0[kYpH]);
  EXPECT_EQ(cb.values, (std::vector<double>{f0[7], f0[8], f0[9], g0[2], g0[3], g0[4], g0[5],
                                            g0[6]}));

  for (int j = 0; j < n; ++j) {
    const Image& image = block.images[j];
    const int ib_id = FindBlock(space, "image " + image.id);
    ASSERT_GE(ib_id, 0) << image.id << ": " << Names(space);
    ASSERT_NE(ib_id, camera);
    const ParameterBlock& ib = space.blocks()[ib_id];
    EXPECT_EQ(ib.param_names, kImageNames);
    EXPECT_EQ(ib.free.size(), ib.param_names.size());
    EXPECT_EQ(ib.quaternion_offsets, (std::vector<int>{3}));
    for (int i = 0; i < 7; ++i) {
      EXPECT_EQ(ib.QuaternionAt(i), i >= 3 ? 0 : -1) << image.id << " " << ib.param_names[i];
    }
    EXPECT_EQ(ib.scope, models::ParamScope::kImage);
    EXPECT_EQ(ib.param_scopes, std::vector<models::ParamScope>(7, models::ParamScope::kImage));
    EXPECT_EQ(ib.owner, j);
    const auto& f = image.chain.F().params;
    const auto& g = image.chain.G()[0].params;
    EXPECT_EQ(ib.values, (std::vector<double>{f[0], f[1], f[2], f[3], f[4], f[5], f[6]}));
    EXPECT_EQ(cb.values,
              (std::vector<double>{f[7], f[8], f[9], g[2], g[3], g[4], g[5], g[6]}));
    // The image reads its own block and the camera's, in first-use order.
    EXPECT_EQ(space.image_blocks(j), (std::vector<int>{ib_id, camera}));
  }
  // Every block belongs to exactly one owner: n distinct image blocks.
  std::vector<int> owners;
  for (const ParameterBlock& b : space.blocks()) {
    if (b.scope == models::ParamScope::kImage) owners.push_back(b.owner);
  }
  std::sort(owners.begin(), owners.end());
  EXPECT_EQ(owners, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(ParameterSpace, ColumnMapTiesBrownCentreToTheFramePrincipalPoint) {
  const SimulatedBlock sim = SmallSim();
  const ParameterSpace space = BuildOrDie(sim.block);
  const int camera = FindBlock(space, "camera cam");
  ASSERT_GE(camera, 0) << Names(space);
  for (int j = 0; j < static_cast<int>(sim.block.images.size()); ++j) {
    const ColumnMap& map = space.columns(j);
    ASSERT_EQ(map.block.size(), static_cast<size_t>(kNumColumns));
    ASSERT_EQ(map.index.size(), static_cast<size_t>(kNumColumns));
    const int image = FindBlock(space, "image " + sim.block.images[j].id);
    ASSERT_GE(image, 0) << Names(space);
    // X0 Y0 Z0 qw qx qy qz -> image block 0..6.
    for (int a = 0; a < 7; ++a) {
      EXPECT_EQ(map.block[kX0 + a], image) << "image " << j << " column " << kX0 + a;
      EXPECT_EQ(map.index[kX0 + a], a) << "image " << j << " column " << kX0 + a;
    }
    EXPECT_EQ(space.blocks()[image].QuaternionAt(map.index[kQw]), 0);
    // c xp_H yp_H -> camera block 0..2.
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(map.block[kC + a], camera) << "image " << j;
      EXPECT_EQ(map.index[kC + a], a) << "image " << j;
    }
    // brown.xp_H, brown.yp_H -> the frame's xp_H, yp_H slots.
    EXPECT_EQ(map.block[kBrown + 0], camera) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 0], map.index[kXpH]) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 0], 1);
    EXPECT_EQ(map.block[kBrown + 1], camera) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 1], map.index[kYpH]) << "image " << j;
    EXPECT_EQ(map.index[kBrown + 1], 2);
    // k1 k2 k3 p1 p2 -> camera block 3..7.
    for (int a = 0; a < 5; ++a) {
      EXPECT_EQ(map.block[kBrown + 2 + a], camera) << "image " << j;
      EXPECT_EQ(map.index[kBrown + 2 + a], 3 + a) << "image " << j;
    }
    // Each column's slot carries that column's name.
    const std::vector<std::string> names = sim.block.images[j].chain.ParamNames();
    ASSERT_EQ(names.size(), static_cast<size_t>(kNumColumns));
    for (int c = 0; c < kNumColumns; ++c) {
      const std::string& slot = space.blocks()[map.block[c]].param_names[map.index[c]];
      const std::string suffix = "." + slot;
      ASSERT_GE(names[c].size(), suffix.size());
      EXPECT_EQ(names[c].substr(names[c].size() - suffix.size()), suffix)
          << "column " << c << " " << names[c] << " -> slot " << slot;
    }
    int b = -1, i = -1;
    ASSERT_TRUE(space.FindFParam(sim.block, j, "c", &b, &i));
    EXPECT_EQ(b, camera);
    EXPECT_EQ(i, 0);
    ASSERT_TRUE(space.FindFParam(sim.block, j, "yp_H", &b, &i));
    EXPECT_EQ(b, camera);
    EXPECT_EQ(i, 2);
    ASSERT_TRUE(space.FindFParam(sim.block, j, "Z0", &b, &i));
    EXPECT_EQ(b, image);
    EXPECT_EQ(i, 2);
    ASSERT_TRUE(space.FindFParam(sim.block, j, "qz", &b, &i));
    EXPECT_EQ(b, image);
    EXPECT_EQ(i, 6);
    EXPECT_FALSE(space.FindFParam(sim.block, j, "k1", &b, &i));  // a G parameter
  }
}

TEST(ParameterSpace, FreedomFollowsParamInfoDefaults) {
  const SimulatedBlock sim = SmallSim();
  const ParameterSpace space = BuildOrDie(sim.block);
  ASSERT_EQ(space.blocks().size(), 7u) << Names(space);
  for (const ParameterBlock& b : space.blocks()) {
    ASSERT_EQ(b.free.size(), b.values.size()) << b.name;
    if (b.scope == models::ParamScope::kImage) {
      // Frame: X0 Y0 Z0 and the quaternion are adjustable by default.
      EXPECT_TRUE(b.AllFree()) << b.name;
      // 3 position + 3 rotation (4 quaternion entries minus the norm).
      EXPECT_EQ(b.TangentSize(), 6) << b.name;
    } else {
      // Frame c xp_H yp_H and all Brown terms are fixed by default.
      EXPECT_EQ(b.scope, models::ParamScope::kCamera) << b.name;
      EXPECT_FALSE(b.AnyFree()) << b.name;
      EXPECT_EQ(b.TangentSize(), 0) << b.name;
    }
  }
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
  block.images[3].freedom.fixed = {"X0", "rotation"};
  block.images[3].freedom.free = {"rotation"};  // fixed wins over free
  const ParameterSpace space = BuildOrDie(block);
  const auto& bs = space.blocks();
  const int camera = FindBlock(space, "camera cam");
  ASSERT_GE(camera, 0) << Names(space);
  const ParameterBlock& cb = bs[camera];
  // c xp_H yp_H k1 k2 k3 p1 p2
  EXPECT_EQ(cb.free, (std::vector<bool>{true, true, false, true, false, false, false, false}));
  EXPECT_EQ(cb.TangentSize(), 3);
  std::vector<int> ids;
  for (int j = 0; j < 4; ++j) {
    ids.push_back(FindBlock(space, "image " + block.images[j].id));
    ASSERT_GE(ids.back(), 0) << Names(space);
  }
  const ParameterBlock& b0 = bs[ids[0]];
  EXPECT_EQ(b0.free, (std::vector<bool>{true, true, false, true, true, true, true}));
  EXPECT_EQ(b0.TangentSize(), 5);
  const ParameterBlock& b1 = bs[ids[1]];
  EXPECT_EQ(b1.free, (std::vector<bool>{true, true, true, false, false, false, false}))
      << "\"rotation\" fixes qw qx qy qz";
  EXPECT_EQ(b1.TangentSize(), 3);
  const ParameterBlock& b2 = bs[ids[2]];
  EXPECT_TRUE(b2.AllFree()) << "\"qw\" is not how the quaternion run is named";
  EXPECT_EQ(b2.TangentSize(), 6);
  const ParameterBlock& b3 = bs[ids[3]];
  EXPECT_EQ(b3.free, (std::vector<bool>{false, true, true, false, false, false, false}));
  EXPECT_EQ(b3.TangentSize(), 2);
  // 36 defaults − Z0 of image 0 − 3 rotation of image 1 − X0 and 3 rotation
  // of image 3 + c + xp_H + k1.
  EXPECT_EQ(space.num_free_params(), 36 - 1 - 3 - 4 + 3);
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
    EXPECT_EQ(block.images[j].chain.G()[0].params, before.images[j].chain.G()[0].params);
  }

  // One image's position and rotation: only that image changes, and its
  // chain is refreshed (the eye U would see is the new projection centre).
  const int image2 = FindBlock(space, "image " + block.images[2].id);
  ASSERT_GE(image2, 0) << Names(space);
  const double h = std::sqrt(0.5);
  space.blocks()[image2].values = {500100.0, 5400200.0, 1700.0, h, 0.0, 0.0, h};
  std::vector<bool> expected(n, false);
  expected[2] = true;
  EXPECT_EQ(space.CopyToChains(&block), expected);
  const auto& f2 = block.images[2].chain.F().params;
  EXPECT_EQ(std::vector<double>(f2.begin(), f2.begin() + 7),
            (std::vector<double>{500100.0, 5400200.0, 1700.0, h, 0.0, 0.0, h}));
  EXPECT_EQ(std::vector<double>(f2.begin() + 7, f2.end()),
            std::vector<double>(before.images[2].chain.F().params.begin() + 7,
                                before.images[2].chain.F().params.end()));
  EXPECT_EQ(block.images[2].chain.eye(), Eigen::Vector3d(500100.0, 5400200.0, 1700.0));
  EXPECT_EQ(block.images[1].chain.F().params, before.images[1].chain.F().params);
  // A second copy without edits reports nothing.
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(n, false));

  // The camera's principal point: every image changes, in F and in Brown's
  // tied centre alike; and a Brown term reaches every image's G.
  const int camera = FindBlock(space, "camera cam");
  ASSERT_GE(camera, 0) << Names(space);
  space.blocks()[camera].values[1] = 20.5;     // xp_H
  space.blocks()[camera].values[2] = -7.25;    // yp_H
  space.blocks()[camera].values[3] = -4.0e-11;  // k1
  space.blocks()[camera].values[7] = 3.0e-8;   // p2
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(n, true));
  for (int j = 0; j < n; ++j) {
    const auto& chain = block.images[j].chain;
    EXPECT_EQ(chain.F().params[kXpH], 20.5) << j;
    EXPECT_EQ(chain.F().params[kYpH], -7.25) << j;
    EXPECT_EQ(chain.G()[0].params[0], 20.5) << j << ": Brown's centre is the principal point";
    EXPECT_EQ(chain.G()[0].params[1], -7.25) << j << ": Brown's centre is the principal point";
    EXPECT_EQ(chain.G()[0].params[2], -4.0e-11) << j;
    EXPECT_EQ(chain.G()[0].params[6], 3.0e-8) << j;
    EXPECT_EQ(chain.G()[0].params[3], before.images[j].chain.G()[0].params[3]) << j;
    EXPECT_EQ(chain.F().params[kC], before.images[j].chain.F().params[kC]) << j;
    if (j != 2) {
      EXPECT_EQ(std::vector<double>(chain.F().params.begin(), chain.F().params.begin() + 7),
                std::vector<double>(before.images[j].chain.F().params.begin(),
                                    before.images[j].chain.F().params.begin() + 7))
          << j;
    }
  }
  // The space still matches the chains: a rebuild gives the same values.
  const ParameterSpace again = BuildOrDie(block);
  ASSERT_EQ(again.blocks().size(), space.blocks().size());
  for (size_t b = 0; b < space.blocks().size(); ++b) {
    EXPECT_EQ(again.blocks()[b].values, space.blocks()[b].values) << space.blocks()[b].name;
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
    EXPECT_NE(error.find("'camera cam'"), std::string::npos) << error;
  }
  {
    SimulatedBlock sim = SmallSim();
    sim.block.images[4].chain.mutable_G_params(0)[2] *= 2.0;  // k1
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("image " + sim.block.images[4].id), std::string::npos) << error;
    EXPECT_NE(error.find("parameter k1 "), std::string::npos) << error;
    EXPECT_NE(error.find("'camera cam'"), std::string::npos) << error;
  }
  {
    // Brown's centre differing from the image's own principal point is
    // the same disagreement (they are one parameter).
    SimulatedBlock sim = SmallSim();
    sim.block.images[0].chain.mutable_G_params(0)[1] += 0.5;  // brown yp_H
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("image " + sim.block.images[0].id), std::string::npos) << error;
    EXPECT_NE(error.find("parameter yp_H "), std::string::npos) << error;
    EXPECT_NE(error.find("'camera cam'"), std::string::npos) << error;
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
  {
    // ... but 1e-9 relative is a different value.
    SimulatedBlock sim = SmallSim();
    sim.block.images[5].chain.mutable_F_params()[kC] *= 1.0 + 1e-9;
    ParameterSpace space;
    std::string error;
    EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
    EXPECT_NE(error.find("parameter c "), std::string::npos) << error;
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
  EXPECT_NE(error.find("'camera cam'"), std::string::npos) << error;
}

// U identity replaced by a Helmert transform on every image.
void UseHelmert(Block* block, const std::vector<double>& u) {
  std::shared_ptr<const models::ObjectTransform> helmert = models::MakeHelmertTransform();
  for (Image& image : block->images) {
    image.chain = models::ImageChain({{helmert, u}}, image.chain.F(), image.chain.G());
  }
}

TEST(ParameterSpace, ObjectSystemParametersFormOneBlockScopeBlock) {
  SimulatedBlock sim = SmallSim();
  Block& block = sim.block;
  const std::vector<double> u = {1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0};
  UseHelmert(&block, u);
  block.object_system_freedom = {ParamFreedom{{"m", "Kappa"}, {}}};
  ParameterSpace space = BuildOrDie(block);
  // n images + 1 camera + 1 object system.
  ASSERT_EQ(static_cast<int>(space.blocks().size()), 6 + 1 + 1) << Names(space);
  const int obj = FindBlock(space, "object system");
  const int camera = FindBlock(space, "camera cam");
  ASSERT_GE(obj, 0) << Names(space);
  ASSERT_GE(camera, 0) << Names(space);
  const ParameterBlock& ob = space.blocks()[obj];
  EXPECT_EQ(ob.scope, models::ParamScope::kBlock);
  EXPECT_EQ(ob.owner, -1);
  EXPECT_EQ(ob.param_scopes, std::vector<models::ParamScope>(7, models::ParamScope::kBlock));
  EXPECT_EQ(ob.param_names,
            (std::vector<std::string>{"xT", "yT", "zT", "m", "Omega", "Phi", "Kappa"}));
  EXPECT_EQ(ob.values, u);
  EXPECT_TRUE(ob.quaternion_offsets.empty());
  EXPECT_EQ(ob.free, (std::vector<bool>{false, false, false, true, false, false, true}));
  EXPECT_EQ(ob.TangentSize(), 2);
  EXPECT_EQ(space.blocks()[camera].param_names, kCameraNames);
  for (int j = 0; j < 6; ++j) {
    const int image = FindBlock(space, "image " + block.images[j].id);
    ASSERT_GE(image, 0) << Names(space);
    EXPECT_EQ(space.blocks()[image].param_names, kImageNames);
    EXPECT_EQ(space.blocks()[image].quaternion_offsets, (std::vector<int>{3}));
    ASSERT_EQ(space.columns(j).block.size(), static_cast<size_t>(7 + kNumColumns));
    for (int a = 0; a < 7; ++a) {
      EXPECT_EQ(space.columns(j).block[a], obj);  // U columns come first
      EXPECT_EQ(space.columns(j).index[a], a);
    }
    for (int a = 0; a < 7; ++a) {
      EXPECT_EQ(space.columns(j).block[7 + kX0 + a], image);
      EXPECT_EQ(space.columns(j).index[7 + kX0 + a], a);
    }
    EXPECT_EQ(space.columns(j).block[7 + kBrown + 1], camera);
    EXPECT_EQ(space.columns(j).index[7 + kBrown + 1], 2);  // Brown yp_H -> frame yp_H
    EXPECT_EQ(space.columns(j).block[7 + kBrown + 2], camera);
    EXPECT_EQ(space.columns(j).index[7 + kBrown + 2], 3);  // k1
    EXPECT_EQ(space.image_blocks(j), (std::vector<int>{obj, image, camera}));
  }
  EXPECT_EQ(space.num_free_params(), 36 + 2);

  // The object system is shared by every image.
  space.blocks()[obj].values[0] = 4.5;
  EXPECT_EQ(space.CopyToChains(&block), std::vector<bool>(6, true));
  for (const Image& image : block.images) {
    EXPECT_EQ(image.chain.U()[0].params[0], 4.5) << image.id;
    EXPECT_EQ(std::vector<double>(image.chain.U()[0].params.begin() + 1,
                                  image.chain.U()[0].params.end()),
              std::vector<double>(u.begin() + 1, u.end()))
        << image.id;
  }
}

TEST(ParameterSpace, ImagesThatDisagreeOnTheObjectSystemFail) {
  SimulatedBlock sim = SmallSim();
  UseHelmert(&sim.block, {1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0});
  sim.block.images[2].chain.mutable_U_params(0)[3] = 1.0 + 1e-6;  // m
  ParameterSpace space;
  std::string error;
  EXPECT_FALSE(ParameterSpace::Build(sim.block, &space, &error));
  EXPECT_NE(error.find("image " + sim.block.images[2].id), std::string::npos) << error;
  EXPECT_NE(error.find("parameter m "), std::string::npos) << error;
  EXPECT_NE(error.find("'object system'"), std::string::npos) << error;
}


// --- corrections: the solver's unknowns (ParameterBlock::StartCorrections)

// An image block with Z0 fixed: δ holds X0 Y0 (scaled) and three rotation
// corrections; the fixed entry stays at its start value.
ParameterBlock CorrectedImageBlock() {
  SimulatedBlock sim = SmallSim();
  sim.block.images[0].freedom.fixed = {"Z0"};
  ParameterSpace space = BuildOrDie(sim.block);
  ParameterBlock pb = space.blocks()[space.image_blocks(0)[0]];
  pb.StartCorrections({2.0, 0.5, 7.0, 1.0, 1.0, 1.0, 1.0});
  return pb;
}

TEST(ParameterBlockCorrections, StartAtZeroAndReproduceTheStartValues) {
  ParameterBlock pb = CorrectedImageBlock();
  const std::vector<double> start = pb.values;
  ASSERT_EQ(pb.delta.size(), 5u);  // X0 Y0 and the rotation vector
  EXPECT_EQ(pb.tangent_index, (std::vector<int>{0, 1, -1, 2, 2, 2, 2}));
  for (double d : pb.delta) EXPECT_EQ(d, 0.0);
  pb.ApplyCorrections();
  for (size_t i = 0; i < start.size(); ++i) EXPECT_NEAR(pb.values[i], start[i], 1e-15) << i;
}

TEST(ParameterBlockCorrections, ScalarsMoveScaledFixedEntriesStayQuaternionsStayUnit) {
  ParameterBlock pb = CorrectedImageBlock();
  const std::vector<double> start = pb.values;
  pb.delta = {1.5, -2.0, 0.01, -0.02, 0.3};
  pb.ApplyCorrections();
  EXPECT_DOUBLE_EQ(pb.values[0], start[0] + 2.0 * 1.5);  // p = p0 + s·δ
  EXPECT_DOUBLE_EQ(pb.values[1], start[1] + 0.5 * -2.0);
  EXPECT_EQ(pb.values[2], start[2]);  // Z0 fixed
  const Eigen::Vector4d q(pb.values[3], pb.values[4], pb.values[5], pb.values[6]);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  // q = exp(δ)·q0: the relative rotation q·q0⁻¹ has angle |δ|.
  const Eigen::Quaterniond qq(q[0], q[1], q[2], q[3]), q0(start[3], start[4], start[5], start[6]);
  EXPECT_NEAR(Eigen::AngleAxisd(qq * q0.conjugate()).angle(), Eigen::Vector3d(0.01, -0.02, 0.3).norm(),
              1e-14);
}

TEST(ParameterBlockCorrections, CorrectionJacobianMatchesCentralDifferences) {
  ParameterBlock pb = CorrectedImageBlock();
  pb.delta = {0.2, -0.1, 0.05, 0.4, -0.2};
  pb.ApplyCorrections();
  const Eigen::MatrixXd P = pb.CorrectionJacobian();
  ASSERT_EQ(P.rows(), 7);
  ASSERT_EQ(P.cols(), 5);
  const double h = 1e-6;
  for (int k = 0; k < 5; ++k) {
    ParameterBlock plus = pb, minus = pb;
    plus.delta[k] += h;
    minus.delta[k] -= h;
    plus.ApplyCorrections();
    minus.ApplyCorrections();
    for (int i = 0; i < 7; ++i) {
      // Central differences: truncation ~h² (1e-12), rounding of the values
      // themselves (UTM-sized X0: ~4 ulp·|value|/h ≈ 1e-4).
      const double rounding = 4e-16 * std::abs(pb.values[i]) / h;
      EXPECT_NEAR(P(i, k), (plus.values[i] - minus.values[i]) / (2 * h),
                  1e-8 * (1.0 + std::abs(P(i, k))) + rounding)
          << "entry " << i << ", correction " << k;
    }
  }
  EXPECT_EQ(P.row(2).norm(), 0.0);  // the fixed Z0
}

TEST(ParameterBlockCorrections, AFixedRotationHasNoCorrections) {
  SimulatedBlock sim = SmallSim();
  sim.block.images[0].freedom.fixed = {"rotation"};
  ParameterSpace space = BuildOrDie(sim.block);
  ParameterBlock pb = space.blocks()[space.image_blocks(0)[0]];
  pb.StartCorrections({});
  EXPECT_EQ(pb.delta.size(), 3u);
  EXPECT_EQ(pb.tangent_index, (std::vector<int>{0, 1, 2, -1, -1, -1, -1}));
  const std::vector<double> start = pb.values;
  pb.delta = {1, 2, 3};
  pb.ApplyCorrections();
  for (int i = 3; i < 7; ++i) EXPECT_EQ(pb.values[i], start[i]);
  EXPECT_EQ(pb.values[0], start[0] + 1.0);  // scale 1 where none is given
}

}  // namespace
}  // namespace uniat::adjust
