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

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatName = "plenillum-capture";
constexpr int kMaxImageSide = 1 << 16;
constexpr double kDirectionTolerance = 1e-6;

// Reads typed fields out of one JSON object, naming `source` and the dotted path on failure.
class Fields {
 public:
  Fields(const json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) fail(path_.empty() ? "the manifest" : path_, "must be a JSON object");
  }

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error(source_ + ": field \"" + field + "\" " + what);
  }
  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  bool has(const std::string& key) const { return j_.contains(key) && !j_.at(key).is_null(); }

  const json& need(const std::string& key, const std::string& expected) const {
    if (!j_.contains(key)) fail(field(key), "is missing (it " + expected + ")");
    return j_.at(key);
  }
  int integer(const std::string& key, int lo, int hi, const std::string& expected) const {
    const json& v = need(key, expected);
    if (!v.is_number_integer()) fail(field(key), expected);
    long long n = v.get<long long>();
    if (v.is_number_unsigned() && v.get<unsigned long long>() > (unsigned long long)hi)
      fail(field(key), expected);
    if (n < lo || n > hi) fail(field(key), expected);
    return static_cast<int>(n);
  }
  double number(const std::string& key, const std::string& expected) const {
    const json& v = need(key, expected);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(field(key), expected);
    return v.get<double>();
  }
  std::string string(const std::string& key, bool allow_empty = true) const {
    std::string expected = allow_empty ? "must be a string" : "must be a non-empty string";
    const json& v = need(key, expected);
    if (!v.is_string() || (!allow_empty && v.get<std::string>().empty()))
      fail(field(key), expected);
    return v.get<std::string>();
  }
  bool boolean(const std::string& key) const {
    const json& v = need(key, "must be true or false");
    if (!v.is_boolean()) fail(field(key), "must be true or false");
    return v.get<bool>();
  }
  Vec3 vec3(const std::string& key) const {
    const char* expected = "must be an array of 3 finite numbers";
    const json& v = need(key, expected);
    if (!v.is_array() || v.size() != 3) fail(field(key), expected);
    for (const json& e : v)
      if (!e.is_number() || !std::isfinite(e.get<double>())) fail(field(key), expected);
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  Fields object(const std::string& key) const {
    return Fields(need(key, "must be a JSON object"), source_, field(key));
  }
  const json& raw() const { return j_; }
  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string source_, path_;
};

json vec3_json(Vec3 v) { return json::array({v.x, v.y, v.z}); }

// A relative path inside the capture folder: frames must join a capture by file name alone.
std::string relative_file(const Fields& f, const std::string& key) {
  std::string name = f.string(key, false);
  fs::path p(name);
  if (p.is_absolute())
    f.fail(f.field(key), "must be relative to the capture folder, got \"" + name + "\"");
  for (const auto& part : p)
    if (part == "..")
      f.fail(f.field(key), "must stay inside the capture folder, got \"" + name + "\"");
  return name;
}

CameraModel camera_fields(const Fields& f) {
  CameraModel c;
  c.model = f.string("model", false);
  if (c.model != "equirect" && c.model != "cylindrical" && c.model != "perspective" &&
      c.model != "two_plane")
    f.fail(
        f.field("model"),
        "must be one of equirect, cylindrical, perspective, two_plane (got \"" + c.model + "\")");
  c.eye = f.vec3("eye");
  c.look_at = f.vec3("look_at");
  c.up = f.vec3("up");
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
  return c;
}

std::vector<FrameEntry> frames_from_json(const Fields& top, const SphereGrid& grid,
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
    Fields f(list[i], top.source(), "frames[" + std::to_string(i) + "]");
    FrameEntry e;
    e.index =
        f.integer("index", 0, std::numeric_limits<int>::max(), "must be a non-negative integer");
    if (e.index != i)
      f.fail(f.field("index"), "is " + std::to_string(e.index) +
                                   " but frames must be listed in grid "
                                   "order (expected " +
                                   std::to_string(i) + ")");
    e.file = relative_file(f, "file");
    auto [seen, fresh] = files.emplace(e.file, i);
    if (!fresh)
      f.fail(f.field("file"), "names \"" + e.file + "\", which frames[" +
                                  std::to_string(seen->second) + "] already uses");
    e.direction = f.vec3("direction");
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
    if (f.has("skipped")) e.skipped = f.boolean("skipped");
    if (e.skipped)
      e.skip_reason = f.string("skip_reason", false);
    else if (f.has("skip_reason"))
      e.skip_reason = f.string("skip_reason");
    frames.push_back(std::move(e));
  }
  return frames;
}

}  // namespace

