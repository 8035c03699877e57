// Temporary-file-and-rename output (see atomic_file.h).
#include "util/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <string>
#include <system_error>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

std::string this_host() {
  char name[256] = {0};
  if (::gethostname(name, sizeof(name) - 1) != 0 || !name[0]) return "localhost";
  return name;
}

// ".<file name>.plenillum-tmp-<host>-": what every temporary of `target` starts with.
std::string temporary_prefix(const fs::path& target) {
  std::string prefix(".");  // appended piece by piece: g++ 12 warns falsely on `"." + string`
  prefix += target.filename().string();
  prefix += ".plenillum-tmp-";
  prefix += this_host();
  prefix += "-";
  return prefix;
}

// The pid of a temporary of `target` written on this host, or -1 if `name` is not one.
long temporary_owner(const std::string& name, const std::string& prefix, const std::string& ext) {
  if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
    return -1;
  std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != digits.npos)
    return -1;
  return std::stol(digits);
}

// Flushes the finished temporary to disk, so the rename never publishes a file whose data a
// power cut could still lose.
void sync_file(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path temporary_path_for(const fs::path& target) {
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  return dir / (temporary_prefix(target) + std::to_string(::getpid()) +
                target.extension().string());
}

int remove_stale_temporaries_of(const fs::path& target) {
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = temporary_prefix(target), ext = target.extension().string();
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    long pid = temporary_owner(entry.path().filename().string(), prefix, ext);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH && fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  remove_stale_temporaries_of(target);
  fs::path tmp = temporary_path_for(target);
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  sync_file(tmp);
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(target.string() + ": cannot move the finished output into place: " + ec.message());
  }
}

void write_text_atomically(const fs::path& target, const std::string& text) {
  write_atomically(target, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(target.string() + ": cannot write");
  });
}

}  // namespace plenillum
