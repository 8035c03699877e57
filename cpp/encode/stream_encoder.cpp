// encode_capture_to_pif, plan_stream, parse_memory_size (see stream_encoder.h).
#include "encode/stream_encoder.h"

#include <omp.h>
#include <sys/mman.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <exception>
#include <random>

#include "capture/load_capture.h"
#include "codec/color_transform.h"
#include "codec/vq_codebook.h"
#include "container/pif_stream.h"
#include "encode/apply_projector.h"
#include "encode/encoder.h"
#include "encode/sample_peak.h"
#include "relight/positional.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

constexpr size_t kVqSamples = VqTraining{}.max_samples;  // training blocks per plane
constexpr uint64_t kReaderRows = 64;
constexpr int kExrChunkRows = 16;
constexpr uint64_t kDefaultBandBytes = uint64_t(96) << 20;  // frames per band without a budget     // rows per chunk of a ZIP-compressed scanline EXR  // what OpenEXR/OIIO may hold per open file, in rows

int threads() { return std::max(1, omp_get_max_threads()); }

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Tiles coded at once by the writer (plan_bytes counts them): two per thread within a budget;
// without one, a strip's width, at most 16.
int writer_batch(int tiles_x, bool budget) {
  const int two_each = 2 * threads();
  return budget ? two_each : std::min(16, std::max(two_each, tiles_x));
}

// A band of `band` rows of every loaded frame (planar float) and the readers' buffers (each
// thread's RGB float rows, and about as much again inside OIIO and OpenEXR).
uint64_t frame_bytes(int W, int loaded, int band) {
  const uint64_t row = uint64_t(W) * 3 * 4;
  return uint64_t(loaded) * band * row + uint64_t(threads()) * (band + kReaderRows) * row * 2;
}

// The bytes a plan with strips of `strip` rows read in bands of `band` rows holds at most.
uint64_t plan_bytes(int W, int loaded, int K, const CodecChoice& codec, int strip, int band,
                    int tiles_x, bool budget) {
  const uint64_t row = uint64_t(W) * 3 * 4;  // one row of RGB float
  const uint64_t t = uint64_t(threads()), T = uint64_t(codec.tile_size);
  uint64_t fixed = 0;
  if (codec.codec == "vq") fixed += uint64_t(3) * K * kVqSamples * 16 * 4 + 3ull * K * 256 * 64;
  const uint64_t frames = frame_bytes(W, loaded, band);
  const uint64_t maps = uint64_t(K) * strip * row;
  const uint64_t tile = uint64_t(3) * K * T * T * 4;
  // The batch's payloads, and per thread the tile's planes, their stored copy and the codec's
  // own buffers (a zstd context at level 6 holds several MiB for a large tile; zstd shrinks its
  // tables for small inputs).
  const uint64_t writer = (uint64_t(writer_batch(tiles_x, budget)) + 4 * t) * tile +
                          t * std::min(uint64_t(8) << 20, 4 * tile);
  return fixed + frames + maps + writer;
}

std::string mib(uint64_t bytes) {
  if (bytes < (uint64_t(16) << 20)) return std::to_string((bytes + 1023) >> 10) + " KiB";
  return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB";
}

