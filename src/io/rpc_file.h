// RPC00B files: the rational polynomial coefficients of one image, read from
// the layouts satellite vendors deliver, into the parameters of the "rpc"
// taking model (models/taking/rpc_model.h).
//
// Formats (detected from the content, not the file name):
//   kKeyValueText   `_RPC.TXT` / `_rpc.txt` (IKONOS, Planet, SkySat, GDAL):
//                   one `KEY: value [unit]` or `KEY=value` per line, the
//                   coefficients as LINE_NUM_COEFF_1 .. _20 (one a line) or as
//                   LINE_NUM_COEFF: c1 c2 .. c20 (one line, GDAL's layout).
//   kRpb            DigitalGlobe/Maxar .RPB: `lineOffset = 1234;`,
//                   `lineNumCoef = (c1, c2, .., c20);` in BEGIN_GROUP = IMAGE.
//   kDigitalGlobeXml DigitalGlobe/Maxar XML (<isd>): <RPB><IMAGE> with
//                   LINEOFFSET .. HEIGHTSCALE and LINENUMCOEF (20 numbers);
//                   the image size from <IMD><NUMROWS>/<NUMCOLUMNS>.
//   kDimapXml       Pléiades / SPOT 6-7 DIMAP v2 RPC (<Dimap_Document>,
//                   <Rational_Function_Model><Global_RFM>): the INVERSE model
//                   (ground -> image, <Inverse_Model>, DIMAP v3
//                   <GroundtoImage_Values>), offsets/scales from <RFM_Validity>.
// Anything else (an XML of another kind, e.g. a GDAL .vrt) is refused with
// "unsupported RPC file".
//
// Pixel convention (every format): RPC00B's, the centre of the first
// (top-left) pixel is (line, sample) = (0, 0); GDAL uses the same for RPCs
// (its pixel/line = sample/line + 0.5 in its pixel-corner raster frame).
// Text, RPB and DigitalGlobe XML already use it. DIMAP counts pixels from 1
// (the centre of the first pixel is (1, 1); FIRST_ROW/FIRST_COL of the
// validity domain): the reader subtracts that origin from LINE_OFF and
// SAMP_OFF (as GDAL and rpcm do) and records it in pixel_origin_*.
//
// Errors: ReadError "file:line: what is wrong" for a missing term, a wrong
// number of coefficients, a non-numeric or non-finite value, a duplicate key,
// a zero scale, an offset or scale outside its physical range
// (CheckRpcScalar) or malformed XML; "file: ..." (no line) when a whole key
// is absent from the file.

#ifndef UNIAT_IO_RPC_FILE_H_
#define UNIAT_IO_RPC_FILE_H_

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace uniat::io {

enum class RpcFormat { kKeyValueText, kRpb, kDigitalGlobeXml, kDimapXml };
const char* RpcFormatName(RpcFormat format);

struct RpcFile {
  // RPC00B numbers, in the pixel convention above (centre of the first pixel
  // at (0, 0)), degrees and metres.
  double line_off = 0.0, samp_off = 0.0;        // px
  double lat_off = 0.0, long_off = 0.0;         // deg
  double height_off = 0.0;                      // m
  double line_scale = 1.0, samp_scale = 1.0;    // px
  double lat_scale = 1.0, long_scale = 1.0;     // deg
  double height_scale = 1.0;                    // m
  std::array<double, 20> line_num{}, line_den{}, samp_num{}, samp_den{};  // RPC00B order

  // Metadata.
  std::string source;  // the path read
  RpcFormat format = RpcFormat::kKeyValueText;
  int image_rows = 0, image_cols = 0;  // image size (px) where the file gives it, else 0
  // What was subtracted from the file's LINE_OFF / SAMP_OFF to reach the
  // (0, 0) convention (DIMAP: 1; others 0).
  double pixel_origin_line = 0.0, pixel_origin_sample = 0.0;
  // The vendor's error estimates (ERR_BIAS, ERR_RAND; m for text/RPB/
  // DigitalGlobe), NaN where absent. Informative only.
  double err_bias = std::numeric_limits<double>::quiet_NaN();
  double err_rand = std::numeric_limits<double>::quiet_NaN();
};

// The physical range of RPC00B offset or scale k (0..9 in RpcFile / model
// order: LINE_OFF SAMP_OFF LAT_OFF LONG_OFF HEIGHT_OFF LINE_SCALE SAMP_SCALE
// LAT_SCALE LONG_SCALE HEIGHT_SCALE; degrees, metres, px). False, with why
// ("must be > 0 (m), got -750"), outside it:
//   every value finite; |LAT_OFF| <= 90; LONG_OFF in [-180, 360] (0..360 is
//   used too); |HEIGHT_OFF| <= 100 km; LINE_SCALE, SAMP_SCALE > 0;
//   0 < |LAT_SCALE| <= 90, 0 < |LONG_SCALE| <= 180 (negative scales only
//   flip the normalised axis, and Planet's L1B products have LAT_SCALE < 0);
//   0 < HEIGHT_SCALE <= 100 km.
bool CheckRpcScalar(int k, double value, std::string* why);

// Reads any supported layout. Throws ReadError.
RpcFile ReadRpcFile(const std::string& path);
// The same from text already in memory; `path` names it in errors.
RpcFile ParseRpcText(const std::string& text, const std::string& path);

// The 96 parameters of models::RpcModel ("rpc"/"rpc-affine"), in its order:
// the six bias terms at `bias` (default zero), then the 90 RPC numbers.
std::vector<double> RpcModelParams(const RpcFile& rpc,
                                   const std::array<double, 6>& bias = {});

}  // namespace uniat::io

#endif  // UNIAT_IO_RPC_FILE_H_
