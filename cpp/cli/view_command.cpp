// plenillum view FILE.pif --lights L.json --yaw .. --pitch .. --fov .. --size WxH -o view.png: a
// relit perspective view of an equirect or cylindrical panorama (cpp/views/panorama_view.h).
#include <chrono>
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "container/pif.h"
#include "encode/write_options.h"
#include "image/image_io.h"
#include "util/error.h"
#include "views/panorama_view.h"

namespace plenillum::cli {

namespace {

struct ViewArgs {
  std::string input, lights, output, size = "640x480";
  ViewSpec view;
};

void run_view(ViewArgs a) {
  if (std::sscanf(a.size.c_str(), "%dx%d", &a.view.width, &a.view.height) != 2 ||
      a.view.width < 1 || a.view.height < 1 || a.view.width > 65536 || a.view.height > 65536)
    throw Error("--size: expected WIDTHxHEIGHT, got '" + a.size + "'");
  PifReader reader(a.input);
  auto lights = read_lights_file(a.lights, world_frame_of_meta(reader.header().meta, a.input));
  auto t0 = std::chrono::steady_clock::now();
  ViewReport r;
  Image out = relight_view(a.input, lights, a.view, &r);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  write_image(a.output, out);
  std::printf("%s: %dx%d view (yaw %g, pitch %g, fov %g) in %.2f ms; %d of %d tiles decoded, "
              "%ld of %ld panorama pixels relit\n",
              a.output.c_str(), out.width, out.height, a.view.yaw_deg, a.view.pitch_deg,
              a.view.fov_deg, ms, r.tiles_decoded, r.tiles_total, r.pixels_relit,
              r.pixels_total);
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* cmd =
      app.add_subcommand("view", "Relight a perspective view of a panorama .pif (equirect, cylindrical)");
  cmd->add_option("input", a->input, ".pif of an equirect or cylindrical capture")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--lights", a->lights, "Lights JSON file (renderer coordinates)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--yaw", a->view.yaw_deg, "Degrees about the panorama's up, towards its right");
  cmd->add_option("--pitch", a->view.pitch_deg, "Degrees up from the horizon")
      ->check(CLI::Range(-89.9, 89.9));
  cmd->add_option("--fov", a->view.fov_deg, "Horizontal field of view, degrees (default 60)")
      ->check(CLI::Range(0.01, 179.0));
  cmd->add_option("--size", a->size, "View size WIDTHxHEIGHT (default 640x480)");
  cmd->add_option("-o,--output", a->output, "Output image (.exr linear, .png sRGB)")->required();
  cmd->callback([a] { run_view(*a); });
}

}  // namespace plenillum::cli
