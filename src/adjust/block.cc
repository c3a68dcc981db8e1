#include "adjust/block.h"

#include <algorithm>
#include <sstream>

#include "models/corrections/lens_fit.h"

#include <cmath>
#include <limits>

namespace uniat::adjust {

int Block::FindImage(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(images.size()); ++i) {
    if (images[i].id == id) return i;
  }
  return -1;
}

int Block::FindPoint(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (points[i].id == id) return i;
  }
  return -1;
}

bool ParamFreedom::IsFree(const std::string& name, bool adjustable) const {
  for (const std::string& f : fixed) {
    if (f == name) return false;
  }
  for (const std::string& f : free) {
    if (f == name) return true;
  }
  return adjustable;
}

int Block::FindCamera(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(cameras.size()); ++i) {
    if (cameras[i].id == id) return i;
  }
  return -1;
}

std::string EvaluationKind(const Block& block, int j, bool u_fixed) {
  const models::ImageChain& chain = block.images[j].chain;
  std::string kind = std::to_string(block.images[j].camera) + " " + chain.F().model->name();
  for (const auto& stage : chain.U()) kind += " U:" + stage.model->name();
  for (const auto& stage : chain.G()) kind += " G:" + stage.model->name();
  return kind + (u_fixed ? " fixed" : "");
}

double DefaultTolerance(const std::string& unit) {
  if (unit == "mm") return 1e-4;
  if (unit == "um") return 0.1;
  return 1e-3;  // px
}

double Block::ToleranceFor(const Image& image) const {
  if (table_options.tolerance > 0.0) return table_options.tolerance;
  return DefaultTolerance(cameras[image.camera].unit);
}

namespace {

bool InExtent(const Eigen::Vector4d& e, const Eigen::Vector2d& xp) {
  return xp[0] >= e[0] && xp[0] <= e[2] && xp[1] >= e[1] && xp[1] <= e[3];
}

}  // namespace

bool ImageFootprint(const Block& block, int i, models::Box* box, std::string* error) {
  const Image& image = block.images[i];
  const Camera& camera = block.cameras[image.camera];
  if (!camera.has_extent) {
    *error = "image " + image.id + ": its camera '" + camera.id + "' has no image format (\"extent\")";
    return false;
  }
  Eigen::Vector3d seen = Eigen::Vector3d::Zero(), all = Eigen::Vector3d::Zero();
  int n_seen = 0;
  // Newton's start: the image's observed points if it has any (cheap), else
  // the block's points that project into its format.
  for (const Observation& o : block.observations) {
    if (o.image != i) continue;
    seen += block.points[o.point].Xbar;
    ++n_seen;
  }
  const bool observed = n_seen > 0;
  for (const ObjectPoint& p : block.points) {
    all += p.Xbar;
    if (observed) continue;
    Eigen::Vector2d xp;
    if (image.chain.Project(p.Xbar, &xp) && InExtent(camera.extent, xp)) {
      seen += p.Xbar;
      ++n_seen;
    }
  }
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  if (n_seen > 0) {
    start = seen / n_seen;
  } else if (!block.points.empty()) {
    start = all / static_cast<double>(block.points.size());
  } else {
    // No points: below the centre, in X̄ (the viewpoint is in x).
    start = ObjectCentre(image);
    if (!start.allFinite()) start = image.chain.eye();
    start[2] = 0.5 * (block.height_min + block.height_max);
  }
  if (!models::FootprintBox(image.chain, camera.extent, block.height_min, block.height_max, start,
                            box)) {
    *error = "image " + image.id +
             ": cannot map its format onto the height range (does it see the block?)";
    return false;
  }
  return true;
}

