// Positional lights in the bench, timing part: add_emitters on synthetic maps and a synthetic
// room's depth (an equirect eye inside a box, every ray hits a wall: the worst case, nothing
// skipped) at 1024×256 and 1024×512 — point, spot, area with N samples, 1–8 point lights — each
// against the bytes it must read ÷ the measured bandwidth, and the previous per-pixel path at
// 1024×256 as the row to beat. PSNR against POV-Ray is measured on the attic capture (with its
// depth) in bench_methods.
#include "bench/bench_positional.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "bench/bench_scene.h"
#include "bench/reference_positional.h"
#include "camera/camera_model.h"
#include "capture/capture_stack.h"
#include "image/metrics.h"
#include "relight/positional.h"
#include "relight/scene_relight.h"

namespace plenillum {

namespace {

// Distance from the eye along each pixel's ray to the inside of the box [-5,5]×[0,4]×[-5,5].
std::vector<float> room_depth(const CameraModel& cam, int width, int height) {
  std::vector<float> depth(size_t(width) * height);
  const double lo[3] = {-5, 0, -5}, hi[3] = {5, 4, 5};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Vec3 r = ray_direction(cam, width, height, x + 0.5, y + 0.5);
      const double o[3] = {cam.eye.x, cam.eye.y, cam.eye.z}, d[3] = {r.x, r.y, r.z};
      double t = 1e30;
      for (int a = 0; a < 3; ++a)
        if (std::abs(d[a]) > 1e-12) t = std::min(t, ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a]);
      depth[size_t(y) * width + x] = float(t);
    }
  return depth;
}

BenchRow positional_row(const std::string& name, double ms, double bytes, const Bandwidth& bw,
                        std::string note = "") {
  return timing_row("positional", name, ms, bytes, bw, std::move(note));
}

}  // namespace

PositionalScene synthetic_room(int width, int height, int lmax) {
  PositionalScene s;
  s.maps = synthetic_maps(width, height, lmax, 777);
  CameraModel cam;
  cam.eye = {0.3, 1.3, -0.4};
  cam.look_at = {0.3, 1.3, 1};
  s.points = surface_points(cam, povray_frame(), width, height, room_depth(cam, width, height));
  return s;
}

Light bench_point_light(int i, int n) {
  Light l;
  l.type = LightType::point;
  double a = 2.399963 * i + 0.5;  // spread round the room, under the roof
  double r = n == 1 ? 1.2 : 1.0 + 2.5 * (i + 0.5) / n;
  l.position = {r * std::cos(a), 2.2 + 0.15 * (i % 4), r * std::sin(a)};
  l.color = {1, 0.95f, 0.85f};
  l.intensity = 4.0 / n;
  return l;
}

Light bench_spot_light() {
  Light l;
  l.type = LightType::spot;
  l.position = {1.0, 3.0, 1.5};
  l.axis = normalize(Vec3{-0.3, -1, 0.2});
  l.cone_angle_deg = 35;
  l.blend = 0.3;
  l.color = {1, 0.9f, 0.7f};
  l.intensity = 6;
  return l;
}

Light bench_area_light(int samples) {
  Light l;
  l.type = LightType::area;
  l.position = {-0.5, 3.0, 1.0};
  l.axis = {0, -1, 0};
  l.edge_u = {1.0, 0, 0};
  l.edge_v = {0, 0, 0.8};
  l.samples = samples;
  l.color = {0.9f, 0.95f, 1};
  l.intensity = 5;
  return l;
}

double positional_bytes(const CoefficientMaps& maps, const SurfacePoints& points) {
  // The maps once, the surface points, and the RGB output read and written.
  return double(maps.data.size()) * 4 + double(points.xyz.size()) * 4 +
         double(maps.pixels()) * 3 * 4 * 2;
}

