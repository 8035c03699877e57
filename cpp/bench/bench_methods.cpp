// Run time against error on the bundled scene: raw-sample interpolation, SH fits at several
// orders, codec settings, sampling density, and what skipping saves — every PSNR against POV-Ray
// renders at lights that are not on the grid.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "bench/bench.h"
#include "bench/bench_positional.h"
#include "bench/bench_scene.h"
#include "capture/capture_stack.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "encode/write_options.h"
#include "image/metrics.h"
#include "relight/half_maps.h"
#include "relight/compressed_relightable.h"
#include "relight/interpolate.h"
#include "relight/relight.h"
#include "sh/projection.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

using RelightFn = std::function<Image(const std::vector<Light>&)>;

double mean_psnr(const std::vector<ReferenceRender>& refs, const RelightFn& relight_fn) {
  double sum = 0;
  for (const auto& ref : refs) sum += compare_images(ref.image, relight_fn(ref.lights)).psnr_db;
  return sum / double(refs.size());
}

BenchRow row(const std::string& group, const std::string& name, double ms, double psnr,
             double bytes, double bound, std::string note = "") {
  BenchRow r;
  r.group = group;
  r.name = name;
  r.ms = ms;
  r.psnr_db = psnr;
  r.bytes = bytes;
  r.bound_ms = bound;
  r.note = std::move(note);
  return r;
}

double sample_bytes(const CaptureStack& c) { return double(c.samples.size()) * sizeof(float); }

// Frames a raw-sample relight must read for these lights (those with a non-zero weight).
int frames_read(const CaptureStack& c, const std::vector<Light>& lights, Interp interp) {
  std::vector<bool> used(c.grid.size(), false);
  for (const auto& l : lights) {
    auto w = interpolation_weights(c.grid, l.direction, interp);
    for (int d = 0; d < c.grid.size(); ++d) used[d] = used[d] || w[d] != 0;
  }
  return int(std::count(used.begin(), used.end(), true));
}

BenchRow raw_row(const std::string& group, const std::string& name, const CaptureStack& c,
                 Interp interp, const std::vector<ReferenceRender>& refs, const Bandwidth& bw) {
  double psnr = mean_psnr(refs, [&](auto& l) { return relight_samples(c, l, interp); });
  double ms = best_ms([&] { relight_samples(c, refs[0].lights, interp); });
  double read = double(frames_read(c, refs[0].lights, interp)) * c.frame_floats() * 4;
  return row(group, name, ms, psnr, sample_bytes(c), bound_ms(read, bw));
}

double relight_ms(const CoefficientMaps& maps, const std::vector<Light>& lights) {
  Image out;
  return best_ms([&] { apply_weights(maps, fold_directional_lights(lights, maps.lmax), out); });
}

// Relighting straight from compressed memory with the tile cache emptied before every run.
double cold_relight_ms(CompressedRelightable& pif, const std::vector<Light>& lights) {
  return best_ms_after([&] { pif.clear_cache(); }, [&] { pif.relight(lights); });
}

double maps_psnr(const CoefficientMaps& maps, const std::vector<ReferenceRender>& refs) {
  return mean_psnr(refs, [&](auto& l) { return relight(maps, l); });
}

struct Fit {
  std::string name;
  FitOptions options;
};

std::vector<Fit> fits(int lmax, int directions) {
  // Laplace–Beltrami damping scaled to the normal matrix (≈ N/4π on the diagonal).
  double lambda = 1e-4 * directions / (4 * 3.14159265358979);
  return {{"quadrature", {lmax, FitMethod::quadrature, Regularizer::none, 0}},
          {"lsq", {lmax, FitMethod::least_squares, Regularizer::none, 0}},
          {"lsq+laplace-beltrami", {lmax, FitMethod::least_squares, Regularizer::laplace_beltrami,
                                    lambda}}};
}

// Encodes `maps` to a .pif with `o` and measures reading it back from disk and relighting, as
// the seed's 0.661 s did (decompression included).
BenchRow pif_row(const std::string& group, const std::string& name, const CoefficientMaps& maps,
                 const nlohmann::json& meta, const PifWriteOptions& o, const fs::path& path,
                 const std::vector<ReferenceRender>& refs, const Bandwidth& bw,
                 PifWriteReport* report_out = nullptr) {
  PifWriteReport rep = write_pif(path, maps, meta, o);
  CoefficientMaps decoded = read_pif(path).maps;
  double psnr = maps_psnr(decoded, refs);
  Image out;
  double ms = best_ms([&] {
    CoefficientMaps m = read_pif(path).maps;
    apply_weights(m, fold_directional_lights(refs[0].lights, m.lmax), out);
  });
  if (report_out) *report_out = rep;
  return row(group, name, ms, psnr, double(rep.bytes), bound_ms(double(rep.bytes), bw),
             "relight after reading and decoding the whole file");
}

