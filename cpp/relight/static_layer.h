// The static layer's add-back, the one place every relight path (CLI relight, Python relight,
// views, light fields) puts back what the scene shows without the grid light (its own lights,
// sky, emitters): the capture subtracted it from every frame before the projection
// (capture/load_capture.h), so the SH maps hold the grid light's response alone and a relit
// image is that response under the new lights plus this layer. Leaving it out (the CLI's
// --no-static-layer) gives the new lights alone.
#pragma once

#include <span>

#include "image/image.h"

namespace plenillum {

// Adds `layer` ([y][x][rgb] of an image `full_width` pixels wide) to `relit`, which holds the
// window of that image whose top-left pixel is (x0, y0). A no-op when `layer` is empty.
void add_static_layer(Image& relit, std::span<const float> layer, int full_width, int x0 = 0,
                      int y0 = 0);

}  // namespace plenillum