void bench_positional(const Bandwidth& bw, BenchReport& report) {
  for (auto [w, h] : {std::pair{1024, 256}, {1024, 512}}) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    for (int lmax : {4, 6}) {
      PositionalScene s = synthetic_room(w, h, lmax);
      const double bytes = positional_bytes(s.maps, s.points);
      Image out(w, h, 3);
      // Best of many runs for the cheap rows: on a shared machine a run in which either thread
      // lost its core for a scheduler tick (4 ms here) measures the other process.
      auto time = [&](const std::vector<Light>& lights, bool per_pixel = false) {
        std::vector<Image> slides;
        std::vector<Emitter> e = make_emitters(lights, slides);
        if (per_pixel)
          return best_ms([&] { add_emitters_per_pixel(s.maps, e, s.points, out); }, 5, 0.3, 10);
        const bool slow = e.size() > 8;
        return best_ms([&] { add_emitters(s.maps, e, s.points, out); }, slow ? 5 : 60,
                       slow ? 0.3 : 1.5, slow ? 20 : 600);
      };
      const std::string tail = " " + size + " l" + std::to_string(lmax);
      double point = time({bench_point_light(0, 1)});
      report.rows.push_back(positional_row("point light" + tail, point, bytes, bw));
      const std::string key = "point_light_" + size + "_l" + std::to_string(lmax) + "_ms";
      report.summary[key] = point;
      if (w == 1024 && h == 256) {
        double before = time({bench_point_light(0, 1)}, true);
        report.rows.push_back(positional_row(
            "point light" + tail + ", previous per-pixel path", before, bytes, bw,
            "same binary, same run; batched path " + std::to_string(before / point).substr(0, 5) +
                "x faster"));
        report.summary["point_light_" + size + "_l" + std::to_string(lmax) + "_previous_ms"] =
            before;
      }
      if (lmax != 4) continue;
      report.rows.push_back(positional_row("spot light" + tail, time({bench_spot_light()}), bytes,
                                           bw, "every pixel tested, the cone lights part"));
      for (int samples : {16, 64})
        if (samples == 16 || h == 256)
          report.rows.push_back(positional_row("area light " + std::to_string(samples) +
                                                   " samples" + tail,
                                               time({bench_area_light(samples)}), bytes, bw,
                                               "one pass over the maps for all samples"));
      for (int n : {1, 2, 4, 8}) {
        if (h != 256 && n != 8) continue;  // the 1024×512 run: 8 lights only (bench time)
        std::vector<Light> lights;
        for (int i = 0; i < n; ++i) lights.push_back(bench_point_light(i, n));
        report.rows.push_back(positional_row(
            "lights " + std::to_string(n) + " point" + tail, time(lights), bytes, bw,
            "one pass over the maps for all lights"));
      }
      if (h == 256) {  // Different colours: per-channel weights, not one set scaled by a colour.
        std::vector<Light> lights;
        for (int i = 0; i < 4; ++i) {
          lights.push_back(bench_point_light(i, 4));
          lights.back().color = {i % 2 ? 1.f : 0.3f, 0.6f, i % 2 ? 0.3f : 1.f};
        }
        report.rows.push_back(positional_row("lights 4 point, different colours" + tail,
                                             time(lights), bytes, bw,
                                             "per-channel weights"));
      }
    }
  }
}

void bench_positional_scene(const BenchOptions& options, const Bandwidth& bw,
                            const CaptureStack& capture, const CoefficientMaps& maps,
                            const std::string& maps_name, BenchReport& report) {
  if (capture.depth.empty()) return;
  std::vector<std::string> names;
  std::vector<ReferenceRender> refs = ensure_positional_references(options, names);
  const SurfacePoints points =
      surface_points(capture.manifest.camera, capture.manifest.world_frame, maps.width,
                     maps.height, capture.depth);
  const double bytes = positional_bytes(maps, points);
  for (size_t i = 0; i < refs.size(); ++i) {
    const auto& lights = refs[i].lights;
    Image out = relight_scene(maps, lights, &points, "bench");
    double psnr = compare_images(refs[i].image, out).psnr_db;
    double ms = best_ms([&] { relight_scene(maps, lights, &points, "bench"); }, 10, 0.3);
    std::string name = names[i] == "area16" ? "area light 16 samples" : names[i] + " light";
    report.rows.push_back(positional_row(
        name + " " + std::to_string(maps.width) + "x" + std::to_string(maps.height) + " " +
            maps_name + " + depth, vs POV-Ray",
        ms, bytes, bw, "the bench scene's capture; PSNR against POV-Ray's render of the light"));
    report.rows.back().psnr_db = psnr;
    report.summary["positional_psnr_db_" + names[i]] = psnr;
  }
}

}  // namespace plenillum
