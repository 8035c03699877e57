// cpp/farm: the split into shares, the farm record, and the status read from a capture folder
// without a scheduler (the real Slurm runs in tests/python/test_farm_slurm.py).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "capture/manifest.h"
#include "farm/farm_job.h"
#include "farm/farm_status.h"
#include "farm/farm_submit.h"
#include "image/image_io.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

TEST(Farm, SharesTileTheGridWithSizesWithinOne) {
  for (int frames : {1, 7, 32, 200, 801}) {
    for (int count : {1, 3, 7}) {
      if (count > frames) continue;
      std::vector<FrameShare> s = split_into_shares(frames, count);
      ASSERT_EQ(int(s.size()), count);
      int next = 0, small = frames, large = 0;
      for (const FrameShare& x : s) {
        EXPECT_EQ(x.first, next);
        small = std::min(small, x.last - x.first + 1);
        large = std::max(large, x.last - x.first + 1);
        next = x.last + 1;
      }
      EXPECT_EQ(next, frames);
      EXPECT_LE(large - small, 1);
    }
  }
  EXPECT_THROW(split_into_shares(32, 0), Error);
  EXPECT_THROW(split_into_shares(32, 33), Error);
}

FarmJob small_job() {
  FarmJob job;
  job.renderer = "povray";
  job.grid = {2, 4, GridLayout::gauss_legendre};
  job.width = 8;
  job.height = 4;
  job.shares = split_into_shares(8, 3);
  job.share_command = {"/bin/plenillum", "capture", "povray", "it's.pov"};
  job.finish_commands = {{"/bin/plenillum", "encode", "c", "-o", "c.pif"}};
  job.encode_output = "c.pif";
  job.workdir = "/tmp";
  job.cpus_per_share = 2;
  job.sbatch_args = {"--partition=render"};
  job.submissions = {{1.5, "12", {0, 2}, "13"}};
  return job;
}

TEST(Farm, RecordRoundTripsAndRejectsAGap) {
  FarmJob job = small_job();
  FarmJob back = farm_job_from_json(farm_job_to_json(job), "farm.json");
  EXPECT_EQ(farm_job_to_json(back), farm_job_to_json(job));
  nlohmann::json j = farm_job_to_json(job);
  j["shares"][1][0] = 4;  // frame 3 belongs to no share
  try {
    farm_job_from_json(j, "farm.json");
    FAIL() << "a gap between shares was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"shares\"[1]"), std::string::npos) << e.what();
  }
}

TEST(Farm, ShellQuoteSurvivesQuotes) {
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
}

// Frames on disk decide: a frame of the capture's size or a probe's skip marker is done, a
// frame of another size is not. Without Slurm on PATH the queue is unknown, and a share whose
// log exists without its frames is reported failed, naming the log.
TEST(Farm, StatusComesFromTheFramesAndTheLogs) {
  TempFolder dir("farm-status");
  FarmJob job = small_job();
  write_farm_job(job, dir.path);
  Image good(8, 4, 3), wrong(4, 4, 3);
  write_image(dir.path / "frame_0000.exr", good);
  write_image(dir.path / "frame_0001.exr", good);
  write_image(dir.path / "frame_0002.exr", good);
  write_image(dir.path / "frame_0003.exr", wrong);
  std::ofstream(dir.path / "frame_0004.exr.skipped") << "probe: black\n";
  fs::create_directories(dir.path / "farm" / "logs");
  std::ofstream(share_log_path(dir.path, 2, "12"))
      << "plenillum-farm: share 2 frames 6-7 start 4.0 host h\nboom\n";

  const char* path = std::getenv("PATH");
  std::string saved = path ? path : "";
  setenv("PATH", "/nonexistent", 1);
  FarmStatus st = farm_status(dir.path);
  setenv("PATH", saved.c_str(), 1);

  EXPECT_NE(st.queue_error.find("squeue"), std::string::npos) << st.queue_error;
  ASSERT_EQ(st.shares.size(), 3u);
  EXPECT_EQ(st.shares[0].state, ShareState::done);  // frames 0-2
  EXPECT_EQ(st.shares[1].done_frames, 1);           // frame 4 skipped; 3 wrong size, 5 absent
  EXPECT_EQ(st.shares[1].missing_frames, (std::vector<int>{3, 5}));
  EXPECT_EQ(st.shares[1].state, ShareState::missing);  // never submitted
  EXPECT_EQ(st.shares[2].state, ShareState::failed);
  EXPECT_EQ(st.shares[2].log, share_log_path(dir.path, 2, "12"));
  EXPECT_NE(st.shares[2].log_tail.find("boom"), std::string::npos);
  EXPECT_DOUBLE_EQ(st.shares[2].queued_seconds, 2.5);
  EXPECT_EQ(st.done_frames, 4);
  EXPECT_EQ(st.failed_frames, 2);
  EXPECT_EQ(st.missing_frames, 2);
}

}  // namespace
}  // namespace plenillum
