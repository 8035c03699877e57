// manifest.json ⇄ Manifest (see manifest.h and docs/format.md). Reading validates every field and
// names the source file and the JSON path of the first one at fault.
#include "capture/manifest.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/json_fields.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatName = "plenillum-capture";
constexpr int kMaxImageSide = 1 << 16;
constexpr double kDirectionTolerance = 1e-6;

json vec3_json(Vec3 v) { return json::array({v.x, v.y, v.z}); }

// A relative path inside the capture folder: frames must join a capture by file name alone.
std::string relative_file(const JsonFields& f, const std::string& key) {
  std::string name = f.string(key, false);
  fs::path p(name);
  if (p.is_absolute())
    f.fail(f.field(key), "must be relative to the capture folder, got \"" + name + "\"");
  for (const auto& part : p)
    if (part == "..")
      f.fail(f.field(key), "must stay inside the capture folder, got \"" + name + "\"");
  return name;
}

CameraModel camera_fields(const JsonFields& f) {
  CameraModel c;
  c.model = f.string("model", false);
  if (c.model != "equirect" && c.model != "cylindrical" && c.model != "perspective" &&
      c.model != "two_plane")
    f.fail(
        f.field("model"),
        "must be one of equirect, cylindrical, perspective, two_plane (got \"" + c.model + "\")");
  c.eye = f.vec3<Vec3>("eye");
  c.look_at = f.vec3<Vec3>("look_at");
  c.up = f.vec3<Vec3>("up");
  Vec3 forward = c.look_at - c.eye;
  if (length(forward) < 1e-12) f.fail(f.field("look_at"), "must differ from camera.eye");
  if (length(c.up) < 1e-12 || length(cross(normalize(forward), normalize(c.up))) < 1e-9)
    f.fail(f.field("up"), "must be a non-zero vector not parallel to look_at - eye");
  const char* fov_range = "must be a number of degrees in (0, 180)";
  if (c.model == "perspective" || f.has("fov_deg")) {
    c.fov_deg = f.number("fov_deg", fov_range);
    if (!(c.fov_deg > 0 && c.fov_deg < 180)) f.fail(f.field("fov_deg"), fov_range);
  }
  if (c.model == "cylindrical" || f.has("vertical_fov_deg")) {
    c.vertical_fov_deg = f.number("vertical_fov_deg", fov_range);
    if (!(c.vertical_fov_deg > 0 && c.vertical_fov_deg < 180))
      f.fail(f.field("vertical_fov_deg"), fov_range);
  }
  f.reject_unknown();
  return c;
}

// A frame's skipped flag and reason: the frame's own, or its unshadowed twin's.
void skip_fields(const JsonFields& f, bool& skipped, std::string& reason) {
  if (f.has("skipped")) skipped = f.boolean("skipped");
  if (skipped)
    reason = f.string("skip_reason", false);
  else if (f.has("skip_reason"))
    reason = f.string("skip_reason");
}

json skip_json(json entry, bool skipped, const std::string& reason) {
  if (skipped) {
    entry["skipped"] = true;
    entry["skip_reason"] = reason;
  }
  return entry;
}

