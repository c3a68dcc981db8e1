// The project file (JSON; docs/FORMATS.md): object system (U), cameras (F and
// G with their parameters), images, object points and the segment-table
// settings. Bulk tables (points, images) may be separate text files, named
// relative to the project file.
//
// Parameters are named as the models name them (`uniat` lists them); values
// of parameters whose unit is rad are read in the file's `angle_unit`
// (deg, gon or rad). A taking model with a quaternion (qw qx qy qz) takes
// omega phi kappa instead. A correction parameter with the name of a taking
// model parameter (Brown's xp_H, yp_H) takes the camera's value unless it is
// given itself.
//
// For an adjustment: "observations" (table `image point x y [σx σy]`, σ
// defaulting to the camera's "sigma"), "control" (table `point X Y Z σX σY
// σZ [check]`), "gnss" (table `image X0 Y0 Z0 σX σY σZ`), "attitude" (table
// `image omega phi kappa σω σφ σκ`, angle unit of the file), "priors" (table
// `image param value σ`: a prior on any free parameter of the image's taking
// model, in the file's units; the projection centre's parameters as a
// complete triple in X̄ like "gnss", σ in m along x), "free"/"fixed"
// lists on cameras, images and object-system transforms, and "adjustment"
// settings.

#ifndef UNIAT_IO_PROJECT_H_
#define UNIAT_IO_PROJECT_H_

#include <array>
#include <string>
#include <vector>

#include "adjust/adjustment.h"
#include "adjust/block.h"
#include "models/registry.h"
#include "models/rotation_convention.h"

namespace uniat::io {

enum class AngleUnit { kRad, kDeg, kGon };
// Radians per unit.
double RadiansPer(AngleUnit unit);
bool ParseAngleUnit(const std::string& text, AngleUnit* unit);

// The parameters of F that hold its projection centre (those
// TakingModel::SetProjectionCentre moves): (*index)[a] holds axis a of the
// centre (frame: X0 Y0 Z0; pushbroom: C0x C0y C0z), each a coordinate of it
// (∂centre/∂p a unit vector). False if F has no centre of three such
// parameters (RPC), or where the centre comes from the image's data
// (pushbroom-ephemeris: its dX dY dZ are corrections). The "gnss" and
// "priors" tables give them in X̄.
bool CentreParams(const models::TakingModel& F, const std::vector<double>& params,
                  std::array<int, 3>* index);

struct Project {
  std::string path;  // the project file
  AngleUnit angle_unit = AngleUnit::kDeg;
  // "rotation": the convention of every ω φ κ in the files (images, attitude).
  models::RotationConvention rotation = models::RotationConvention::kOmegaPhiKappa;
  adjust::Block block;
  // "reference_object_system": the map grid the coordinates are given in
  // (optional): U's defaults take the latitude from it, and the report says
  // how far the block's object system differs from it.
  std::vector<models::Stage<models::ObjectTransform>> reference_object_system;
  // The "adjustment" settings of the file (command-line flags override them).
  adjust::AdjustOptions adjust_options;
  // The files the project was read from (outputs never overwrite them).
  std::vector<std::string> input_files;
  // Things the reader dropped or doubts, one line each ("file:line: ...").
  std::vector<std::string> warnings;
};

// Reads and validates a project; throws ReadError ("file:line: ...").
Project ReadProject(const std::string& path,
                    const models::ModelRegistry& registry = models::DefaultRegistry());

// The same from JSON text (`path` names it in errors and anchors relative
// table paths).
Project ParseProject(const std::string& text, const std::string& path,
                     const models::ModelRegistry& registry = models::DefaultRegistry());

}  // namespace uniat::io

#endif  // UNIAT_IO_PROJECT_H_
