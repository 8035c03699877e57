// A fresh folder under the system's temporary directory for one test, removed with everything
// in it when the test ends. The name carries the process id, so parallel ctest runs of the same
// binary do not share folders.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace plenillum {

struct TempFolder {
  std::filesystem::path path;
  explicit TempFolder(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("plenillum-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempFolder() { std::filesystem::remove_all(path); }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

}  // namespace plenillum
