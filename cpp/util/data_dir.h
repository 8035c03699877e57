// Finding a folder of data plenillum ships (povray_templates, the web page's assets, …) from
// wherever plenillum runs: an installed prefix, a pip-installed Python package, a build tree.
#pragma once

#include <filesystem>
#include <string>

namespace plenillum {

// The folder `name` holding `marker` (a file that must be in it), looked for in this order:
//  1. $env_var, when set (an explicit choice always wins);
//  2. beside the installed code: <prefix>/share/plenillum/<name> for the executable or the
//     shared library holding this function (the CLI in <prefix>/bin, the Python module in
//     <prefix>/lib/pythonX.Y/site-packages/plenillum), or <package>/data/<name> inside a
//     pip-installed Python package;
//  3. the source tree this was built from.
// Returns the first that holds `marker`, else the source tree's (which the caller's check
// then reports as missing, naming `env_var`).
std::filesystem::path find_data_dir(const std::string& name, const char* env_var,
                                    const std::string& marker);

}  // namespace plenillum
