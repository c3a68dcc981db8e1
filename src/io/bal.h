// BAL (Bundle Adjustment in the Large) problems:
//
//   num_cameras num_points num_observations
//   camera point x y                      (num_observations lines)
//   9 parameters per camera: angle-axis R (3), t (3), f, k1, k2
//   3 coordinates per point
//
// BAL's projection P = R·X + t, p = −P/P_z, pixel = f·(1 + k1|p|² + k2|p|⁴)·p
// maps exactly onto uniat's frame + Brown chain (U identity, unit px):
//   R_object_from_image = R_balᵀ, X0 = −R_balᵀ t, c = f, x'_H = y'_H = 0,
//   k1_ours = k1/f², k2_ours = k2/f⁴, k3 = p1 = p2 = 0.
// Each BAL camera is one image with a camera of its own (f, k1, k2 free).
// Observations get σ = 1 px, so uniat's cost equals BAL's ½Σr². Points
// behind their camera (P_z >= 0) are kept, as Ceres' bundle_adjuster keeps
// them; the reader counts them in a warning.

#ifndef UNIAT_IO_BAL_H_
#define UNIAT_IO_BAL_H_

#include <string>

#include "io/project.h"

namespace uniat::io {

// Throws ReadError ("file:line: ...").
Project ReadBal(const std::string& path);

// Writes a block of frame + Brown images (U identity, one camera per image,
// principal point 0, k3 = p1 = p2 = 0) as BAL, atomically. Throws
// std::runtime_error if the block does not map onto BAL.
void WriteBal(const std::string& path, const adjust::Block& block);

}  // namespace uniat::io

#endif  // UNIAT_IO_BAL_H_