PifWriteOptions codec_options(CodecKind kind, double quality_db, const CaptureStack& c, int count) {
  CodecChoice choice;
  choice.codec = to_string(kind);
  choice.quality_db = quality_db;
  return pif_write_options(choice, count, kind == CodecKind::dct ? capture_peak(c) : 1.0);
}

// Relighting straight from compressed memory (CompressedRelightable: DCT tiles relit in the
// DCT domain), cache cold and warm, next to relighting the same file's decoded maps: issue 3
// asks for cold ≤ 3× decoded.
void compressed_rows(const CoefficientMaps& maps, const fs::path& path, const std::string& name,
                     const std::vector<ReferenceRender>& refs, const Bandwidth& bw,
                     BenchReport& report) {
  CoefficientMaps decoded = read_pif(path).maps;
  const double bytes = double(fs::file_size(path));
  const double decoded_bytes = double(decoded.data.size()) * 4;
  double decoded_ms = relight_ms(decoded, refs[0].lights);
  report.rows.push_back(row("compressed", name + ", relight from decoded maps", decoded_ms,
                            maps_psnr(decoded, refs), decoded_bytes, bound_ms(decoded_bytes, bw),
                            "maps decoded beforehand (decode not timed)"));
  CompressedRelightable pif(path);
  double psnr = mean_psnr(refs, [&](auto& l) { return pif.relight(l); });
  double cold = cold_relight_ms(pif, refs[0].lights);
  double warm = best_ms([&] { pif.relight(refs[0].lights); });
  char note[160];
  std::snprintf(note, sizeof note, "%.1fx the decoded-maps time (issue 3: cold <= 3x); %.1f MB "
                "in memory", cold / decoded_ms, double(pif.memory_in_use()) / 1e6);
  report.rows.push_back(row("compressed", name + ", relight from compressed memory, cache cold",
                            cold, psnr, bytes, bound_ms(bytes, bw), note));
  std::snprintf(note, sizeof note, "%.1fx the decoded-maps time", warm / decoded_ms);
  report.rows.push_back(row("compressed", name + ", relight from compressed memory, cache warm",
                            warm, psnr, bytes, bound_ms(bytes, bw), note));
  report.summary["compressed_cold_x_decoded"] = cold / decoded_ms;
  report.summary["compressed_warm_x_decoded"] = warm / decoded_ms;
}

void log(const BenchOptions& o, const std::string& m) {
  if (o.log) o.log(m);
}

}  // namespace

