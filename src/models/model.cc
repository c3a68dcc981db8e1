#include "models/model.h"

namespace uniat::models {

int Model::ParamIndex(const std::string& name) const {
  const std::vector<ParamInfo>& info = params_info();
  for (int i = 0; i < static_cast<int>(info.size()); ++i) {
    if (info[i].name == name) return i;
  }
  return -1;
}

std::vector<double> Model::DefaultParams() const {
  std::vector<double> p;
  for (const ParamInfo& info : params_info()) p.push_back(info.default_value);
  return p;
}

std::vector<int> Model::quaternion_offsets() const {
  std::vector<int> offsets;
  const std::vector<ParamInfo>& info = params_info();
  for (int i = 0; i + 3 < static_cast<int>(info.size()); ++i) {
    if (info[i].name == "qw" && info[i + 1].name == "qx" && info[i + 2].name == "qy" &&
        info[i + 3].name == "qz") {
      offsets.push_back(i);
    }
  }
  return offsets;
}

}  // namespace uniat::models
