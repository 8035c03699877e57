// The capture manifest (manifest.json, versioned; docs/format.md): what was rendered, by which
// renderer in which world frame, with which camera, on which light grid, frame file by frame
// file. Frames rendered on other machines join a capture by file name alone.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera/camera.h"
#include "sphere/grid.h"
#include "sphere/world_frame.h"

namespace plenillum {

// Version 2 adds frames[i].unshadowed, version 3 static_file (the static layer); the writer
// writes the lowest version that holds the manifest (1 without either), so such captures stay
// readable by older builds.
constexpr int kManifestVersion = 3;

// A second image of a frame's direction, e.g. the unshadowed pass: the same unit light with
// shadows off (POV-Ray's shadowless), which the hard-shadow relight factors radiance with.
struct FramePassFile {
  std::string file;      // relative to the capture folder
  bool skipped = false;  // a probe found it black: treated as exactly zero
  std::string skip_reason;
};

struct FrameEntry {
  int index = 0;                 // grid index row·n_φ + col
  Vec3 direction;                // towards the light, renderer coordinates
  std::string file;              // relative to the capture folder
  bool skipped = false;          // a probe found it lights nothing: treated as exactly zero
  std::string skip_reason;
  // The unshadowed frame (manifest version 2); every frame has one or none has.
  std::optional<FramePassFile> unshadowed;
};

// Which image of each direction: the frame itself or its unshadowed twin.
enum class FramePass { shadowed, unshadowed };

struct UnitLight {
  std::string description = "POV-Ray parallel light_source, color rgb 1";
  double strength = 1;
};

struct Manifest {
  int version = kManifestVersion;  // as read; manifest_to_json writes the lowest that holds it
  std::string renderer = "povray";
  std::string renderer_version;
  WorldFrame world_frame = povray_frame();
  CameraModel camera;
  int width = 0, height = 0;
  GridSpec grid;
  std::vector<FrameEntry> frames;  // one per grid direction, in grid order
  std::optional<std::string> depth_file;
  // What the scene shows without the grid light (its own lights, sky, emitters), rendered once:
  // subtracted from every frame when loaded and kept as the .pif's static layer (version 3).
  std::optional<std::string> static_file;
  UnitLight unit_light;
  nlohmann::json sampler = nlohmann::json::object();  // sampler-specific settings, kept as given

  bool has_unshadowed() const { return !frames.empty() && frames.front().unshadowed.has_value(); }
};

// Frame i's file of `pass` (its file, skipped flag and reason); the unshadowed pass of a
// manifest without one is an Error.
FramePassFile frame_pass_file(const Manifest& manifest, int i, FramePass pass);
// "frame" or "unshadowed frame", for messages.
const char* frame_pass_name(FramePass pass);

// The frame entries for every direction of `grid`, named frame_0000.exr… (renderer frame).
std::vector<FrameEntry> frame_entries_for_grid(const SphereGrid& grid, const WorldFrame& frame);

// Gives every frame its unshadowed twin, named beside it: unshadowed_0000.exr…
void add_unshadowed_entries(std::vector<FrameEntry>& frames);

// "grid direction 7 (row 0, column 7: theta 12 deg, phi 126 deg)", for messages.
std::string describe_grid_direction(const SphereGrid& grid, int index);

nlohmann::json manifest_to_json(const Manifest& manifest);
// The manifest without its format, version and frame list, plus "skipped": [{index, reason}]:
// the subset a .pif's header keeps as its "meta" (renderer, world frame, camera, image, grid,
// unit light, sampler).
nlohmann::json manifest_meta(const Manifest& manifest);
// Throws Error naming `source` and the field for every missing, mistyped or inconsistent field.
Manifest manifest_from_json(const nlohmann::json& j, const std::string& source);
// A manifest's "camera" object alone (as a .pif's meta keeps it), checked the same way; errors
// name `source` and the field.
CameraModel camera_from_json(const nlohmann::json& camera, const std::string& source);

// `path` is the capture folder or the manifest file itself.
Manifest read_manifest(const std::filesystem::path& path);
// Writes <dir>/manifest.json atomically.
void write_manifest(const Manifest& manifest, const std::filesystem::path& dir);

}  // namespace plenillum
