// Image: a plain interleaved float image (row-major, channels fastest), linear radiance.
#pragma once

#include <cstddef>
#include <vector>

namespace plenillum {

struct Image {
  int width = 0, height = 0, channels = 3;
  std::vector<float> pixels;  // [y][x][c]

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.f) {}
  size_t pixel_count() const { return size_t(width) * height; }
  float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
};

}  // namespace plenillum
