// The shadow layer in the bench (docs/shadows.md): on a 200-direction attic capture with its
// unshadowed and depth passes, the layer encoded raw and dct q30 (bytes of each part: maps,
// hull, depth, selector), its ablation (hull off, selector off, max(f, U) off, anchors off, hull resolution
// halved), beside plain SH and the raw samples interpolated, every PSNR and share of pixels
// within 5 % against POV-Ray at the bench's off-grid directional lights; and the time of a
// shadowed directional relight at 1024×256 beside the SH kernel's in the same run, and of the
// demo's point, area and environment lights.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <omp.h>

#include "bench/bench.h"
#include "bench/bench_scene.h"
#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "container/depth_codec.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "encode/shadow_encode.h"
#include "encode/write_options.h"
#include "image/image_io.h"
#include "image/metrics.h"
#include "relight/interpolate.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "sh/projection.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// fn's CPU time on the calling thread, ms.
template <typename Fn>
double thread_cpu_ms(const Fn& fn) {
  timespec a, b;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
  fn();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
  return (b.tv_sec - a.tv_sec) * 1e3 + (b.tv_nsec - a.tv_nsec) * 1e-6;
}

struct Score {
  double psnr = 0, within = 0;  // means over the references; within in %
};

template <typename Fn>
Score score(const std::vector<ReferenceRender>& refs, const Fn& relight_fn) {
  Score s;
  for (const auto& ref : refs) {
    const ImageComparison c = compare_images(ref.image, relight_fn(ref.lights));
    s.psnr += c.psnr_db / double(refs.size());
    s.within += 100.0 * c.share_within / double(refs.size());
  }
  return s;
}

BenchRow shadow_row(const std::string& name, double ms, const Score& s, double bytes,
                    double pixels, const std::string& note) {
  BenchRow r;
  r.group = "shadow";
  r.name = name;
  r.ms = ms;
  r.psnr_db = s.psnr;
  r.bytes = bytes;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.1f%% within 5%%, %.2f B/px", s.within, bytes / pixels);
  r.note = buf + (note.empty() ? std::string() : "; " + note);
  return r;
}

// What one variant of the layer stores and scores, read back from its .pif as `relight` does.
struct LayerFile {
  PifContents pif;
  SurfacePoints points;
  ShadowLayer layer;
  double maps_bytes = 0, hull_bytes = 0, depth_bytes = 0, selector_bytes = 0, ambient_bytes = 0;
  double total = 0;
};

LayerFile write_and_read(const fs::path& path, const ShadowEncoding& enc, const CaptureStack& f,
                         const Projector& projector, const CodecChoice& codec) {
  PifWriteOptions w = pif_write_options(codec, enc.maps.count(), capture_peak(f));
  w.depth = f.depth;
  add_shadow_layer(w, enc.layer);
  const PifWriteReport rep = write_pif(path, enc.maps, pif_meta(f.manifest, projector), w);
  LayerFile out;
  out.pif = read_pif(path);
  out.points = surface_points_from_meta(out.pif.header.meta, f.width, f.height, out.pif.depth,
                                        path.string());
  out.layer = shadow_layer_from_sections(out.pif.visibility_hull, out.pif.shadow_selector,
                                         out.pif.ambient_visibility, f.pixels(), path.string());
  out.total = double(rep.bytes);
  out.hull_bytes = double(w.visibility_hull.size());
  out.selector_bytes = double(w.shadow_selector.size());
  out.ambient_bytes = double(w.ambient_visibility.size());
  out.depth_bytes = double(encode_depth_log16(f.depth, f.width).size());
  out.maps_bytes =
      out.total - out.hull_bytes - out.selector_bytes - out.ambient_bytes - out.depth_bytes;
  return out;
}

std::string parts_note(const LayerFile& l, double pixels) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "B/px: maps %.2f, hull %.2f, depth %.2f, selector %.3f, ambient %.2f",
                l.maps_bytes / pixels, l.hull_bytes / pixels, l.depth_bytes / pixels,
                l.selector_bytes / pixels, l.ambient_bytes / pixels);
  return buf;
}

// The layer's relight (relight_scene, the CLI's path) scored and timed; with `trace` off the
// same maps relit with visibility 1 (the hull-off ablation).
BenchRow layer_row(const std::string& name, const LayerFile& l, bool trace,
                   const std::vector<ReferenceRender>& refs, double pixels, std::string note) {
  const ShadowLayer none;
  const ShadowLayer* layer = trace ? &l.layer : &none;
  auto relit = [&](const std::vector<Light>& lights) {
    return relight_scene(l.pif.maps, lights, &l.points, name, layer);
  };
  const Score s = score(refs, relit);
  const double ms = best_ms([&] { relit(refs[0].lights); }, 5, 0.2, 20);
  return shadow_row(name, ms, s, l.total, pixels, note);
}

