// COLMAP text models: a folder with cameras.txt, images.txt and points3D.txt
// (https://colmap.github.io/format.html; lines starting with '#' are comments).
//
//   cameras.txt   CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt    IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME
//                 POINTS2D[] as (X Y POINT3D_ID), POINT3D_ID -1: no 3-D point
//                 (two lines per image; the second may be empty)
//   points3D.txt  POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID POINT2D_IDX)
//
// COLMAP: x_cam = R(q)·X + t (world to camera, Hamilton quaternion w x y z),
// the camera looks along +z, x_n = x_cam/z_cam, y_n = y_cam/z_cam, distorted
// (x_d, y_d), pixel u = cx + f·x_d, v = cy + f·y_d (v down, the top-left
// pixel's centre at (0.5, 0.5)). The models that are frame + Brown map onto
// uniat's chain exactly (U identity, unit px):
//
//   observed x' = u, y' = −v; camera extent [0, −HEIGHT, WIDTH, 0]
//   R_object_from_image = R(q)ᵀ·diag(1, −1, −1)   (so d = diag(1, −1, −1)·x_cam;
//                         as a quaternion q_ours = (qx, qw, −qz, qy), exactly)
//   X0 = −R(q)ᵀ t,  c = f,  x'_H = cx,  y'_H = −cy
//   Brown: xp_H yp_H = the principal point, k1 = k1_colmap/f², k2 = k2_colmap/f⁴,
//          k3 = 0, p1 = p2_opencv/f, p2 = −p1_opencv/f
//
// (The tangential terms: OpenCV's x_d gets 2 p1 x y + p2 (r² + 2x²) with y
// down; ours x̄ = f·x_n, ȳ = −f·y_n give f·(2 p1 x_n y_n) = −(2 p1/f) x̄ȳ and
// f·p2 (r_n² + 2x_n²) = (p2/f)(r² + 2x̄²), so p1_ours = p2/f, p2_ours = −p1/f;
// the y equation agrees. tests/io/colmap_test.cc proves it against COLMAP's
// formula.)
//
// Camera models: SIMPLE_PINHOLE (f cx cy), PINHOLE (fx fy cx cy; fx = fy to
// 1e-9 relative, f = their mean), SIMPLE_RADIAL (f cx cy k), RADIAL
// (f cx cy k1 k2), OPENCV (fx fy cx cy k1 k2 p1 p2, fx = fy as PINHOLE).
// The pinhole models get no G; the others one Brown G. Every other model
// (FULL_OPENCV, the fisheye models, FOV, ...) is refused.
//
// ReadColmap: one uniat camera per COLMAP camera that an image uses (id =
// CAMERA_ID; an unused camera is dropped with a warning), one image per
// images.txt entry (id = IMAGE_ID; the NAMEs are returned separately), one
// object point per points3D.txt entry (id = POINT3D_ID, X Y Z as start values,
// colour and ERROR not kept). Every POINTS2D entry with a 3-D point becomes an
// observation (σ = 1 px, its line the POINTS2D line of images.txt). Tracks
// must list exactly the POINTS2D entries that refer to their point. Frees c and
// the model's distortion parameters, as COLMAP's bundle adjuster refines them
// by default (the principal point stays fixed). rigs.txt / frames.txt (COLMAP
// ≥ 3.12) are not read: the images are independent (a warning says so).
//
// WriteColmap: the inverse, for blocks of frame (+ one Brown) images in a
// cartesian system with camera unit px. Per camera the model is OPENCV if
// p1 or p2 ≠ 0, else RADIAL if k2 ≠ 0, else SIMPLE_RADIAL if k1 ≠ 0, else
// SIMPLE_PINHOLE. A camera with an extent [xmin, ymin, xmax, ymax] gets
// WIDTH = xmax − xmin, HEIGHT = ymax − ymin (integers to 1e-9 relative are
// taken as such, others rounded up) and its top-left corner (xmin, ymax)
// becomes COLMAP's origin: u = x' − xmin, v = ymax − y', cx = x'_H − xmin,
// cy = ymax − y'_H — an exact translation, the identity for the extents
// ReadColmap makes. A camera without extent (BAL)
// keeps its coordinates (u = x', v = −y'; a BAL principal point 0 gives
// cx = cy = 0, which COLMAP's bundle adjuster accepts) and WIDTH × HEIGHT is
// the size of the bounding box of its observations (at least 1 × 1). Ids:
// CAMERA_ID / IMAGE_ID / POINT3D_ID are the uniat ids when all ids of that kind
// are distinct unsigned integers COLMAP can hold, else 1, 2, 3 ... in block
// order; NAME is the given name or the image id. Points get colour 0 0 0 and
// ERROR = their mean reprojection error (px, −1 if a ray does not project).
// POINTS2D list each image's observations in block order (so a block read
// back has its observations grouped by image). Not represented (silently
// dropped): σ, control/check kinds and reference coordinates, priors,
// free/fixed lists, cameras without images. COLMAP reads cameras.bin etc.
// in preference to the text files: do not write into a folder that holds a
// binary model. Double precision: COLMAP's R·X + t cancels terms of the
// size of the object coordinates (UTM: ~1e-8 px at c/Z ≈ 11 px/m).

#ifndef UNIAT_IO_COLMAP_H_
#define UNIAT_IO_COLMAP_H_

#include <string>
#include <vector>

#include "io/project.h"

namespace uniat::io {

// Reads folder/{cameras,images,points3D}.txt. Throws ReadError
// ("file:line: ..."). `image_names` (optional) receives the NAME of each
// block image, in block order.
Project ReadColmap(const std::string& folder, std::vector<std::string>* image_names);
Project ReadColmap(const std::string& folder);

// Writes the three files into `folder` (created if missing), each atomically,
// after checking the whole block. `image_names`: the NAME of each image
// (block order, no whitespace, distinct); empty: the image ids. Throws
// std::runtime_error ("folder: ...") if the block does not map onto COLMAP.
void WriteColmap(const std::string& folder, const adjust::Block& block,
                 const std::vector<std::string>& image_names);
void WriteColmap(const std::string& folder, const adjust::Block& block);

}  // namespace uniat::io

#endif  // UNIAT_IO_COLMAP_H_
