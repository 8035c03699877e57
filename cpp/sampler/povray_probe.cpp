// Group probes (see povray_probe.h): quarter rows at probe size, then the black ones confirmed at
// full size.
#include "sampler/povray_probe.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "image/image_io.h"
#include "sampler/povray_sdl.h"
#include "util/atomic_file.h"

namespace plenillum::povray_detail {

namespace fs = std::filesystem;

namespace {

using Groups = std::vector<std::vector<int>>;

// Whether `image` equals `dark` (empty: zero) to `level` in every value.
bool is_black(const Image& image, const Image& dark, double level) {
  const bool minus = dark.pixels.size() == image.pixels.size();
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float v = image.pixels[i] - (minus ? dark.pixels[i] : 0.f);
    if (!(std::abs(v) < level)) return false;  // NaN and infinity are not black
  }
  return true;
}

// One frame per group at width × height, all in one batch of POV-Ray runs; which are black.
std::vector<bool> render_groups(const GroupProbe& p, const Groups& groups, bool shadowless,
                                bool full_size, GroupProbeResult& result) {
  std::vector<bool> black(groups.size(), false);
  if (groups.empty()) return black;
  write_text_atomically(p.include, povray_groups_include(p.grid_include, groups, shadowless));
  const int w = full_size ? p.width : p.probe_width, h = full_size ? p.height : p.probe_height;
  const Image& dark = full_size ? p.dark : p.probe_dark;
  std::vector<int> numbers(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) numbers[g] = int(g);
  // Every run at once: the frames are cheap and their cost is POV-Ray's idle per-frame time.
  const int jobs = std::max(1, p.jobs);
  const int per_run = std::max<int>(1, (int(groups.size()) + jobs - 1) / jobs);
  const std::string name = std::string(shadowless ? "twin" : "frame") + "_groups" +
                           std::to_string(result.povray_runs) + (full_size ? "_full" : "_probe");
  PovrayPool pool(p.invocation, p.work_dir / name, jobs);
  long done = 0;
  pool.run(
      split_into_runs(numbers, per_run, w, h),
      [&](int g, const fs::path& file) {
        black[size_t(g)] = is_black(read_image(file), dark, p.black_level);
        ++done;
      },
      [&] { report_progress(p.progress, done, long(groups.size()), "probing"); });
  result.frames += int(groups.size());
  result.povray_runs += pool.processes_started();
  return black;
}

// Up to four runs of consecutive columns of `group` (one row's directions, sorted).
Groups quarters(const std::vector<int>& group) {
  Groups parts;
  const size_t n = group.size(), k = std::min<size_t>(4, n);
  for (size_t q = 0; q < k; ++q)
    parts.emplace_back(group.begin() + long(q * n / k), group.begin() + long((q + 1) * n / k));
  return parts;
}

}  // namespace

GroupProbeResult probe_black_directions(const GroupProbe& p, const SphereGrid& grid,
                                        const std::vector<int>& candidates, bool shadowless) {
  GroupProbeResult result;
  std::map<int, std::vector<int>> by_row;
  for (int i : candidates) by_row[i / grid.n_phi()].push_back(i);
  // 1. A frame per quarter row, at probe size.
  Groups parts;
  std::vector<int> part_row;
  for (auto& [row, members] : by_row) {
    std::sort(members.begin(), members.end());
    for (auto& q : quarters(members)) parts.push_back(q), part_row.push_back(row);
  }
  std::vector<bool> black_part = render_groups(p, parts, shadowless, false, result);
  // 2. The black quarters, consecutive ones of a row joined, confirmed at full size (small
  // details a probe cannot see keep them rendered): only what is black there is skipped.
  Groups found;
  for (size_t q = 0; q < parts.size(); ++q) {
    if (!black_part[q]) continue;
    if (q > 0 && black_part[q - 1] && part_row[q - 1] == part_row[q])
      found.back().insert(found.back().end(), parts[q].begin(), parts[q].end());
    else
      found.push_back(parts[q]);
  }
  std::vector<bool> confirmed = render_groups(p, found, shadowless, true, result);
  for (size_t g = 0; g < found.size(); ++g)
    if (confirmed[g]) result.black.insert(result.black.end(), found[g].begin(), found[g].end());
  std::sort(result.black.begin(), result.black.end());
  return result;
}

}  // namespace plenillum::povray_detail
