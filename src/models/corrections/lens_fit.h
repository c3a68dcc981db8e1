// Fitting one image correction to another (`uniat convert --fit_lens_model`):
// users moving between computer-vision (forward Brown, COLMAP/OpenCV) and
// photogrammetric software (backward Brown, PhotoModeler, DBAT) need the
// other model's coefficients for the same lens.
//
// Least squares over a grid of ideal points x' spanning a box of the image
// (camera units): minimise Σ |T(x'; p) − S(x'; q)|² over the target's free
// parameters p, both as ideal -> observed maps (Apply: a backward model
// through its Newton inverse), by Gauss–Newton from `start` with T's own
// parameter Jacobian. Reports the fit's RMS and largest residual (camera
// units): what the change of model costs, which no choice of p removes
// (a forward polynomial is not the inverse of a backward one).

#ifndef UNIAT_MODELS_CORRECTIONS_LENS_FIT_H_
#define UNIAT_MODELS_CORRECTIONS_LENS_FIT_H_

#include <vector>

#include <Eigen/Core>

#include "models/model.h"

namespace uniat::models {

struct LensFit {
  bool ok = false;
  std::vector<double> params;  // the target's, fitted
  double rms = 0.0;            // of |T − S| over the grid (camera units)
  double max = 0.0;
  int iterations = 0;
};

// `box` = [xmin, ymin, xmax, ymax] of x' (camera units), `grid` points per
// side; `free`: indices of the target's parameters to fit.
LensFit FitCorrection(const ImageCorrection& source, const std::vector<double>& source_params,
                      const ImageCorrection& target, std::vector<double> start,
                      const std::vector<int>& free, const Eigen::Vector4d& box, int grid = 21);

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CORRECTIONS_LENS_FIT_H_
