// plenillum: the command-line face of the core. Parses, dispatches to a verb, and turns every
// core Error into a message on stderr and exit status 1 (2 for usage errors, 130 for Ctrl-C).
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "util/error.h"

int main(int argc, char** argv) {
  CLI::App app{"plenillum " PLENILLUM_VERSION
               ": relight rendered scenes (the plenoptic illumination function)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", PLENILLUM_VERSION);
  plenillum::cli::add_capture_command(app);
  plenillum::cli::add_encode_command(app);
  plenillum::cli::add_relight_command(app);
  plenillum::cli::add_info_command(app);
  plenillum::cli::add_compare_command(app);
  plenillum::cli::add_view_command(app);
  plenillum::cli::add_bench_command(app);
  plenillum::cli::add_export_command(app);
  plenillum::cli::add_farm_command(app);
  plenillum::cli::install_interrupt_handler();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const plenillum::Cancelled&) {
    std::fprintf(stderr, "plenillum: cancelled; no partial output was left in place\n");
    return 130;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plenillum: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
