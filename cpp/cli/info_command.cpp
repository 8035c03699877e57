// plenillum info FILE.pif: what a .pif holds (sizes, header, tile grid, bytes per tile, meta),
// as text or --json. Reads the header and tile index only; the core's describe_pif does the work.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "container/pif.h"

namespace plenillum::cli {

namespace {

using nlohmann::json;

std::string human_bytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) b /= 1024, ++u;
  char buf[48];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.2f %s", b, units[u]);
  return buf;
}

std::string bytes_field(const json& j) {
  double b = j.get<double>();
  return std::to_string(static_cast<unsigned long long>(b)) + " B" +
         (b >= 1024 ? " (" + human_bytes(b) + ")" : "");
}

std::string vec_text(const json& v) {
  if (!v.is_array()) return v.dump();
  std::string s = "(";
  for (size_t i = 0; i < v.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.6g", i ? ", " : "",
                  v[i].is_number() ? v[i].get<double>() : 0.0);
    s += buf;
  }
  return s + ")";
}

// One line per well-known meta entry, then the rest as compact JSON.
void print_meta(const json& meta) {
  if (meta.empty()) {
    std::printf("  meta        (none)\n");
    return;
  }
  json rest = meta;
  if (meta.contains("renderer")) {
    const json& r = meta["renderer"];
    std::string text =
        r.is_object() ? r.value("name", std::string("?")) + " " + r.value("version", std::string())
                      : r.dump();
    if (meta.contains("world_frame") && meta["world_frame"].is_string())
      text += " (world frame " + meta["world_frame"].get<std::string>() + ")";
    std::printf("  renderer    %s\n", text.c_str());
    rest.erase("renderer");
    rest.erase("world_frame");
  }
  if (meta.contains("grid") && meta["grid"].is_object()) {
    const json& g = meta["grid"];
    std::string text = g.value("n_theta", json()).dump() + " x " + g.value("n_phi", json()).dump();
    if (g.contains("layout")) text += " " + g["layout"].get<std::string>();
    size_t skipped = 0;
    if (meta.contains("skipped") && meta["skipped"].is_array()) skipped = meta["skipped"].size();
    if (meta.contains("skipped_directions") && meta["skipped_directions"].is_number_unsigned())
      skipped = meta["skipped_directions"].get<size_t>();
    if (skipped) text += ", " + std::to_string(skipped) + " skipped by the probe";
    std::printf("  light grid  %s\n", text.c_str());
    rest.erase("grid");
    rest.erase("skipped");
    rest.erase("skipped_directions");
  }
  if (meta.contains("camera") && meta["camera"].is_object()) {
    const json& c = meta["camera"];
    std::string text = c.value("model", std::string("?"));
    if (c.contains("eye")) text += ", eye " + vec_text(c["eye"]);
    if (c.contains("look_at")) text += ", look_at " + vec_text(c["look_at"]);
    std::printf("  camera      %s\n", text.c_str());
    rest.erase("camera");
  }
  if (meta.contains("fit")) {
    std::printf("  fit         %s\n", meta["fit"].dump().c_str());
    rest.erase("fit");
  }
  rest.erase("image");  // shown above from the header itself
  for (auto it = rest.begin(); it != rest.end(); ++it)
    if (!it.value().is_null())
      std::printf("  %-11s %s\n", it.key().c_str(), it.value().dump().c_str());
}

void print_contents(const json& c, int channels) {
  const char* approx = c["exact"].get<bool>() ? "" : " (dct: shared out by stream bytes)";
  std::printf("  by band%s\n", approx);
  const auto& bands = c["bytes_by_band"];
  for (size_t l = 0; l < bands.size(); ++l)
    std::printf("    l=%-3zu %s\n", l, bytes_field(bands[l]).c_str());
  std::printf("  by channel (%s)", c["stored_channels"].get<std::string>().c_str());
  for (int ch = 0; ch < channels; ++ch)
    std::printf("  %s", bytes_field(c["bytes_by_channel"][ch]).c_str());
  const auto& s = c["stored_coefficients"];
  std::printf("\n  stored per tile  min %d, median %d, max %d coefficients\n", s["min"].get<int>(),
              s["median"].get<int>(), s["max"].get<int>());
  const auto& m = c["constant_masks"];
  std::printf("  constant-pixel masks  %d tiles, %llu pixels, %s\n", m["tiles"].get<int>(),
              static_cast<unsigned long long>(m["pixels"].get<uint64_t>()),
              bytes_field(m["bytes"]).c_str());
}

