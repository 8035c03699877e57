// write_atomically: a failed write leaves neither output nor temporary; temporaries of dead
// processes (a SIGKILLed encode) are removed by the next write of the same target, while those
// of live processes and every other file are left alone.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("plenillum_atomic_" + std::to_string(::getpid()) +
                                             "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A pid that belonged to a process which has exited and been reaped.
pid_t dead_pid() {
  pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

// The temporary name `pid` would use for `target` (this process's name with its pid swapped).
fs::path temporary_of(const fs::path& target, pid_t pid) {
  std::string mine = temporary_path_for(target).filename().string();
  std::string own = std::to_string(::getpid()) + target.extension().string();
  EXPECT_EQ(mine.substr(mine.size() - own.size()), own);
  return target.parent_path() /
         (mine.substr(0, mine.size() - own.size()) + std::to_string(pid) +
          target.extension().string());
}

TEST(AtomicFile, TemporaryIsHiddenAndNamesItsTarget) {
  fs::path tmp = temporary_path_for("/some/dir/scene.pif");
  EXPECT_EQ(tmp.parent_path(), "/some/dir");
  EXPECT_EQ(tmp.filename().string().rfind(".scene.pif.plenillum-tmp-", 0), 0u) << tmp;
  EXPECT_EQ(tmp.extension(), ".pif");
}

TEST(AtomicFile, FailedWriteLeavesTheOldFileAndNoTemporary) {
  fs::path dir = fresh_dir("fail");
  write_text(dir / "out.txt", "old");
  EXPECT_THROW(write_atomically(dir / "out.txt",
                                [](const fs::path& tmp) {
                                  write_text(tmp, "half");
                                  throw Error("disk full");
                                }),
               Error);
  EXPECT_EQ(read_text(dir / "out.txt"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemovedOthersKept) {
  fs::path dir = fresh_dir("stale");
  fs::path target = dir / "scene.pif";
  write_text(target, "previous");
  fs::path stale = temporary_of(target, dead_pid());
  fs::path live = temporary_of(target, ::getppid());  // the test runner's parent is alive
  fs::path other = temporary_of(dir / "other.pif", dead_pid());  // another target's: not ours
  for (const fs::path& p : {stale, live, other}) write_text(p, "partial");
  write_text(dir / "notes.pif", "a user's file");

  write_atomically(target, [](const fs::path& tmp) { write_text(tmp, "new"); });
  EXPECT_EQ(read_text(target), "new");
  EXPECT_FALSE(fs::exists(stale)) << stale;
  EXPECT_TRUE(fs::exists(live)) << live;
  EXPECT_TRUE(fs::exists(other)) << other;
  EXPECT_TRUE(fs::exists(dir / "notes.pif"));
  EXPECT_FALSE(fs::exists(temporary_path_for(target)));
  fs::remove_all(dir);
}

// A text smaller than the stream's buffer reaches the disk only when the stream is closed: a
// file-size limit (standing in for a full disk) must make that flush an error, leaving the old
// file. Run in a child process, whose limit cannot affect the other tests.
TEST(AtomicFile, WriteTextChecksTheFlushAtClose) {
  fs::path dir = fresh_dir("flush");
  write_text(dir / "index.json", "old");
  pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // then an oversized write fails with EFBIG instead
    rlimit limit{100, 100};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    int status = 3;
    try {
      write_text_atomically(dir / "index.json", std::string(1000, 'x'));
    } catch (const Error& e) {
      status = std::string(e.what()).find("index.json: cannot write") != std::string::npos ? 0 : 4;
    }
    ::_exit(status);
  }
  int status = -1;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: no error; 4: an error not naming the file";
  EXPECT_EQ(read_text(dir / "index.json"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  write_text_atomically(dir / "index.json", "new\n");
  EXPECT_EQ(read_text(dir / "index.json"), "new\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace plenillum
