// `capture povray`: the resume scan, the probe and full-size passes over the frames and their
// unshadowed twins, the manifest (see povray_driver.h). The POV-Ray processes themselves are run
// by PovrayPool.
#include "sampler/povray_driver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <system_error>

#include "camera/camera_model.h"
#include "image/image_io.h"
#include "sampler/povray_internal.h"
#include "sampler/povray_pool.h"
#include "sampler/povray_probe.h"
#include "sampler/povray_sdl.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using namespace povray_detail;

namespace {

const char* kGridInclude = "plenillum_grid.inc";
const char* kCaptureScene = "plenillum_capture.pov";
const char* kSkipSuffix = kSkipMarkerSuffix;
const char* kDepthFile = "depth.exr";
const char* kStaticFile = "static.exr";
const char* kGroupsInclude = "plenillum_groups.inc";
const char* kGroupsScene = "plenillum_groups.pov";

void note(const LogFn& log, const std::string& message) {
  if (log) log(message);
}

bool same(Vec3 a, Vec3 b) { return length(a - b) <= 1e-9 * (1 + length(a)); }

// A folder already holding a capture must hold this one: frames join by file name alone, so
// frames of different settings must never mix.
void check_existing_manifest(const Manifest& old, const Manifest& now, const fs::path& file) {
  auto mismatch = [&](const std::string& field, const std::string& was, const std::string& is) {
    throw Error(file.string() + ": " + field + " is " + was +
                " in the capture already there, but " + is +
                " in this run; use another output folder or the same settings");
  };
  auto grid_text = [](const GridSpec& g) {
    return std::to_string(g.n_theta) + "x" + std::to_string(g.n_phi) + " " + to_string(g.layout);
  };
  if (old.renderer != now.renderer) mismatch("renderer", old.renderer, now.renderer);
  if (old.grid.n_theta != now.grid.n_theta || old.grid.n_phi != now.grid.n_phi ||
      old.grid.layout != now.grid.layout) {
    mismatch("grid", grid_text(old.grid), grid_text(now.grid));
  }
  if (old.width != now.width || old.height != now.height) {
    mismatch("size", std::to_string(old.width) + "x" + std::to_string(old.height),
             std::to_string(now.width) + "x" + std::to_string(now.height));
  }
  const CameraModel &a = old.camera, &b = now.camera;
  if (a.model != b.model) mismatch("camera", a.model, b.model);
  bool fov_differs =
      (a.model == "perspective" && std::abs(a.fov_deg - b.fov_deg) > 1e-9) ||
      (a.model == "cylindrical" && std::abs(a.vertical_fov_deg - b.vertical_fov_deg) > 1e-9);
  if (!same(a.eye, b.eye) || !same(a.look_at, b.look_at) || !same(a.up, b.up) || fov_differs) {
    mismatch("camera placement (eye, look_at, up, fov)", "one setting", "another");
  }
}

// A frame file is kept when its header has the capture's size and ≥ 3 channels and all its
// pixels decode (a truncated file fails the latter).
bool frame_is_valid(const fs::path& file, int width, int height, std::string& why) {
  try {
    ImageSpecInfo spec = read_image_spec(file);
    if (spec.width != width || spec.height != height || spec.channels < 3) {
      why = "is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " with " +
            std::to_string(spec.channels) + " channels";
      return false;
    }
    read_image(file);
    return true;
  } catch (const Error& e) {
    why = std::string("cannot be read (") + e.what() + ")";
    return false;
  }
}

Manifest manifest_for(const PovrayCaptureOptions& o, const SphereGrid& grid,
                      const std::string& version, const fs::path& templates) {
  Manifest m;
  m.renderer = "povray";
  m.renderer_version = version;
  m.world_frame = povray_frame();
  m.camera = o.povray.camera;
  m.width = o.povray.width;
  m.height = o.povray.height;
  m.grid = o.grid;
  m.frames = frame_entries_for_grid(grid, m.world_frame);
  if (o.unshadowed) add_unshadowed_entries(m.frames);
  m.unit_light = UnitLight{};
  m.sampler = {
      {"scene", fs::absolute(o.povray.scene).lexically_normal().string()},
      {"templates", templates.string()},
      {"declares", o.povray.declares},
      {"light_distance", o.povray.light_distance},
      {"capture_scene", kCaptureScene},
      {"probe",
       {{"enabled", o.probe}, {"divisor", o.probe_divisor}, {"black_level", o.probe_black_level}}}};
  return m;
}

// The dark frame, before any grid frame: at full size as the static layer (kept from an earlier
// run when valid), or at probe size for the report alone. The static layer is recorded only
// when something is lit: a geometry-only scene's capture stays as it was.
DarkFrameReport dark_frame(const PovrayCaptureOptions& o, const fs::path& dir, Manifest& manifest) {
  const PovraySettings& s = o.povray;
  if (!o.static_layer) {
    TempDir work(dir);
    const int pw = std::max(4, s.width / std::max(1, o.probe_divisor));
    const int ph = std::max(2, s.height / std::max(1, o.probe_divisor));
    DarkFrameReport d = render_dark_frame(s, pw, ph, work.path() / "dark.exr",
                                          povray_image_threads(o.jobs), o.progress);
    d.left_in_frames = true;
    return d;
  }
  const fs::path file = dir / kStaticFile;
  std::string why;
  DarkFrameReport d;
  if (fs::exists(file) && frame_is_valid(file, s.width, s.height, why)) {
    d.width = s.width, d.height = s.height;
    measure_dark_frame(read_image_channels(file, 3), d);
    d.findings = scan_povray_scene(s.scene);
  } else {
    if (fs::exists(file)) note(o.log, std::string(kStaticFile) + " " + why + ": rendering it again");
    // One thread, as every grid frame: pixels must not depend on thread timing.
    d = render_dark_frame(s, s.width, s.height, file, 1, o.progress);
  }
  d.static_layer = d.max_value > 0;
  if (d.static_layer) manifest.static_file = kStaticFile;
  return d;
}

int automatic_frames_per_run(int frames, int jobs) {
  return std::clamp((frames + 2 * jobs - 1) / (2 * jobs), 1, 10);
}

// One image of the capture: a grid direction's frame or its unshadowed twin. POV-Ray renders it
// as frame_number index (frame) or N + index (twin, plenillum_lights.inc), so frames and twins
// missing for consecutive directions are consecutive frame numbers and share POV-Ray runs.
struct PassImage {
  int index;
  FramePass pass;
};
int frame_number(PassImage p, int n) {
  return p.pass == FramePass::shadowed ? p.index : n + p.index;
}
PassImage pass_image(int number, int n) {
  return number < n ? PassImage{number, FramePass::shadowed}
                    : PassImage{number - n, FramePass::unshadowed};
}

// The file, skip flag and reason of an image, writable.
std::string& image_file(Manifest& m, PassImage p) {
  FrameEntry& f = m.frames[size_t(p.index)];
  return p.pass == FramePass::shadowed ? f.file : f.unshadowed->file;
}
void set_skipped(Manifest& m, PassImage p, bool skipped, std::string reason) {
  FrameEntry& f = m.frames[size_t(p.index)];
  (p.pass == FramePass::shadowed ? f.skipped : f.unshadowed->skipped) = skipped;
  (p.pass == FramePass::shadowed ? f.skip_reason : f.unshadowed->skip_reason) = std::move(reason);
}

std::vector<FramePass> passes_of(const Manifest& m) {
  if (m.has_unshadowed()) return {FramePass::shadowed, FramePass::unshadowed};
  return {FramePass::shadowed};
}

// A skip marker (<file>.skipped, so skips join by file name too) marks an image skipped unless
// its file exists after all (rendered elsewhere, or the marker is stale).
void apply_skip_markers(Manifest& m, const fs::path& dir) {
  for (FramePass pass : passes_of(m))
    for (int i = 0; i < int(m.frames.size()); ++i) {
      const std::string& file = image_file(m, {i, pass});
      std::ifstream in(dir / (file + kSkipSuffix));
      bool skipped = bool(in) && !fs::exists(dir / file);
      std::string reason;
      if (skipped && !std::getline(in, reason)) reason = "probe: black";
      set_skipped(m, {i, pass}, skipped, skipped ? reason : "");
    }
}

// Resume: which images of directions [first, first + count) must be rendered (frame numbers,
// sorted), counting those kept; broken files are noted and rendered again. Decoding every
// existing file is the slow part of a resume, so it runs in parallel.
std::vector<int> images_to_render(const Manifest& m, const fs::path& dir, int first, int count,
                                  const PovrayCaptureOptions& o, PovrayCaptureReport& report) {
  const int n = int(m.frames.size());
  std::vector<PassImage> images;
  for (FramePass pass : passes_of(m))
    for (int k = 0; k < count; ++k) images.push_back({first + k, pass});
  std::vector<std::string> why(images.size());
  std::vector<char> state(images.size());  // s: skipped, m: missing, v: valid, b: broken
#pragma omp parallel for schedule(dynamic)
  for (size_t k = 0; k < images.size(); ++k) {
    FramePassFile f = frame_pass_file(m, images[k].index, images[k].pass);
    if (f.skipped) {
      state[k] = 's';
    } else if (!fs::exists(dir / f.file)) {
      state[k] = 'm';
    } else {
      state[k] = frame_is_valid(dir / f.file, o.povray.width, o.povray.height, why[k]) ? 'v' : 'b';
    }
  }
  std::vector<int> todo;
  for (size_t k = 0; k < images.size(); ++k) {
    bool twin = images[k].pass == FramePass::unshadowed;
    if (state[k] == 's') ++(twin ? report.unshadowed.already_skipped : report.already_skipped);
    if (state[k] == 'v') ++(twin ? report.unshadowed.already_present : report.already_present);
    if (state[k] == 'b')
      note(o.log, frame_pass_file(m, images[k].index, images[k].pass).file + " " + why[k] +
                      ": rendering it again");
    if (state[k] == 'm' || state[k] == 'b') todo.push_back(frame_number(images[k], n));
  }
  return todo;
}

// The dark frame at probe size and at full size (empty: the scene shows nothing on its own).
void dark_images(const PovrayCaptureOptions& o, const fs::path& dir, const fs::path& work,
                 const DarkFrameReport& dark, GroupProbe& p) {
  if (!(dark.max_value > 0)) return;
  const PovraySettings& s = o.povray;
  render_dark_frame(s, p.probe_width, p.probe_height, work / "probe_dark.exr", 1, o.progress);
  p.probe_dark = read_image(work / "probe_dark.exr");
  if (dark.static_layer) {
    p.dark = read_image(dir / kStaticFile);
  } else {  // --no-static-layer: the dark frame was rendered at probe size only
    render_dark_frame(s, s.width, s.height, work / "dark.exr", 1, o.progress);
    p.dark = read_image(work / "dark.exr");
  }
}

// --probe: group probes (povray_probe.h) over the frames still to render, then over the twins
// of the frames found black (shadows can blacken a frame whose unshadowed twin is lit: a light
// from below the floor still reaches the objects' sides). Black ones get a skip marker and
// leave `todo`.
void probe_groups(const PovrayCaptureOptions& o, const SphereGrid& grid, const fs::path& dir,
                  const fs::path& exe, const fs::path& work, PovrayCaptureReport& report,
                  Manifest& manifest, std::vector<int>& todo) {
  const PovraySettings& s = o.povray;
  const int n = grid.size();
  std::vector<int> frames;
  for (int k : todo)
    if (k < n) frames.push_back(k);
  GroupProbe p;
  p.include = dir / kGroupsInclude;
  p.grid_include = dir / kGridInclude;
  write_text_atomically(dir / kGroupsScene,
                        povray_wrapper_scene(p.include, fs::absolute(s.scene),
                                             "group probes: several grid lights per frame_number"));
  p.invocation = invocation_for(s, exe, dir / kGroupsScene, 1);
  p.work_dir = work;
  p.jobs = o.jobs;
  p.probe_width = std::max(4, s.width / std::max(1, o.probe_divisor));
  p.probe_height = std::max(2, s.height / std::max(1, o.probe_divisor));
  p.width = s.width, p.height = s.height;
  p.black_level = o.probe_black_level;
  p.progress = o.progress;
  dark_images(o, dir, work, report.dark, p);
  auto skip = [&](const GroupProbeResult& r, FramePass pass, int& probed, int& skipped) {
    probed += r.frames;
    report.povray_runs += r.povray_runs;
    for (int i : r.black) {
      write_text_atomically(dir / (image_file(manifest, {i, pass}) + kSkipSuffix),
                            "probe: black\n");
      ++skipped;
      std::erase(todo, frame_number({i, pass}, n));
    }
    apply_skip_markers(manifest, dir);
    write_manifest(manifest, dir);
  };
  if (!frames.empty())
    skip(probe_black_directions(p, grid, frames, false), FramePass::shadowed, report.probed,
         report.skipped_black);
  std::vector<int> twins;
  for (int k : todo)
    if (k >= n && manifest.frames[size_t(k - n)].skipped) twins.push_back(k - n);
  if (!twins.empty())
    skip(probe_black_directions(p, grid, twins, true), FramePass::unshadowed,
         report.unshadowed.probed, report.unshadowed.skipped_black);
}

}  // namespace

