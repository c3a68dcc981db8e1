#include "adjust/parameter_space.h"

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <iomanip>
#include <map>
#include <sstream>

namespace uniat::adjust {

bool ParameterBlock::AnyFree() const {
  return std::find(free.begin(), free.end(), true) != free.end();
}

bool ParameterBlock::AllFree() const {
  return std::find(free.begin(), free.end(), false) == free.end();
}

int ParameterBlock::QuaternionAt(int i) const {
  for (size_t r = 0; r < quaternion_offsets.size(); ++r) {
    if (i >= quaternion_offsets[r] && i < quaternion_offsets[r] + 4) return static_cast<int>(r);
  }
  return -1;
}

int ParameterBlock::TangentSize() const {
  int n = 0;
  for (int i = 0; i < static_cast<int>(free.size()); ++i) n += free[i] ? 1 : 0;
  for (int o : quaternion_offsets) n -= free[o] ? 1 : 0;  // the unit norm
  return n;
}

namespace {

// q = exp(d)·q0 with exp(d) the unit quaternion of rotation vector d.
template <typename T>
void CorrectQuaternion(const T* d, const double* q0, T* q) {
  T e[4];
  ceres::AngleAxisToQuaternion(d, e);
  const T r[4] = {T(q0[0]), T(q0[1]), T(q0[2]), T(q0[3])};
  ceres::QuaternionProduct(e, r, q);
}

}  // namespace

void ParameterBlock::StartCorrections(const std::vector<double>& scales) {
  const int n = static_cast<int>(values.size());
  reference = values;
  scale.assign(n, 1.0);
  for (int i = 0; i < n && i < static_cast<int>(scales.size()); ++i) scale[i] = scales[i];
  tangent_index.assign(n, -1);
  int t = 0;
  for (int i = 0; i < n; ++i) {
    const int run = QuaternionAt(i);
    if (run >= 0) {
      const int o = quaternion_offsets[run];
      if (free[o]) {
        if (i == o) {
          tangent_index[i] = t;
          t += 3;
        } else {
          tangent_index[i] = tangent_index[o];
        }
      }
      continue;
    }
    if (free[i]) tangent_index[i] = t++;
  }
  delta.assign(t, 0.0);
  quaternion_jacobian.assign(quaternion_offsets.size(), Eigen::Matrix<double, 4, 3>::Zero());
  ApplyCorrections();
}

Eigen::Vector4d ParameterBlock::QuaternionAtCorrection(int run, const double* d) const {
  Eigen::Vector4d q;
  CorrectQuaternion(d, &reference[quaternion_offsets[run]], q.data());
  return q;
}

void ParameterBlock::ApplyCorrections() {
  if (reference.size() != values.size()) return;  // corrections not started
  const int n = static_cast<int>(values.size());
  for (int i = 0; i < n; ++i) {
    if (QuaternionAt(i) >= 0) continue;
    values[i] = tangent_index[i] >= 0 ? reference[i] + scale[i] * delta[tangent_index[i]]
                                      : reference[i];
  }
  for (size_t r = 0; r < quaternion_offsets.size(); ++r) {
    const int o = quaternion_offsets[r];
    if (tangent_index[o] < 0) {
      for (int k = 0; k < 4; ++k) values[o + k] = reference[o + k];
      continue;
    }
    using J = ceres::Jet<double, 3>;
    J d[3], q[4];
    for (int k = 0; k < 3; ++k) d[k] = J(delta[tangent_index[o] + k], k);
    CorrectQuaternion(d, &reference[o], q);
    for (int k = 0; k < 4; ++k) {
      values[o + k] = q[k].a;
      for (int c = 0; c < 3; ++c) quaternion_jacobian[r](k, c) = q[k].v[c];
    }
  }
}

Eigen::MatrixXd ParameterBlock::CorrectionJacobian() const {
  const int n = static_cast<int>(values.size());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, static_cast<int>(delta.size()));
  for (int i = 0; i < n; ++i) {
    if (tangent_index[i] < 0 || QuaternionAt(i) >= 0) continue;
    P(i, tangent_index[i]) = scale[i];
  }
  for (size_t r = 0; r < quaternion_offsets.size(); ++r) {
    const int o = quaternion_offsets[r];
    if (tangent_index[o] < 0) continue;
    P.block<4, 3>(o, tangent_index[o]) = quaternion_jacobian[r];
  }
  return P;
}