std::vector<FrameEntry> frames_from_json(const JsonFields& top, const SphereGrid& grid,
                                         const WorldFrame& world) {
  const json& list = top.need("frames", "must be an array with one entry per grid direction");
  if (!list.is_array()) top.fail("frames", "must be an array with one entry per grid direction");
  if (int(list.size()) != grid.size())
    top.fail("frames", "has " + std::to_string(list.size()) + " entries but the " +
                           std::to_string(grid.n_theta()) + "x" + std::to_string(grid.n_phi()) +
                           " grid has " + std::to_string(grid.size()) + " directions");
  std::vector<FrameEntry> frames;
  std::map<std::string, int> files;
  for (int i = 0; i < grid.size(); ++i) {
    JsonFields f(list[i], top.source(), "frames[" + std::to_string(i) + "]");
    FrameEntry e;
    e.index =
        f.integer("index", 0, std::numeric_limits<int>::max(), "must be a non-negative integer");
    if (e.index != i)
      f.fail(f.field("index"), "is " + std::to_string(e.index) +
                                   " but frames must be listed in grid "
                                   "order (expected " +
                                   std::to_string(i) + ")");
    e.file = relative_file(f, "file");
    // Names are unique among frames and their twins: they join a capture by file name alone.
    auto claim = [&](const JsonFields& at, const std::string& file) {
      auto [seen, fresh] = files.emplace(file, i);
      if (!fresh)
        at.fail(at.field("file"), "names \"" + file + "\", which frames[" +
                                      std::to_string(seen->second) + "] already uses");
    };
    claim(f, e.file);
    e.direction = f.vec3<Vec3>("direction");
    Vec3 want = world.from_core(grid.direction(i));
    Vec3 d = e.direction - want;
    if (std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) > kDirectionTolerance) {
      std::ostringstream msg;
      msg.precision(9);
      msg << "is (" << e.direction.x << ", " << e.direction.y << ", " << e.direction.z << ") but "
          << describe_grid_direction(grid, i) << " in the " << world.name << " frame is (" << want.x
          << ", " << want.y << ", " << want.z << ")";
      f.fail(f.field("direction"), msg.str());
    }
    skip_fields(f, e.skipped, e.skip_reason);
    if (f.has("unshadowed")) {
      JsonFields u = f.object("unshadowed");
      FramePassFile twin;
      twin.file = relative_file(u, "file");
      claim(u, twin.file);
      skip_fields(u, twin.skipped, twin.skip_reason);
      u.reject_unknown();
      e.unshadowed = std::move(twin);
    }
    // The unshadowed pass covers every direction or none: a relight factors all of them.
    if (i > 0 && e.unshadowed.has_value() != frames.front().unshadowed.has_value())
      f.fail(f.field("unshadowed"), std::string(e.unshadowed ? "is present" : "is missing") +
                                        " but frames[0] " +
                                        (e.unshadowed ? "has none" : "has one") +
                                        " (the unshadowed pass covers every frame or none)");
    f.reject_unknown();
    frames.push_back(std::move(e));
  }
  return frames;
}

}  // namespace

CameraModel camera_from_json(const nlohmann::json& camera, const std::string& source) {
  return camera_fields(JsonFields(camera, source, "camera"));
}

std::string describe_grid_direction(const SphereGrid& grid, int i) {
  char buf[128];
  std::snprintf(buf, sizeof buf,
                "grid direction %d (row %d, column %d: theta %.4g deg, phi %.4g deg)", i,
                i / grid.n_phi(), i % grid.n_phi(), grid.theta(i / grid.n_phi()) * 180 / M_PI,
                grid.phi(i % grid.n_phi()) * 180 / M_PI);
  return buf;
}

FramePassFile frame_pass_file(const Manifest& m, int i, FramePass pass) {
  const FrameEntry& e = m.frames.at(size_t(i));
  if (pass == FramePass::shadowed) return {e.file, e.skipped, e.skip_reason};
  if (!e.unshadowed)
    throw Error("frames[" + std::to_string(i) + "]: the capture has no unshadowed pass");
  return *e.unshadowed;
}

const char* frame_pass_name(FramePass pass) {
  return pass == FramePass::shadowed ? "frame" : "unshadowed frame";
}

void add_unshadowed_entries(std::vector<FrameEntry>& frames) {
  for (FrameEntry& e : frames) {
    char name[32];
    std::snprintf(name, sizeof name, "unshadowed_%04d.exr", e.index);
    e.unshadowed = FramePassFile{name, false, ""};
  }
}

std::vector<FrameEntry> frame_entries_for_grid(const SphereGrid& grid, const WorldFrame& frame) {
  std::vector<FrameEntry> frames(grid.size());
  for (int i = 0; i < grid.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.exr", i);
    frames[i].index = i;
    frames[i].direction = frame.from_core(grid.direction(i));
    frames[i].file = name;
  }
  return frames;
}

json manifest_meta(const Manifest& m) {
  json j = manifest_to_json(m);
  for (const char* key : {"format", "version", "frames"}) j.erase(key);
  json skipped = json::array();
  for (const FrameEntry& e : m.frames)
    if (e.skipped) skipped.push_back({{"index", e.index}, {"reason", e.skip_reason}});
  j["skipped"] = skipped;
  return j;
}