FrameRange parse_frame_range(const std::string& text, const std::string& field) {
  static const std::regex pattern(R"(\s*(\d+)\s*(?:-\s*(\d+)\s*)?)");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) {
    throw Error(field + ": '" + text + "' is not a frame range A-B (grid indices, inclusive)");
  }
  FrameRange r;
  r.first = std::stoi(m[1]);
  r.last = m[2].matched ? std::stoi(m[2]) : r.first;
  if (r.last < r.first) throw Error(field + ": range '" + text + "' ends before it starts");
  return r;
}

PovrayCaptureReport capture_povray(const PovrayCaptureOptions& o) {
  auto start = std::chrono::steady_clock::now();
  const PovraySettings& s = o.povray;
  check_settings(s);
  if (o.output_dir.empty()) throw Error("output: no output folder given");
  if (o.jobs < 1) throw Error("jobs: must be at least 1, got " + std::to_string(o.jobs));
  SphereGrid grid(o.grid);
  FrameRange range = o.frames.value_or(FrameRange{0, grid.size() - 1});
  if (range.first < 0 || range.last >= grid.size() || range.last < range.first) {
    throw Error("frames: " + std::to_string(range.first) + "-" + std::to_string(range.last) +
                " is outside the grid's frames 0-" + std::to_string(grid.size() - 1));
  }
  fs::path exe = resolve_povray(s.povray);
  fs::path templates = povray_templates_dir(s);
  const fs::path dir = fs::absolute(o.output_dir);
  fs::create_directories(dir);

  PovrayCaptureReport report;
  report.renderer_version = povray_version(exe.string());
  report.grid_frames = grid.size();
  report.requested = range.last - range.first + 1;
  Manifest manifest = manifest_for(o, grid, report.renderer_version, templates);
  report.unshadowed.recorded = manifest.has_unshadowed();

  if (o.depth) manifest.sampler["depth"] = {{"encoding", "fog"}, {"scale", o.depth_scale}};
  // A capture already in the folder: same settings, and its skip records carry over.
  if (fs::exists(dir / "manifest.json")) {
    Manifest old = read_manifest(dir);
    if (old.depth_file && fs::exists(dir / *old.depth_file)) {  // a depth pass made earlier
      manifest.depth_file = old.depth_file;
      if (!o.depth && old.sampler.contains("depth")) manifest.sampler["depth"] = old.sampler["depth"];
    }
    check_existing_manifest(old, manifest, dir / "manifest.json");
    for (FramePass pass : passes_of(old))
      for (int i = 0; i < grid.size(); ++i) {
        FramePassFile f = frame_pass_file(old, i, pass);
        fs::path marker = dir / (f.file + kSkipSuffix);
        if (f.skipped && !fs::exists(dir / f.file) && !fs::exists(marker))
          write_text_atomically(marker, f.skip_reason + "\n");
      }
  }
  write_text_atomically(dir / kGridInclude,
                        povray_grid_include(s.camera, s.width, s.height, grid, s.light_distance));
  write_text_atomically(dir / kCaptureScene,
                        povray_wrapper_scene(dir / kGridInclude, fs::absolute(s.scene),
                                             "one light-grid frame per frame_number (+KFI/+KFF)"));
  remove_stale_temporaries(dir);
  apply_skip_markers(manifest, dir);
  report.dark = dark_frame(o, dir, manifest);
  note(o.log, describe_dark_frame(report.dark));
  const int n = grid.size();
  std::vector<int> todo =
      images_to_render(manifest, dir, range.first, range.last - range.first + 1, o, report);
  write_manifest(manifest, dir);

  TempDir work(dir);
  PovrayInvocation inv = invocation_for(s, exe, dir / kCaptureScene, 1);
  if (o.probe && !todo.empty())
    probe_groups(o, grid, dir, exe, work.path(), report, manifest, todo);
  const int per_run =
      o.frames_per_run > 0 ? o.frames_per_run : automatic_frames_per_run(int(todo.size()), o.jobs);

  if (!todo.empty()) {
    PovrayPool pool(inv, work.path() / "render", o.jobs);
    long done = 0, total = long(todo.size());
    std::string last_file;
    pool.run(
        split_into_runs(todo, per_run, s.width, s.height),
        [&](int k, const fs::path& file) {
          PassImage p = pass_image(k, n);
          std::string why;
          if (!frame_is_valid(file, s.width, s.height, why)) {
            throw Error(s.scene.string() + ": POV-Ray's " + frame_pass_name(p.pass) + " " +
                        std::to_string(p.index) + " " + why);
          }
          last_file = image_file(manifest, p);
          fs::rename(file, dir / last_file);
          (p.pass == FramePass::shadowed ? report.rendered : report.unshadowed.rendered)
              .push_back(p.index);
          ++done;
        },
        [&] { report_progress(o.progress, done, total, last_file); });
    report.povray_runs += pool.processes_started();
    std::sort(report.rendered.begin(), report.rendered.end());
    std::sort(report.unshadowed.rendered.begin(), report.unshadowed.rendered.end());
  }
  if (o.depth && !depth_file_is_valid(dir / kDepthFile, s.width, s.height)) {
    render_depth_pass(o, exe, dir, dir / kDepthFile, report.dark.max_value > 0);
    report.depth_rendered = true;
    ++report.povray_runs;
  }
  if (o.depth) manifest.depth_file = kDepthFile;
  apply_skip_markers(manifest, dir);
  write_manifest(manifest, dir);
  report.manifest = manifest;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace plenillum