CameraModel camera_from_json(const nlohmann::json& camera, const std::string& source) {
  return camera_fields(Fields(camera, source, "camera"));
}

std::string describe_grid_direction(const SphereGrid& grid, int i) {
  char buf[128];
  std::snprintf(buf, sizeof buf,
                "grid direction %d (row %d, column %d: theta %.4g deg, phi %.4g deg)", i,
                i / grid.n_phi(), i % grid.n_phi(), grid.theta(i / grid.n_phi()) * 180 / M_PI,
                grid.phi(i % grid.n_phi()) * 180 / M_PI);
  return buf;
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
    json f = {{"index", e.index}, {"file", e.file}, {"direction", vec3_json(e.direction)}};
    if (e.skipped) {
      f["skipped"] = true;
      f["skip_reason"] = e.skip_reason;
    }
    frames.push_back(std::move(f));
  }
  return {{"format", kFormatName},
          {"version", m.version},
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
}

Manifest manifest_from_json(const json& j, const std::string& source) {
  Fields top(j, source, "");
  Manifest m;
  if (top.string("format") != kFormatName)
    top.fail("format",
             std::string("must be \"") + kFormatName + "\" (is this a capture manifest?)");
  const json& version = top.need("version", "must be an integer");
  if (!version.is_number_integer()) top.fail("version", "must be an integer");
  if (version.get<long long>() != kManifestVersion)
    throw Error(source + ": unsupported manifest version " + version.dump() +
                " (this build reads " + std::to_string(kManifestVersion) + ")");
  m.version = kManifestVersion;

  Fields renderer = top.object("renderer");
  m.renderer = renderer.string("name", false);
  m.renderer_version = renderer.string("version");
  m.world_frame =
      world_frame_by_name(top.string("world_frame", false), source + ": field \"world_frame\"");
  m.camera = camera_fields(top.object("camera"));
  m.camera.right_handed = m.world_frame.right_handed;

  Fields image = top.object("image");
  std::string side = "must be an integer in 1.." + std::to_string(kMaxImageSide);
  m.width = image.integer("width", 1, kMaxImageSide, side);
  m.height = image.integer("height", 1, kMaxImageSide, side);

  Fields grid = top.object("grid");
  m.grid.n_theta =
      grid.integer("n_theta", 1, std::numeric_limits<int>::max(), "must be a positive integer");
  m.grid.n_phi =
      grid.integer("n_phi", 1, std::numeric_limits<int>::max(), "must be a positive integer");
  if (grid.has("layout"))
    m.grid.layout = parse_grid_layout(grid.string("layout"), source + ": field \"grid.layout\"");
  std::optional<SphereGrid> sphere;
  try {
    sphere.emplace(m.grid);
  } catch (const Error& e) {
    grid.fail("grid", std::string("does not describe a usable grid: ") + e.what());
  }

  Fields unit = top.object("unit_light");
  m.unit_light.description = unit.string("description");
  m.unit_light.strength = unit.number("strength", "must be a positive number");
  if (!(m.unit_light.strength > 0)) unit.fail("unit_light.strength", "must be a positive number");

  if (top.has("depth_file")) m.depth_file = relative_file(top, "depth_file");
  if (top.has("sampler")) {
    if (!j.at("sampler").is_object()) top.fail("sampler", "must be a JSON object");
    m.sampler = j.at("sampler");
  }
  m.frames = frames_from_json(top, *sphere, m.world_frame);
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
  std::string text = j.dump(2) + "\n";
  write_atomically(file, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), std::streamsize(text.size()));
    out.close();
    if (!out) throw Error(file.string() + ": cannot write the manifest");
  });
}

}  // namespace plenillum
