// Faults (issue 6): an output directory that cannot be created or written, or has too little room,
// stops the run before its first step with a message naming the directory; a write that fails
// mid-run stops it naming the file and the last checkpoint, which resumes to the same result; a
// numeric blow-up names the particle, the time and the step, and keeps the files written so far.
// Tests run as root, for whom permission bits do not stop a write: the unwritable directories are
// made with a path through a regular file and with a file-size limit (RLIMIT_FSIZE) instead.
#include <gtest/gtest.h>

#include "regression/run_helpers.hpp"

using namespace wetdem::test;

namespace {

std::vector<std::string> small_drum(const fs::path& out, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {
      "run",       "--out", out.string(), "--no-progress",      "--no-analyze",
      "--threads", "1",     "--set",      "particles.count=600"};
  for (const auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

// The text between `from` and the next `to` after it ("" if absent).
std::string after(const std::string& text, const std::string& from, const std::string& to) {
  const auto b = text.find(from);
  if (b == std::string::npos) return "";
  const auto e = text.find(to, b + from.size());
  return e == std::string::npos ? "" : text.substr(b + from.size(), e - b - from.size());
}

}  // namespace

TEST(Faults, OutputDirectoryThatCannotBeCreatedFailsBeforeAnyStep) {
  const fs::path base = fresh_dir("uncreatable");
  write_bytes(base / "file.txt", "a regular file, not a directory\n");
  const fs::path out = base / "file.txt" / "out";
  const RunResult r = run_wetdem(small_drum(out, {"simulation.end_time=0.01"}));
  EXPECT_EQ(r.status, 2) << r.output;
  expect_has(r.output, {"the output directory '" + out.string() + "' cannot be created"});
  EXPECT_EQ(r.output.find("wetdem 0.1.0 |"), std::string::npos) << "the run started";
  EXPECT_EQ(files_under(base), std::set<std::string>{"file.txt"});
}

TEST(Faults, OutputDirectoryWhereWritesFailIsRefusedBeforeAnyStep) {
  // the directory exists, but no file in it can grow (as full as a full disk, for root too)
  const fs::path out = fresh_dir("unwritable") / "out";
  const RunResult r =
      run_wetdem(small_drum(out, {"simulation.end_time=0.01"}), {.file_size_limit = 0});
  EXPECT_EQ(r.status, 2) << r.output;
  expect_has(r.output, {"the output directory '" + out.string() + "' is not writable"});
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(out / "wetdem.log"));
  EXPECT_TRUE(files_under(out / "checkpoints").empty());
}

TEST(Faults, RunThatCannotFitOnTheDiskIsRefusedBeforeAnyStep) {
  const fs::path out = fresh_dir("no_room") / "out";
  // a year of VTU snapshots every 10 microseconds: far more than any disk holds
  const RunResult r =
      run_wetdem(small_drum(out, {"simulation.end_time=3e7", "output.vtu_interval=1e-5"}));
  // simulation.end_time is limited to 1e7 s: the range error comes first
  EXPECT_EQ(r.status, 2) << r.output;
  expect_has(r.output, {"simulation.end_time", "(0, 10000000] s"});
  const RunResult big =
      run_wetdem(small_drum(out, {"simulation.end_time=1e6", "output.vtu_interval=1e-5"}));
  EXPECT_EQ(big.status, 2) << big.output;
  expect_has(big.output,
             {"the output directory '" + out.string() + "' has", "MB free", "writes about"});
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
}

TEST(Faults, WriteFailureMidRunStopsNamingTheFileAndTheLastCheckpoint) {
  // uncompressed frames, so that frames.bin's growth per row is known
  const std::vector<std::string> sets = {"output.vtu_interval=0", "output.interval=0.0005",
                                         "checkpoint.every=0.004", "simulation.end_time=0.03",
                                         "analysis.frame_compression=\"none\""};
  const fs::path base = fresh_dir("write_failure");
  const fs::path full = base / "full", out = base / "out";
  ASSERT_EQ(run_wetdem(small_drum(full, sets)).status, 0);
  // frames.bin grows ~28 kB per row; 400 kB holds the checkpoints (~290 kB) but not the frames
  const RunResult r = run_wetdem(small_drum(out, sets), {.file_size_limit = 400 * 1024});
  ASSERT_EQ(r.status, 3) << r.output;
  expect_has(r.output, {"writing '" + (out / "frames.bin").string() + "' failed",
                        "Files written so far are kept", "the last checkpoint is",
                        "resume with: wetdem run --resume " + out.string()});
  const std::string last = after(r.output, "the last checkpoint is ", " (t = ");
  ASSERT_TRUE(fs::exists(last)) << r.output;
  EXPECT_EQ(fs::path(last), newest_checkpoint(out));
  // with room again, the run resumes from that checkpoint and ends as if nothing had happened
  const RunResult resumed = run_wetdem(
      {"run", "--resume", out.string(), "--no-progress", "--no-analyze", "--threads", "1"});
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  for (const char* f : {"timeseries.csv", "frames.bin", "case.toml"})
    EXPECT_TRUE(read_bytes(full / f) == read_bytes(out / f)) << f;
  EXPECT_TRUE(read_bytes(newest_checkpoint(full)) == read_bytes(newest_checkpoint(out)));
}

TEST(Faults, BlowUpNamesParticleTimeAndStepAndKeepsTheFiles) {
  const fs::path out = fresh_dir("blow_up") / "out";
  // the bed falls from rest: g t passes 0.05 m/s after about 5.1 ms (step ~2040)
  const RunResult r =
      run_wetdem(small_drum(out, {"simulation.max_speed=0.05", "checkpoint.every=0.004",
                                  "output.interval=0.001", "simulation.end_time=0.1"}));
  ASSERT_EQ(r.status, 3) << r.output;
  expect_has(r.output,
             {"numeric blow-up: particle ", " m/s above simulation.max_speed = 0.05 m/s"});
  const std::string id = after(r.output, "numeric blow-up: particle ", " has ");
  EXPECT_FALSE(id.empty());
  EXPECT_EQ(id.find_first_not_of("0123456789"), std::string::npos) << id;
  const double speed = std::stod(after(r.output, " has speed ", " m/s"));
  const double t = std::stod(after(r.output, " at t = ", " s (step "));
  const long step = std::stol(after(r.output, " s (step ", ")"));
  EXPECT_GT(speed, 0.05);
  EXPECT_NEAR(t, static_cast<double>(step) * 2.5e-6, 1e-12);
  EXPECT_GT(t, 0.004);
  EXPECT_LT(t, 0.007);
  expect_has(r.output, {"Files written so far are kept",
                        "the last checkpoint is " +
                            (out / "checkpoints" / "checkpoint_000000001600.bin").string()});
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "checkpoint_000000001600.bin"));
  EXPECT_TRUE(fs::exists(out / "case.toml"));
  EXPECT_GE(count_lines(out / "timeseries.csv"), 6u) << "rows written before the blow-up lost";
  expect_has(read_bytes(out / "wetdem.log"), {"error: numeric blow-up"});
}
