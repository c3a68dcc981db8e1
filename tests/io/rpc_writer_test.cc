// io/rpc_writer.h: the _RPC.TXT text round-trips through io::ReadRpcFile bit
// for bit; RpcFileFromModelParams inverts RpcModelParams; WriteRpcProject
// names each image's RPC file and io::ReadProject gets the same parameters.

#include "io/rpc_writer.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "io/project.h"
#include "io/rpc_file.h"
#include "io_test_util.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using uniat::testing::ScopedTempDir;

// Doubles that print with many digits, signs and exponents.
RpcFile RandomRpc(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RpcFile r;
  r.line_off = 2999.5 + u(rng);
  r.samp_off = 3000.123456789 + u(rng);
  r.lat_off = 48.0 + u(rng) * 1e-3;
  r.long_off = 15.4 + u(rng) * 1e-3;
  r.height_off = 750.0 + u(rng);
  r.line_scale = 3100.0 + u(rng);
  r.samp_scale = 3200.0 + u(rng);
  r.lat_scale = 0.27 + u(rng) * 1e-4;
  r.long_scale = 0.39 + u(rng) * 1e-4;
  r.height_scale = 750.0 + u(rng);
  for (int i = 0; i < 20; ++i) {
    r.line_num[i] = u(rng) * std::pow(10.0, -i / 2);
    r.line_den[i] = i == 0 ? 1.0 : u(rng) * 1e-5 * std::pow(10.0, -i / 3);
    r.samp_num[i] = u(rng) * 1e-3 / 3.0;
    r.samp_den[i] = i == 0 ? 1.0 : u(rng) * 1e-300;  // tiny magnitudes
  }
  return r;
}

void ExpectBitExact(const RpcFile& a, const RpcFile& b) {
  const double sa[10] = {a.line_off,   a.samp_off,   a.lat_off,   a.long_off,  a.height_off,
                         a.line_scale, a.samp_scale, a.lat_scale, a.long_scale, a.height_scale};
  const double sb[10] = {b.line_off,   b.samp_off,   b.lat_off,   b.long_off,  b.height_off,
                         b.line_scale, b.samp_scale, b.lat_scale, b.long_scale, b.height_scale};
  for (int k = 0; k < 10; ++k) EXPECT_EQ(sa[k], sb[k]) << "scalar " << k;
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(a.line_num[i], b.line_num[i]) << i;
    EXPECT_EQ(a.line_den[i], b.line_den[i]) << i;
    EXPECT_EQ(a.samp_num[i], b.samp_num[i]) << i;
    EXPECT_EQ(a.samp_den[i], b.samp_den[i]) << i;
  }
}

TEST(RpcWriter, TextRoundTripsBitExactly) {
  ScopedTempDir dir;
  for (unsigned seed : {1u, 2u, 3u}) {
    const RpcFile rpc = RandomRpc(seed);
    const std::string path = dir.File("a_RPC.TXT");
    WriteRpcText(path, rpc);
    const RpcFile back = ReadRpcFile(path);
    EXPECT_EQ(back.format, RpcFormat::kKeyValueText);
    ExpectBitExact(rpc, back);
    EXPECT_TRUE(std::isnan(back.err_bias));
  }
}

TEST(RpcWriter, ErrorEstimatesAreWrittenWhereGiven) {
  RpcFile rpc = RandomRpc(4);
  rpc.err_bias = 3.5;
  rpc.err_rand = 0.25;
  const RpcFile back = ParseRpcText(RpcText(rpc), "mem");
  EXPECT_EQ(back.err_bias, 3.5);
  EXPECT_EQ(back.err_rand, 0.25);
}

TEST(RpcWriter, ShippedSyntheticFileRoundTrips) {
  const RpcFile rpc = ReadRpcFile(std::string(UNIAT_TEST_DATA_DIR) + "/rpc/synthetic_a_RPC.TXT");
  ExpectBitExact(rpc, ParseRpcText(RpcText(rpc), "mem"));
}

TEST(RpcWriter, ModelParamsRoundTrip) {
  const RpcFile rpc = RandomRpc(5);
  const std::vector<double> p = RpcModelParams(rpc, {1, 2, 3, 4, 5, 6});
  ExpectBitExact(rpc, RpcFileFromModelParams(p));
  EXPECT_THROW(RpcFileFromModelParams(std::vector<double>(95, 0.0)), std::invalid_argument);
}

TEST(RpcWriter, UnwritablePathThrows) {
  EXPECT_THROW(WriteRpcText("/nonexistent_dir_uniat/x_RPC.TXT", RandomRpc(6)), std::runtime_error);
}

// A two-image RPC block written by WriteRpcProject and read back: the
// images name their files, and the 96 parameters (bias start values
// included) come back exactly.
TEST(RpcWriter, WriteRpcProjectIsReadBack) {
  ScopedTempDir dir;
  const RpcFile rpc = ReadRpcFile(std::string(UNIAT_TEST_DATA_DIR) + "/rpc/synthetic_a_RPC.TXT");
  std::shared_ptr<const models::ObjectTransform> U = models::MakeUtmGeodeticTransform();
  std::vector<double> Up = U->DefaultParams();
  Up[U->ParamIndex("zone")] = 6;
  Up[U->ParamIndex("north")] = 0;
  auto F = std::make_shared<models::RpcModel>(true);
  adjust::Block block;
  adjust::Camera cam;
  cam.id = "sat";
  cam.extent = Eigen::Vector4d(0, 0, 1000, 1000);
  block.cameras.push_back(cam);
  const std::array<double, 6> bias[2] = {{0.5, 1e-5, 0, -0.25, 0, 2e-5}, {0, 0, 0, 0, 0, 0}};
  const Eigen::Vector3d x(rpc.lat_off, rpc.long_off, rpc.height_off);
  Eigen::Vector3d Xbar;
  ASSERT_TRUE(U->Inverse(Up.data(), nullptr, x, &Xbar));
  for (int k = 0; k < 2; ++k) {
    adjust::Image image;
    image.id = k == 0 ? "a" : "b";
    image.camera = 0;
    image.chain = models::ImageChain({{U, Up}}, {F, RpcModelParams(rpc, bias[k])}, {});
    block.images.push_back(image);
  }
  adjust::ObjectPoint p;
  p.id = "P";
  p.Xbar = Xbar;
  block.points.push_back(p);
  for (int k = 0; k < 2; ++k) {
    adjust::Observation o;
    o.image = k;
    o.point = 0;
    o.xp = Eigen::Vector2d(rpc.line_off, rpc.samp_off);
    o.sigma = Eigen::Vector2d(0.3, 0.3);
    block.observations.push_back(o);
  }
  block.height_min = 0;
  block.height_max = 100;
  WriteRpcProject(dir.path(), block, "test");
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.File("a_RPC.TXT")));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.File("b_RPC.TXT")));
  const std::string json = uniat::testing::ReadTextFile(dir.File("project.json"));
  EXPECT_NE(json.find("\"rpc_file\": \"a_RPC.TXT\""), std::string::npos) << json;
  EXPECT_EQ(json.find("LINE_NUM_COEFF_1"), std::string::npos);  // not inline
  const Project project = ReadProject(dir.File("project.json"));
  ASSERT_EQ(project.block.images.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(project.block.images[k].chain.F().model->name(), "rpc-affine");
    EXPECT_EQ(project.block.images[k].chain.F().params, block.images[k].chain.F().params) << k;
  }
}

}  // namespace
}  // namespace uniat::io
