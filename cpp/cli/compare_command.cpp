// plenillum compare REFERENCE TEST: PSNR, RMSE, max error and the share of pixels within a
// tolerance, on linear radiance; --json for scripts, --min-psnr to fail below a floor.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "image/image_io.h"
#include "image/metrics.h"
#include "util/error.h"

namespace plenillum::cli {

namespace {

struct CompareArgs {
  std::string reference, test;
  double tolerance = 0.05, min_psnr = -1e300;
  bool json = false;
};

void run_compare(const CompareArgs& a) {
  ImageComparison c = compare_images(read_image_channels(a.reference, 3),
                                     read_image_channels(a.test, 3), a.tolerance);
  if (a.json) {
    nlohmann::json j = {{"psnr_db", c.psnr_db},         {"peak", c.peak},
                        {"rmse", c.rmse},               {"max_abs_error", c.max_abs_error},
                        {"share_within", c.share_within}, {"tolerance", a.tolerance}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("PSNR %.2f dB (peak %.4g), RMSE %.4g, max error %.4g, %.1f%% of pixels within %g%%\n",
                c.psnr_db, c.peak, c.rmse, c.max_abs_error, 100 * c.share_within,
                100 * a.tolerance);
  }
  if (c.psnr_db < a.min_psnr)
    throw Error(a.test + ": PSNR " + std::to_string(c.psnr_db) + " dB is below --min-psnr " +
                std::to_string(a.min_psnr));
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare an image with a reference (linear)");
  cmd->add_option("reference", args->reference, "Reference image (e.g. the renderer's)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("test", args->test, "Image to judge")->required()->check(CLI::ExistingFile);
  cmd->add_option("--tolerance", args->tolerance, "Relative tolerance for the within share");
  cmd->add_option("--min-psnr", args->min_psnr, "Exit non-zero below this PSNR (dB)");
  cmd->add_flag("--json", args->json, "Print one JSON object");
  cmd->callback([args] { run_compare(*args); });
}

}  // namespace plenillum::cli
