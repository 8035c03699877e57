// The peak the dct quantiser scales its steps by (`--quality` is dB against it). It is the
// capture's brightest sample unless that sample is an outlier: HDR renders carry fireflies, and
// one 1e6 sample among values near 1 would make every step ~1e6·10^(-q/20) and erase every
// other pixel's detail. So the samples go into a log histogram (16 bins per octave, every
// positive float), and samples more than kOutlierRatio above the level that only kOutlierShare
// of the samples (and at most kOutlierSamples of them) exceed are outliers: the peak is then the brightest of the others (to the
// histogram's 4.4 % bins, rounded up).
// Underestimating the peak only costs bytes (finer steps); overestimating it costs detail.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace plenillum {

class SamplePeak {
 public:
  static constexpr double kOutlierShare = 1e-5;
  static constexpr double kOutlierSamples = 64;  // so a small capture's firefly is one too
  static constexpr double kOutlierRatio = 4.0;

  void add(float v) {
    if (v > 0) ++bins_[bin_of(v)], max_ = v > max_ ? v : max_;  // NaN and ≤ 0 do not count
    ++count_;
  }
  void add(const float* v, size_t n) {
    for (size_t i = 0; i < n; ++i) add(v[i]);
  }
  void merge(const SamplePeak& other);

  float brightest() const { return max_; }
  // The upper edge of the bin that the brightest kOutlierShare of the samples (or
  // kOutlierSamples, whichever is more) lie above.
  float high_level() const;
  // brightest(), or the brightest sample at most kOutlierRatio × high_level() when the brightest
  // is an outlier; 0 if no sample is positive.
  float peak() const;

 private:
  static constexpr int kBins = 1 << 12;  // float bits >> 19: 8 exponent + 4 mantissa bits
  static int bin_of(float v);

  std::array<uint64_t, kBins> bins_{};
  uint64_t count_ = 0;
  float max_ = 0;
};

}  // namespace plenillum