namespace {

using models::ParamScope;

enum class StageKind { kU, kF, kG };

ParamScope EffectiveScope(StageKind kind, ParamScope scope) {
  if (scope != ParamScope::kDefault) return scope;
  switch (kind) {
    case StageKind::kU:
      return ParamScope::kBlock;
    case StageKind::kF:
      return ParamScope::kImage;
    case StageKind::kG:
      return ParamScope::kCamera;
  }
  return ParamScope::kImage;
}

struct StageRef {
  StageKind kind;
  int index;  // U or G stage index
  const models::Model* model;
  int offset;  // chain column offset
};

std::vector<StageRef> Stages(const models::ImageChain& chain) {
  std::vector<StageRef> out;
  for (size_t i = 0; i < chain.U().size(); ++i) {
    out.push_back({StageKind::kU, static_cast<int>(i), chain.U()[i].model.get(),
                   chain.U_offset(static_cast<int>(i))});
  }
  out.push_back({StageKind::kF, 0, chain.F().model.get(), chain.F_offset()});
  for (size_t i = 0; i < chain.G().size(); ++i) {
    out.push_back({StageKind::kG, static_cast<int>(i), chain.G()[i].model.get(),
                   chain.G_offset(static_cast<int>(i))});
  }
  return out;
}

const std::vector<double>& StageParams(const models::ImageChain& chain, const StageRef& s) {
  switch (s.kind) {
    case StageKind::kU:
      return chain.U()[s.index].params;
    case StageKind::kF:
      return chain.F().params;
    case StageKind::kG:
      return chain.G()[s.index].params;
  }
  return chain.F().params;
}

std::vector<double>& MutableStageParams(models::ImageChain* chain, StageKind kind, int index) {
  switch (kind) {
    case StageKind::kU:
      return chain->mutable_U_params(index);
    case StageKind::kF:
      return chain->mutable_F_params();
    case StageKind::kG:
      return chain->mutable_G_params(index);
  }
  return chain->mutable_F_params();
}

std::string KindName(StageKind kind) {
  return kind == StageKind::kU ? "U" : kind == StageKind::kF ? "F" : "G";
}

}  // namespace