CodecChoice codec(const std::string& kind, double quality) {
  CodecChoice c;
  c.codec = kind;
  c.quality_db = quality;
  return c;
}

// The capture the rows use: options.shadow_capture, or the bench's own 200-direction capture
// (rendered with its depth and unshadowed passes when missing).
CaptureStack load_shadow_capture(const BenchOptions& options) {
  fs::path dir = options.shadow_capture;
  if (dir.empty()) dir = ensure_capture(options, {10, 20}, false, "attic_10x20", true).dir;
  LoadOptions load;
  load.unshadowed = true;
  if (options.log) options.log("shadow layer: loading " + dir.string());
  CaptureStack c = load_capture(dir, load);
  if (!c.has_unshadowed() || c.depth.empty())
    throw Error(dir.string() + ": the shadow-layer rows need a capture with its unshadowed and "
                "depth passes (plenillum capture povray --depth)");
  // Its references are rendered from the bench's camera (bench_scene.cpp): it must be the same.
  const CameraModel& cam = c.manifest.camera;
  const CameraModel want = bench_povray_settings(options).camera;
  if (cam.model != want.model || length(cam.eye - want.eye) > 1e-6 ||
      length(cam.look_at - want.look_at) > 1e-6)
    throw Error(dir.string() + ": the shadow-layer rows compare against POV-Ray renders from the "
                "bench's camera (equirect, eye 0,1.3,-1.5, look-at 0,1.3,1); this capture's "
                "camera differs");
  return c;
}

