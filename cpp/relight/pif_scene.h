// A .pif relit under any mix of lights at the pixels a caller needs (a window, a view's bilinear
// footprints): the distant lights straight from the compressed tiles that hold a needed pixel
// (CompressedRelightable), shadows through the file's shadow layer at the needed pixels' surface
// points, positional lights and shadowed environments from the maps of those tiles alone, and
// the static layer added. What relight_scene does for whole decoded maps; the views and the
// CLI's relight of a .pif go through here. What it read
// (payloads, depth, shadow layer, decoded tiles) is kept for the next call.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "relight/compressed_relightable.h"
#include "relight/positional.h"
#include "shadow/shadow_layer.h"

namespace plenillum {

class PifScene {
 public:
  // static_layer: add the file's static layer (what the scene shows without the grid light,
  // relight/static_layer.h) to every relit image; false leaves it out (--no-static-layer).
  explicit PifScene(const std::filesystem::path& path, bool static_layer = true);

  const PifHeader& header() const { return pif_.header(); }
  const std::string& source() const { return source_; }
  CompressedRelightable& tiles() { return pif_; }

  // The relit image (the file's size, RGB) at the pixels where needed[y·width + x] is 1 (null:
  // every pixel); other pixels hold unspecified values. Errors name the file.
  Image relight(std::span<const Light> lights, const uint8_t* needed = nullptr);
  // The same into `out`, reusing its memory when it already has the file's size.
  void relight(std::span<const Light> lights, const uint8_t* needed, Image& out);
  // Tiles the last relight read or relit (those with a needed pixel).
  int tiles_touched() const { return tiles_touched_; }
  // The depth section (read once; empty when the file has none).
  const std::vector<float>& depth();

 private:
  // Decodes the tiles with a needed pixel into maps_ (once per tile).
  void decode_tiles(const uint8_t* needed);

  std::string source_;
  CompressedRelightable pif_;
  ShadowLayer layer_;
  std::optional<std::vector<float>> depth_;
  std::vector<float> static_layer_;      // empty without one, or when left out
  std::optional<CoefficientMaps> maps_;  // positional lights, environments: the decoded tiles
  std::vector<uint8_t> decoded_;         // per tile: already in maps_
  int tiles_touched_ = 0;
};

}  // namespace plenillum
