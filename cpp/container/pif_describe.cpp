// describe_pif (see pif.h): what a .pif holds, from its header and index alone.
#include <algorithm>
#include <cmath>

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
  // Each section's bytes by name (depth, shadow layer, codebooks), in index order.
  json by_section = json::object();
  const json names = h.codec_params.value("sections", json::array());
  for (size_t i = 0; i < names.size(); ++i) {
    const size_t entry = size_t(h.tile_count()) + i;
    if (entry < reader.index().size()) by_section[names[i].get<std::string>()] = reader.index()[entry].size;
  }
  json tile_bytes = json::object();
  if (!sizes.empty()) {
    size_t n = sizes.size();
    double median = n % 2 ? double(sizes[n / 2]) : 0.5 * (sizes[n / 2 - 1] + sizes[n / 2]);
    tile_bytes = {{"min", sizes.front()}, {"median", median}, {"max", sizes.back()}};
  }
  const uint64_t index_start =
      reader.payload_start() - 4 - 8 - pif::kIndexEntryBytes * reader.index().size();
  // Checked by the reader: an object with a threshold, when present.
  const json constant = h.codec_params.value("constant_pixels", json::object());
  const uint64_t raw = uint64_t(4) * h.channels * sh_count(h.lmax) * h.width * h.height;
  return {{"file_size", reader.file_size()},
          {"version", reader.version()},
          {"constant_threshold", constant.value("threshold", 0.0)},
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
            {"by_section", by_section},
            {"overhead", reader.file_size() - payload},
            {"float32_maps", raw}}},
          {"tile_bytes", tile_bytes},
          {"meta", h.meta}};
}

namespace {

// Bytes each of a tile's planes takes ([c][k < stored]); the tile header and mask not counted.
std::vector<double> plane_bytes(const pif::TilePayload& tile, const PifTileRect& rect,
                                const CodecConfig& codec, const std::string& where) {
  const int stored = tile.header.stored;
  const size_t n = size_t(codec.channels) * stored, body = tile.body_size;
  std::vector<double> out(n, n ? double(body) / n : 0.0);  // raw and vq: every plane alike
  if (codec.kind != CodecKind::dct || n == 0) return out;
  const DctSettings s = dct_settings_for(codec, stored);
  auto stream = dct_unpack(tile.body, body, int(n), rect.width, rect.height, where);
  auto counts = dct_stream_plane_bytes(stream, int(n), rect.width, rect.height, s, where);
  double total = 0;
  for (size_t v : counts) total += double(v);
  for (size_t p = 0; p < n; ++p) out[p] = total > 0 ? double(body) * counts[p] / total : 0.0;
  return out;
}

}  // namespace

uint64_t count_constant_pixels(PifReader& reader) {
  const PifHeader& h = reader.header();
  if (!h.codec_params.contains("constant_pixels") || h.lmax == 0) return 0;
  uint64_t n = 0;
  for (int t = 0; t < h.tile_count(); ++t) {
    const std::string where = "tile " + std::to_string(t) + " of " + reader.path().string();
    std::vector<uint8_t> payload = reader.read_payload(t);
    const PifTileRect rect = h.tile_rect(t);
    const pif::TilePayload tile =
        pif::split_tile_payload(payload.data(), payload.size(), rect, reader.codec(), where);
    n += tile.header.stored <= 1 ? uint64_t(rect.width) * rect.height : uint64_t(tile.mask.count);
  }
  return n;
}

json describe_pif_contents(PifReader& reader) {
  const PifHeader& h = reader.header();
  const CodecConfig& codec = reader.codec();
  std::vector<double> by_band(h.lmax + 1, 0.0), by_channel(h.channels, 0.0);
  std::vector<int> stored_counts;
  uint64_t mask_bytes = 0, masked_pixels = 0, masked_tiles = 0;
  for (int t = 0; t < h.tile_count(); ++t) {
    const std::string where = "tile " + std::to_string(t) + " of the file";
    std::vector<uint8_t> payload = reader.read_payload(t);
    const PifTileRect rect = h.tile_rect(t);
    const pif::TilePayload tile =
        pif::split_tile_payload(payload.data(), payload.size(), rect, codec, where);
    const int stored = tile.header.stored;
    stored_counts.push_back(stored);
    mask_bytes += uint64_t(tile.body - payload.data()) - pif::kTileHeaderBytes;
    masked_pixels += tile.mask.count;
    masked_tiles += tile.mask.empty() ? 0 : 1;
    auto bytes = plane_bytes(tile, rect, codec, where);
    for (int c = 0; c < h.channels; ++c)
      for (int k = 0; k < stored; ++k) {
        int l = int(std::sqrt(double(k)));
        by_band[l] += bytes[size_t(c) * stored + k];
        by_channel[c] += bytes[size_t(c) * stored + k];
      }
  }
  std::sort(stored_counts.begin(), stored_counts.end());
  return {{"bytes_by_band", by_band},
          {"bytes_by_channel", by_channel},
          {"stored_channels", to_string(codec.color)},
          {"stored_coefficients",
           {{"min", stored_counts.empty() ? 0 : stored_counts.front()},
            {"median", stored_counts.empty() ? 0 : stored_counts[stored_counts.size() / 2]},
            {"max", stored_counts.empty() ? 0 : stored_counts.back()}}},
          {"constant_masks",
           {{"tiles", masked_tiles}, {"pixels", masked_pixels}, {"bytes", mask_bytes}}},
          {"exact", codec.kind != CodecKind::dct}};
}

}  // namespace plenillum
