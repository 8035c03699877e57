// The POV-Ray sampler as a library call: renders a geometry-only scene once per light direction
// of a sphere grid (povray_templates/plenillum.inc adds the light and the camera), resumably and
// with several POV-Ray processes at once, and writes the capture manifest. Also renders
// reference images of the same scene under a list of lights, for accuracy tests and the demo.
// docs/povray.md is the user's guide.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "capture/manifest.h"
#include "light/lights.h"
#include "sampler/povray_scene_scan.h"
#include "sphere/grid.h"
#include "util/progress.h"

namespace plenillum {

using LogFn = std::function<void(const std::string& message)>;

// The fog distance of the depth pass: the scale its accuracy is relative to.
constexpr double kDefaultDepthScale = 100;

struct FrameRange {
  int first = 0, last = 0;  // grid indices, inclusive
};
// Parses "A-B" (or "A"); throws Error naming `field`.
FrameRange parse_frame_range(const std::string& text, const std::string& field);

// What every POV-Ray run of a capture or reference render shares.
struct PovraySettings {
  std::filesystem::path scene;  // a geometry-only .pov file
  CameraModel camera;           // renderer (POV-Ray) coordinates
  int width = 512, height = 256;
  std::string povray = "povray";        // executable: a path, or a name looked up on PATH
  std::filesystem::path templates_dir;  // empty: find_data_dir (util/data_dir.h)
  std::vector<std::string> declares;    // NAME=VALUE, passed to POV-Ray as Declare=NAME=VALUE
  double light_distance = 1e5;          // see kDefaultPovrayLightDistance
};

// POV-Ray processes a capture runs at once by default: 4 per core (at most 32). A frame's time
// is mostly POV-Ray's idle per-frame overhead (~0.25 s of waiting, ~0.01 s of CPU at 64×48),
// so processes beyond the cores overlap it: a 200-frame 256×128 capture took 12.9 s with 8
// processes on 2 cores against 30.8 s with 2 (docs/povray.md, "Processes").
int default_povray_jobs();
// Threads for one POV-Ray process that renders a single image (dark frame, depth pass,
// reference) with `jobs` allowed: no more than the cores, whose threads would only wait.
int povray_image_threads(int jobs);

struct PovrayCaptureOptions {
  PovraySettings povray;
  GridSpec grid;
  std::filesystem::path output_dir;
  std::optional<FrameRange> frames;  // render only these grid indices (a render-farm share)
  int jobs = default_povray_jobs();  // POV-Ray processes at once, each with one thread
  // Skip the directions whose frame would be the dark frame, found with group probes
  // (povray_probe.h: several grid lights per frame, every skip confirmed at full size).
  bool probe = false;
  int probe_divisor = 8;             // probe size = size / divisor (at least 4 × 2)
  double probe_black_level = 1e-6;   // black: |frame − dark frame| below this everywhere
  int frames_per_run = 0;            // frames per POV-Ray process (animation); 0: automatic
  // Also render the depth pass (distance along each ray to the first surface) into depth.exr,
  // recorded as the manifest's depth_file. Distances are accurate to about 5e-4 relative
  // between depth_scale·3e-5 and depth_scale·1.3 (docs/povray.md, "Depth pass").
  bool depth = false;
  double depth_scale = kDefaultDepthScale;
  // Also render every direction's unshadowed frame (unshadowed_NNNN.exr: the same unit light,
  // shadowless), in the same POV-Ray runs as the frames; recorded as frames[i].unshadowed.
  // The hard-shadow relight factors radiance with it (docs/povray.md, "Unshadowed pass").
  bool unshadowed = true;
  // Render what the scene shows without the grid light (its own lights, sky_sphere, emission,
  // media…) once at full size into static.exr and record it as the manifest's static_file when
  // anything is lit: the encoder takes it out of every frame and the .pif keeps it as its
  // static layer, which every relight adds back (docs/povray.md, "Static layer"). Off, the dark
  // frame is rendered at probe size for the report only.
  bool static_layer = true;
  ProgressFn progress;
  LogFn log;  // notes such as "frame_0003.exr is truncated: rendering it again"
};

// A direction whose probe was black has, instead of its frame, a marker file named after the
// frame with this suffix (frame_0007.exr.skipped) holding the reason.
inline constexpr const char* kSkipMarkerSuffix = ".skipped";

// Depth files hold this where a ray hits nothing (Blender's panorama Depth pass does the same).
constexpr float kDepthBackground = kNoSurfaceDepth;

// What happened to the unshadowed twins of the requested directions.
struct PovrayUnshadowedReport {
  bool recorded = false;      // the manifest records the pass (options.unshadowed)
  int already_present = 0;    // valid twins found and kept
  int already_skipped = 0;    // twins a previous probe found black
  int probed = 0;             // twin group probe frames (of directions whose frame is black)
  int skipped_black = 0;      // twins found black by them
  std::vector<int> rendered;  // grid indices whose twin was rendered at full size in this run
};

// The dark frame: the scene rendered with the capture's camera and templates but no grid light.
struct DarkFrameReport {
  int width = 0, height = 0;  // as rendered (full size, or probe size)
  long lit_pixels = 0;        // pixels with a channel above kDarkLitLevel
  float max_value = 0;
  double seconds = 0;         // its POV-Ray run, process start included
  std::vector<SceneFinding> findings;  // what the scene's text says (povray_scene_scan.h)
  bool static_layer = false;           // kept as the capture's static_file
  bool left_in_frames = false;         // a capture with static_layer off: the frames keep it
  double lit_share() const {
    return width > 0 && height > 0 ? double(lit_pixels) / (double(width) * height) : 0;
  }
};
// A dark-frame pixel counts as lit above this (linear radiance; a white diffuse surface facing
// the unit light is 1).
constexpr float kDarkLitLevel = 1e-3f;

// The report `capture povray --check` prints and every capture logs first: the share of pixels
// lit without the grid light, the findings with file:line and what they do, and how to guard
// the scene's lights. `frame_seconds` > 0 adds the time one grid frame took.
std::string describe_dark_frame(const DarkFrameReport& dark, double frame_seconds = 0);

struct PovrayCheckReport {
  DarkFrameReport dark;       // at probe size
  double frame_seconds = 0;   // one full-size frame under one light, process start included
  std::string text;           // describe_dark_frame of both
};
// `capture povray --check`: the dark frame at probe size and one full-size frame under one
// light (timed), in a temporary folder; writes nothing else. Costs those two renders.
PovrayCheckReport check_povray_scene(const PovrayCaptureOptions& options);

struct PovrayCaptureReport {
  int grid_frames = 0;        // directions in the grid
  int requested = 0;          // directions in the requested range
  int already_present = 0;    // valid frames found and kept
  int already_skipped = 0;    // directions a previous probe found black
  int probed = 0;             // group probe frames rendered in this run
  int skipped_black = 0;      // directions found black by them (not rendered at full size)
  std::vector<int> rendered;  // grid indices rendered at full size in this run
  int povray_runs = 0;        // POV-Ray processes started
  bool depth_rendered = false;  // the depth pass was rendered in this run (not kept)
  PovrayUnshadowedReport unshadowed;
  DarkFrameReport dark;  // rendered first, before any grid frame
  double seconds = 0;
  std::string renderer_version;
  Manifest manifest;  // as written
};

// Renders every missing frame of the requested range and (re)writes <output_dir>/manifest.json.
// Frames already there, readable and of the right size, are kept. Throws Error when POV-Ray is
// missing or fails (with the tail of its output), when the scene does not exist, or when the
// folder holds a capture made with different settings; Cancelled when progress asks to stop
// (its POV-Ray processes are killed and their temporaries removed; finished frames stay).
PovrayCaptureReport capture_povray(const PovrayCaptureOptions& options);

struct PovrayReferenceOptions {
  PovraySettings povray;
  std::filesystem::path output;  // .exr keeps POV-Ray's linear half-float output as it is
  int threads = 2;               // POV-Ray's +WT
  ProgressFn progress;
};

// Renders the scene with the same camera and settings as a capture, lit by `lights` (core
// frame): directional lights become parallel lights of colour × intensity, environment lights
// one parallel light per pixel, positional lights their POV-Ray light_source
// (povray_positional_light in povray_sdl.h).
// Writes `output` atomically.
void render_povray_reference(const PovrayReferenceOptions& options,
                             const std::vector<Light>& lights);

// "POV-Ray 3.7.0.10.unofficial", from `povray --version`; throws Error if it cannot run.
std::string povray_version(const std::string& povray);

// The folder holding plenillum.inc for these settings (checked to exist).
std::filesystem::path povray_templates_dir(const PovraySettings& settings);

}  // namespace plenillum
