// PhotoModeler projects as DBAT exports them (the "PhotoModeler export text
// file" its loadpm reads; Börlin & Grussenmeyer, DBAT): a header, one block
// per photo, control points, object points and marked image points, blocks
// separated by blank lines (docs/FORMATS.md "PhotoModeler export"). An
// optional separate control file in DBAT's layout, `id, name, X, Y, Z[, σ |
// σX, σY, σZ]` (comma- or blank-separated, '#' comments; no σ: fixed, σ = 0).
//
// The block it gives: one camera (the export's default camera, unit mm),
// frame F with ω φ κ as exported (PhotoModeler writes κ φ ω, same rotation
// R = R_ω·R_φ·R_κ), and the lens model G (`lens_model`, by default the
// backward Brown PhotoModeler uses) with the export's K1 K2 K3 P1 P2 as
// they are (PhotoModeler's backward model is ours, sign for sign: DBAT's
// model 3 on camcal converges to k1 = +0.0045886 from K1 = +0.00498); a
// forward lens model starts from −K, −P. Image coordinates: marked points (x right, y
// down, px) become mm with y up, x = col·s, y = −row·s, s = the format
// height / image height (px), as DBAT does; the principal point (xp, −yp);
// the two pixel sizes' ratio goes to the lens model's `aspect`, as
// psx/psy − 1, where it has one. Marked point σ are in px.

#ifndef UNIAT_IO_PHOTOMODELER_H_
#define UNIAT_IO_PHOTOMODELER_H_

#include <string>

#include "io/project.h"

namespace uniat::io {

struct PhotoModelerOptions {
  // A separate control file (DBAT's layout, above); empty: the export's
  // control block only. A point in both takes the file's values.
  std::string control_file;
  // The camera's image correction G (registry name): a backward model
  // reproduces PhotoModeler and DBAT's models 1–5, "brown" DBAT's model −1.
  std::string lens_model = "brown-backward";
  // Which interior orientation the adjustment frees:
  //   kExport  the export's: parameters with σ > 0 free, their σ priors
  //            where the block carries them (c, xp_H, yp_H), others fixed;
  //   kAll     c, the principal point and every lens parameter (the
  //            self-calibration DBAT runs on a calibration project);
  //   kFixed   none.
  enum class Interior { kExport, kAll, kFixed };
  Interior interior = Interior::kExport;
};

// Parses "export", "all", "fixed"; false otherwise.
bool ParseInterior(const std::string& text, PhotoModelerOptions::Interior* interior);

// Reads the export (and the control file); throws ReadError (file:line) on
// a missing block, a short or non-numeric row, an unknown photo or point,
// a duplicate, a σ < 0.
Project ReadPhotoModeler(const std::string& path, const PhotoModelerOptions& options = {});

}  // namespace uniat::io

#endif  // UNIAT_IO_PHOTOMODELER_H_
