// The web export (see web_export.h): quantised planes, depth, scene.json and the page's files.
#include "export/web_export.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "camera/camera_model.h"
#include "container/pif.h"
#include "export/web_planes.h"
#include "image/image_io.h"
#include "relight/scene_relight.h"
#include "util/atomic_file.h"
#include "util/data_dir.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec_json(Vec3 v) { return json::array({v.x, v.y, v.z}); }

std::string plane_file(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "sh_%02d.png", k);
  return name;
}

// The camera in the core frame, as the page needs it: the basis maps the page's view rays and
// light directions onto the panorama (docs/conventions.md, "Cameras").
json camera_json(const json& meta, const WorldFrame& frame, const std::string& source) {
  CameraModel cam = camera_from_meta(meta, source);
  if (cam.model != "equirect" && cam.model != "cylindrical" && cam.model != "perspective")
    throw Error(source + ": camera model '" + cam.model +
                "' cannot be exported for the web (equirect, cylindrical or perspective)");
  CameraBasis b = camera_basis(cam);
  return {{"model", cam.model},
          {"fov_deg", cam.fov_deg},
          {"vertical_fov_deg", cam.vertical_fov_deg},
          {"eye", vec_json(frame.to_core(cam.eye))},
          {"right", vec_json(frame.to_core(b.right))},
          {"up", vec_json(frame.to_core(b.up))},
          {"forward", vec_json(frame.to_core(b.forward))}};
}

// Every frame a lights list may name, as the rows of its renderer → core matrix.
json frames_json() {
  json frames = json::object();
  for (const char* name : {"povray", "blender", "core"}) {
    json rows = json::array();
    for (const Vec3& r : world_frame_by_name(name, "frame").to_core_matrix.rows) rows.push_back(vec_json(r));
    frames[name] = rows;
  }
  return frames;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw Error(path.string() + ": cannot write");
}

// Copies the page's files (the top level of the assets folder) into `dir`; returns their bytes.
uint64_t copy_assets(const fs::path& assets, const fs::path& dir) {
  uint64_t bytes = 0;
  for (const auto& e : fs::directory_iterator(assets)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    std::error_code ec;
    fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing, ec);
    if (ec) throw Error(e.path().string() + ": cannot copy into the export: " + ec.message());
    bytes += fs::file_size(e.path());
  }
  return bytes;
}

bool is_earlier_export(const fs::path& dir) {
  std::ifstream in(dir / "scene.json");
  if (!in) return false;
  json j = json::parse(in, nullptr, false);
  return j.is_object() && j.value("format", "") == "plenillum-web";
}

// Throws when `out_dir` holds something an export must not replace (checked before the work and
// again before the rename).
void check_replaceable(const fs::path& out_dir) {
  if (fs::exists(out_dir) &&
      (!fs::is_directory(out_dir) || (!fs::is_empty(out_dir) && !is_earlier_export(out_dir))))
    throw Error(out_dir.string() +
                ": exists and is not an earlier web export; choose another -o or remove it");
}

// Puts the finished temporary folder in place of `out_dir` (see export_web).
void move_into_place(const fs::path& tmp, const fs::path& out_dir) {
  std::error_code ec;
  check_replaceable(out_dir);
  if (fs::exists(out_dir)) {
    fs::remove_all(out_dir, ec);
    if (ec) throw Error(out_dir.string() + ": cannot replace the earlier export: " + ec.message());
  }
  fs::rename(tmp, out_dir, ec);
  if (ec) throw Error(out_dir.string() + ": cannot move the export into place: " + ec.message());
}

