// The bench's bundled scene: POV-Ray captures of it on several grids and reference renders at
// off-grid lights, made on first use and cached (resumably) under the bench's folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "image/image.h"
#include "light/lights.h"
#include "sampler/povray_driver.h"

namespace plenillum {

struct BenchCapture {
  std::filesystem::path dir;
  double seconds = kNoValue;  // wall time of the run(s) that rendered it (bench_capture.json)
  int rendered = 0, skipped = 0, probed = 0;
};

struct ReferenceRender {
  std::vector<Light> lights;  // core frame
  Image image;
};

PovraySettings bench_povray_settings(const BenchOptions& options);
// Renders what is missing of the capture in `dir` (kept when complete); with `depth`, also its
// depth pass (one extra render; positional lights need it).
BenchCapture ensure_capture(const BenchOptions& options, GridSpec grid, bool probe,
                            const std::string& name, bool depth = false);
// The off-grid light settings and their POV-Ray renders.
std::vector<ReferenceRender> ensure_references(const BenchOptions& options);
// POV-Ray renders under the bench's point, spot and area light (bench_positional.h), in that
// order, named by `names`.
std::vector<ReferenceRender> ensure_positional_references(const BenchOptions& options,
                                                          std::vector<std::string>& names);

}  // namespace plenillum
