// The dark frame (see povray_driver.h): the scene with the capture's camera and templates but no
// grid light, which is what the scene shows on its own (its lights, sky, emitters). Rendered as
// a reference render under no lights; measured, explained from the scene's text, and kept by a
// capture as its static layer. Also `capture povray --check`.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "image/image_io.h"
#include "sampler/povray_internal.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace povray_detail {

DarkFrameReport render_dark_frame(const PovraySettings& settings, int width, int height,
                                  const fs::path& output, int threads, const ProgressFn& progress) {
  PovrayReferenceOptions r;
  r.povray = settings;
  r.povray.width = width, r.povray.height = height;
  r.output = output;
  r.threads = threads;
  r.progress = progress;
  auto t0 = std::chrono::steady_clock::now();
  render_povray_reference(r, {});
  DarkFrameReport d;
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  d.width = width, d.height = height;
  measure_dark_frame(read_image_channels(output, 3), d);
  d.findings = scan_povray_scene(settings.scene);
  return d;
}

void measure_dark_frame(const Image& image, DarkFrameReport& d) {
  d.lit_pixels = 0, d.max_value = 0;
  for (size_t p = 0; p < image.pixel_count(); ++p) {
    float m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(image.pixels[p * 3 + c]));
    d.max_value = std::max(d.max_value, std::isfinite(m) ? m : INFINITY);
    d.lit_pixels += m > kDarkLitLevel;
  }
}

}  // namespace povray_detail

std::string describe_dark_frame(const DarkFrameReport& d, double frame_seconds) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line,
                "dark frame (%dx%d, no grid light): %.1f %% of the pixels lit (above %g), "
                "brightest %.3g\n",
                d.width, d.height, 100 * d.lit_share(), double(kDarkLitLevel), double(d.max_value));
  s << line;
  int unguarded_lights = 0, adds = 0;
  for (const SceneFinding& f : d.findings) {
    s << "  " << f.file.string() << ":" << f.line << ": " << f.keyword << ": "
      << (f.guarded ? "guarded by #ifndef (PLENILLUM): left out of the capture"
                    : finding_effect(f.keyword))
      << "\n";
    if (!f.guarded && f.keyword == "light_source") ++unguarded_lights;
    if (!f.guarded && finding_adds_light(f.keyword)) ++adds;
  }
  if (d.lit_pixels > 0 && adds == 0)
    s << "  the scene's text names nothing that glows on its own; look for it in included files "
         "that are not next to the scene\n";
  if (d.lit_pixels > 0 && d.left_in_frames)
    s << "  --no-static-layer: what is lit here stays in every grid frame, and relighting will "
         "scale it with the new lights\n";
  else if (d.lit_pixels > 0)
    s << "  what is lit here is " << (d.static_layer ? "kept" : "to be kept")
      << " as the static layer: taken out of every grid frame, stored in the .pif, added back "
         "by relight (--no-static-layer leaves it out)\n";
  else
    s << "  nothing is lit without the grid light: no static layer needed\n";
  if (unguarded_lights > 0)
    s << "  to capture without the scene's own lights instead, guard them:\n"
         "    #ifndef (PLENILLUM)  light_source { … }  #end\n"
         "  (the capture's wrapper scene declares PLENILLUM = 1 before including the scene)\n";
  if (frame_seconds > 0) {
    std::snprintf(line, sizeof line,
                  "one frame at full size: %.2f s (one POV-Ray process, its start-up of about "
                  "0.5 s included; a capture's runs of frames share one start)\n",
                  frame_seconds);
    s << line;
  }
  return s.str();
}

PovrayCheckReport check_povray_scene(const PovrayCaptureOptions& o) {
  const PovraySettings& s = o.povray;
  povray_detail::check_settings(s);
  const fs::path parent = o.output_dir.empty() ? fs::temp_directory_path() : fs::absolute(o.output_dir);
  fs::create_directories(parent);
  povray_detail::TempDir work(parent);
  PovrayCheckReport r;
  const int pw = std::max(4, s.width / std::max(1, o.probe_divisor));
  const int ph = std::max(2, s.height / std::max(1, o.probe_divisor));
  r.dark = povray_detail::render_dark_frame(s, pw, ph, work.path() / "dark.exr",
                                            povray_image_threads(o.jobs),
                                            o.progress);
  PovrayReferenceOptions one;
  one.povray = s;
  one.output = work.path() / "one.exr";
  one.threads = 1;  // as a capture's processes run
  auto t0 = std::chrono::steady_clock::now();
  render_povray_reference(one, {Light{}});
  r.frame_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.text = describe_dark_frame(r.dark, r.frame_seconds);
  return r;
}

}  // namespace plenillum
