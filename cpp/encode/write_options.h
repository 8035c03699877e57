// The user's codec choice (as the CLI flags and the Python keywords say it) turned into
// PifWriteOptions, and the world frame a .pif's meta names. Kept in the core so the CLI and the
// bindings cannot drift apart.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "capture/capture_stack.h"
#include "container/pif.h"
#include "shadow/shadow_layer.h"
#include "sphere/world_frame.h"

namespace plenillum {

struct CodecChoice {
  std::string codec = "raw";   // raw | dct | vq
  std::string color = "auto";  // auto (ycocg for the lossy codecs) | rgb | ycocg
  std::string matrix = "flat"; // dct quantisation matrix: flat | jpeg
  double quality_db = 50;      // dct: target noise PSNR against the peak (sample_peak.h)
  double adaptive_order = 0;   // per-tile energy fraction that may be dropped
  int tile_size = 64;
  // Pixels whose k ≥ 1 energy is at most this fraction of their k = 0 energy are stored as
  // their constant (0: off). See PifWriteOptions::constant_fraction.
  double constant_fraction = kDefaultConstantFraction;
};

// `peak` scales the dct steps: the capture's brightest sample, fireflies excepted (capture_peak,
// SamplePeak in sample_peak.h).
PifWriteOptions pif_write_options(const CodecChoice& choice, int coefficient_count, double peak);
// The layer's sections into `options`: hull, selector and, when it has one, its ambient
// visibility (docs/format.md, "Shadow layer"); nothing for an empty layer.
void add_shadow_layer(PifWriteOptions& options, const ShadowLayer& layer);
float capture_peak(const CaptureStack& capture);

}  // namespace plenillum
