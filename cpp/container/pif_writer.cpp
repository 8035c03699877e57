// write_pif (see pif.h, docs/format.md §2): streams the tiles after a placeholder index, then
// seeks back to fill in the index, so the maps are never held twice in memory.
#include <algorithm>
#include <cstring>
#include <fstream>

#include "container/pif_format.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void check_writable(const fs::path& path, const CoefficientMaps& maps, const json& meta,
                    int tile_size) {
  std::string where = path.string() + ": cannot write .pif: ";
  if (maps.width < 1 || maps.height < 1 || maps.width > pif::kMaxSide ||
      maps.height > pif::kMaxSide)
    throw Error(where + "image size " + std::to_string(maps.width) + "x" +
                std::to_string(maps.height) + " is outside 1.." + std::to_string(pif::kMaxSide));
  if (maps.lmax < 0 || maps.lmax > pif::kMaxLmax)
    throw Error(where + "l_max " + std::to_string(maps.lmax) + " is outside 0.." +
                std::to_string(pif::kMaxLmax));
  if (maps.channels < 1 || maps.channels > pif::kMaxChannels)
    throw Error(where + std::to_string(maps.channels) + " channels (1.." +
                std::to_string(pif::kMaxChannels) + " allowed)");
  if (maps.data.size() != size_t(maps.channels) * maps.count() * maps.pixels())
    throw Error(where + "coefficient maps hold " + std::to_string(maps.data.size()) +
                " values, their size says " +
                std::to_string(size_t(maps.channels) * maps.count() * maps.pixels()));
  if (tile_size < 1 || tile_size > pif::kMaxTileSize)
    throw Error(where + "tile size " + std::to_string(tile_size) + " is outside 1.." +
                std::to_string(pif::kMaxTileSize));
  if (!meta.is_object()) throw Error(where + "meta must be a JSON object");
}

json header_json(const PifHeader& h) {
  return {{"format", "plenillum-pif"},
          {"width", h.width},
          {"height", h.height},
          {"lmax", h.lmax},
          {"coefficients", sh_count(h.lmax)},
          {"channels", h.channels},
          {"tile_size", h.tile_size},
          {"codec", h.codec},
          {"codec_params", h.codec_params},
          {"sh_basis", "real, orthonormal, Condon-Shortley phase, index l*l+l+m"},
          {"meta", h.meta}};
}

void write_bytes(std::ofstream& out, const std::vector<uint8_t>& bytes) {
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// The codec as it will be written: sizes filled in, steps checked, VQ codebooks trained.
CodecConfig prepare_codec(const CodecConfig& requested, const CoefficientMaps& stored_maps,
                          const fs::path& path) {
  CodecConfig c = requested;
  c.channels = stored_maps.channels;
  c.count = stored_maps.count();
  if (c.kind == CodecKind::dct && int(c.plane_steps.size()) != c.planes())
    throw Error(path.string() + ": cannot write .pif: the dct codec needs " +
                std::to_string(c.planes()) + " plane steps, got " +
                std::to_string(c.plane_steps.size()));
  if (c.kind == CodecKind::vq && c.codebooks.empty()) {
    c.codebooks.resize(c.planes());
#pragma omp parallel for schedule(dynamic)
    for (int p = 0; p < c.planes(); ++p) {
      const float* map = stored_maps.map(p / c.count, p % c.count);
      auto blocks = plane_blocks4(map, stored_maps.width, stored_maps.height);
      c.codebooks[p] = train_codebook(blocks.data(), blocks.size() / 16, 16, {});  // no throw:
    }  // maps of ≥ 1 pixel always give ≥ 1 block, and 256 entries are in range
  }
  return c;
}

// The maps in the codec's colour space (a copy only when that is not RGB).
const CoefficientMaps& stored_colour(const CoefficientMaps& maps, ColorSpace color,
                                     CoefficientMaps& scratch) {
  if (color == ColorSpace::rgb || maps.channels != 3) return maps;
  scratch = maps;
  for (int k = 0; k < maps.count(); ++k)
    transform_planes(forward_matrix(color), scratch.map(0, k), scratch.map(1, k),
                     scratch.map(2, k), maps.pixels());
  return scratch;
}

}  // namespace