Eigen::Vector3d ObjectCentre(const Image& image, const Eigen::Vector3d& x) {
  Eigen::Vector3d Xbar;
  if (!models::CentreToObject(image.chain.U(), x, &Xbar)) {
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return Xbar;
}

Eigen::Vector3d ObjectCentre(const Image& image) {
  const auto& F = image.chain.F();
  Eigen::Vector3d x;
  if (!F.model->ProjectionCentre(F.params.data(), &x, nullptr)) {
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return ObjectCentre(image, x);
}

bool ImageObjectBox(const Block& block, int i, models::Box* box, bool* from_points,
                    std::string* error) {
  *from_points = false;
  if (ImageFootprint(block, i, box, error)) return true;
  models::Box seen = models::Box::Empty();
  int n = 0;
  for (const Observation& o : block.observations) {
    if (o.image != i) continue;
    seen.Extend(block.points[o.point].Xbar);
    ++n;
  }
  if (n < 4) return false;
  const Eigen::Vector3d margin =
      (0.05 * seen.size()).cwiseMax(Eigen::Vector3d::Constant(1e-3 * (1.0 + seen.size().norm())));
  box->lo = seen.lo - margin;
  box->hi = seen.hi + margin;
  *from_points = true;
  error->clear();
  return true;
}

bool BuildImageTable(const Block& block, int i, models::SegmentTable* table, models::Box* box,
                     std::string* error) {
  if (!ImageFootprint(block, i, box, error)) return false;
  models::SegmentTableOptions options = block.table_options;
  options.tolerance = block.ToleranceFor(block.images[i]);
  if (!models::SegmentTable::Build(block.images[i].chain, *box, options, table, error)) {
    *error = "image " + block.images[i].id + ": " + *error;
    return false;
  }
  return true;
}

bool ImageProjector::Create(const Block& block, int image, bool rigorous,
                            ImageProjector* projector, std::string* error) {
  ImageProjector p;
  p.chain_ = &block.images[image].chain;
  p.rigorous_ = rigorous;
  if (!rigorous) {
    models::Box box;
    if (!BuildImageTable(block, image, &p.table_, &box, error)) return false;
    const Eigen::Vector3d half = 0.5 * block.table_options.verify_scale * box.size();
    p.box_.lo = box.centre() - half;
    p.box_.hi = box.centre() + half;
  }
  *projector = std::move(p);
  return true;
}

bool ImageProjector::Project(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xpk) const {
  if (rigorous_) return chain_->Project(Xbar, xpk);
  if (!box_.Contains(Xbar)) {
    ++outside_count_;
    return chain_->Project(Xbar, xpk);
  }
  if (table_.direct()) return chain_->Project(Xbar, xpk);
  Eigen::Vector2d xp;
  return table_.ProjectIdeal(Xbar, &xp) && chain_->Correct(xp, xpk);
}

bool ObservationResiduals(const models::ImageChain& chain, const Eigen::Vector3d& Xbar,
                          const Eigen::Vector2d& xp_obs, Eigen::Vector2d* v,
                          Eigen::Vector2d* v_observed) {
  Eigen::Vector2d xpk;
  if (!chain.Project(Xbar, &xpk)) return false;
  *v_observed = xp_obs - xpk;
  if (!chain.corrects_observation()) {
    *v = *v_observed;
    return true;
  }
  Eigen::Vector2d xp, predicted, corrected;
  if (!chain.ProjectIdeal(Xbar, &xp) || !chain.CorrectToResidualSpace(xp, &predicted) ||
      !chain.ObservationToResidualSpace(xp_obs, &corrected, nullptr)) {
    return false;
  }
  *v = corrected - predicted;
  return true;
}

namespace {

// The index of the lens stage (a G with "k1") of a chain, or -1.
int LensStage(const models::ImageChain& chain) {
  for (size_t g = 0; g < chain.G().size(); ++g) {
    if (chain.G()[g].model->ParamIndex("k1") >= 0) return static_cast<int>(g);
  }
  return -1;
}

}  // namespace

bool RefitLensModels(Block* block, std::shared_ptr<const models::ImageCorrection> target,
                     std::vector<std::string>* report, std::string* error) {
  for (size_t c = 0; c < block->cameras.size(); ++c) {
    const Camera& camera = block->cameras[c];
    int first = -1;
    for (size_t j = 0; j < block->images.size() && first < 0; ++j) {
      if (block->images[j].camera == static_cast<int>(c)) first = static_cast<int>(j);
    }
    if (first < 0) continue;
    const models::ImageChain& chain = block->images[first].chain;
    const int g = LensStage(chain);
    if (g < 0 || !camera.has_extent) {
      *error = "camera " + camera.id + (g < 0 ? ": no lens correction (a G with k1) to refit"
                                              : ": no extent to fit the lens model over");
      return false;
    }
    const models::Stage<models::ImageCorrection> source = chain.G()[g];  // a copy: replaced below
    std::vector<double> start = target->DefaultParams();
    std::vector<int> free;
    const double sign =
        source.model->corrects_observation() == target->corrects_observation() ? 1.0 : -1.0;
    for (int q = 0; q < target->num_params(); ++q) {
      const std::string& name = target->params_info()[q].name;
      const int s = source.model->ParamIndex(name);
      const bool centre = name == "xp_H" || name == "yp_H";
      if (s >= 0) start[q] = (centre ? 1.0 : sign) * source.params[s];
      if (!centre) free.push_back(q);
    }
    const models::LensFit fit =
        models::FitCorrection(*source.model, source.params, *target, start, free, camera.extent);
    if (!fit.ok) {
      *error = "camera " + camera.id + ": fitting " + target->name() + " to " +
               source.model->name() + " failed";
      return false;
    }
    for (Image& image : block->images) {
      if (image.camera != static_cast<int>(c) || LensStage(image.chain) != g) continue;
      std::vector<models::Stage<models::ImageCorrection>> G = image.chain.G();
      G[g] = {target, fit.params};
      image.chain = models::ImageChain(image.chain.U(), image.chain.F(), G);
    }
    // Free/fixed names the new chain no longer has (a backward model's
    // aspect) are dropped from the camera's lists.
    const models::ImageChain& now = block->images[first].chain;
    auto known = [&](const std::string& name) {
      if (now.F().model->ParamIndex(name) >= 0) return true;
      for (const auto& stage : now.G()) {
        if (stage.model->ParamIndex(name) >= 0) return true;
      }
      return name == "rotation";
    };
    for (std::vector<std::string>* list : {&block->cameras[c].freedom.free, &block->cameras[c].freedom.fixed}) {
      list->erase(std::remove_if(list->begin(), list->end(), [&](const std::string& n) { return !known(n); }),
                  list->end());
    }
    std::ostringstream line;
    line << "camera " << camera.id << ": " << source.model->name() << " -> " << target->name()
         << ", fit RMS " << fit.rms << " max " << fit.max << " " << camera.unit;
    report->push_back(line.str());
  }
  return true;
}

}  // namespace uniat::adjust
