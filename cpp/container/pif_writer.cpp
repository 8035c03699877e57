// write_pif and write_pif_streamed (see pif.h, pif_stream.h, docs/format.md §2): the header and
// a placeholder index, then the tiles as they are coded, then the sections, then the index is
// filled in by seeking back, so the maps are never held twice in memory.
#include <algorithm>
#include <cstring>
#include <fstream>

#include "container/depth_codec.h"
#include "container/pif_format.h"
#include "container/pif_stream.h"
#include "container/static_layer_codec.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void check_writable(const fs::path& path, const PifStreamSpec& s) {
  std::string where = path.string() + ": cannot write .pif: ";
  if (s.width < 1 || s.height < 1 || s.width > pif::kMaxSide || s.height > pif::kMaxSide)
    throw Error(where + "image size " + std::to_string(s.width) + "x" +
                std::to_string(s.height) + " is outside 1.." + std::to_string(pif::kMaxSide));
  if (s.lmax < 0 || s.lmax > pif::kMaxLmax)
    throw Error(where + "l_max " + std::to_string(s.lmax) + " is outside 0.." +
                std::to_string(pif::kMaxLmax));
  if (s.channels < 1 || s.channels > pif::kMaxChannels)
    throw Error(where + std::to_string(s.channels) + " channels (1.." +
                std::to_string(pif::kMaxChannels) + " allowed)");
  const int tile_size = s.options.tile_size;
  if (tile_size < 1 || tile_size > pif::kMaxTileSize)
    throw Error(where + "tile size " + std::to_string(tile_size) + " is outside 1.." +
                std::to_string(pif::kMaxTileSize));
  if (!s.meta.is_object()) throw Error(where + "meta must be a JSON object");
  if (!s.options.depth.empty() && s.options.depth.size() != size_t(s.width) * s.height)
    throw Error(where + "the depth holds " + std::to_string(s.options.depth.size()) +
                " values for " + std::to_string(size_t(s.width) * s.height) + " pixels");
  if (!s.options.static_layer.empty() &&
      s.options.static_layer.size() != size_t(s.width) * s.height * 3)
    throw Error(where + "the static layer holds " + std::to_string(s.options.static_layer.size()) +
                " values for " + std::to_string(size_t(s.width) * s.height) + " RGB pixels");
}

void check_maps_size(const fs::path& path, const CoefficientMaps& maps) {
  if (maps.data.size() != size_t(maps.channels) * maps.count() * maps.pixels())
    throw Error(path.string() + ": cannot write .pif: coefficient maps hold " +
                std::to_string(maps.data.size()) + " values, their size says " +
                std::to_string(size_t(maps.channels) * maps.count() * maps.pixels()));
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

// The codec as it will be written: sizes filled in and dct steps checked.
CodecConfig prepare_codec(const CodecConfig& requested, int channels, int count,
                          const fs::path& path) {
  CodecConfig c = requested;
  c.channels = channels;
  c.count = count;
  if (c.kind == CodecKind::dct && int(c.plane_steps.size()) != c.planes())
    throw Error(path.string() + ": cannot write .pif: the dct codec needs " +
                std::to_string(c.planes()) + " plane steps, got " +
                std::to_string(c.plane_steps.size()));
  if (c.kind == CodecKind::vq && int(c.codebooks.size()) != c.planes())
    throw Error(path.string() + ": cannot write .pif: the vq codec needs " +
                std::to_string(c.planes()) + " codebooks, got " +
                std::to_string(c.codebooks.size()));
  return c;
}

// One codebook per plane of the maps in the codec's colour space, trained on the whole plane.
std::vector<VqCodebook> train_codebooks(const CoefficientMaps& maps, ColorSpace color) {
  CoefficientMaps scratch;
  const CoefficientMaps* src = &maps;
  if (color != ColorSpace::rgb && maps.channels == 3) {
    scratch = maps;
    for (int k = 0; k < maps.count(); ++k)
      transform_planes(forward_matrix(color), scratch.map(0, k), scratch.map(1, k),
                       scratch.map(2, k), maps.pixels());
    src = &scratch;
  }
  const int count = maps.count(), planes = maps.channels * count;
  std::vector<VqCodebook> books(planes);
#pragma omp parallel for schedule(dynamic)
  for (int p = 0; p < planes; ++p) {
    auto blocks = plane_blocks4(src->map(p / count, p % count), src->width, src->height);
    books[p] = train_codebook(blocks.data(), blocks.size() / 16, 16, {});  // no throw: maps
  }  // of ≥ 1 pixel always give ≥ 1 block, and 256 entries are in range
  return books;
}

// A tile's planes [c][k][y][x] in the codec's colour space, from a region of the maps.
std::vector<float> stored_tile_planes(const CoefficientMaps& region, const PifTileRect& local,
                                      ColorSpace color) {
  std::vector<float> planes = pif::tile_planes(region, local, region.count());
  if (color == ColorSpace::rgb || region.channels != 3) return planes;
  const size_t pixels = size_t(local.width) * local.height, count = region.count();
  for (size_t k = 0; k < count; ++k)
    transform_planes(forward_matrix(color), planes.data() + k * pixels,
                     planes.data() + (count + k) * pixels, planes.data() + (2 * count + k) * pixels,
                     pixels);
  return planes;
}

}  // namespace

