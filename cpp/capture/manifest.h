// The capture manifest (manifest.json, versioned; docs/format.md): what was rendered, by which
// renderer in which world frame, with which camera, on which light grid, frame file by frame
// file. Frames rendered on other machines join a capture by file name alone.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sphere/grid.h"
#include "sphere/world_frame.h"

namespace plenillum {

constexpr int kManifestVersion = 1;

struct CameraModel {
  std::string model = "equirect";  // equirect | cylindrical | perspective | two_plane
  Vec3 eye{0, 0, 0};               // renderer coordinates
  Vec3 look_at{0, 0, 1};           // renderer coordinates
  Vec3 up{0, 1, 0};                // renderer coordinates
  double fov_deg = 60;             // perspective: horizontal field of view
  double vertical_fov_deg = 90;    // cylindrical: vertical extent of the cylinder
  // The renderer's handedness (WorldFrame::right_handed), not a JSON field: whoever reads a
  // camera with its world frame sets it, so rays come out the renderer's way round.
  bool right_handed = false;
};

struct FrameEntry {
  int index = 0;                 // grid index row·n_φ + col
  Vec3 direction;                // towards the light, renderer coordinates
  std::string file;              // relative to the capture folder
  bool skipped = false;          // a probe found it lights nothing: treated as exactly zero
  std::string skip_reason;
};

struct UnitLight {
  std::string description = "POV-Ray parallel light_source, color rgb 1";
  double strength = 1;
};

struct Manifest {
  int version = kManifestVersion;
  std::string renderer = "povray";
  std::string renderer_version;
  WorldFrame world_frame = povray_frame();
  CameraModel camera;
  int width = 0, height = 0;
  GridSpec grid;
  std::vector<FrameEntry> frames;  // one per grid direction, in grid order
  std::optional<std::string> depth_file;
  UnitLight unit_light;
  nlohmann::json sampler = nlohmann::json::object();  // sampler-specific settings, kept as given
};

// The frame entries for every direction of `grid`, named frame_0000.exr… (renderer frame).
std::vector<FrameEntry> frame_entries_for_grid(const SphereGrid& grid, const WorldFrame& frame);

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
