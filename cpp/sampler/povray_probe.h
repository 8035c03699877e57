// Group probes (`capture povray --probe`, docs/povray.md "Probe"): which grid directions light
// nothing the camera sees, found with far fewer POV-Ray frames than directions. Light adds up
// and never subtracts, so a frame lit by the unit lights of a whole group of directions at once
// that equals the dark frame proves that each of them alone would too: one frame answers for
// the group. A POV-Ray frame costs ~0.25 s of mostly idle per-frame overhead whatever its size,
// which made one probe per direction cost more than it saved. Here each grid row is probed in
// quarters (runs of consecutive φ; a grid row is where a floor's horizon falls), one frame per
// quarter at 1/8 size; then the black quarters, consecutive ones of a row joined, are confirmed
// by one frame each at full size (small details a probe cannot see then keep them rendered).
// So what is skipped is exactly what its frames would hold, the dark frame, to the threshold,
// for two batches of POV-Ray frames: 4·n_θ small ones and one per black run.
#pragma once

#include <filesystem>
#include <vector>

#include "image/image.h"
#include "sampler/povray_pool.h"
#include "sphere/grid.h"
#include "util/progress.h"

namespace plenillum::povray_detail {

struct GroupProbe {
  PovrayInvocation invocation;         // of the groups scene (the wrapper around `include`)
  std::filesystem::path include;       // where povray_groups_include is written
  std::filesystem::path grid_include;  // the capture's plenillum_grid.inc
  std::filesystem::path work_dir;      // temporaries
  int jobs = 2;                        // POV-Ray processes at once
  int probe_width = 4, probe_height = 2, width = 4, height = 2;
  Image probe_dark, dark;  // the dark frame at each size; empty: the scene shows nothing alone
  double black_level = 1e-6;
  ProgressFn progress;
};

struct GroupProbeResult {
  std::vector<int> black;  // grid indices, sorted
  int frames = 0;          // group frames rendered
  int povray_runs = 0;     // POV-Ray processes started
};

// The directions of `candidates` (grid indices) whose frame (or, `shadowless`, unshadowed
// twin) would equal the dark frame to `black_level`.
GroupProbeResult probe_black_directions(const GroupProbe& probe, const SphereGrid& grid,
                                        const std::vector<int>& candidates, bool shadowless);

}  // namespace plenillum::povray_detail