json manifest_to_json(const Manifest& m) {
  json camera = {{"model", m.camera.model},
                 {"eye", vec3_json(m.camera.eye)},
                 {"look_at", vec3_json(m.camera.look_at)},
                 {"up", vec3_json(m.camera.up)},
                 {"fov_deg", m.camera.fov_deg},
                 {"vertical_fov_deg", m.camera.vertical_fov_deg}};
  json frames = json::array();
  for (const FrameEntry& e : m.frames) {
    json f =
        skip_json({{"index", e.index}, {"file", e.file}, {"direction", vec3_json(e.direction)}},
                  e.skipped, e.skip_reason);
    if (e.unshadowed) {
      const FramePassFile& u = *e.unshadowed;
      f["unshadowed"] = skip_json({{"file", u.file}}, u.skipped, u.skip_reason);
    }
    frames.push_back(std::move(f));
  }
  json j = {{"format", kFormatName},
          {"version", m.static_file ? 3 : m.has_unshadowed() ? 2 : 1},
          {"renderer", {{"name", m.renderer}, {"version", m.renderer_version}}},
          {"world_frame", m.world_frame.name},
          {"camera", camera},
          {"image", {{"width", m.width}, {"height", m.height}}},
          {"grid",
           {{"n_theta", m.grid.n_theta},
            {"n_phi", m.grid.n_phi},
            {"layout", to_string(m.grid.layout)}}},
          {"unit_light",
           {{"description", m.unit_light.description}, {"strength", m.unit_light.strength}}},
          {"depth_file", m.depth_file ? json(*m.depth_file) : json(nullptr)},
          {"frames", frames},
          {"sampler", m.sampler}};
  if (m.static_file) j["static_file"] = *m.static_file;
  return j;
}

Manifest manifest_from_json(const json& j, const std::string& source) {
  JsonFields top(j, source, "");
  Manifest m;
  if (top.string("format") != kFormatName)
    top.fail("format",
             std::string("must be \"") + kFormatName + "\" (is this a capture manifest?)");
  const json& version = top.need("version", "must be an integer");
  if (!version.is_number_integer()) top.fail("version", "must be an integer");
  if (version.get<long long>() < 1 || version.get<long long>() > kManifestVersion)
    throw Error(source + ": unsupported manifest version " + version.dump() +
                " (this build reads 1.." + std::to_string(kManifestVersion) + ")");
  m.version = version.get<int>();

  JsonFields renderer = top.object("renderer");
  m.renderer = renderer.string("name", false);
  m.renderer_version = renderer.string("version");
  renderer.reject_unknown();
  m.world_frame =
      world_frame_by_name(top.string("world_frame", false), source + ": field \"world_frame\"");
  m.camera = camera_fields(top.object("camera"));
  m.camera.right_handed = m.world_frame.right_handed;

  JsonFields image = top.object("image");
  std::string side = "must be an integer in 1.." + std::to_string(kMaxImageSide);
  m.width = image.integer("width", 1, kMaxImageSide, side);
  m.height = image.integer("height", 1, kMaxImageSide, side);
  image.reject_unknown();

  JsonFields grid = top.object("grid");
  m.grid.n_theta =
      grid.integer("n_theta", 1, std::numeric_limits<int>::max(), "must be a positive integer");
  m.grid.n_phi =
      grid.integer("n_phi", 1, std::numeric_limits<int>::max(), "must be a positive integer");
  if (grid.has("layout"))
    m.grid.layout = parse_grid_layout(grid.string("layout"), source + ": field \"grid.layout\"");
  grid.reject_unknown();
  std::optional<SphereGrid> sphere;
  try {
    sphere.emplace(m.grid);
  } catch (const Error& e) {
    grid.fail("grid", std::string("does not describe a usable grid: ") + e.what());
  }

  JsonFields unit = top.object("unit_light");
  m.unit_light.description = unit.string("description");
  m.unit_light.strength = unit.number("strength", "must be a positive number");
  if (!(m.unit_light.strength > 0)) unit.fail("unit_light.strength", "must be a positive number");
  unit.reject_unknown();

  if (top.has("depth_file")) m.depth_file = relative_file(top, "depth_file");
  if (top.has("static_file")) m.static_file = relative_file(top, "static_file");
  if (top.has("sampler")) {
    if (!j.at("sampler").is_object()) top.fail("sampler", "must be a JSON object");
    m.sampler = j.at("sampler");
  }
  m.frames = frames_from_json(top, *sphere, m.world_frame);
  top.reject_unknown();
  return m;
}

Manifest read_manifest(const fs::path& path) {
  std::error_code ec;
  fs::path file = fs::is_directory(path, ec) ? path / "manifest.json" : path;
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the capture manifest");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
  return manifest_from_json(j, file.string());
}

void write_manifest(const Manifest& manifest, const fs::path& dir) {
  fs::path file = dir / "manifest.json";
  json j = manifest_to_json(manifest);
  manifest_from_json(j, file.string() + " (about to be written)");  // never write a bad manifest
  write_text_atomically(file, j.dump(2) + "\n");
}

}  // namespace plenillum
