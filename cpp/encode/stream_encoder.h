// Encoding a capture folder straight to a .pif with bounded memory: for each strip of tile rows,
// read that band of rows of every frame (OpenImageIO reads only the chunks or tiles holding it),
// project it onto SH, hand the strip's tiles to the writer and drop it. With no budget the
// whole image is one strip (the fast path); the per-pixel arithmetic is the same either way
// (apply_projector), so the .pif is byte-identical whatever the budget.
//
// What needs the whole capture runs first, as an earlier streamed pass, only when the image
// does not fit in one strip: the dct steps need the peak (a pass that only reads
// frames); the vq codebooks are trained on a fixed random sample of 4×4 blocks (4096 per plane,
// chosen before any pixel is read), gathered by a pass that reads and projects.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "container/pif.h"
#include "encode/shadow_encode.h"
#include "encode/write_options.h"
#include "sh/projection.h"
#include "util/progress.h"

namespace plenillum {

struct StreamEncodeOptions {
  FitOptions fit;
  CodecChoice codec;
  bool allow_nonfinite = false;
  uint64_t memory_budget = 0;  // bytes for the encoder's buffers; 0: no bound (one strip)
  ProgressFn progress;
  // The shadow layer (docs/shadows.md), made when the capture has depth and an unshadowed pass
  // (`unshadowed_dir`: a capture folder of the same lights with shadows off) unless `shadows`
  // is false. It needs the whole capture in memory, so it is not streamed.
  bool shadows = true;
  std::filesystem::path unshadowed_dir;
  ShadowEncodeOptions shadow;
};

// How the image is cut: strips of whole tile rows, each read in bands of rows.
struct StreamPlan {
  int strip_rows = 0, band_rows = 0, strips = 0;
  int scan_rows = 0;       // bands of dct's first pass, which holds no maps (≥ band_rows)
  int passes = 1;          // 2 when the codec needs a whole-capture pass first
  uint64_t bytes = 0;      // the buffers this plan holds at most (what the budget bounds)
};

struct StreamEncodeReport {
  PifWriteReport written;
  Projector projector;
  StreamPlan plan;
  int width = 0, height = 0, directions = 0, loaded = 0;  // loaded: directions not skipped
  size_t nonfinite_replaced = 0;
  double read_seconds = 0, project_seconds = 0, code_seconds = 0, seconds = 0;
  bool shadow_layer = false;  // whether the .pif got one
  bool shadow_layer_left_out = false;  // the capture could have had one, but memory_budget streams
  ShadowEncodeReport shadows;
};

// Encodes capture `dir` into `output` (atomically). Errors name the file and pixel, as
// load_capture's do; with a budget too small for one tile row the Error says how much it needs.
StreamEncodeReport encode_capture_to_pif(const std::filesystem::path& dir,
                                         const std::filesystem::path& output,
                                         const StreamEncodeOptions& options);

// The plan for an image, or an Error naming the smallest budget that works. held_bytes: the
// whole-image buffers the encoder holds beside the plan's (the depth, the static layer).
StreamPlan plan_stream(int width, int height, int loaded, int lmax, const CodecChoice& codec,
                       uint64_t held_bytes, uint64_t budget);

// "512M", "2G", "65536", "48k": bytes (K, M, G, T are powers of 1024; a trailing B is allowed).
uint64_t parse_memory_size(const std::string& text, const std::string& field);

}  // namespace plenillum
