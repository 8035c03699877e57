// Data folders next to the installed code, else the source tree (see data_dir.h).
#include "util/data_dir.h"

#include <dlfcn.h>

#include <cstdlib>
#include <vector>

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// How far above the code's own folder <prefix> may be: the Python module sits in
// <prefix>/lib/python3.11/site-packages/plenillum/.
constexpr int kPrefixLevels = 5;

// The folders of the object holding this code (the CLI, or the Python module's shared
// library) and of the running executable; for the CLI both are the same.
std::vector<fs::path> code_folders() {
  std::vector<fs::path> out;
  std::error_code ec;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&find_data_dir), &info) && info.dli_fname) {
    fs::path object = fs::canonical(info.dli_fname, ec);
    if (!ec && object.is_absolute()) out.push_back(object.parent_path());
  }
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path());
  return out;
}

}  // namespace

fs::path find_data_dir(const std::string& name, const char* env_var, const std::string& marker) {
  const char* env = env_var ? std::getenv(env_var) : nullptr;
  if (env && *env) return fs::path(env);
  auto holds = [&](const fs::path& dir) {
    std::error_code ec;
    return fs::is_regular_file(dir / marker, ec);
  };
  for (const fs::path& code : code_folders()) {
    if (holds(code / "data" / name)) return code / "data" / name;
    fs::path up = code;
    for (int i = 0; i < kPrefixLevels && !up.empty(); ++i, up = up.parent_path()) {
      fs::path candidate = up / "share" / "plenillum" / name;
      if (holds(candidate)) return candidate;
      if (up == up.root_path()) break;
    }
  }
  return fs::path(PLENILLUM_SOURCE_DIR) / name;
}

}  // namespace plenillum
