// Reference renders: the scene under a list of lights, with a capture's camera and templates
// (see povray_driver.h).
#include <fstream>

#include "image/image_io.h"
#include "light/environment_image.h"
#include "sampler/povray_internal.h"
#include "util/atomic_file.h"
#include "sampler/povray_sdl.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using namespace povray_detail;

void render_povray_reference(const PovrayReferenceOptions& o, const std::vector<Light>& lights) {
  const PovraySettings& s = o.povray;
  check_settings(s);
  if (o.output.empty()) throw Error("output: no output image given");
  fs::path exe = resolve_povray(s.povray);
  fs::path out = fs::absolute(o.output);
  fs::create_directories(out.parent_path());
  TempDir work(out.parent_path());
  fs::path setup = work.path() / "plenillum_lights.inc", wrapper = work.path() / "reference.pov";
  // Environments become parallel lights; slides become linear EXRs POV-Ray reads.
  std::vector<Light> expanded;
  std::vector<SlideFile> slides;
  for (const Light& l : lights) {
    if (l.type == LightType::environment) {
      for (const Light& d : environment_as_directional(l)) expanded.push_back(d);
      continue;
    }
    slides.resize(expanded.size() + 1);
    if (l.type == LightType::projector) {
      Image slide = read_image_channels(l.image, 3);
      slides.back().path = work.path() / ("slide_" + std::to_string(expanded.size()) + ".exr");
      slides.back().aspect = double(slide.height) / slide.width;
      write_image(slides.back().path, slide);
    }
    expanded.push_back(l);
  }
  write_text_atomically(setup, povray_lights_include(s.camera, s.width, s.height, expanded,
                                                     s.light_distance, slides));
  write_text_atomically(wrapper, povray_wrapper_scene(setup, fs::absolute(s.scene),
                                                      "a reference render under a list of lights"));
  PovrayPool pool(invocation_for(s, exe, wrapper, std::max(1, o.threads)), work.path(), 1);
  bool written = false;
  pool.run(
      {PovrayRun{0, 0, s.width, s.height}},
      [&](int, const fs::path& file) {
        if (out.extension() == ".exr") {
          fs::rename(file, out);
        } else {
          write_image(out, read_image_channels(file, 3));
        }
        written = true;
      },
      [&] { report_progress(o.progress, written ? 1 : 0, 1, out.filename().string()); });
  if (!written) throw Error(s.scene.string() + ": POV-Ray wrote no image");
}

}  // namespace plenillum
