// Shared pieces of the POV-Ray driver (see povray_internal.h), the templates folder and
// `povray --version` (see povray_driver.h).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <system_error>
#include <thread>

#include "camera/camera_model.h"
#include "sampler/child_process.h"
#include "sampler/povray_internal.h"
#include "util/atomic_file.h"
#include "util/data_dir.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace povray_detail {

namespace {

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "host";
  return buf;
}

}  // namespace

void remove_stale_temporaries(const fs::path& dir) {
  static const std::regex name(R"(\.plenillum-tmp-(.+)-(\d+)-\d+)");
  std::string host = host_name();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    std::string file = e.path().filename().string();
    if (!std::regex_match(file, m, name) || m[1] != host) continue;
    pid_t pid = pid_t(std::stol(m[2]));
    if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
}

fs::path resolve_povray(const std::string& povray) {
  auto exe = find_executable(povray);
  if (exe) return *exe;
  if (povray.find('/') != std::string::npos) {
    throw Error(povray + ": POV-Ray executable not found (or not executable); check --povray");
  }
  throw Error(
      "povray: POV-Ray not found on PATH; install it (Debian: apt-get install povray) "
      "or give its path with --povray");
}

void check_settings(const PovraySettings& s) {
  if (s.scene.empty()) throw Error("scene: no POV-Ray scene file given");
  if (!fs::is_regular_file(s.scene)) throw Error(s.scene.string() + ": scene file not found");
  if (s.width < 1 || s.height < 1) {
    throw Error("size: image size must be positive, got " + std::to_string(s.width) + "x" +
                std::to_string(s.height));
  }
  validate_camera_model(s.camera, "camera");
  for (const auto& d : s.declares) {
    if (d.find('=') == std::string::npos || d.front() == '=') {
      throw Error("declare: '" + d + "' is not NAME=VALUE");
    }
  }
  if (!(s.light_distance > 0)) throw Error("light_distance: must be positive");
}

PovrayInvocation invocation_for(const PovraySettings& s, const fs::path& exe,
                                const fs::path& wrapper, int threads) {
  PovrayInvocation inv;
  inv.executable = exe;
  inv.scene = wrapper;
  inv.library_paths = {povray_templates_dir(s), fs::absolute(s.scene).parent_path()};
  inv.declares = s.declares;
  inv.source_scene = s.scene.string();
  inv.threads = threads;
  return inv;
}

TempDir::TempDir(const fs::path& parent) {
  static int counter = 0;
  path_ = parent / (".plenillum-tmp-" + host_name() + "-" + std::to_string(::getpid()) + "-" +
                    std::to_string(counter++));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace povray_detail

int default_povray_jobs() {
  return std::clamp(4 * int(std::max(1u, std::thread::hardware_concurrency())), 2, 32);
}

int povray_image_threads(int jobs) {
  return std::clamp(jobs, 1, int(std::max(1u, std::thread::hardware_concurrency())));
}

fs::path povray_templates_dir(const PovraySettings& settings) {
  fs::path dir = settings.templates_dir;
  if (dir.empty()) {
    dir = find_data_dir("povray_templates", "PLENILLUM_POVRAY_TEMPLATES", "plenillum.inc");
  }
  if (!fs::is_regular_file(dir / "plenillum.inc")) {
    throw Error((dir / "plenillum.inc").string() +
                ": POV-Ray template not found (set PLENILLUM_POVRAY_TEMPLATES to the folder "
                "holding plenillum.inc)");
  }
  return fs::absolute(dir);
}

std::string povray_version(const std::string& povray) {
  fs::path exe = povray_detail::resolve_povray(povray);
  // Even `--version` starts POV-Ray's threads, and gives up when they are slow to start on a
  // loaded machine (see povray_pool.cpp): asked again a few times before that is an error.
  std::string out;
  for (int attempt = 0;; ++attempt) {
    try {
      out = run_and_capture(exe, {"--version"}, "povray --version");
      break;
    } catch (const Error& e) {
      bool startup = std::string(e.what()).find("waiting for worker thread startup") !=
                     std::string::npos;
      if (!startup || attempt == 3) throw;
    }
  }
  std::smatch m;
  static const std::regex version(R"(POV-Ray\s+([0-9][^\s]*))");
  if (!std::regex_search(out, m, version)) {
    throw Error(exe.string() + ": `--version` does not name a POV-Ray version");
  }
  return "POV-Ray " + m[1].str();
}

}  // namespace plenillum
