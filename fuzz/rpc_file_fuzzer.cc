// libFuzzer target: RPC files (io::ParseRpcText, every layout: key/value
// text, .RPB, DigitalGlobe XML, DIMAP XML), then the parameters the "rpc"
// model takes from them (io::RpcModelParams).

#include <exception>

#include "fuzz_util.h"
#include "io/rpc_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const uniat::io::RpcFile rpc =
        uniat::io::ParseRpcText(uniat::fuzz::AsString(data, size), "fuzz_RPC.TXT");
    uniat::io::RpcModelParams(rpc);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