// The codec's parameters as compact JSON, each long list of numbers (a dct file's 147 plane
// steps) shortened to its count and range; --json prints them whole.
std::string codec_params_text(json params) {
  for (auto& [key, value] : params.items()) {
    if (!value.is_array() || value.size() <= 6 ||
        !std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_number(); }))
      continue;
    double lo = value[0].get<double>(), hi = lo;
    for (const json& v : value) lo = std::min(lo, v.get<double>()), hi = std::max(hi, v.get<double>());
    char buf[96];
    std::snprintf(buf, sizeof buf, "%zu values, %.4g to %.4g", value.size(), lo, hi);
    value = buf;
  }
  return params.dump();
}

void print_text(const std::string& file, const json& d) {
  std::printf("%s: %s, .pif version %d\n", file.c_str(), bytes_field(d["file_size"]).c_str(),
              d["version"].get<int>());
  std::printf("  image       %d x %d, %d channels\n", d["width"].get<int>(), d["height"].get<int>(),
              d["channels"].get<int>());
  std::printf("  SH          l_max %d: %d coefficients per channel, %d maps\n",
              d["lmax"].get<int>(), d["coefficients"].get<int>(),
              d["coefficients"].get<int>() * d["channels"].get<int>());
  std::printf("  codec       %s %s\n", d["codec"].get<std::string>().c_str(),
              codec_params_text(d["codec_params"]).c_str());
  std::printf("  tiles       %d x %d of %d px = %d tiles\n", d["tiles_x"].get<int>(),
              d["tiles_y"].get<int>(), d["tile_size"].get<int>(), d["tile_count"].get<int>());
  const json& t = d["tile_bytes"];
  if (!t.empty())
    std::printf("  tile bytes  min %s, median %s, max %s\n", bytes_field(t["min"]).c_str(),
                bytes_field(t["median"]).c_str(), bytes_field(t["max"]).c_str());
  if (d["constant_threshold"].get<double>() > 0)
    std::printf("  constant    %llu of %d pixels stored as their constant (k >= 1 energy <= "
                "%g of k = 0)\n",
                static_cast<unsigned long long>(d["constant_pixels"].get<uint64_t>()),
                d["width"].get<int>() * d["height"].get<int>(),
                d["constant_threshold"].get<double>());
  else
    std::printf("  constant    off (no pixel stored as its constant)\n");
  const json& b = d["bytes"];
  std::printf("  sections    header %s, index %s, payload %s\n",
              bytes_field(b["fixed_and_header"]).c_str(), bytes_field(b["index"]).c_str(),
              bytes_field(b["payload"]).c_str());
  const json& sections = b["by_section"];
  for (auto it = sections.begin(); it != sections.end(); ++it)
    std::printf("  section     %-16s %s\n", it.key().c_str(), bytes_field(it.value()).c_str());
  double ratio = b["float32_maps"].get<double>() / d["file_size"].get<double>();
  std::printf("  vs float32  maps would take %s: %.3f:1\n", bytes_field(b["float32_maps"]).c_str(),
              ratio);
  print_meta(d["meta"]);
  if (d.contains("contents")) print_contents(d["contents"], d["channels"].get<int>());
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("info", "Show what a .pif file holds (its header and index, and every tile for the "
                         "constant-pixel count)");
  auto file = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  auto detail = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "a .pif file")->required();
  cmd->add_flag("--json", *as_json, "print the description as JSON");
  cmd->add_flag("--detail", *detail, "also read every tile: bytes by band and by channel");
  cmd->callback([file, as_json, detail] {
    PifReader reader(*file);
    json d = describe_pif(reader);
    d["constant_pixels"] = count_constant_pixels(reader);
    if (*detail) d["contents"] = describe_pif_contents(reader);
    if (*as_json) {
      d["file"] = *file;
      std::cout << d.dump(2) << "\n";
    } else {
      print_text(*file, d);
    }
  });
}

}  // namespace plenillum::cli
