// `plenillum export web`: a .pif as a folder a browser relights from any static file server,
// offline (docs/web.md): the page's own files (the repository's web/ folder) plus the data —
// scene.json (size, order, camera, frame, how to decode the planes) and one 8-bit PNG plane per
// SH coefficient (export/web_planes.h), the depth as 24-bit PNG when the .pif has it, and the
// static layer as static.png when it has one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "util/progress.h"

namespace plenillum {

// The fragment shader holds the per-coefficient weights as a uniform array of this many vec3s
// (WebGL2 guarantees 224 fragment uniform vectors): l_max 9.
constexpr int kWebMaxLmax = 9;

struct WebExportOptions {
  int lmax = -1;  // bands to export (−1: the file's own l_max, which must be ≤ kWebMaxLmax)
  std::filesystem::path assets_dir;  // the page's files; empty: web_assets_dir()
  // A .pif's static layer (what the scene shows without the grid light) is exported as
  // static.png, which the page adds to every relit image (its "static layer" control leaves it
  // out); this leaves it out of the export: the page shows the new lights alone.
  bool leave_out_static_layer = false;
};

struct WebExportReport {
  int width = 0, height = 0, lmax = 0, planes = 0;
  bool depth = false;
  bool static_layer = false;  // static.png written
  uint64_t data_bytes = 0, total_bytes = 0;  // the planes and depth; everything written
};

// Where the page's files are: $PLENILLUM_WEB_ASSETS, else the source tree's web/ folder. One
// function, so an installed build can add a location relative to the binary here. Throws Error
// when the folder holds no index.html.
std::filesystem::path web_assets_dir();

// Writes the folder into a temporary beside `out_dir` and renames it into place; an existing
// `out_dir` is replaced only when it is an earlier web export (it holds a plenillum-web
// scene.json) or empty. Throws Error naming the file or field at fault.
WebExportReport export_web(const std::filesystem::path& pif, const std::filesystem::path& out_dir,
                           const WebExportOptions& options = {}, const ProgressFn& progress = {});

}  // namespace plenillum
