// The .pif container (docs/format.md): magic, version, a JSON header, a tile index, and tiles of
// coefficient maps, each with a CRC-32. A reader can decode one tile without reading the others;
// unknown versions, absurd sizes and failed checksums are Errors naming the file and section.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "codec/coefficient_maps.h"
#include "codec/tile_codec.h"

namespace plenillum {

// Version 2 added the constant-pixel mask (a tile-header flag, docs/format.md §2.4); version 3
// the shadow layer's sections (docs/format.md, "Shadow layer"); version 4 the static layer's
// section (docs/format.md, "Static layer"); version 5 the shadow layer's ambient visibility
// (docs/format.md, "Shadow layer"). This build reads 1 to 5 and writes the lowest version that
// holds the file: 5 with ambient visibility, else 4 with a static layer, else 3.
constexpr uint32_t kPifVersion = 5;
constexpr uint32_t kPifVersionWithStatic = 4;
constexpr uint32_t kPifVersionWithoutStatic = 3;
constexpr uint32_t kPifOldestVersion = 1;
// The default constant-pixel threshold: the k ≥ 1 energy fraction below which a pixel is stored
// as its constant (docs/format.md §2.4 gives the measurement that set it).
constexpr double kDefaultConstantFraction = 1e-6;

struct PifTileRect {
  int x0 = 0, y0 = 0, width = 0, height = 0;
};

struct PifTileEntry {
  uint64_t offset = 0;  // from the start of the file
  uint64_t size = 0;    // bytes of the payload
  uint32_t crc32 = 0;   // of the payload
  uint32_t flags = 0;   // reserved, 0 in version 1
};

struct PifHeader {
  int width = 0, height = 0, lmax = 0, channels = 3;
  int tile_size = 64;
  std::string codec = "raw";
  nlohmann::json meta = nlohmann::json::object();  // manifest subset: renderer, frame, camera, grid
  nlohmann::json codec_params = nlohmann::json::object();

