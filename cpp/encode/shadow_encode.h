// Encoding the shadow layer (shadow/shadow_layer.h, docs/shadows.md) from a capture that has
// both the shadowed frames f and the unshadowed pass U of the same lights, and a depth pass:
//   S = max(f, U) per channel: the unshadowed response (POV-Ray's `shadowless` light also drops
//     the highlight, which max() takes back from f wherever the pixel is lit);
//   lit / shadowed masks per frame from f against S;
//   the visibility hull carved by the eye's rays and every frame's lit rays;
//   per pixel, whether its traced visibility agrees with the capture's own masks: there the maps
//     get S's SH and visibility is traced, elsewhere the plain SH of f.
#pragma once

#include <cstdint>
#include <string>

#include "capture/capture_stack.h"
#include "codec/coefficient_maps.h"
#include "relight/positional.h"
#include "shadow/shadow_layer.h"
#include "sh/projection.h"
#include "util/progress.h"

namespace plenillum {

struct ShadowEncodeOptions {
  int hull_resolution = 256;     // voxels along the hull's longest side
  double center_radius = 0.4;    // carve voxels whose centre is this close to a ray (voxels)
  // A second pass of the shadowed rays marks only those that no solid voxel within this many
  // voxels of a seen surface explains (0: one pass, every shadowed ray marks)
  int anchor_reach = 12;
  double lit_ratio = 0.5;        // a sample is lit when lum(f) ≥ lit_ratio · lum(S)
  double significant = 1e-3;     // samples with lum(S) below this fraction of the peak decide nothing
  double min_agreement = 0.85;   // traced where the hull matches this share of the pixel's masks
  int min_samples = 8;           // ... over at least this many significant samples
  bool unshadowed_max = true;    // S = max(f, U); false: S = U alone (the bench's ablation)
  bool never_worse = true;       // untraced where plain SH fits the pixel's own samples better
  double plain_fit_margin = 1.5;   // ... by this factor × N/(N−K) in squared error
};

struct ShadowEncodeReport {
  uint64_t traced_pixels = 0, pixels = 0;
  uint64_t plain_fits_better = 0;  // pixels the hull agreed on that plain SH explains better
  double mean_agreement = 0;  // over pixels with enough significant samples
  double hull_seconds = 0, agreement_seconds = 0;
  int hull_nx = 0, hull_ny = 0, hull_nz = 0;
  double hull_cell = 0;
};

struct ShadowEncoding {
  CoefficientMaps maps;  // S's SH where traced, f's elsewhere
  ShadowLayer layer;
  ShadowEncodeReport report;
};

// `unshadowed` must match `shadowed` (grid, size); `points` are the capture's surface points
// (core frame, NaN without a surface) and `eye` the camera position (core frame).
ShadowEncoding encode_shadow_layer(const CaptureStack& shadowed, CaptureStack unshadowed,
                                   const Projector& projector, const SurfacePoints& points,
                                   Vec3 eye, const ShadowEncodeOptions& options = {},
                                   const ProgressFn& progress = {});

}  // namespace plenillum