PifTileSink::PifTileSink(const fs::path& path, const PifHeader& header, const CodecConfig& codec,
                         const PifWriteOptions& options, int batch, std::ofstream& out,
                         uint64_t offset)
    : path_(path), h_(header), codec_(codec), options_(options), batch_(std::max(batch, 1)),
      out_(out), offset_(offset), seen_(header.tile_count(), false) {
  report_.tiles = header.tile_count();
}

void PifTileSink::append(const std::vector<uint8_t>& payload) {
  pif::put_u64(index_, offset_);
  pif::put_u64(index_, payload.size());
  pif::put_u32(index_, pif::crc32_of(payload));
  pif::put_u32(index_, 0);  // flags, reserved
  write_bytes(out_, payload);
  offset_ += payload.size();
}

void PifTileSink::flush_ready() {
  for (auto it = pending_.begin(); it != pending_.end() && it->first == next_;
       it = pending_.erase(it), ++next_) {
    append(it->second);
    pending_bytes_ -= it->second.size();
  }
}

void PifTileSink::add_region(const CoefficientMaps& region, int x0, int y0) {
  const std::string where = path_.string() + ": cannot write .pif: ";
  check_maps_size(path_, region);
  const int T = h_.tile_size;
  if (region.lmax != h_.lmax || region.channels != h_.channels || x0 < 0 || y0 < 0 ||
      x0 % T || y0 % T || region.width < 1 || region.height < 1 ||
      x0 + region.width > h_.width || y0 + region.height > h_.height ||
      (region.width % T && x0 + region.width != h_.width) ||
      (region.height % T && y0 + region.height != h_.height))
    throw Error(where + "a region of " + std::to_string(region.width) + "x" +
                std::to_string(region.height) + " at (" + std::to_string(x0) + ", " +
                std::to_string(y0) + ") is not a whole number of tiles of this file");
  std::vector<int> tiles;
  for (int ty = y0 / T; ty * T < y0 + region.height; ++ty)
    for (int tx = x0 / T; tx * T < x0 + region.width; ++tx) tiles.push_back(ty * h_.tiles_x() + tx);
  for (int t : tiles)
    if (seen_[t]) throw Error(where + "tile " + std::to_string(t) + " was given twice");
  const int count = region.count();
  // Constant pixels depend on each pixel's own coefficients only, so a region finds its own.
  const double fraction = options_.constant_fraction;
  const std::vector<uint8_t> constant = constant_pixel_flags(region, fraction);
  // Tiles are coded in parallel a batch at a time (bounded memory) and written in order.
  std::vector<std::vector<uint8_t>> payloads(batch_);
  std::vector<int> stored(batch_), constant_count(batch_);
  for (size_t b0 = 0; b0 < tiles.size(); b0 += batch_) {
    const int n = int(std::min(tiles.size() - b0, size_t(batch_)));
    std::string failure;  // an exception must not leave an OpenMP region
#pragma omp parallel for schedule(dynamic)
    for (int i = 0; i < n; ++i) {
      try {
        PifTileRect rect = h_.tile_rect(tiles[b0 + i]);
        rect.x0 -= x0, rect.y0 -= y0;
        std::vector<float> planes = stored_tile_planes(region, rect, codec_.color);
        const pif::TileMask mask = pif::tile_mask(constant, region.width, rect);
        pif::zero_constant_pixels(planes.data(), region.channels, count, mask);
        const size_t pixels = size_t(rect.width) * rect.height;
        stored[i] = pif::adaptive_count(planes, region.channels, region.lmax, pixels,
                                        options_.order_energy_fraction);
        if (size_t(mask.count) == pixels) stored[i] = std::min(stored[i], 1);
        // Every pixel of a tile stored with S ≤ 1 is its constant; otherwise the mask's.
        constant_count[i] = fraction > 0 && count > 1 && stored[i] <= 1 ? int(pixels) : mask.count;
        payloads[i] = pif::encode_tile(planes, rect, stored[i], codec_, mask);
      } catch (const std::exception& e) {
#pragma omp critical
        failure = "tile " + std::to_string(tiles[b0 + i]) + ": " + e.what();
      }
    }
    if (!failure.empty()) throw Error(where + failure);
    for (int i = 0; i < n; ++i) {
      const int t = tiles[b0 + i];
      const PifTileRect rect = h_.tile_rect(t);
      const size_t pixels = size_t(rect.width) * rect.height;
      report_.reduced_order_tiles += stored[i] < count ? 1 : 0;
      report_.empty_tiles += stored[i] == 0 ? 1 : 0;
      report_.coefficients_stored += uint64_t(stored[i]) * pixels;
      report_.coefficients_full += uint64_t(count) * pixels;
      report_.constant_pixels += uint64_t(constant_count[i]);
      seen_[t] = true;
      pending_bytes_ += payloads[i].size();
      pending_[t] = std::move(payloads[i]);
      payloads[i] = {};
    }
    flush_ready();
  }
}

