// compare_images (see metrics.h).
#include "image/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace plenillum {

ImageComparison compare_images(const Image& ref, const Image& test, double tolerance) {
  if (ref.width != test.width || ref.height != test.height || ref.channels < 3 ||
      test.channels < 3)
    throw Error("cannot compare a " + std::to_string(ref.width) + "x" +
                std::to_string(ref.height) + " image with a " + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " one (both need ≥ 3 channels)");
  ImageComparison out;
  const size_t n = ref.pixel_count();
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) out.peak = std::max(out.peak, double(ref.pixels[i * ref.channels + c]));
  const double floor = 0.01 * out.peak;
  double sse = 0;
  size_t within = 0;
  for (size_t i = 0; i < n; ++i) {
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      double r = ref.pixels[i * ref.channels + c], t = test.pixels[i * test.channels + c];
      double e = std::abs(t - r);
      sse += e * e;
      out.max_abs_error = std::max(out.max_abs_error, e);
      ok = ok && e <= tolerance * std::max(r, floor);
    }
    within += ok ? 1 : 0;
  }
  double mse = sse / double(3 * n);
  out.rmse = std::sqrt(mse);
  out.psnr_db = mse > 0 && out.peak > 0 ? 10 * std::log10(out.peak * out.peak / mse)
                                        : std::numeric_limits<double>::infinity();
  out.share_within = n ? double(within) / double(n) : 1.0;
  return out;
}

}  // namespace plenillum
