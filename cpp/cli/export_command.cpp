// plenillum export web SCENE.pif -o DIR: a folder that relights the scene in a browser
// (docs/web.md). The core's export_web does the work; this verb parses and reports.
#include <cstdio>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "export/web_export.h"

namespace plenillum::cli {

namespace {

struct ExportWebArgs {
  std::string input, output;
  int lmax = -1;
  bool no_static_layer = false;
};

void run_export_web(const ExportWebArgs& a) {
  WebExportOptions options;
  options.lmax = a.lmax;
  options.leave_out_static_layer = a.no_static_layer;
  WebExportReport r = export_web(a.input, a.output, options, progress_line("export web"));
  std::printf("%s: %dx%d, l_max %d, %d planes%s%s; data %.2f MB, %.2f MB in all\n",
              a.output.c_str(), r.width, r.height, r.lmax, r.planes,
              r.depth ? " and depth" : " (no depth: point and spot lights unavailable)",
              r.static_layer ? ", static layer" : "",
              r.data_bytes / 1e6, r.total_bytes / 1e6);
  std::printf("serve it with e.g. `python3 -m http.server -d %s` and open "
              "http://127.0.0.1:8000/ (add ?view=flat for the flat image)\n",
              a.output.c_str());
}

}  // namespace

void add_export_command(CLI::App& app) {
  CLI::App* group = app.add_subcommand("export", "Export a .pif for other viewers");
  group->require_subcommand(1);
  auto args = std::make_shared<ExportWebArgs>();
  CLI::App* web = group->add_subcommand(
      "web", "A self-contained folder that relights the .pif in a browser (WebGL2), offline");
  web->add_option("input", args->input, ".pif file")->required()->check(CLI::ExistingFile);
  web->add_option("-o,--output", args->output, "Output folder")->required();
  web->add_option("--lmax", args->lmax, "Export only bands up to this l_max (at most 9)")
      ->check(CLI::Range(0, 64));
  web->add_flag("--no-static-layer", args->no_static_layer,
                "Leave the .pif's static layer out of the export (the page shows the new lights "
                "alone; with the layer, the page's \"static layer\" box does that)");
  web->callback([args] { run_export_web(*args); });
}

}  // namespace plenillum::cli
