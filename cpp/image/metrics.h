// Accuracy metrics on linear radiance: PSNR, maximum error, and the share of pixels within a
// relative tolerance of a reference. Used by the CLI's compare verb, the tests and the benchmarks.
#pragma once

#include "image/image.h"

namespace plenillum {

struct ImageComparison {
  double psnr_db = 0;        // 10·log10(peak² / MSE) over every channel
  double peak = 0;           // the reference's maximum value, the PSNR's peak
  double rmse = 0;
  double max_abs_error = 0;
  double share_within = 0;   // pixels whose every channel is within `tolerance` (relative)
};

// Compares `test` against `reference` (same size; the first 3 channels). A pixel is "within"
// when |t − r| ≤ tolerance·max(r, floor) for every channel, floor = 1 % of the peak, so that
// near-black pixels are judged against the image's scale rather than against zero.
ImageComparison compare_images(const Image& reference, const Image& test, double tolerance = 0.05);

}  // namespace plenillum