  int tiles_x() const { return (width + tile_size - 1) / tile_size; }
  int tiles_y() const { return (height + tile_size - 1) / tile_size; }
  int tile_count() const { return tiles_x() * tiles_y(); }
  PifTileRect tile_rect(int tile) const;
  // Whether tile `tile` holds a pixel where needed[y·width + x] is 1 (null: every pixel).
  bool tile_is_needed(int tile, const uint8_t* needed) const;
};

struct PifWriteOptions {
  int tile_size = 64;
  // How tiles are coded. For dct, plane_steps must be set (steps_for_target_psnr); for vq an
  // empty codebook list is trained here, one codebook per plane over the whole map.
  CodecConfig codec;
  // Per-tile adaptive order: a tile keeps the fewest bands whose dropped higher bands carry at
  // most this fraction of the tile's coefficient energy (0: every tile keeps every band).
  double order_energy_fraction = 0;
  // Constant pixels: a pixel whose coefficients k ≥ 1 carry at most this fraction of its k = 0
  // energy (all channels) is stored as its constant (0: no pixel is).
  double constant_fraction = kDefaultConstantFraction;
  // Optional: the capture's depth ([y][x] distances along each ray, width·height values), stored
  // as the "depth" section (docs/format.md) so positional lights can relight the file.
  std::vector<float> depth;
  // Optional: the shadow layer (shadow/shadow_layer.h), as its sections' bytes
  // ("visibility_hull", "shadow_selector": both or neither; "ambient_visibility" only with them).
  std::vector<uint8_t> visibility_hull, shadow_selector, ambient_visibility;
  // Optional: the static layer ([y][x][rgb], width·height·3 values): what the scene shows
  // without the grid light, added back by every relight (the "static_layer" section).
  std::vector<float> static_layer;
};

// What write_pif did, for reports and the rate–distortion study.
struct PifWriteReport {
  uint64_t bytes = 0;
  int tiles = 0, reduced_order_tiles = 0, empty_tiles = 0;
  uint64_t constant_pixels = 0;  // stored as their constant (k ≥ 1 zero)
  uint64_t coefficients_stored = 0, coefficients_full = 0;  // per channel, summed over pixels
};

// Writes maps and meta atomically (temporary file + rename).
PifWriteReport write_pif(const std::filesystem::path& path, const CoefficientMaps& maps,
                         const nlohmann::json& meta, const PifWriteOptions& options = {});

// Random access to a .pif: open reads the header and the tile index only.
class PifReader {
 public:
  explicit PifReader(const std::filesystem::path& path);
  const PifHeader& header() const { return header_; }
  uint32_t version() const { return version_; }  // of the file, kPifOldestVersion..kPifVersion
  const std::filesystem::path& path() const { return path_; }
  const std::vector<PifTileEntry>& index() const { return index_; }
  uint64_t file_size() const { return file_size_; }
  uint64_t payload_start() const { return payload_start_; }  // first byte after the index
  const CodecConfig& codec() const { return codec_; }
  int tile_count() const { return header_.tile_count(); }
  // One tile's payload (tile header included), checksum verified.
  std::vector<uint8_t> read_payload(int tile);
  // Decodes one tile into `maps` (which must have the header's size), checking its checksum.
  void decode_tile(int tile, CoefficientMaps& maps);
  CoefficientMaps read_all();
  // The "depth" section: [y][x] distances along each ray; empty when the file has none.
  bool has_depth() const { return depth_entry_ >= 0; }
  std::vector<float> read_depth();
  // The shadow layer's sections; empty vectors when the file has none.
  bool has_shadow_layer() const { return hull_entry_ >= 0; }
  std::vector<uint8_t> read_hull_section();
  std::vector<uint8_t> read_selector_section();
  std::vector<uint8_t> read_ambient_section();  // empty in files written before it
  // The "static_layer" section ([y][x][rgb]); empty when the file has none.
  bool has_static_layer() const { return static_entry_ >= 0; }
  std::vector<float> read_static_layer();

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  PifHeader header_;
  std::vector<PifTileEntry> index_;
  uint64_t file_size_ = 0;
  uint32_t version_ = 0;
  uint64_t payload_start_ = 0;
  CodecConfig codec_;
  int depth_entry_ = -1;  // index entry of the depth section, −1 without one
  bool depth_log16_ = false;  // the depth section's encoding (version 3) or raw float32
  int hull_entry_ = -1, selector_entry_ = -1, ambient_entry_ = -1;  // −1 without
  int static_entry_ = -1;                      // the static layer's section, −1 without
  void read_sections();
};

// A tile payload's 8-byte header: which codec (low 8 bits of the first word), the tile's flags
// (its upper 24 bits) and how many coefficients per channel it stores.
constexpr uint32_t kTileFlagConstantMask = 1;  // a constant-pixel mask follows the header
struct TileHeader {
  CodecKind codec = CodecKind::raw;
  int stored = 0;
  uint32_t flags = 0;
};
// Parses and checks a payload's tile header against the file's codec and order.
TileHeader parse_tile_header(const uint8_t* data, size_t size, const CodecConfig& codec,
                             const std::string& where);

struct PifContents {
  PifHeader header;
  CoefficientMaps maps;
  std::vector<float> depth;  // empty when the file has no depth section
  // The shadow layer's sections as stored (shadow/shadow_layer.h decodes them); empty without.
  std::vector<uint8_t> visibility_hull, shadow_selector, ambient_visibility;
  std::vector<float> static_layer;  // [y][x][rgb]; empty when the file has none
};
PifContents read_pif(const std::filesystem::path& path);

// What `plenillum info` shows, as JSON: file and section sizes, header fields, tile grid, bytes
// per tile (min/median/max), and the meta. Reads the header and index only.
nlohmann::json describe_pif(const PifReader& reader);

// Pixels stored as their constant (docs/format.md §2.4): every pixel of a tile that stores at
// most one coefficient, and the masked pixels of the others; 0 when the writer did not look for
// constant pixels. Reads every tile's payload (checksums verified).
uint64_t count_constant_pixels(PifReader& reader);

// Where the bytes go, from every tile's payload: bytes by band and by channel (stored colour
// space), and how many coefficients tiles store. Exact for raw and vq; for dct each tile's
// compressed size is shared out in proportion to its planes' run/level stream bytes.
nlohmann::json describe_pif_contents(PifReader& reader);

}  // namespace plenillum
