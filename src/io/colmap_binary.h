// COLMAP binary models: cameras.bin, images.bin, points3D.bin
// (https://colmap.github.io/format.html#binary-file-format; little-endian):
//
//   cameras.bin   uint64 n; n × {uint32 CAMERA_ID, int32 MODEL_ID, uint64 WIDTH,
//                 uint64 HEIGHT, double PARAMS[the model's count]}
//   images.bin    uint64 n; n × {uint32 IMAGE_ID, double QW QX QY QZ TX TY TZ,
//                 uint32 CAMERA_ID, char NAME[] (NUL-terminated), uint64 m,
//                 m × {double X, double Y, uint64 POINT3D_ID (2^64−1: none)}}
//   points3D.bin  uint64 n; n × {uint64 POINT3D_ID, double X Y Z, uint8 R G B,
//                 double ERROR, uint64 m, m × {uint32 IMAGE_ID, uint32 POINT2D_IDX}}
//
// Model ids: 0 SIMPLE_PINHOLE, 1 PINHOLE, 2 SIMPLE_RADIAL, 3 RADIAL,
// 4 OPENCV, 5 OPENCV_FISHEYE, 6 FULL_OPENCV, 7 FOV, 8 SIMPLE_RADIAL_FISHEYE,
// 9 RADIAL_FISHEYE, 10 THIN_PRISM_FISHEYE, 11 RAD_TAN_THIN_PRISM_FISHEYE.
//
// The binary files are transcoded to and from COLMAP's text files exactly
// (every double with 17 significant digits, so binary → text → binary gives
// the same bytes), and the block comes from the text reader (colmap.h: the
// same camera models, checks and conventions). Errors name the binary file
// and the byte offset of the record at fault ("images.bin:1234: ..."):
// a truncated file, an unknown model id, a count that the remaining bytes
// cannot hold (no allocation trusts a count), a NAME without its NUL or
// with blanks, trailing bytes; and the text reader's own findings, mapped
// back to the record's offset.

#ifndef UNIAT_IO_COLMAP_BINARY_H_
#define UNIAT_IO_COLMAP_BINARY_H_

#include <string>
#include <vector>

#include "io/project.h"

namespace uniat::io {

// Reads folder/{cameras,images,points3D}.bin. Throws ReadError.
Project ReadColmapBinary(const std::string& folder, std::vector<std::string>* image_names = nullptr);

// Writes folder/{cameras,images,points3D}.bin for a block WriteColmap can
// write (its checks and choices). Throws std::runtime_error.
void WriteColmapBinary(const std::string& folder, const adjust::Block& block,
                       const std::vector<std::string>& image_names = {});

// Exact transcoding between the two layouts (folders; the target's three
// files written atomically). Throw ReadError for a malformed input.
void ColmapBinaryToText(const std::string& binary_folder, const std::string& text_folder);
void ColmapTextToBinary(const std::string& text_folder, const std::string& binary_folder);

}  // namespace uniat::io

#endif  // UNIAT_IO_COLMAP_BINARY_H_