void bench_methods(const BenchOptions& options, const Bandwidth& bw, BenchReport& report) {
  const fs::path scratch = options.out_dir / "scratch";
  fs::create_directories(scratch);
  // Captures first (the slow part, resumable), then references.
  struct Density {
    GridSpec grid;
    std::string name;
  };
  std::vector<Density> densities = {{{5, 10}, "attic_5x10"},
                                    {{7, 14}, "attic_7x14"},
                                    {{10, 20}, "attic_10x20"},
                                    {{14, 28}, "attic_14x28"},
                                    {{20, 40}, "attic_20x40"}};
  if (options.quick) densities.resize(3);
  std::vector<BenchCapture> captures;
  // The 200-direction capture also gets its depth pass, for the positional-light rows.
  for (auto& d : densities)
    captures.push_back(ensure_capture(options, d.grid, false, d.name, d.name == "attic_10x20"));
  BenchCapture probed = ensure_capture(options, {10, 20}, true, "attic_10x20_group_probe");
  std::vector<ReferenceRender> refs = ensure_references(options);

  // Every method on the 200-direction capture.
  log(options, "methods on the 200-direction capture");
  CaptureStack main = load_capture(captures[2].dir);
  for (Interp interp : {Interp::nearest, Interp::bilinear, Interp::bicubic})
    report.rows.push_back(raw_row("method", "raw samples " + to_string(interp), main, interp, refs,
                                  bw));
  double f16_loss = 0;
  CoefficientMaps codec_base;
  Projector codec_projector;
  for (int lmax = 2; lmax <= 8; ++lmax)
    for (const Fit& fit : fits(lmax, main.grid.size())) {
      Projector p;
      try {
        p = make_projector(main.grid, fit.options);
      } catch (const std::exception& e) {
        log(options, std::string("skipped: ") + e.what());
        continue;
      }
      CoefficientMaps maps = project_capture(main, p);
      std::string name = "SH l" + std::to_string(lmax) + " " + fit.name;
      double psnr = maps_psnr(maps, refs);
      double bytes = double(maps.data.size()) * 4;
      report.rows.push_back(row("method", name + " float32", relight_ms(maps, refs[0].lights), psnr,
                                bytes, bound_ms(bytes, bw)));
      if (fit.options.method == FitMethod::quadrature) {
        HalfCoefficientMaps half = to_half(maps);
        double psnr16 = mean_psnr(refs, [&](auto& l) {
          Image out;
          apply_weights(half, fold_directional_lights(l, lmax), out);
          return out;
        });
        Image out;
        double ms16 = best_ms(
            [&] { apply_weights(half, fold_directional_lights(refs[0].lights, lmax), out); });
        report.rows.push_back(row("method", name + " float16", ms16, psnr16, bytes / 2,
                                  bound_ms(bytes / 2, bw),
                                  "PSNR loss vs float32 " + std::to_string(psnr - psnr16) + " dB"));
        f16_loss = std::max(f16_loss, psnr - psnr16);
        if (lmax == 6) {
          codec_base = maps;
          codec_projector = p;
        }
      }
    }
  report.summary["float16_max_psnr_loss_db"] = f16_loss;

  // Codec settings on the l_max-6 quadrature maps.
  log(options, "codecs");
  const nlohmann::json meta = pif_meta(main.manifest, codec_projector);
  const int count = codec_base.count();
  report.rows.push_back(pif_row("method", "pif raw l6", codec_base, meta,
                                codec_options(CodecKind::raw, 0, main, count),
                                scratch / "raw.pif", refs, bw));
  for (double q : {35.0, 45.0, 55.0})
    report.rows.push_back(pif_row("method", "pif dct " + std::to_string(int(q)) + " dB l6",
                                  codec_base, meta, codec_options(CodecKind::dct, q, main, count),
                                  scratch / ("dct" + std::to_string(int(q)) + ".pif"), refs, bw));
  report.rows.push_back(pif_row("method", "pif vq l6", codec_base, meta,
                                codec_options(CodecKind::vq, 0, main, count), scratch / "vq.pif",
                                refs, bw));
  compressed_rows(codec_base, scratch / "dct45.pif", "pif dct 45 dB l6", refs, bw, report);

  // Positional lights on the same maps and the capture's depth, against POV-Ray.
  log(options, "positional lights");
  bench_positional_scene(options, bw, main, codec_base, "SH l6 quadrature", report);

  // Skip what the scene doesn't need: lower-order and empty tiles, each setting encoded with the
  // skip off (fraction 0) and on, so bytes, encode time, relight time and PSNR are compared.
  log(options, "adaptive order");
  struct SkipCodec {
    const char* name;
    CodecKind kind;
    double quality_db;
    std::vector<double> fractions;
  };
  for (const SkipCodec& sc : {SkipCodec{"raw", CodecKind::raw, 0, {0.0, 1e-4, 1e-3, 1e-2}},
                              SkipCodec{"dct 45 dB", CodecKind::dct, 45, {0.0, 1e-3}}}) {
    BenchRow off;
    double off_encode = kNoValue;
    for (double fraction : sc.fractions) {
      PifWriteOptions o = codec_options(sc.kind, sc.quality_db, main, count);
      o.tile_size = 16;
      o.order_energy_fraction = fraction;
      o.constant_fraction = 0;  // measured alone below
      PifWriteReport rep;
      char name[96];
      std::snprintf(name, sizeof name, "order_energy_fraction %g (%s l6, 16px tiles)", fraction,
                    sc.name);
      const fs::path path = scratch / "order.pif";
      double encode_ms = best_ms([&] { write_pif(path, codec_base, meta, o); }, 1, 0, 2);
      BenchRow r = pif_row("skip", name, codec_base, meta, o, path, refs, bw, &rep);
      if (sc.kind == CodecKind::dct) {  // what the viewer does: relight from compressed memory
        CompressedRelightable pif(path);
        r.ms = cold_relight_ms(pif, refs[0].lights);
        r.note = "relight from compressed memory, cache cold";
      }
      if (fraction == 0) {
        off = r;
        off_encode = encode_ms;
      }
      char note[320];
      std::snprintf(note, sizeof note,
                    "%d of %d tiles lower order, %d empty; %.1f%% of coefficients stored; vs off: "
                    "%.0f bytes saved, encode %.0f ms (%+.0f), relight %+.2f ms, PSNR cost %.3f dB",
                    rep.reduced_order_tiles, rep.tiles, rep.empty_tiles,
                    100.0 * double(rep.coefficients_stored) / double(rep.coefficients_full),
                    off.bytes - r.bytes, encode_ms, encode_ms - off_encode, r.ms - off.ms,
                    off.psnr_db - r.psnr_db);
      r.note = note + (sc.kind == CodecKind::dct ? "; relight from compressed memory, cold"
                                                 : std::string("; relight after decoding"));
      report.rows.push_back(r);
    }
  }

  // Skip what the scene doesn't need: pixels the light does not change, stored as their
  // constant (Y00 only), encoded with the option off and on.
  log(options, "constant pixels");
  for (const SkipCodec& sc : {SkipCodec{"raw", CodecKind::raw, 0, {}},
                              SkipCodec{"dct 45 dB", CodecKind::dct, 45, {}}}) {
    BenchRow off;
    double off_encode = kNoValue;
    for (bool on : {false, true}) {
      PifWriteOptions o = codec_options(sc.kind, sc.quality_db, main, count);
      o.tile_size = 16;
      o.constant_fraction = on ? kDefaultConstantFraction : 0;
      PifWriteReport rep;
      char name[96];
      std::snprintf(name, sizeof name, "constant pixels %s (%s l6, 16px tiles)",
                    on ? "on" : "off", sc.name);
      const fs::path path = scratch / "constant.pif";
      double encode_ms = best_ms([&] { write_pif(path, codec_base, meta, o); }, 1, 0, 2);
      BenchRow r = pif_row("skip", name, codec_base, meta, o, path, refs, bw, &rep);
      if (sc.kind == CodecKind::dct) {
        CompressedRelightable pif(path);
        r.ms = cold_relight_ms(pif, refs[0].lights);
      }
      if (!on) {
        off = r;
        off_encode = encode_ms;
      }
      char note[320];
      std::snprintf(note, sizeof note,
                    "%llu of %zu pixels stored as constants (threshold %g); vs off: %.0f bytes "
                    "saved, encode %.0f ms (%+.0f), relight %+.2f ms, PSNR cost %.3f dB; %s",
                    (unsigned long long)rep.constant_pixels, codec_base.pixels(),
                    o.constant_fraction, off.bytes - r.bytes, encode_ms, encode_ms - off_encode,
                    r.ms - off.ms, off.psnr_db - r.psnr_db,
                    sc.kind == CodecKind::dct ? "relight from compressed memory, cold"
                                              : "relight after decoding");
      r.note = note;
      report.rows.push_back(r);
      if (on) report.summary[std::string("constant_pixels_") + sc.name] = rep.constant_pixels;
    }
  }

  // Skip what the scene doesn't need: renders the probe found black.
  {
    CaptureStack pc = load_capture(probed.dir);
    CoefficientMaps maps = project_capture(pc, codec_projector);
    double psnr = maps_psnr(maps, refs);
    double full = maps_psnr(codec_base, refs);
    report.rows.push_back(row("skip", "capture 200 directions, no probe", captures[2].seconds * 1e3,
                              full, sample_bytes(main), kNoValue, "SH l6 quadrature PSNR"));
    char note[200];
    std::snprintf(note, sizeof note,
                  "%d group probe frames, %d of 200 renders skipped; PSNR cost %.3f dB",
                  probed.probed, probed.skipped, full - psnr);
    report.rows.push_back(row("skip", "capture 200 directions, probe", probed.seconds * 1e3, psnr,
                              sample_bytes(pc), kNoValue, note));
    report.summary["probe_skipped_renders"] = probed.skipped;
    report.summary["probe_capture_s"] = probed.seconds;
    report.summary["full_capture_s"] = captures[2].seconds;
  }

  // Sampling density: how many renders the scene needs.
  log(options, "sampling density");
  for (size_t i = 0; i < captures.size(); ++i) {
    CaptureStack c = i == 2 ? std::move(main) : load_capture(captures[i].dir);
    const std::string n = std::to_string(c.grid.size()) + " dirs (" +
                          std::to_string(c.grid.n_theta()) + "x" +
                          std::to_string(c.grid.n_phi()) + ")";
    report.rows.push_back(raw_row("density", n + " raw bilinear", c, Interp::bilinear, refs, bw));
    int lmax = std::min(8, c.grid.max_exact_lmax());
    Projector p = make_projector(c.grid, {lmax, FitMethod::quadrature, Regularizer::none, 0});
    CoefficientMaps maps = project_capture(c, p);
    double bytes = double(maps.data.size()) * 4;
    report.rows.push_back(row("density", n + " SH l" + std::to_string(lmax) + " quadrature",
                              relight_ms(maps, refs[0].lights), maps_psnr(maps, refs), bytes,
                              bound_ms(bytes, bw),
                              "capture " + std::to_string(captures[i].seconds) + " s"));
  }
}

}  // namespace plenillum
