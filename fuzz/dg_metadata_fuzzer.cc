// libFuzzer target: DigitalGlobe/Maxar image metadata (io::ParseDgMetadata),
// then its conversion to the sampled ephemeris of the pushbroom-ephemeris
// model (io::SampledEphemerisFromDg), as a project's "model_data" reads it.

#include <exception>

#include "fuzz_util.h"
#include "io/dg_metadata.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const uniat::io::DgMetadata dg =
        uniat::io::ParseDgMetadata(uniat::fuzz::AsString(data, size), "fuzz.XML");
    uniat::io::SampledEphemerisFromDg(dg);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
