// Writing RPC00B files in the `_RPC.TXT` key: value layout that
// io::ReadRpcFile reads (io/rpc_file.h):
//   LINE_OFF: <v> pixels       SAMP_OFF, LAT_OFF (degrees), LONG_OFF,
//   HEIGHT_OFF (meters), the five scales likewise,
//   LINE_NUM_COEFF_1: <v> .. _20, LINE_DEN_COEFF_*, SAMP_NUM_COEFF_*,
//   SAMP_DEN_COEFF_*          (RPC00B term order)
// every number with 17 significant digits, so that reading it back gives
// the same doubles bit for bit. ERR_BIAS / ERR_RAND are written where
// finite. Pixel convention: RPC00B's (centre of the first pixel (0, 0)).
//
// WriteRpcProject: a block whose images use the "rpc"/"rpc-affine" taking
// model written as a project with each image's RPC in its own file
// <dir>/<image id>_RPC.TXT, named by the inline image's "rpc_file" (its
// "params" keep only the six bias terms, the start values).

#ifndef UNIAT_IO_RPC_WRITER_H_
#define UNIAT_IO_RPC_WRITER_H_

#include <string>
#include <vector>

#include "adjust/block.h"
#include "io/rpc_file.h"

namespace uniat::io {

// The _RPC.TXT text of `rpc`.
std::string RpcText(const RpcFile& rpc);
// Writes RpcText(rpc) to `path`. Throws std::runtime_error if it cannot.
void WriteRpcText(const std::string& path, const RpcFile& rpc);

// The RPC numbers of the 96 parameters of models::RpcModel (the inverse of
// RpcModelParams; the bias terms are not part of the file). Throws
// std::invalid_argument for another count.
RpcFile RpcFileFromModelParams(const std::vector<double>& params);

// WriteProject(dir, block, description), then every "rpc"/"rpc-affine"
// image's RPC to dir/<id>_RPC.TXT and its inline "params" reduced to the
// bias terms with "rpc_file" added. Throws std::runtime_error.
void WriteRpcProject(const std::string& dir, const adjust::Block& block,
                     const std::string& description);

}  // namespace uniat::io

#endif  // UNIAT_IO_RPC_WRITER_H_