// The shadowed directional relight at 1024×256 l_max 4 (the SH kernel rows' size): synthetic
// maps, the capture's surface points and traced bits widened to 1024 columns (nearest), its real
// hull; timed beside the SH kernel on the same maps, in the same run.
void speed_rows(const LayerFile& l, const std::vector<ReferenceRender>& refs, const Bandwidth& bw,
                const fs::path& scratch, BenchReport& report) {
  const int W = 1024, H = 256, w0 = l.points.width, h0 = l.points.height;
  CoefficientMaps maps = synthetic_maps(W, H, 4, 7);
  SurfacePoints points{W, H, std::vector<float>(size_t(W) * H * 3)};
  ShadowLayer layer;
  layer.hull = l.layer.hull;
  layer.traced.resize(size_t(W) * H);
  if (l.layer.has_ambient()) layer.ambient.resize(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t from = size_t(std::min(h0 - 1, y * h0 / H)) * w0 + size_t(x) * w0 / W;
      const size_t to = size_t(y) * W + x;
      std::copy_n(l.points.xyz.data() + 3 * from, 3, points.xyz.data() + 3 * to);
      layer.traced[to] = l.layer.traced[from];
      if (l.layer.has_ambient()) layer.ambient[to] = l.layer.ambient[from];
    }
  const std::vector<Light>& lights = refs[0].lights;
  Image out;
  const double sh_ms =
      best_ms([&] { apply_weights(maps, fold_directional_lights(lights, maps.lmax), out); });
  // Each iteration's light is a fresh direction (a degree apart), so nothing of one shadow map
  // can serve the next: what is timed is one splat of the hull and one look-up per pixel. Like
  // the SH kernel's, the relight writes into an image kept between iterations (a fresh 3 MB
  // image is paged in each time: about 1 ms of page faults, as much as the shadow map).
  int iteration = 0;
  std::vector<Light> moving = lights;
  Image relit;
  const double shadow_ms = best_ms(
      [&] {
        const double a = 0.0175 * (++iteration % 16);
        const Vec3 d = lights[0].direction;
        moving[0].direction = {d.x * std::cos(a) - d.z * std::sin(a), d.y,
                               d.x * std::sin(a) + d.z * std::cos(a)};
        relight_scene(maps, moving, &points, "bench", &layer, relit);
      },
      10, 0.3, 60);
  // The same ratio in CPU time on one thread, best of 20: on this shared machine the wall-clock
  // ratio moves with the load (other processes take the second core mid-run), this far less.
  double sh_cpu = 1e30, shadow_cpu = 1e30;
  {
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    for (int i = 0; i < 20; ++i) {
      sh_cpu = std::min(sh_cpu, thread_cpu_ms([&] {
        apply_weights(maps, fold_directional_lights(lights, maps.lmax), out);
      }));
      shadow_cpu = std::min(shadow_cpu, thread_cpu_ms([&] {
        moving[0].direction = normalize(lights[0].direction + Vec3{0.001 * (i % 7), 0, 0});
        relight_scene(maps, moving, &points, "bench", &layer, relit);
      }));
    }
    omp_set_num_threads(threads);
  }
  const double bytes = double(maps.data.size()) * 4;
  report.rows.push_back(timing_row("shadow", "SH kernel 1024x256 l4 (same run)", sh_ms, bytes, bw));
  char note[200];
  std::snprintf(note, sizeof note,
                "%.2fx the SH kernel in the same run (issue 11: <= 3x); one thread's CPU time "
                "%.2f against %.2f ms: %.2fx",
                shadow_ms / sh_ms, shadow_cpu, sh_cpu, shadow_cpu / sh_cpu);
  report.rows.push_back(timing_row("shadow", "shadow layer directional 1024x256 l4", shadow_ms,
                                   bytes + double(points.xyz.size()) * 4, bw, note));
  report.summary["shadow_directional_1024x256_ms"] = shadow_ms;
  report.summary["shadow_directional_x_sh_kernel"] = shadow_ms / sh_ms;
  report.summary["shadow_directional_x_sh_kernel_cpu_1_thread"] = shadow_cpu / sh_cpu;
  // The demo's point, area (36 samples) and environment (a 32x16 sky with a one-pixel sun)
  // lights, scripts/demo.sh's, relit with the layer at the same size; and the point with a
  // radius (16 shadow rays per pixel, one SH basis).
  const fs::path sky = scratch / "bench_sky.exr";
  {
    Image im(32, 16, 3);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 32; ++x) {
        const float t = (y + 0.5f) / 16;
        const float top[3] = {0.25f, 0.35f, 0.55f}, bottom[3] = {0.04f, 0.035f, 0.03f};
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = top[c] + (bottom[c] - top[c]) * t;
      }
    im.at(28, 3, 0) = 40, im.at(28, 3, 1) = 36, im.at(28, 3, 2) = 30;
    write_image(sky, im);
  }
  const nlohmann::json others = nlohmann::json::parse(R"([
    {"name": "point", "lights": [{"type": "point", "position": [1.2, 3.9, -1.6],
      "color": [1, 0.9, 0.75], "intensity": 8}]},
    {"name": "point_radius", "lights": [{"type": "point",
      "position": [1.2, 3.9, -1.6], "color": [1, 0.9, 0.75], "intensity": 8, "radius": 0.2}]},
    {"name": "area", "lights": [{"type": "area", "position": [-1.2, 3.9, -1.6],
      "axis1": [1.2, 0, 0], "axis2": [0, 0, 0.8], "samples": 36, "color": [0.8, 0.9, 1],
      "intensity": 8}]},
    {"name": "environment", "lights": [{"type": "environment", "image": "bench_sky.exr",
      "intensity": 1}]}])");
  for (const auto& o : others) {
    const std::string name = o["name"].get<std::string>();
    const std::vector<Light> ls = parse_lights(o["lights"], povray_frame(), "bench", scratch);
    const double ms =
        best_ms([&] { relight_scene(maps, ls, &points, "bench", &layer, relit); }, 3, 0.3, 10);
    std::snprintf(note, sizeof note, "%.1fx the SH kernel; the demo's %s light", ms / sh_ms,
                  name.c_str());
    report.rows.push_back(timing_row("shadow", "shadow layer " + name + " 1024x256 l4", ms,
                                     bytes + double(points.xyz.size()) * 4, bw, note));
    report.summary["shadow_" + name + "_1024x256_ms"] = ms;
  }
}

}  // namespace

