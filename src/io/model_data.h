// Taking models whose instance carries one image's data read from a file — a
// project image's "model_data" — rather than parameters alone:
//
//   "pushbroom-ephemeris"  DigitalGlobe/Maxar image metadata (the .XML of a
//                          Basic/1B product; io/dg_metadata.h): sampled
//                          ephemeris and attitude, detector and camera
//                          (models/taking/line_scanner/pushbroom_ephemeris_model.h). Its x is ECEF
//                          (m) where the project has no object system, else
//                          the east-north-up frame of the object system's
//                          tangent point: a single map-projection transform
//                          ("utm", "transverse-mercator", "geodetic",
//                          "geocentric") whose lat0 lon0 h0 are fixed.
//
// A camera names the model; each of its images names its file. The camera
// holds a description of the model (name and parameters, for "params",
// "free" and "fixed"), which refuses to evaluate: an image without its data
// is an error.

#ifndef UNIAT_IO_MODEL_DATA_H_
#define UNIAT_IO_MODEL_DATA_H_

#include <memory>
#include <string>
#include <vector>

#include "adjust/block.h"
#include "universal/chain.h"
#include "models/model.h"

namespace uniat::io {

// Whether `name` is a taking model that needs an image's "model_data".
bool IsDataTakingModel(const std::string& name);
// Their names (for `uniat models`).
std::vector<std::string> DataTakingModelNames();

// The camera-level description of such a model: its name and parameters;
// every evaluation returns false and CheckParams says that the image needs
// its "model_data". Null for any other name.
std::shared_ptr<const models::TakingModel> DataTakingModelDescription(const std::string& name);

// The image's model from its file at `path`, in the object frame of `U` (the
// object system, its parameters final; `U_freedom` what the adjustment
// frees of each stage). Throws ReadError for the file ("path:line: what");
// returns null with *error where the object system cannot carry the model
// (the message says why).
std::shared_ptr<const models::TakingModel> ReadDataTakingModel(
    const std::string& name, const std::string& path,
    const std::vector<models::Stage<models::ObjectTransform>>& U,
    const std::vector<adjust::ParamFreedom>& U_freedom, std::string* error);

}  // namespace uniat::io

#endif  // UNIAT_IO_MODEL_DATA_H_