// Sizes a large buffer so the kernel backs it with transparent huge pages where it can: one page
// fault per 2 MiB instead of per 4 KiB when it is first written (faults dominated the encode of
// a 1024×256 × 200 capture otherwise).
void resize_huge(std::vector<float>& v, size_t n) {
  v.clear();
  v.shrink_to_fit();
  v.reserve(n);
  const uintptr_t page = 4096, begin = (reinterpret_cast<uintptr_t>(v.data()) + page - 1) & ~(page - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(v.data() + n) & ~(page - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  v.resize(n);
}

// The fixed random sample of 4×4 blocks the vq codebooks train on: selection sampling (sorted,
// uniform) of min(n, 4096) of the n blocks of a plane, the same for every plane.
std::vector<size_t> vq_sample_blocks(size_t n) {
  const size_t m = std::min(n, kVqSamples);
  std::vector<size_t> chosen;
  chosen.reserve(m);
  std::mt19937_64 rng(VqTraining{}.seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (size_t i = 0; i < n && chosen.size() < m; ++i)
    if (double(n - i) * u(rng) < double(m - chosen.size())) chosen.push_back(i);
  return chosen;
}

// The training blocks of every plane, in the codec's colour space, gathered strip by strip.
struct VqGather {
  int width = 0, height = 0, count = 0;
  ColorSpace color = ColorSpace::rgb;
  std::vector<size_t> blocks;
  std::vector<std::vector<float>> planes;  // [plane][sample·16 + e]

  VqGather(int w, int h, int lmax, ColorSpace c) : width(w), height(h), count(sh_count(lmax)),
      color(c), blocks(vq_sample_blocks(size_t((w + 3) / 4) * ((h + 3) / 4))),
      planes(3 * sh_count(lmax), std::vector<float>(blocks.size() * 16)) {}

  // Takes the samples' pixels that lie in `strip` (rows y0 .. y0 + strip.height).
  void add(const CoefficientMaps& strip, int y0) {
    const int bw = (width + 3) / 4;
    const Mat3& m = forward_matrix(color);
    for (size_t s = 0; s < blocks.size(); ++s)
      for (int e = 0; e < 16; ++e) {
        const int bx = int(blocks[s] % bw), by = int(blocks[s] / bw);
        const int y = std::min(by * 4 + e / 4, height - 1), x = std::min(bx * 4 + e % 4, width - 1);
        if (y < y0 || y >= y0 + strip.height) continue;
        const size_t at = size_t(y - y0) * width + x;
        for (int k = 0; k < count; ++k) {
          float v[3] = {strip.map(0, k)[at], strip.map(1, k)[at], strip.map(2, k)[at]};
          if (color != ColorSpace::rgb) transform_planes(m, v, v + 1, v + 2, 1);
          for (int c = 0; c < 3; ++c) planes[size_t(c) * count + k][s * 16 + e] = v[c];
        }
      }
  }

  std::vector<VqCodebook> train() const {
    std::vector<VqCodebook> books(planes.size());
    VqTraining opt;
    opt.max_samples = blocks.size();
#pragma omp parallel for schedule(dynamic)
    for (int p = 0; p < int(planes.size()); ++p)
      books[p] = train_codebook(planes[p].data(), blocks.size(), 16, opt);
    return books;
  }
};

// Reads bands of rows of every kept frame and projects them into strips of coefficient maps.
class StripReader {
 public:
  StripReader(const fs::path& dir, const Manifest& manifest, const FloatProjector& projector,
              const StreamPlan& plan, bool allow_nonfinite, const std::vector<float>& static_layer,
              StreamEncodeReport& report)
      : dir_(dir), manifest_(manifest), p_(projector), plan_(plan), allow_(allow_nonfinite),
        static_(static_layer), report_(report), width_(manifest.width),
        interleaved_(threads()) {}

  // (Re)sizes the buffers for bands of `rows` rows.
  void use_bands_of(int rows) {
    if (rows == rows_) return;
    rows_ = rows;
    resize_huge(band_, size_t(p_.cols) * rows * width_ * 3);
    for (auto& b : interleaved_) resize_huge(b, size_t(rows) * width_ * 3);
  }

  // Reads rows [y0, y0 + maps.height) into `maps` (projected when `project`), tracking the
  // brightest sample. `count_nonfinite`: add replaced values to the report (final pass only).
  void fill(int y0, CoefficientMaps* maps, bool count_nonfinite) {
    const int rows = maps ? maps->height : 0;
    use_bands_of(plan_.band_rows);
    for (int b0 = 0; b0 < rows; b0 += plan_.band_rows) {
      const int h = std::min(plan_.band_rows, rows - b0);
      auto t0 = std::chrono::steady_clock::now();
      read_band(y0 + b0, h, count_nonfinite);
      report_.read_seconds += since(t0);
      t0 = std::chrono::steady_clock::now();
      project_band(*maps, b0, h);
      report_.project_seconds += since(t0);
    }
  }
  // Reads rows only, for the peak (SamplePeak).
  void scan(int y0, int rows) {
    use_bands_of(plan_.scan_rows);
    for (int b0 = 0; b0 < rows; b0 += plan_.scan_rows) {
      auto t0 = std::chrono::steady_clock::now();
      read_band(y0 + b0, std::min(plan_.scan_rows, rows - b0), false);
      report_.read_seconds += since(t0);
    }
  }
  float peak() const { return peak_.peak(); }

 private:
  // Every kept frame's rows [y0, y0 + h), planar ([frame][c][pixel]), checked. The first
  // failing frame in grid order is reported, whatever the thread timing.
  void read_band(int y0, int h, bool count_nonfinite) {
    const int n = p_.cols;
    const size_t plane = size_t(h) * width_;
    std::vector<std::exception_ptr> errors(n);
    size_t replaced = 0;
    std::vector<SamplePeak> peaks(threads());
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : replaced)
    for (int j = 0; j < n; ++j) {
      try {
        float* rgb = interleaved_[omp_get_thread_num()].data();
        const fs::path file = dir_ / manifest_.frames[p_.directions[j]].file;
        replaced += read_frame_rows(file, y0, y0 + h, width_, allow_, rgb);
        subtract_static_rows(static_, y0, y0 + h, width_, rgb);
        float* dst = band_.data() + size_t(j) * 3 * plane;
        SamplePeak& peak = peaks[omp_get_thread_num()];
        for (size_t i = 0; i < plane; ++i)
          for (int c = 0; c < 3; ++c) {
            const float v = rgb[i * 3 + c];
            dst[c * plane + i] = v;
            peak.add(v);
          }
      } catch (...) {
        errors[j] = std::current_exception();
      }
    }
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    for (const auto& p : peaks) peak_.merge(p);
    if (count_nonfinite) report_.nonfinite_replaced += replaced;
  }

  void project_band(CoefficientMaps& maps, int row0, int h) {
    const size_t plane = size_t(h) * width_;
    std::vector<const float*> rows(p_.cols);
    std::vector<float*> out(p_.rows);
    for (int c = 0; c < 3; ++c) {
      for (int j = 0; j < p_.cols; ++j) rows[j] = band_.data() + (size_t(j) * 3 + c) * plane;
      for (int k = 0; k < p_.rows; ++k) out[k] = maps.map(c, k) + size_t(row0) * width_;
      apply_projector(p_, rows.data(), plane, out.data());
    }
  }

  const fs::path& dir_;
  const Manifest& manifest_;
  const FloatProjector& p_;
  const StreamPlan& plan_;
  bool allow_;
  const std::vector<float>& static_;  // taken out of every frame (capture/load_capture.h)
  StreamEncodeReport& report_;
  int width_;
  std::vector<float> band_;
  std::vector<std::vector<float>> interleaved_;
  int rows_ = 0;  // the bands the buffers hold
  SamplePeak peak_;  // of every sample read; skipped directions are zero (as capture_peak)
};

// Whether a capture folder has what the shadow layer needs: an unshadowed pass and depth.
bool wants_shadow_layer(const fs::path& dir) {
  const Manifest m = read_manifest(dir);
  return m.has_unshadowed() && m.depth_file.has_value();
}

// The capture and its unshadowed pass whole in memory, the shadow layer, then one write_pif.
StreamEncodeReport encode_with_shadow_layer(const fs::path& dir, const fs::path& output,
                                            const StreamEncodeOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  StreamEncodeReport report;
  LoadOptions load{o.allow_nonfinite, o.progress};
  load.unshadowed = o.unshadowed_dir.empty();  // the capture's own pass
  CaptureStack f = load_capture(dir, load);
  if (f.depth.empty())
    throw Error(dir.string() + ": the shadow layer needs the capture's depth pass (capture with "
                "--depth, or encode with --no-shadows)");
  CaptureStack u;
  if (o.unshadowed_dir.empty()) {
    u.dir = f.dir, u.manifest = f.manifest, u.grid = f.grid;
    u.width = f.width, u.height = f.height;
    u.samples = std::move(f.unshadowed);
    f.unshadowed = {};
  } else {
    load.unshadowed = false;
    u = load_capture(o.unshadowed_dir, load);
  }
  report.read_seconds = since(t_start);
  report.projector = make_projector(f.grid, o.fit);
  const Manifest& m = f.manifest;
  const SurfacePoints points = surface_points(m.camera, m.world_frame, f.width, f.height, f.depth);
  const Vec3 eye = m.world_frame.to_core(m.camera.eye);
  const double peak = capture_peak(f);
  ShadowEncoding enc =
      encode_shadow_layer(f, std::move(u), report.projector, points, eye, o.shadow, o.progress);
  report.project_seconds = since(t_start) - report.read_seconds;
  PifWriteOptions w = pif_write_options(o.codec, enc.maps.count(), peak);
  w.depth = f.depth;
  w.static_layer = f.static_layer;
  add_shadow_layer(w, enc.layer);
  nlohmann::json meta = pif_meta(m, report.projector);
  meta["shadows"] = {{"method", "visibility_hull"},
                     {"traced_pixels", enc.report.traced_pixels},
                     {"plain_fits_better", enc.report.plain_fits_better},
                     {"hull", {{"cells", {enc.report.hull_nx, enc.report.hull_ny, enc.report.hull_nz}},
                               {"cell", enc.report.hull_cell}}},
                     {"min_agreement", o.shadow.min_agreement}};
  auto t0 = std::chrono::steady_clock::now();
  report.written = write_pif(output, enc.maps, meta, w);
  report.code_seconds = since(t0);
  report.width = f.width, report.height = f.height, report.directions = f.grid.size();
  report.loaded = int(std::count_if(m.frames.begin(), m.frames.end(),
                                    [](const FrameEntry& e) { return !e.skipped; }));
  report.nonfinite_replaced = f.nonfinite_replaced;
  report.plan = StreamPlan{f.height, f.height, 1, f.height, 1, 0};
  report.shadow_layer = true;
  report.shadows = enc.report;
  report.seconds = since(t_start);
  return report;
}

}  // namespace

uint64_t parse_memory_size(const std::string& text, const std::string& field) {
  std::string s = text;
  if (!s.empty() && (s.back() == 'B' || s.back() == 'b')) s.pop_back();
  int shift = 0;
  if (!s.empty() && std::isalpha(static_cast<unsigned char>(s.back()))) {
    const char unit = char(std::toupper(static_cast<unsigned char>(s.back())));
    const std::string units = "KMGT";
    const size_t at = units.find(unit);
    if (at == std::string::npos)
      throw Error(field + ": unknown unit in '" + text + "' (use K, M, G or T)");
    shift = 10 * int(at + 1);
    s.pop_back();
  }
  if (s.empty() || s.find_first_not_of("0123456789.") != std::string::npos)
    throw Error(field + ": expected a size such as 512M or 2G, got '" + text + "'");
  const double v = std::stod(s) * double(uint64_t(1) << shift);
  if (!(v >= 1) || v > 1e18) throw Error(field + ": '" + text + "' is not a usable size");
  return uint64_t(v);
}

StreamPlan plan_stream(int W, int H, int loaded, int lmax, const CodecChoice& codec,
                       uint64_t held, uint64_t budget) {
  const int K = sh_count(lmax), T = codec.tile_size, tiles_x = (W + T - 1) / T;
  const int tiles_y = (H + T - 1) / T;
  auto bytes = [&](int strip, int band) {
    return plan_bytes(W, loaded, K, codec, strip, band, tiles_x, budget != 0) + held;
  };
  StreamPlan plan;
  auto make = [&](int strip, int band) {
    plan.strip_rows = strip, plan.band_rows = band, plan.strips = (H + strip - 1) / strip;
    plan.passes = plan.strips > 1 && (codec.codec == "dct" || codec.codec == "vq") ? 2 : 1;
    plan.bytes = bytes(strip, band);
    // dct's first pass only reads (no maps, no writer): it may read in longer bands, on chunks.
    plan.scan_rows = band;
    if (plan.passes == 2 && codec.codec == "dct") {
      for (int r = H; r > band; r = (r - 1) / kExrChunkRows * kExrChunkRows)
        if (held + frame_bytes(W, loaded, r) <= budget) {
          plan.scan_rows = r;
          plan.bytes = std::max(plan.bytes, held + frame_bytes(W, loaded, r));
          break;
        }
    }
    return plan;
  };
  if (budget == 0) {
    // No bound: all the maps at once (one pass whatever the codec), the frames in bands of
    // about kDefaultBandBytes, on EXR chunks. Reusing one band buffer instead of holding every
    // frame saves touching hundreds of MB of fresh pages (page faults and the kernel's zeroing
    // cost more than the projection on a 1024×256 × 200 capture).
    const uint64_t per_row = uint64_t(loaded) * W * 12;
    int band = int(std::min<uint64_t>(H, std::max<uint64_t>(1, kDefaultBandBytes / per_row)));
    if (band < H && band >= kExrChunkRows) band -= band % kExrChunkRows;
    return make(H, band);
  }
  if (bytes(H, H) <= budget) return make(H, H);
  // All the maps and bands of at least a chunk (one pass), before strips (two for dct, vq).
  for (int band = (H - 1) / kExrChunkRows * kExrChunkRows; band >= kExrChunkRows;
       band -= kExrChunkRows)
    if (bytes(H, band) <= budget) return make(H, band);
  for (int r = tiles_y - 1; r >= 1; --r)
    if (bytes(r * T, r * T) <= budget) return make(r * T, r * T);
  for (int band = T - 1; band >= 1; --band)
    if (bytes(T, band) <= budget) {
      // OpenEXR decodes ZIP scanline files 16 rows at a time: bands on those chunks decode each
      // chunk once (a band of 15 rows decoded about twice the rows it used).
      return make(T, band >= kExrChunkRows ? band - band % kExrChunkRows : band);
    }
  throw Error("--memory-budget " + mib(budget) + " cannot hold even one row of pixels of " +
              std::to_string(loaded) + " frames with one tile row of coefficient maps (" +
              std::to_string(W) + " pixels wide, tile size " + std::to_string(T) + ", l_max " +
              std::to_string(lmax) + "): it needs at least " + mib(bytes(T, 1)) +
              " (raise the budget or lower --tile-size)");
}

StreamEncodeReport encode_capture_to_pif(const fs::path& dir, const fs::path& output,
                                         const StreamEncodeOptions& o) {
  // The shadow layer needs the whole capture in memory: a budget streams without it.
  const bool layer = o.shadows && (!o.unshadowed_dir.empty() || wants_shadow_layer(dir));
  if (layer && o.memory_budget == 0) return encode_with_shadow_layer(dir, output, o);
  const auto t_start = std::chrono::steady_clock::now();
  StreamEncodeReport report;
  report.shadow_layer_left_out = layer;
  std::error_code ec;
  const fs::path root = fs::is_directory(dir, ec) ? dir : dir.parent_path();
  const Manifest manifest = read_manifest(dir);
  const SphereGrid grid(manifest.grid);
  // Refuse an unsupported l_max from the manifest alone, before reading any frame.
  report.projector = make_projector(grid, o.fit);
  const FloatProjector p = float_projector(report.projector, kept_directions(manifest));
  const int W = manifest.width, H = manifest.height, lmax = o.fit.lmax;
  report.width = W, report.height = H, report.directions = grid.size(), report.loaded = p.cols;
  for (int i : p.directions) check_frame_file(root, manifest, grid, i);  // before any pixel
  PifStreamSpec spec{W, H, lmax, 3, pif_meta(manifest, report.projector), {}};
  spec.options.depth = load_capture_depth(root, manifest);
  const std::vector<float> static_layer = load_capture_static(root, manifest);
  const uint64_t held = (spec.options.depth.size() + static_layer.size()) * sizeof(float);
  const StreamPlan plan = plan_stream(W, H, p.cols, lmax, o.codec, held, o.memory_budget);
  report.plan = plan;
  spec.batch = writer_batch((W + o.codec.tile_size - 1) / o.codec.tile_size, o.memory_budget != 0);

  StripReader reader(root, manifest, p, plan, o.allow_nonfinite, static_layer, report);
  const bool vq = o.codec.codec == "vq";
  const int count = sh_count(lmax);
  // Strip i's maps; the last strip may be shorter (the buffer is made anew only then).
  CoefficientMaps strip;
  auto strip_maps = [&](int i) -> CoefficientMaps& {
    const int rows = std::min(plan.strip_rows, H - i * plan.strip_rows);
    if (strip.height != rows) {
      strip = CoefficientMaps();
      strip.width = W, strip.height = rows, strip.lmax = lmax;
      resize_huge(strip.data, size_t(3) * count * W * rows);
    }
    return strip;
  };
  long done = 0;
  const long total = long(plan.strips) * plan.passes;
  auto progress = [&](const char* what) { report_progress(o.progress, ++done, total, what); };
  report_progress(o.progress, 0, total, "encoding strips");

  // The whole-capture facts the header and the codec need: the peak (dct), codebooks (vq).
  std::unique_ptr<VqGather> gather;
  if (vq) {
    ColorSpace color = pif_write_options(o.codec, count, 1).codec.color;
    gather = std::make_unique<VqGather>(W, H, lmax, color);
  }
  if (plan.strips == 1) {
    reader.fill(0, &strip_maps(0), true);
    if (gather) gather->add(strip, 0);
  } else if (plan.passes == 2 && gather) {
    for (int i = 0; i < plan.strips; ++i) {
      reader.fill(i * plan.strip_rows, &strip_maps(i), false);
      gather->add(strip, i * plan.strip_rows);
      progress("whole-capture pass");
    }
  } else if (plan.passes == 2) {  // dct: a read-only pass for the peak
    reader.scan(0, H);
    reader.use_bands_of(0);  // the scan's longer bands go before the strips' maps come
    done += plan.strips;
    report_progress(o.progress, done, total, "whole-capture pass");
  }
  spec.options = [&] {
    PifWriteOptions w = pif_write_options(o.codec, count, reader.peak());
    w.depth = std::move(spec.options.depth);
    w.static_layer = static_layer;
    if (gather) w.codec.codebooks = gather->train();
    return w;
  }();
  gather.reset();

  report.written = write_pif_streamed(output, spec, [&](PifTileSink& sink) {
    for (int i = 0; i < plan.strips; ++i) {
      if (plan.strips > 1) reader.fill(i * plan.strip_rows, &strip_maps(i), true);
      auto t0 = std::chrono::steady_clock::now();
      sink.add_region(strip, 0, i * plan.strip_rows);
      report.code_seconds += since(t0);
      if (plan.strips > 1 || plan.passes == 1) progress("encoding strips");
    }
  });
  report.seconds = since(t_start);
  return report;
}

}  // namespace plenillum
