// SamplePeak (see sample_peak.h).
#include "encode/sample_peak.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace plenillum {

int SamplePeak::bin_of(float v) {
  return int(std::min<uint32_t>(std::bit_cast<uint32_t>(v) >> 19, kBins - 1));
}

void SamplePeak::merge(const SamplePeak& other) {
  for (int i = 0; i < kBins; ++i) bins_[i] += other.bins_[i];
  count_ += other.count_;
  max_ = std::max(max_, other.max_);
}

float SamplePeak::high_level() const {
  const double allowed = std::max(kOutlierSamples, kOutlierShare * double(count_));
  double above = 0;
  for (int i = kBins - 1; i >= 0; --i) {
    above += double(bins_[i]);
    if (above > allowed) {
      if (i + 1 >= kBins) return max_;
      return std::min(max_, std::bit_cast<float>(uint32_t(i + 1) << 19));
    }
  }
  return 0;
}

float SamplePeak::peak() const {
  const float level = high_level();
  if (level <= 0 || max_ <= kOutlierRatio * level) return max_;
  // The brightest sample that is not an outlier, to the bin: the upper edge of the highest
  // non-empty bin at or below kOutlierRatio × level.
  for (int i = bin_of(float(kOutlierRatio * level)); i >= 0; --i)
    if (bins_[i]) return std::bit_cast<float>(uint32_t(i + 1) << 19);
  return level;
}

}  // namespace plenillum
