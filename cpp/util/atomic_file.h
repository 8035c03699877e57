// Atomic output: write to a temporary file beside the target, then rename into place, so a
// crash, a full disk or a cancel never leaves a half-written output where the user expects one.
// A process killed outright (SIGKILL, power cut) cannot remove its temporary; temporaries are
// therefore hidden and named after their target, host and process,
//   .<target file name>.plenillum-tmp-<host>-<pid><target extension>
// and the next write of the same target removes those whose process no longer exists.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace plenillum {

// Calls write(tmp_path), flushes tmp_path to disk and renames it to `target` only if write
// returns normally. The temporary keeps the target's extension so format-sniffing writers
// (OpenImageIO) work. Stale temporaries of `target` from dead processes are removed first.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// write_atomically for a text file: `text` as it is.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

// The temporary this process writes `target` through.
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

// Removes the temporaries of `target` left by dead processes on this host; returns how many.
int remove_stale_temporaries_of(const std::filesystem::path& target);

}  // namespace plenillum
