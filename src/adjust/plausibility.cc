#include "adjust/plausibility.h"

#include <cmath>
#include <sstream>

namespace uniat::adjust {
namespace {

std::string Number(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

bool Plausible(const Eigen::Vector3d& v) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxCoordinate;
}

// Every parameter of one stage: finite, bounded, in its model's domain.
template <typename StageT>
bool CheckStage(const StageT& stage, const std::string& owner, std::string* error) {
  const auto& info = stage.model->params_info();
  for (size_t i = 0; i < stage.params.size(); ++i) {
    const double v = stage.params[i];
    if (!std::isfinite(v) || std::abs(v) > kMaxParameter) {
      *error = owner + ": " + stage.model->name() + " parameter " +
               (i < info.size() ? info[i].name : std::to_string(i)) + " = " + Number(v) +
               (std::isfinite(v) ? " is absurd (beyond 1e15)" : " is not finite");
      return false;
    }
  }
  std::string why;
  if (!stage.model->CheckParams(stage.params.data(), &why)) {
    *error = owner + ": " + stage.model->name() + ": " + why;
    return false;
  }
  return true;
}

bool CheckChainParams(const Block& block, std::string* error) {
  for (const Image& image : block.images) {
    const models::ImageChain& chain = image.chain;
    const std::string owner = "image " + image.id;
    for (const auto& u : chain.U()) {
      if (!CheckStage(u, owner, error)) return false;
    }
    if (!CheckStage(chain.F(), owner, error)) return false;
    for (const auto& g : chain.G()) {
      if (!CheckStage(g, owner, error)) return false;
    }
    const Eigen::Vector3d centre = ObjectCentre(image);
    // NaN: a taking model without a centre of its own (RPC).
    if (!std::isnan(centre[0]) && !Plausible(centre)) {
      *error = owner + ": projection centre " + Number(centre[0]) + " " + Number(centre[1]) + " " +
               Number(centre[2]) + " is not finite or beyond 1e9";
      return false;
    }
  }
  return true;
}

bool CheckPoints(const Block& block, std::string* error) {
  for (const ObjectPoint& p : block.points) {
    if (!Plausible(p.Xbar) || (p.kind != PointKind::kTie && !Plausible(p.reference))) {
      *error = "point " + p.id + ": a coordinate is not finite or beyond 1e9";
      return false;
    }
  }
  return true;
}

// The observations at the start values: finite, not overflowing the cost;
// counts of points behind the sensor per image and per point.
bool CheckObservations(const Block& block, std::vector<int>* behind_per_image,
                       std::vector<int>* views_per_image, std::vector<int>* behind_per_point,
                       std::vector<int>* views_per_point, std::string* error) {
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const Observation& o = block.observations[k];
    const std::string place = ObservationPlace(block, static_cast<int>(k));
    if (!o.xp.allFinite() || !o.sigma.allFinite() || !(o.sigma.minCoeff() > 0.0)) {
      *error = place + ": the image coordinates and their σ must be finite, σ > 0";
      return false;
    }
    const models::ImageChain& chain = block.images[o.image].chain;
    const Eigen::Vector3d& X = block.points[o.point].Xbar;
    ++(*views_per_image)[o.image];
    ++(*views_per_point)[o.point];
    if (!chain.InFront(X)) {
      ++(*behind_per_image)[o.image];
      ++(*behind_per_point)[o.point];
    }
    Eigen::Vector2d xp;
    if (!chain.Project(X, &xp)) continue;  // Adjust refuses these with its own message
    const Eigen::Vector2d w = (o.xp - xp).cwiseQuotient(o.sigma);
    if (!w.allFinite() || w.cwiseAbs().maxCoeff() > kMaxStartResidual) {
      *error = place + ": the observation lies " + Number(w.cwiseAbs().maxCoeff()) +
               " σ from its projection at the start values (absurd image coordinates, σ or "
               "start values)";
      return false;
    }
  }
  return true;
}

int FirstObservationOf(const Block& block, bool by_image, int index) {
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const Observation& o = block.observations[k];
    if ((by_image ? o.image : o.point) == index) return static_cast<int>(k);
  }
  return 0;
}

}  // namespace

