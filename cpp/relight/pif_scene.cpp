// PifScene (see pif_scene.h).
#include "relight/pif_scene.h"

#include "relight/scene_relight.h"
#include "relight/static_layer.h"

namespace plenillum {

PifScene::PifScene(const std::filesystem::path& path, bool static_layer)
    : source_(path.string()), pif_(path) {
  PifReader& reader = pif_.reader();
  if (static_layer) static_layer_ = reader.read_static_layer();
  if (reader.has_shadow_layer())
    layer_ = shadow_layer_from_sections(reader.read_hull_section(), reader.read_selector_section(),
                                        reader.read_ambient_section(),
                                        size_t(header().width) * header().height, source_);
}

const std::vector<float>& PifScene::depth() {
  if (!depth_) depth_ = pif_.reader().read_depth();
  return *depth_;
}

void PifScene::decode_tiles(const uint8_t* needed) {
  const PifHeader& h = header();
  if (!maps_) {
    maps_.emplace(h.width, h.height, h.lmax, h.channels);
    decoded_.assign(size_t(h.tile_count()), 0);
  }
  for (int t = 0; t < h.tile_count(); ++t) {
    if (decoded_[size_t(t)] || !h.tile_is_needed(t, needed)) continue;
    pif_.reader().decode_tile(t, *maps_);
    decoded_[size_t(t)] = 1;
  }
}

Image PifScene::relight(std::span<const Light> lights, const uint8_t* needed) {
  Image out;
  relight(lights, needed, out);
  return out;
}

void PifScene::relight(std::span<const Light> lights, const uint8_t* needed, Image& out) {
  const PifHeader& h = header();
  const bool positional = any_positional(lights);
  SurfacePoints points;
  // Without depth the relight says why a shadow layer or a positional light needs it.
  if ((!layer_.empty() || positional) && pif_.reader().has_depth())
    points = surface_points_from_meta(h.meta, h.width, h.height, depth(), source_, needed);
  require_points(lights, &points, source_);
  relight_distant_pixels(pif_, lights, &points, &layer_, needed, source_, out,
                         [&]() -> const CoefficientMaps& {
                           decode_tiles(needed);
                           return *maps_;
                         });
  tiles_touched_ = pif_.last_stats().tiles_touched;
  if (positional) {
    decode_tiles(needed);
    std::vector<Image> slides;
    const std::vector<Emitter> emitters = make_emitters(lights, slides);
    add_emitters(*maps_, emitters, points, out, needed, layer_.empty() ? nullptr : &layer_);
  }
  add_static_layer(out, static_layer_, h.width);
}

}  // namespace plenillum
