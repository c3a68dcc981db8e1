// Writes a block as a project (project.json and its tables), e.g. what
// `uniat simulate` generates. Frame-like taking models only need X0 Y0 Z0
// and a quaternion per image (written as omega phi kappa in deg); camera
// parameters and corrections come from the first image of each camera.

#ifndef UNIAT_IO_PROJECT_WRITER_H_
#define UNIAT_IO_PROJECT_WRITER_H_

#include <string>

#include "adjust/block.h"
#include "models/rotation_convention.h"

namespace uniat::io {

// Writes dir/project.json, images.txt, points.txt, observations.txt and,
// when the block has them, control.txt, gnss.txt (priors on a frame's X0 Y0
// Z0, as the centre in X̄) and priors.txt (every other prior, in the file's
// units: angles in deg, other centre triples such as a pushbroom's C0 in X̄).
// `description` goes into the project file. Throws std::runtime_error (and
// writes no file) for priors the files cannot carry: on a parameter the
// model lacks, or on part of a projection centre.
// The image table's angles follow `rotation` (models/rotation_convention.h;
// written as the project's "rotation" unless it is omega-phi-kappa).
void WriteProject(const std::string& dir, const adjust::Block& block, const std::string& description,
                  models::RotationConvention rotation = models::RotationConvention::kOmegaPhiKappa);

// Writes the true values: dir/truth_images.txt (id X0 Y0 Z0 omega phi kappa,
// deg; no row, but a comment, for images without a centre and rotation of
// their own: RPC, pushbroom), dir/truth_images.json (every parameter of the
// images the table cannot carry), dir/truth_points.txt (id X Y Z kind) and
// dir/truth_cameras.json.
void WriteTruth(const std::string& dir, const adjust::Block& truth);

}  // namespace uniat::io

#endif  // UNIAT_IO_PROJECT_WRITER_H_
