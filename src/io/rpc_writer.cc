#include "io/rpc_writer.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/project_writer.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using RK = models::RpcKernel;

bool IsRpc(const models::TakingModel& F) { return F.name() == "rpc" || F.name() == "rpc-affine"; }

}  // namespace

std::string RpcText(const RpcFile& rpc) {
  std::ostringstream out;
  out.precision(17);
  const struct {
    const char* name;
    double value;
    const char* unit;
  } scalars[10] = {{"LINE_OFF", rpc.line_off, "pixels"},      {"SAMP_OFF", rpc.samp_off, "pixels"},
                   {"LAT_OFF", rpc.lat_off, "degrees"},       {"LONG_OFF", rpc.long_off, "degrees"},
                   {"HEIGHT_OFF", rpc.height_off, "meters"},  {"LINE_SCALE", rpc.line_scale, "pixels"},
                   {"SAMP_SCALE", rpc.samp_scale, "pixels"},  {"LAT_SCALE", rpc.lat_scale, "degrees"},
                   {"LONG_SCALE", rpc.long_scale, "degrees"}, {"HEIGHT_SCALE", rpc.height_scale, "meters"}};
  if (std::isfinite(rpc.err_bias)) out << "ERR_BIAS: " << rpc.err_bias << " meters\n";
  if (std::isfinite(rpc.err_rand)) out << "ERR_RAND: " << rpc.err_rand << " meters\n";
  for (const auto& s : scalars) out << s.name << ": " << s.value << " " << s.unit << "\n";
  const struct {
    const char* name;
    const std::array<double, 20>* terms;
  } blocks[4] = {{"LINE_NUM_COEFF", &rpc.line_num},
                 {"LINE_DEN_COEFF", &rpc.line_den},
                 {"SAMP_NUM_COEFF", &rpc.samp_num},
                 {"SAMP_DEN_COEFF", &rpc.samp_den}};
  for (const auto& b : blocks) {
    for (int i = 0; i < 20; ++i) out << b.name << "_" << i + 1 << ": " << (*b.terms)[i] << "\n";
  }
  return out.str();
}

void WriteRpcText(const std::string& path, const RpcFile& rpc) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot write the RPC file");
  out << RpcText(rpc);
  out.close();
  if (!out) throw std::runtime_error(path + ": writing the RPC file failed");
}

RpcFile RpcFileFromModelParams(const std::vector<double>& p) {
  if (static_cast<int>(p.size()) != RK::kNumParams) {
    throw std::invalid_argument("RpcFileFromModelParams: expected " +
                                std::to_string(RK::kNumParams) + " parameters, got " +
                                std::to_string(p.size()));
  }
  RpcFile rpc;
  double* scalars[10] = {&rpc.line_off,   &rpc.samp_off,   &rpc.lat_off,   &rpc.long_off,
                         &rpc.height_off, &rpc.line_scale, &rpc.samp_scale, &rpc.lat_scale,
                         &rpc.long_scale, &rpc.height_scale};
  for (int k = 0; k < 10; ++k) *scalars[k] = p[RK::kLineOff + k];
  for (int i = 0; i < 20; ++i) {
    rpc.line_num[i] = p[RK::kLineNum + i];
    rpc.line_den[i] = p[RK::kLineDen + i];
    rpc.samp_num[i] = p[RK::kSampNum + i];
    rpc.samp_den[i] = p[RK::kSampDen + i];
  }
  return rpc;
}

void WriteRpcProject(const std::string& dir, const adjust::Block& block,
                     const std::string& description) {
  WriteProject(dir, block, description);
  const std::string project_path = (std::filesystem::path(dir) / "project.json").string();
  nlohmann::json project;
  {
    std::ifstream in(project_path);
    if (!in) throw std::runtime_error(project_path + ": cannot read it back");
    in >> project;
  }
  if (!project["images"].is_array()) {
    throw std::runtime_error("WriteRpcProject: expected inline images in " + project_path);
  }
  for (size_t j = 0; j < block.images.size(); ++j) {
    const adjust::Image& image = block.images[j];
    const auto& F = image.chain.F();
    if (!IsRpc(*F.model)) continue;
    const std::string name = image.id + "_RPC.TXT";
    WriteRpcText((std::filesystem::path(dir) / name).string(), RpcFileFromModelParams(F.params));
    nlohmann::json& im = project["images"][j];
    nlohmann::json params = nlohmann::json::object();
    for (int i = 0; i < RK::kNumBiasParams; ++i) {
      params[F.model->params_info()[i].name] = F.params[i];
    }
    im["params"] = params;
    im["rpc_file"] = name;
  }
  WriteFileAtomically(project_path, project.dump(2) + "\n");
}

}  // namespace uniat::io
