// describe_pif (see pif.h): what a .pif holds, from its header and index alone.
#include <algorithm>

#include "container/pif_format.h"

namespace plenillum {

using nlohmann::json;

json describe_pif(const PifReader& reader) {
  const PifHeader& h = reader.header();
  std::vector<uint64_t> sizes;
  uint64_t payload = 0, sections = 0;
  for (size_t t = 0; t < reader.index().size(); ++t) {
    const PifTileEntry& e = reader.index()[t];
    payload += e.size;
    if (int(t) < h.tile_count()) sizes.push_back(e.size);
    else sections += e.size;
  }
  std::sort(sizes.begin(), sizes.end());
  json tile_bytes = json::object();
  if (!sizes.empty()) {
    size_t n = sizes.size();
    double median = n % 2 ? double(sizes[n / 2]) : 0.5 * (sizes[n / 2 - 1] + sizes[n / 2]);
    tile_bytes = {{"min", sizes.front()}, {"median", median}, {"max", sizes.back()}};
  }
  const uint64_t index_start =
      reader.payload_start() - 4 - 8 - pif::kIndexEntryBytes * reader.index().size();
  const uint64_t raw = uint64_t(4) * h.channels * sh_count(h.lmax) * h.width * h.height;
  return {{"file_size", reader.file_size()},
          {"version", kPifVersion},
          {"codec", h.codec},
          {"codec_params", h.codec_params},
          {"width", h.width},
          {"height", h.height},
          {"channels", h.channels},
          {"lmax", h.lmax},
          {"coefficients", sh_count(h.lmax)},
          {"tile_size", h.tile_size},
          {"tiles_x", h.tiles_x()},
          {"tiles_y", h.tiles_y()},
          {"tile_count", sizes.size()},
          {"bytes",
           {{"fixed_and_header", index_start},
            {"index", reader.payload_start() - index_start},
            {"payload", payload},
            {"sections", sections},
            {"overhead", reader.file_size() - payload},
            {"float32_maps", raw}}},
          {"tile_bytes", tile_bytes},
          {"meta", h.meta}};
}

}  // namespace plenillum
