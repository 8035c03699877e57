// project_capture and pif_meta (see encoder.h). The projection goes through apply_projector in
// pixel chunks (so the temporary stays small), with the same per-pixel arithmetic as the
// streamed encoder: both give bit-identical coefficient maps.
#include "encode/encoder.h"

#include <algorithm>

#include "encode/apply_projector.h"
#include "util/error.h"

namespace plenillum {

std::vector<bool> kept_directions(const Manifest& manifest) {
  std::vector<bool> keep(manifest.frames.size());
  for (size_t i = 0; i < keep.size(); ++i) keep[i] = !manifest.frames[i].skipped;
  return keep;
}

CoefficientMaps project_capture(const CaptureStack& capture, const Projector& projector,
                                const ProgressFn& progress) {
  const int n = capture.grid.size();
  if (projector.matrix.cols() != n)
    throw Error("projector has " + std::to_string(projector.matrix.cols()) +
                " columns but the capture has " + std::to_string(n) + " directions");
  std::vector<bool> keep = kept_directions(capture.manifest);
  keep.resize(n, true);
  const FloatProjector p = float_projector(projector, keep);
  const int K = p.rows;
  CoefficientMaps maps(capture.width, capture.height, projector.options.lmax);
  const long pixels = long(capture.pixels());
  constexpr long kChunk = 16384;
  std::vector<float> interleaved(size_t(K) * 3 * std::min(kChunk, pixels));
  std::vector<const float*> rows(p.cols);
  std::vector<float*> out(K);
  for (long p0 = 0; p0 < pixels; p0 += kChunk) {
    const long m = std::min(kChunk, pixels - p0);
    for (int j = 0; j < p.cols; ++j) rows[j] = capture.frame(p.directions[j]) + p0 * 3;
    for (int k = 0; k < K; ++k) out[k] = interleaved.data() + size_t(k) * 3 * m;
    apply_projector(p, rows.data(), size_t(m) * 3, out.data());
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < K; ++k) {
        float* dst = maps.map(c, k) + p0;
        const float* src = out[k] + c;
        for (long i = 0; i < m; ++i) dst[i] = src[i * 3];
      }
    report_progress(progress, p0 + m, pixels, "projecting pixels onto SH");
  }
  return maps;
}

nlohmann::json pif_meta(const Manifest& manifest, const Projector& projector) {
  nlohmann::json capture = manifest_to_json(manifest);
  nlohmann::json meta;
  for (const char* key : {"renderer", "renderer_version", "world_frame", "camera", "grid",
                          "unit_light", "depth_file"})
    if (capture.contains(key)) meta[key] = capture[key];
  int skipped = 0;
  for (const auto& f : manifest.frames) skipped += f.skipped ? 1 : 0;
  meta["skipped_directions"] = skipped;
  meta["fit"] = {{"method", to_string(projector.options.method)},
                 {"lmax", projector.options.lmax},
                 {"regularizer", to_string(projector.options.regularizer)},
                 {"lambda", projector.options.lambda},
                 {"condition_number", projector.condition_number}};
  return meta;
}

}  // namespace plenillum
