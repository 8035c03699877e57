// Atomic output: write to a temporary file beside the target, then rename into place, so a
// crash, a full disk or a cancel never leaves a half-written output where the user expects one.
#pragma once

#include <filesystem>
#include <functional>

namespace plenillum {

// Calls write(tmp_path) and renames tmp_path to `target` only if write returns normally.
// The temporary keeps the target's extension so format-sniffing writers (OpenImageIO) work.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace plenillum
