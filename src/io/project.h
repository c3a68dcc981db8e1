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

#ifndef UNIAT_IO_PROJECT_H_
#define UNIAT_IO_PROJECT_H_

#include <string>

#include "adjust/block.h"
#include "models/registry.h"

namespace uniat::io {

enum class AngleUnit { kRad, kDeg, kGon };
// Radians per unit.
double RadiansPer(AngleUnit unit);
bool ParseAngleUnit(const std::string& text, AngleUnit* unit);

struct Project {
  std::string path;  // the project file
  AngleUnit angle_unit = AngleUnit::kDeg;
  adjust::Block block;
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
