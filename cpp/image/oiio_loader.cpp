// dlopen of the OpenImageIO module, once per process (see oiio_loader.h).
#include "image/oiio_loader.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

constexpr const char* kModuleFile = "libplenillum_oiio.so";

std::atomic<const PlenillumOiioApi*> loaded{nullptr};

// The directory of the binary or shared object this code was linked into (the CLI, the Python
// extension, a test), resolved to an absolute path.
fs::path directory_of_this_code() {
  Dl_info info{};
  std::error_code ec;
  if (::dladdr(reinterpret_cast<void*>(&oiio_module_loaded), &info) && info.dli_fname) {
    fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p.parent_path();
  }
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::vector<fs::path> candidates() {
  // An explicit setting is the only place looked in (a test or a packager can rely on it).
  if (const char* env = std::getenv("PLENILLUM_OIIO_MODULE"); env && *env) return {fs::path(env)};
  std::vector<fs::path> out;
  fs::path here = directory_of_this_code();
  if (!here.empty())
    for (const char* sub : {".", "../lib", "../lib/plenillum", "../../lib"})
      out.push_back((here / sub / kModuleFile).lexically_normal());
#ifdef PLENILLUM_OIIO_MODULE_BUILD_PATH
  out.emplace_back(PLENILLUM_OIIO_MODULE_BUILD_PATH);
#endif
  return out;
}

const PlenillumOiioApi* load(const fs::path& for_file) {
  std::string tried, problems;
  for (const fs::path& path : candidates()) {
    tried += "\n  " + path.string();
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    // Lazy binding: OpenImageIO pulls in a few hundred libraries, most of whose symbols a PNG
    // never calls; resolving them all up front (RTLD_NOW) costs more than the work.
    void* handle = ::dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
      problems += std::string("\n  ") + ::dlerror();
      continue;
    }
    auto entry =
        reinterpret_cast<PlenillumOiioApiFunction>(::dlsym(handle, "plenillum_oiio_api"));
    const PlenillumOiioApi* api = entry ? entry() : nullptr;
    if (api && api->abi_version == kPlenillumOiioAbiVersion) return api;
    problems += "\n  " + path.string() + ": not a plenillum OpenImageIO module of ABI version " +
                std::to_string(kPlenillumOiioAbiVersion);
    ::dlclose(handle);
  }
  throw Error(for_file.string() + ": formats other than EXR are read and written through " +
              kModuleFile + " (OpenImageIO), which was not found; looked in:" + tried +
              problems + "\n(set PLENILLUM_OIIO_MODULE to its path)");
}

}  // namespace

const PlenillumOiioApi& oiio_module(const fs::path& for_file) {
  if (const PlenillumOiioApi* api = loaded.load()) return *api;
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (!loaded.load()) loaded = load(for_file);  // a failure throws and is retried next time
  return *loaded.load();
}

bool oiio_module_loaded() { return loaded.load() != nullptr; }

}  // namespace plenillum