json write_data(const PifContents& pif, int lmax, bool leave_out_static_layer, const fs::path& dir,
                const ProgressFn& progress, WebExportReport& report) {
  json planes = json::array(), files = json::object();
  const int count = sh_count(lmax);
  for (int k = 0; k < count; ++k) {
    report_progress(progress, k, count, "planes");
    WebPlane plane = quantise_web_plane(pif.maps, k);
    std::string name = plane_file(k);
    write_png_bytes(dir / name, plane.width, plane.height, 3, plane.rgb);
    planes.push_back({{"file", name}, {"scale", {plane.scale[0], plane.scale[1], plane.scale[2]}}});
    files[name] = fs::file_size(dir / name);
  }
  report_progress(progress, count, count, "planes");
  json depth = nullptr;
  if (!pif.depth.empty()) {
    WebDepth d = quantise_web_depth(pif.depth);
    write_png_bytes(dir / "depth.png", pif.maps.width, pif.maps.height, 3, d.rgb);
    depth = {{"file", "depth.png"}, {"max", d.max_depth}};
    files["depth.png"] = fs::file_size(dir / "depth.png");
  }
  json layer = nullptr;
  if (!pif.static_layer.empty() && !leave_out_static_layer) {
    WebPlane s = quantise_web_static(pif.static_layer, pif.maps.width, pif.maps.height);
    write_png_bytes(dir / "static.png", s.width, s.height, 3, s.rgb);
    layer = {{"file", "static.png"}, {"scale", {s.scale[0], s.scale[1], s.scale[2]}}};
    files["static.png"] = fs::file_size(dir / "static.png");
    report.static_layer = true;
  }
  for (auto& [name, size] : files.items()) report.data_bytes += size.get<uint64_t>();
  return {{"planes", planes}, {"depth", depth}, {"static_layer", layer}, {"files", files}};
}

}  // namespace

fs::path web_assets_dir() {
  const fs::path dir = find_data_dir("web", "PLENILLUM_WEB_ASSETS", "index.html");
  if (!fs::is_regular_file(dir / "index.html"))
    throw Error((dir / "index.html").string() +
                ": the web viewer's page was not found (set PLENILLUM_WEB_ASSETS to the folder "
                "holding index.html)");
  return fs::absolute(dir);
}

WebExportReport export_web(const fs::path& pif_path, const fs::path& out_dir,
                           const WebExportOptions& options, const ProgressFn& progress) {
  const std::string source = pif_path.string();
  check_replaceable(out_dir);
  const fs::path assets = options.assets_dir.empty() ? web_assets_dir() : options.assets_dir;
  PifContents pif = read_pif(pif_path);
  // Its maps hold the unshadowed response where the layer traces shadows: shown without the
  // hull they would have no shadows at all.
  if (!pif.visibility_hull.empty())
    throw Error(source + " has a shadow layer (docs/shadows.md), which the web viewer does not "
                "trace yet: export a .pif encoded with --no-shadows (plain SH)");
  const int lmax = options.lmax < 0 ? pif.maps.lmax : options.lmax;
  if (lmax > pif.maps.lmax)
    throw Error(source + ": --lmax " + std::to_string(lmax) + " is above the file's l_max " +
                std::to_string(pif.maps.lmax));
  if (lmax > kWebMaxLmax)
    throw Error(source + ": l_max " + std::to_string(lmax) + " is above the web viewer's " +
                std::to_string(kWebMaxLmax) + " (its shader's uniform budget); export fewer "
                "bands with --lmax " + std::to_string(kWebMaxLmax));
  const json& meta = pif.header.meta;
  const WorldFrame frame = world_frame_of_meta(meta, source);
  json scene = {{"format", "plenillum-web"},
                {"version", 1},
                {"source", pif_path.filename().string()},
                {"width", pif.maps.width},
                {"height", pif.maps.height},
                {"lmax", lmax},
                {"dc_gamma", kWebDcGamma},
                {"shading", "plain spherical harmonics (no hard-shadow representation)"},
                {"camera", camera_json(meta, frame, source)},
                {"world_frame", frame.name},
                {"frames", frames_json()},
                {"meta", meta}};

  std::error_code ec;
  fs::create_directories(fs::absolute(out_dir).parent_path(), ec);
  const fs::path tmp = temporary_path_for(out_dir);
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec))
    throw Error(tmp.string() + ": cannot create the export's temporary folder: " + ec.message());
  WebExportReport report{pif.maps.width, pif.maps.height, lmax, sh_count(lmax),
                         !pif.depth.empty()};
  try {
    scene.update(write_data(pif, lmax, options.leave_out_static_layer, tmp, progress, report));
    report.total_bytes = report.data_bytes + copy_assets(assets, tmp);
    std::string text = scene.dump(1);
    write_text(tmp / "scene.json", text);
    report.total_bytes += text.size();
    move_into_place(tmp, out_dir);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return report;
}

}  // namespace plenillum
