// plenillum capture blender SCENE.blend --farm slurm: the add-on's bake of a saved .blend on a
// cluster. Blender itself reads the bake settings (grid, size, output folder) from the .blend
// (plenillum_blender/operators/farm.py, `plan`); each share runs the bake's RENDER stage for its
// directions in `blender -b`, and a finish job its ENCODE stage. Parses and submits only.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/farm_command.h"
#include "sampler/child_process.h"
#include "util/error.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

struct BlenderArgs {
  std::string scene, blender = "blender";
  int jobs = 2;
};

const char* kFarmEntry = "from plenillum_blender.operators import farm; farm.main()";
const char* kPlanTag = "PLENILLUM_PLAN ";

// `blender -b SCENE` with the add-on enabled and farm.main() given `verb` after `--`.
std::vector<std::string> blender_farm_command(const fs::path& blender, const fs::path& scene,
                                              int threads, const std::string& verb) {
  return {blender.string(), "-b", scene.string(), "-t", std::to_string(threads),
          "--python-exit-code", "1", "--addons", "plenillum_blender", "--python-expr", kFarmEntry,
          "--", verb};
}

FarmCapture plan_of(const std::vector<std::string>& plan_command, const std::string& scene) {
  std::vector<std::string> args(plan_command.begin() + 1, plan_command.end());
  std::string out = run_and_capture(plan_command[0], args, "blender (reading " + scene + ")");
  size_t at = out.rfind(kPlanTag);
  if (at == std::string::npos) {
    throw Error(scene + ": Blender printed no bake plan; is the plenillum add-on installed for "
                        "this Blender (make blender-addon-zip)? Its output:\n" + out);
  }
  const size_t start = at + std::string(kPlanTag).size(), end = out.find('\n', start);
  FarmCapture c;
  c.renderer = "blender";
  try {
    nlohmann::json p = nlohmann::json::parse(out.substr(start, end - start));
    c.grid = {p.at("n_theta").get<int>(), p.at("n_phi").get<int>(),
              parse_grid_layout(p.at("layout").get<std::string>(), "layout")};
    c.width = p.at("width").get<int>();
    c.height = p.at("height").get<int>();
    c.output = p.at("capture_dir").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(scene + ": Blender's bake plan cannot be read (" + e.what() + ")");
  }
  return c;
}

void run(const BlenderArgs& a, const FarmArgs& farm) {
  if (farm.scheduler.empty()) {
    throw Error("capture blender: only with --farm slurm (bake on this machine in Blender: "
                "Properties > Render > plenillum Relightable Bake)");
  }
  auto blender = find_executable(a.blender);
  if (!blender) throw Error(a.blender + ": Blender not found; check --blender");
  const fs::path scene = fs::absolute(a.scene);
  FarmCapture c = plan_of(blender_farm_command(*blender, scene, 1, "plan"), a.scene);
  c.jobs = a.jobs;
  FarmJob job = farm_job_for(farm, c);
  job.share_command = blender_farm_command(*blender, scene, a.jobs, "share");
  job.finish_commands = {blender_farm_command(*blender, scene, a.jobs, "encode")};
  submit_and_report(c.output, std::move(job));
}

}  // namespace

void add_capture_blender_command(CLI::App& capture) {
  auto a = std::make_shared<BlenderArgs>();
  auto farm = std::make_shared<FarmArgs>();
  CLI::App* cmd = capture.add_subcommand(
      "blender", "Bake a saved .blend with the plenillum add-on's settings on a cluster (--farm)");
  cmd->add_option("scene", a->scene, "The .blend (its plenillum bake settings are used)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--blender", a->blender, "Blender executable on the cluster's nodes")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "Cycles threads per share (Slurm's --cpus-per-task)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  add_farm_options(*cmd, *farm, false);
  cmd->callback([a, farm] { run(*a, *farm); });
}

}  // namespace plenillum::cli
