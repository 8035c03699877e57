// plenillum bench: runs the benchmark (cpp/bench/), prints its table, writes the JSON rows and
// the plot (bench/plot.py with the system Python and matplotlib).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "bench/bench.h"
#include "cli/commands.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum::cli {

namespace {

struct BenchArgs {
  std::string out_dir = "out/bench", json, plot, python = "/usr/bin/python3";
  std::string shadow_capture, view_pif;
  bool quick = false, no_plot = false, kernels_only = false, shadows_only = false,
       views_only = false;
};

void write_text(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  write_text_atomically(path, text);
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void run_bench_command(const BenchArgs& a) {
  BenchOptions o;
  o.out_dir = a.out_dir;
  o.quick = a.quick;
  o.kernels_only = a.kernels_only;
  o.shadows_only = a.shadows_only;
  o.shadow_capture = a.shadow_capture;
  o.views_only = a.views_only;
  o.view_pif = a.view_pif;
  o.log = [](const std::string& m) { std::fprintf(stderr, "bench: %s\n", m.c_str()); };
  BenchReport report = run_bench(o);
  std::printf("machine: %s; read bandwidth %.2f GB/s\n%s", report.machine.c_str(),
              report.bandwidth.bytes_per_second / 1e9, format_table(report).c_str());
  const std::string json_path = a.json.empty() ? a.out_dir + "/bench.json" : a.json;
  write_text(json_path, to_json(report).dump(1) + "\n");
  std::printf("rows: %s\n", json_path.c_str());
  if (a.no_plot || a.kernels_only || a.shadows_only || a.views_only) return;
  const std::string plot = a.plot.empty() ? a.out_dir + "/bench.png" : a.plot;
  const std::string script = std::string(PLENILLUM_SOURCE_DIR) + "/bench/plot.py";
  const std::string cmd = quoted(a.python) + " " + quoted(script) + " " + quoted(json_path) + " " +
                          quoted(plot);
  if (std::system(cmd.c_str()) != 0) throw Error(script + ": plotting failed (" + cmd + ")");
  std::printf("plot: %s\n", plot.c_str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run time against error for every relighting method; kernels against bandwidth");
  cmd->add_option("--out", a->out_dir, "Folder for cached captures, references and results")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Write every row as JSON here (default OUT/bench.json)");
  cmd->add_option("--plot", a->plot, "PNG plot (default OUT/bench.png)");
  cmd->add_option("--python", a->python, "Python with matplotlib for the plot")
      ->capture_default_str();
  cmd->add_flag("--quick", a->quick, "Skip the 392- and 800-direction captures");
  cmd->add_flag("--no-plot", a->no_plot, "Do not draw the plot");
  cmd->add_flag("--views-only", a->views_only, "Only the panorama and light-field view rows");
  cmd->add_option("--view-pif", a->view_pif,
                  "Also time a 1024x768 view of this panorama .pif (e.g. out/demo/attic.pif)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--kernels-only", a->kernels_only,
                "Only the bandwidth, kernel scaling and reference rows (no captures; no plot)");
  cmd->add_flag("--shadows-only", a->shadows_only,
                "Only the shadow-layer rows and their ablation (group shadow; no plot)");
  cmd->add_option("--shadow-capture", a->shadow_capture,
                  "Capture for the shadow-layer rows (an attic capture from the bench's camera "
                  "with unshadowed and depth passes, e.g. make demo's out/demo/capture); default "
                  "the bench's own 10x20 capture")
      ->check(CLI::ExistingDirectory);
  cmd->callback([a] { run_bench_command(*a); });
}

}  // namespace plenillum::cli