bool ParameterSpace::Build(const Block& block, ParameterSpace* space, std::string* error) {
  ParameterSpace s;
  std::map<std::string, int> block_ids;                 // block key -> id
  std::map<std::string, std::pair<int, int>> slots;     // slot key -> (block, index)
  std::vector<int> images_of_camera(block.cameras.size(), 0);
  for (const Image& image : block.images) ++images_of_camera[image.camera];
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) {
    const Image& image = block.images[j];
    const Camera& camera = block.cameras[image.camera];
    const models::ImageChain& chain = image.chain;
    ColumnMap map;
    map.block.assign(chain.num_params(), -1);
    map.index.assign(chain.num_params(), -1);
    std::vector<int> used;
    for (const StageRef& stage : Stages(chain)) {
      const auto& info = stage.model->params_info();
      const std::vector<double>& values = StageParams(chain, stage);
      const std::vector<int> quaternions = stage.model->quaternion_offsets();
      for (int p = 0; p < static_cast<int>(info.size()); ++p) {
        const ParamScope scope = EffectiveScope(stage.kind, info[p].scope);
        const int owner = scope == ParamScope::kImage    ? j
                          : scope == ParamScope::kCamera ? image.camera
                                                         : -1;
        const bool single = scope == ParamScope::kCamera && images_of_camera[image.camera] == 1;
        const std::string owner_key = scope == ParamScope::kImage || single ? "image:" + image.id
                                      : scope == ParamScope::kCamera       ? "camera:" + camera.id
                                                                           : "block";
        std::string stage_key = KindName(stage.kind) + std::to_string(stage.index) + ":" +
                                stage.model->name();
        std::string slot_key = owner_key + "|" + stage_key + "|" + info[p].name;
        // A G parameter named like a camera-scoped F parameter is that parameter.
        if (stage.kind == StageKind::kG) {
          const int fi = chain.F().model->ParamIndex(info[p].name);
          if (fi >= 0) {
            const ParamScope fscope =
                EffectiveScope(StageKind::kF, chain.F().model->params_info()[fi].scope);
            if (fscope == scope) {
              slot_key = owner_key + "|F0:" + chain.F().model->name() + "|" + info[p].name;
            }
          }
        }
        auto slot = slots.find(slot_key);
        if (slot == slots.end()) {
          int quaternion_start = -1;
          for (int q : quaternions) {
            if (p >= q && p < q + 4) quaternion_start = q;
          }
          const std::string block_key = owner_key;
          auto b = block_ids.find(block_key);
          if (b == block_ids.end()) {
            ParameterBlock pb;
            pb.name = scope == ParamScope::kImage || single ? "image " + image.id
                      : scope == ParamScope::kCamera       ? "camera " + camera.id
                                                           : std::string("object system");
            pb.scope = single ? ParamScope::kImage : scope;
            pb.owner = single ? j : owner;
            b = block_ids.emplace(block_key, static_cast<int>(s.blocks_.size())).first;
            s.blocks_.push_back(pb);
          }
          if (quaternion_start == p) {
            s.blocks_[b->second].quaternion_offsets.push_back(
                static_cast<int>(s.blocks_[b->second].values.size()));
          }
          ParameterBlock& pb = s.blocks_[b->second];
          const ParamFreedom& freedom = scope == ParamScope::kImage    ? image.freedom
                                        : scope == ParamScope::kCamera ? camera.freedom
                                        : (stage.kind == StageKind::kU &&
                                           stage.index < static_cast<int>(
                                                             block.object_system_freedom.size()))
                                            ? block.object_system_freedom[stage.index]
                                            : ParamFreedom{};
          const std::string free_name = quaternion_start >= 0 ? "rotation" : info[p].name;
          pb.param_names.push_back(info[p].name);
          pb.param_scopes.push_back(scope);
          pb.values.push_back(values[p]);
          pb.free.push_back(freedom.IsFree(free_name, info[p].adjustable));
          slot = slots.emplace(slot_key, std::make_pair(b->second,
                                                        static_cast<int>(pb.values.size()) - 1))
                     .first;
        } else {
          const ParameterBlock& pb = s.blocks_[slot->second.first];
          const double existing = pb.values[slot->second.second];
          // Relative: distortion coefficients are tiny (k2 ~ 1e-19 px^-4).
          if (std::abs(existing - values[p]) >
              1e-12 * std::max(std::abs(existing), std::abs(values[p]))) {
            std::ostringstream why;
            why << std::setprecision(17) << "image " << image.id << ": " << stage.model->name()
                << " parameter " << info[p].name << " = " << values[p]
                << " differs from the value shared in '" << pb.name << "' (" << existing << ")";
            *error = why.str();
            return false;
          }
        }
        map.block[stage.offset + p] = slot->second.first;
        map.index[stage.offset + p] = slot->second.second;
        if (std::find(used.begin(), used.end(), slot->second.first) == used.end()) {
          used.push_back(slot->second.first);
        }
      }
    }
    s.columns_.push_back(map);
    s.image_blocks_.push_back(used);
  }
  *space = std::move(s);
  return true;
}

bool ParameterSpace::FindFParam(const Block& block, int image, const std::string& name,
                                int* block_id, int* index) const {
  const models::ImageChain& chain = block.images[image].chain;
  const int p = chain.F().model->ParamIndex(name);
  if (p < 0) return false;
  *block_id = columns_[image].block[chain.F_offset() + p];
  *index = columns_[image].index[chain.F_offset() + p];
  return true;
}

void ParameterSpace::ApplyCorrections() {
  for (ParameterBlock& b : blocks_) b.ApplyCorrections();
}

std::vector<bool> ParameterSpace::CopyToChains(Block* block) const {
  std::vector<bool> changed(block->images.size(), false);
  for (int j = 0; j < static_cast<int>(block->images.size()); ++j) {
    models::ImageChain& chain = block->images[j].chain;
    const ColumnMap& map = columns_[j];
    for (const StageRef& stage : Stages(chain)) {
      std::vector<double>& params = MutableStageParams(&chain, stage.kind, stage.index);
      for (int p = 0; p < static_cast<int>(params.size()); ++p) {
        const int c = stage.offset + p;
        const double v = blocks_[map.block[c]].values[map.index[c]];
        if (params[p] != v) {
          params[p] = v;
          changed[j] = true;
        }
      }
    }
    if (changed[j]) chain.Refresh();
  }
  return changed;
}

int ParameterSpace::num_free_params() const {
  int n = 0;
  for (const ParameterBlock& b : blocks_) n += b.TangentSize();
  return n;
}

}  // namespace uniat::adjust
