// project_capture and pif_meta (see encoder.h). The projection is a float GEMM of the K × N
// projector with the N × 3P stack of frames, done in pixel chunks so the temporary stays small.
#include "encode/encoder.h"

#include <Eigen/Core>
#include <algorithm>

#include "util/error.h"

namespace plenillum {

CoefficientMaps project_capture(const CaptureStack& capture, const Projector& projector,
                                const ProgressFn& progress) {
  const int n = capture.grid.size();
  if (projector.matrix.cols() != n)
    throw Error("projector has " + std::to_string(projector.matrix.cols()) +
                " columns but the capture has " + std::to_string(n) + " directions");
  const int K = int(projector.matrix.rows());
  CoefficientMaps maps(capture.width, capture.height, projector.options.lmax);
  const long pixels = long(capture.pixels());
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<const RowMajor> stack(capture.samples.data(), n, pixels * 3);
  const Eigen::MatrixXf P = projector.matrix.cast<float>();
  constexpr long kChunk = 16384;
  RowMajor coeffs;
  for (long p0 = 0; p0 < pixels; p0 += kChunk) {
    const long m = std::min(kChunk, pixels - p0);
    coeffs.noalias() = P * stack.middleCols(p0 * 3, m * 3);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < K; ++k) {
        float* dst = maps.map(c, k) + p0;
        const float* src = coeffs.row(k).data() + c;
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
