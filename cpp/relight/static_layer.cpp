// add_static_layer (see static_layer.h).
#include "relight/static_layer.h"

#include "util/error.h"

namespace plenillum {

void add_static_layer(Image& relit, std::span<const float> layer, int full_width, int x0, int y0) {
  if (layer.empty()) return;
  const size_t full_height = full_width > 0 ? layer.size() / (size_t(full_width) * 3) : 0;
  if (relit.channels < 3 || x0 < 0 || y0 < 0 || x0 + relit.width > full_width ||
      size_t(y0 + relit.height) > full_height)
    throw Error("static layer: a " + std::to_string(relit.width) + "x" +
                std::to_string(relit.height) + " image at (" + std::to_string(x0) + ", " +
                std::to_string(y0) + ") does not fit the layer's " + std::to_string(full_width) +
                "x" + std::to_string(full_height) + " pixels");
  for (int y = 0; y < relit.height; ++y)
    for (int x = 0; x < relit.width; ++x) {
      const float* s = layer.data() + (size_t(y0 + y) * full_width + x0 + x) * 3;
      for (int c = 0; c < 3; ++c) relit.at(x, y, c) += s[c];
    }
}

}  // namespace plenillum