void bench_shadows(const BenchOptions& options, const Bandwidth& bw, BenchReport& report) {
  const fs::path scratch = options.out_dir / "scratch";
  fs::create_directories(scratch);
  CaptureStack f = load_shadow_capture(options);
  BenchOptions ref_options = options;  // the references at the capture's size
  ref_options.width = f.width, ref_options.height = f.height;
  const std::vector<ReferenceRender> refs = ensure_references(ref_options);
  const double pixels = double(f.pixels());
  CaptureStack u;
  u.dir = f.dir, u.manifest = f.manifest, u.grid = f.grid, u.width = f.width, u.height = f.height;
  u.samples = std::move(f.unshadowed);
  f.unshadowed = {};

  if (options.log) options.log("shadow layer: raw samples and plain SH");
  const double raw_bytes = double(f.samples.size()) * 4;
  for (Interp interp : {Interp::bilinear, Interp::bicubic}) {
    const Score s = score(refs, [&](auto& l) { return relight_samples(f, l, interp); });
    const double ms = best_ms([&] { relight_samples(f, refs[0].lights, interp); }, 5, 0.2, 20);
    report.rows.push_back(shadow_row("raw samples " + to_string(interp), ms, s, raw_bytes, pixels,
                                     "all samples"));
  }
  const Projector projector = make_projector(f.grid, {6, FitMethod::quadrature, Regularizer::none, 0});
  const CoefficientMaps plain = project_capture(f, projector);
  for (const auto& [kind, q] : {std::pair{"raw", 0.0}, std::pair{"dct", 30.0}}) {
    const fs::path path = scratch / (std::string("plain_") + kind + ".pif");
    const CodecChoice c = codec(kind, q);
    const PifWriteReport rep = write_pif(path, plain, pif_meta(f.manifest, projector),
                                         pif_write_options(c, plain.count(), capture_peak(f)));
    const CoefficientMaps decoded = read_pif(path).maps;
    const Score s = score(refs, [&](auto& l) { return relight(decoded, l); });
    Image out;
    const double ms =
        best_ms([&] { apply_weights(decoded, fold_directional_lights(refs[0].lights, 6), out); });
    report.rows.push_back(shadow_row(std::string("SH l6 alone, ") + kind +
                                         (q > 0 ? " q30" : ""),
                                     ms, s, double(rep.bytes), pixels, "decoded maps"));
  }

  // The layer as encode makes it, then each part off in turn.
  const Manifest& m = f.manifest;
  const SurfacePoints points = surface_points(m.camera, m.world_frame, f.width, f.height, f.depth);
  const Vec3 eye = m.world_frame.to_core(m.camera.eye);
  auto encode = [&](const std::string& what, const ShadowEncodeOptions& o) {
    if (options.log) options.log("shadow layer: encoding, " + what);
    return encode_shadow_layer(f, u, projector, points, eye, o);
  };
  const ShadowEncodeOptions defaults;
  ShadowEncoding base = encode("default settings", defaults);
  char note[200];
  std::snprintf(note, sizeof note, "%llu of %llu pixels traced; hull %dx%dx%d of %.3f",
                (unsigned long long)base.report.traced_pixels,
                (unsigned long long)base.report.pixels, base.report.hull_nx, base.report.hull_ny,
                base.report.hull_nz, base.report.hull_cell);
  {
    const LayerFile raw = write_and_read(scratch / "shadow_raw.pif", base, f, projector, codec("raw", 0));
    report.rows.push_back(layer_row("shadow layer, raw", raw, true, refs, pixels,
                                    parts_note(raw, pixels) + "; " + note));
    report.rows.push_back(layer_row("ablation: hull off (S alone at traced pixels), raw", raw,
                                    false, refs, pixels, ""));
    if (options.log) options.log("shadow layer: relight speed at 1024x256");
    speed_rows(raw, refs, bw, scratch, report);
    const LayerFile dct = write_and_read(scratch / "shadow_dct30.pif", base, f, projector, codec("dct", 30));
    report.rows.push_back(layer_row("shadow layer, dct q30", dct, true, refs, pixels,
                                    parts_note(dct, pixels)));
    report.summary["shadow_dct30_bytes_per_pixel"] = dct.total / pixels;
  }
  const int longest = std::max({base.report.hull_nx, base.report.hull_ny, base.report.hull_nz});
  base = {};
  struct Ablation {
    std::string name;
    ShadowEncodeOptions o;
  };
  std::vector<Ablation> ablations(4, {"", defaults});
  ablations[0].name = "ablation: selector off (every surface pixel traced), raw";
  ablations[0].o.min_agreement = 0, ablations[0].o.min_samples = 1;
  ablations[1].name = "ablation: max(f, U) off (S = U alone), raw";
  ablations[1].o.unshadowed_max = false;
  ablations[2].name = "ablation: hull resolution halved, raw";
  ablations[2].o.hull_resolution = longest / 2;
  ablations[3].name = "ablation: one pass of shadowed rays (no anchors), raw";
  ablations[3].o.anchor_reach = 0;
  for (const Ablation& a : ablations) {
    const ShadowEncoding enc = encode(a.name, a.o);
    const LayerFile raw = write_and_read(scratch / "shadow_ablation.pif", enc, f, projector, codec("raw", 0));
    std::snprintf(note, sizeof note, "%llu pixels traced; hull %dx%dx%d of %.3f",
                  (unsigned long long)enc.report.traced_pixels, enc.report.hull_nx,
                  enc.report.hull_ny, enc.report.hull_nz, enc.report.hull_cell);
    report.rows.push_back(layer_row(a.name, raw, true, refs, pixels, note));
  }
}

}  // namespace plenillum
