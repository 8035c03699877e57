// Temporary-file-and-rename output (see atomic_file.h).
#include "util/atomic_file.h"

#include <unistd.h>

#include <string>
#include <system_error>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                        target.extension().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(target.string() + ": cannot move the finished output into place: " + ec.message());
  }
}

}  // namespace plenillum