std::string ObservationPlace(const Block& block, int k) {
  const Observation& o = block.observations[k];
  const std::string what = "point " + block.points[o.point].id + " in image " + block.images[o.image].id;
  if (!block.observation_file.empty() && o.line > 0) {
    return block.observation_file + ":" + std::to_string(o.line) + ": " + what;
  }
  return what;
}

bool CheckStartValues(const Block& block, std::vector<std::string>* warnings, std::string* error) {
  if (!CheckChainParams(block, error) || !CheckPoints(block, error)) return false;
  const int num_images = static_cast<int>(block.images.size());
  const int num_points = static_cast<int>(block.points.size());
  std::vector<int> behind_image(num_images, 0), views_image(num_images, 0);
  std::vector<int> behind_point(num_points, 0), views_point(num_points, 0);
  if (!CheckObservations(block, &behind_image, &views_image, &behind_point, &views_point, error)) {
    return false;
  }
  int behind = 0;
  for (int j = 0; j < num_images; ++j) {
    behind += behind_image[j];
    if (views_image[j] > 0 && behind_image[j] == views_image[j]) {
      *error = ObservationPlace(block, FirstObservationOf(block, true, j)) + ": every point image " +
               block.images[j].id + " observes (" + std::to_string(views_image[j]) +
               ") lies behind it at the start values";
      return false;
    }
  }
  if (2 * behind > static_cast<int>(block.observations.size())) {
    *error = std::to_string(behind) + " of " + std::to_string(block.observations.size()) +
             " observations are of points behind their image at the start values, e.g. " +
             ObservationPlace(block, FirstObservationOf(block, true, 0));
    return false;
  }
  int warned = 0;
  for (int i = 0; i < num_points; ++i) {
    if (views_point[i] == 0 || behind_point[i] < views_point[i]) continue;
    if (warned++ < kMaxWarnings) {
      warnings->push_back(ObservationPlace(block, FirstObservationOf(block, false, i)) +
                          ": point " + block.points[i].id + " lies behind every image that observes it (" +
                          std::to_string(views_point[i]) + ") at the start values");
    }
  }
  if (warned > kMaxWarnings) {
    warnings->push_back(std::to_string(warned - kMaxWarnings) +
                        " more point(s) behind every image that observes them");
  }
  return true;
}

std::string FirstNonFinite(const Block& block) {
  for (const Image& image : block.images) {
    const models::ImageChain& chain = image.chain;
    const std::vector<std::string> names = chain.ParamNames();
    std::vector<const std::vector<double>*> all;
    for (const auto& u : chain.U()) all.push_back(&u.params);
    all.push_back(&chain.F().params);
    for (const auto& g : chain.G()) all.push_back(&g.params);
    size_t column = 0;
    for (const std::vector<double>* params : all) {
      for (double v : *params) {
        if (!std::isfinite(v)) {
          return "image " + image.id + ": parameter " +
                 (column < names.size() ? names[column] : std::to_string(column)) + " went " +
                 Number(v);
        }
        ++column;
      }
    }
  }
  for (const ObjectPoint& p : block.points) {
    if (!p.Xbar.allFinite()) return "point " + p.id + ": its coordinates went non-finite";
  }
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const Observation& o = block.observations[k];
    Eigen::Vector2d xp;
    if (!block.images[o.image].chain.Project(block.points[o.point].Xbar, &xp)) continue;
    const Eigen::Vector2d w = (o.xp - xp).cwiseQuotient(o.sigma);
    if (!w.allFinite() || !std::isfinite(w.squaredNorm())) {
      return ObservationPlace(block, static_cast<int>(k)) + ": its residual went non-finite";
    }
  }
  return "";
}

}  // namespace uniat::adjust
