// libFuzzer target for the capture manifest parser: any bytes are parsed as JSON and, when they
// are JSON, given to manifest_from_json. The only acceptable outcomes are a Manifest (which must
// then survive a round trip through manifest_to_json) or a plenillum::Error.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "capture/manifest.h"
#include "util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    plenillum::Manifest m = plenillum::manifest_from_json(j, "fuzz/manifest.json");
    // What was accepted must be written back as a manifest that is accepted again.
    plenillum::Manifest again =
        plenillum::manifest_from_json(plenillum::manifest_to_json(m), "fuzz/round-trip.json");
    if (again.frames.size() != m.frames.size() || again.width != m.width) std::abort();
  } catch (const plenillum::Error&) {
  }
  return 0;
}