PifWriteReport write_pif_streamed(const fs::path& path, const PifStreamSpec& spec,
                                  const std::function<void(PifTileSink&)>& produce) {
  check_writable(path, spec);
  const PifWriteOptions& options = spec.options;
  const CodecConfig codec =
      prepare_codec(options.codec, spec.channels, sh_count(spec.lmax), path);
  PifHeader h;
  h.width = spec.width;
  h.height = spec.height;
  h.lmax = spec.lmax;
  h.channels = spec.channels;
  h.tile_size = options.tile_size;
  h.codec = to_string(codec.kind);
  h.codec_params = codec.to_json();
  const bool has_codebooks = codec.kind == CodecKind::vq;
  const bool has_depth = !options.depth.empty();
  json sections = json::array();
  if (has_codebooks) sections.push_back("vq_codebooks");
  if (has_depth) sections.push_back("depth_log16");
  const bool has_shadows = !options.visibility_hull.empty();
  if (has_shadows != !options.shadow_selector.empty())
    throw Error(path.string() + ": cannot write .pif: a shadow layer needs both its hull and "
                "its selector");
  const bool has_ambient = !options.ambient_visibility.empty();
  if (has_ambient && !has_shadows)
    throw Error(path.string() + ": cannot write .pif: ambient visibility belongs to a shadow "
                "layer, and there is none");
  if (has_shadows) {
    sections.push_back("visibility_hull");
    sections.push_back("shadow_selector");
  }
  if (has_ambient) sections.push_back("ambient_visibility");
  const bool has_static = !options.static_layer.empty();
  if (has_static) sections.push_back("static_layer");
  if (!sections.empty()) h.codec_params["sections"] = sections;
  // The count is only known once every tile is coded: readers add it up from the tiles.
  if (options.constant_fraction > 0)
    h.codec_params["constant_pixels"] = {{"threshold", options.constant_fraction}};
  h.meta = spec.meta;
  std::string text = header_json(h).dump();
  const int tiles = h.tile_count();
  const int entries = tiles + int(sections.size());

  std::vector<uint8_t> head(pif::kMagic, pif::kMagic + 8);
  pif::put_u32(head, has_ambient  ? kPifVersion
                     : has_static ? kPifVersionWithStatic
                                  : kPifVersionWithoutStatic);
  pif::put_u32(head, uint32_t(text.size()));
  head.insert(head.end(), text.begin(), text.end());
  pif::put_u32(head, pif::crc32_of(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  const uint64_t count_at = head.size();
  pif::put_u64(head, uint64_t(entries));
  const uint64_t index_bytes = pif::kIndexEntryBytes * entries;

  PifWriteReport report;
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot create file");
    write_bytes(out, head);
    write_bytes(out, std::vector<uint8_t>(index_bytes + 4, 0));  // filled in below
    PifTileSink sink(path, h, codec, options, spec.batch, out, head.size() + index_bytes + 4);
    produce(sink);
    if (sink.next_ != tiles) {
      int missing = sink.next_;
      throw Error(path.string() + ": cannot write .pif: tile " + std::to_string(missing) +
                  " was never given (" + std::to_string(tiles - missing) + " tiles not written)");
    }
    if (has_codebooks) sink.append(pif::encode_codebooks(codec.codebooks));
    if (has_depth) sink.append(encode_depth_log16(options.depth, spec.width));
    if (has_shadows) {
      sink.append(options.visibility_hull);
      sink.append(options.shadow_selector);
    }
    if (has_ambient) sink.append(options.ambient_visibility);
    if (has_static) sink.append(encode_static_layer(options.static_layer));
    std::vector<uint8_t> index(head.begin() + count_at, head.end());  // the count, then entries
    index.insert(index.end(), sink.index_.begin(), sink.index_.end());
    pif::put_u32(index, pif::crc32_of(index));
    out.seekp(std::streamoff(count_at));
    write_bytes(out, index);
    out.close();
    if (!out) throw Error(path.string() + ": write failed (disk full?)");
    report = sink.report_;
    report.bytes = sink.offset_;
  });
  return report;
}

PifWriteReport write_pif(const fs::path& path, const CoefficientMaps& maps, const json& meta,
                         const PifWriteOptions& options) {
  PifStreamSpec spec{maps.width, maps.height, maps.lmax, maps.channels, meta, options};
  check_writable(path, spec);
  check_maps_size(path, maps);
  if (spec.options.codec.kind == CodecKind::vq && spec.options.codec.codebooks.empty())
    spec.options.codec.codebooks = train_codebooks(maps, spec.options.codec.color);
  return write_pif_streamed(path, spec, [&](PifTileSink& sink) { sink.add_region(maps, 0, 0); });
}

}  // namespace plenillum
