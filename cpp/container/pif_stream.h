// Incremental .pif writing (docs/format.md §2): the header and a reserved tile index first, then
// tile payloads as the encoder produces them (a strip of tile rows at a time, or single tiles in
// any order), then the sections and the index. write_pif is this with the whole maps as one
// region, so a file written strip by strip is byte-identical to one written at once.
#pragma once

#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "container/pif.h"

namespace plenillum {

struct PifStreamSpec {
  int width = 0, height = 0, lmax = 0, channels = 3;
  nlohmann::json meta = nlohmann::json::object();
  // As for write_pif, except that a vq codec must come with its codebooks (they are trained on
  // the whole maps, which a streamed writer never holds: see encode/stream_encoder.h).
  PifWriteOptions options;
  int batch = 16;  // tiles coded at once, in parallel (each holds about one tile's raw bytes)
};

class PifTileSink {
 public:
  // Codes the tiles inside `region`, the coefficient maps (RGB, as projected) of the image
  // rectangle whose top-left pixel is (x0, y0), and writes them. The rectangle must start on a
  // tile corner and end on tile or image edges. Tiles may come in any order; a tile that comes
  // before its predecessors waits (coded, in memory) until they are written, so the file is the
  // same whatever the order.
  void add_region(const CoefficientMaps& region, int x0, int y0);
  // Bytes held by tiles waiting for their predecessors.
  size_t pending_bytes() const { return pending_bytes_; }

 private:
  friend PifWriteReport write_pif_streamed(const std::filesystem::path&, const PifStreamSpec&,
                                           const std::function<void(PifTileSink&)>&);
  PifTileSink(const std::filesystem::path& path, const PifHeader& header, const CodecConfig& codec,
              const PifWriteOptions& options, int batch, std::ofstream& out, uint64_t offset);
  void append(const std::vector<uint8_t>& payload);
  void flush_ready();

  const std::filesystem::path& path_;
  const PifHeader& h_;
  const CodecConfig& codec_;
  const PifWriteOptions& options_;
  int batch_;
  std::ofstream& out_;
  uint64_t offset_;
  std::vector<uint8_t> index_;  // entries written so far
  std::map<int, std::vector<uint8_t>> pending_;
  std::vector<bool> seen_;
  size_t pending_bytes_ = 0;
  int next_ = 0;  // the next tile to write
  PifWriteReport report_;
};

// Writes a .pif atomically (temporary file + rename): `produce` must hand every tile to the
// sink exactly once; the sections and the index follow. Errors leave no file behind.
PifWriteReport write_pif_streamed(const std::filesystem::path& path, const PifStreamSpec& spec,
                                  const std::function<void(PifTileSink&)>& produce);

}  // namespace plenillum