PifWriteReport write_pif(const fs::path& path, const CoefficientMaps& maps, const json& meta,
                         const PifWriteOptions& options) {
  check_writable(path, maps, meta, options.tile_size);
  CoefficientMaps scratch;
  const CoefficientMaps& src = stored_colour(maps, options.codec.color, scratch);
  const CodecConfig codec = prepare_codec(options.codec, src, path);
  PifHeader h;
  h.width = maps.width;
  h.height = maps.height;
  h.lmax = maps.lmax;
  h.channels = maps.channels;
  h.tile_size = options.tile_size;
  h.codec = to_string(codec.kind);
  h.codec_params = codec.to_json();
  const bool has_codebooks = codec.kind == CodecKind::vq;
  const bool has_depth = !options.depth.empty();
  if (has_depth && options.depth.size() != maps.pixels())
    throw Error(path.string() + ": cannot write .pif: the depth holds " +
                std::to_string(options.depth.size()) + " values for " +
                std::to_string(maps.pixels()) + " pixels");
  json sections = json::array();
  if (has_codebooks) sections.push_back("vq_codebooks");
  if (has_depth) sections.push_back("depth");
  if (!sections.empty()) h.codec_params["sections"] = sections;
  // Constant pixels are found on the whole image first, so the header can count them.
  const std::vector<uint8_t> constant =
      constant_pixel_flags(maps, options.constant_fraction);
  uint64_t constant_count = 0;
  for (uint8_t f : constant) constant_count += f;
  if (options.constant_fraction > 0)
    h.codec_params["constant_pixels"] = {{"threshold", options.constant_fraction},
                                         {"count", constant_count}};
  h.meta = meta;
  std::string text = header_json(h).dump();
  const int tiles = h.tile_count();
  const int entries = tiles + int(sections.size());

  std::vector<uint8_t> head(pif::kMagic, pif::kMagic + 8);
  pif::put_u32(head, kPifVersion);
  pif::put_u32(head, uint32_t(text.size()));
  head.insert(head.end(), text.begin(), text.end());
  pif::put_u32(head, pif::crc32_of(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  const uint64_t count_at = head.size();
  pif::put_u64(head, uint64_t(entries));
  const uint64_t index_bytes = pif::kIndexEntryBytes * entries;

  PifWriteReport report;
  report.tiles = tiles;
  report.constant_pixels = constant_count;
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot create file");
    write_bytes(out, head);
    write_bytes(out, std::vector<uint8_t>(index_bytes + 4, 0));  // filled in below

    std::vector<uint8_t> index(head.begin() + count_at, head.end());  // the count, then entries
    uint64_t offset = head.size() + index_bytes + 4;
    auto append = [&](const std::vector<uint8_t>& payload) {
      pif::put_u64(index, offset);
      pif::put_u64(index, payload.size());
      pif::put_u32(index, pif::crc32_of(payload));
      pif::put_u32(index, 0);  // flags, reserved
      write_bytes(out, payload);
      offset += payload.size();
    };
    // Tiles are coded in parallel a batch at a time (bounded memory) and written in order.
    const int batch = 16;
    std::vector<std::vector<uint8_t>> payloads(batch);
    std::vector<int> stored(batch);
    for (int t0 = 0; t0 < tiles; t0 += batch) {
      const int n = std::min(batch, tiles - t0);
      std::string failure;  // an exception must not leave an OpenMP region
#pragma omp parallel for schedule(dynamic)
      for (int i = 0; i < n; ++i) {
        try {
          const PifTileRect rect = h.tile_rect(t0 + i);
          std::vector<float> planes = pif::tile_planes(src, rect, src.count());
          const pif::TileMask mask = pif::tile_mask(constant, h.width, rect);
          pif::zero_constant_pixels(planes.data(), src.channels, src.count(), mask);
          const size_t pixels = size_t(rect.width) * rect.height;
          stored[i] = pif::adaptive_count(planes, src.channels, src.lmax, pixels,
                                          options.order_energy_fraction);
          if (size_t(mask.count) == pixels) stored[i] = std::min(stored[i], 1);
          payloads[i] = pif::encode_tile(planes, rect, stored[i], codec, mask);
        } catch (const std::exception& e) {
#pragma omp critical
          failure = "tile " + std::to_string(t0 + i) + ": " + e.what();
        }
      }
      if (!failure.empty()) throw Error(path.string() + ": cannot write .pif: " + failure);
      for (int i = 0; i < n; ++i) {
        const PifTileRect rect = h.tile_rect(t0 + i);
        const size_t pixels = size_t(rect.width) * rect.height;
        report.reduced_order_tiles += stored[i] < src.count() ? 1 : 0;
        report.empty_tiles += stored[i] == 0 ? 1 : 0;
        report.coefficients_stored += uint64_t(stored[i]) * pixels;
        report.coefficients_full += uint64_t(src.count()) * pixels;
        append(payloads[i]);
        payloads[i] = {};
      }
    }
    if (has_codebooks) append(pif::encode_codebooks(codec.codebooks));
    if (has_depth) {
      std::vector<uint8_t> bytes;
      bytes.reserve(options.depth.size() * 4);
      for (float d : options.depth) {
        uint32_t u;
        std::memcpy(&u, &d, 4);
        pif::put_u32(bytes, u);
      }
      append(bytes);
    }
    pif::put_u32(index, pif::crc32_of(index));
    out.seekp(std::streamoff(count_at));
    write_bytes(out, index);
    out.close();
    if (!out) throw Error(path.string() + ": write failed (disk full?)");
    report.bytes = offset;
  });
  return report;
}

}  // namespace plenillum
