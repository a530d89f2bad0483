// Checkpoint and resume end to end (issue 6, "Done when"): a small wet drum (600 particles,
// rotating from t = 0.01 s, bridges forming) run in pieces — stopped half-way by its end time, by
// SIGTERM at an arbitrary step, or resumed from an older checkpoint because the newest is
// corrupt — writes bitwise the same timeseries.csv, frames.bin, .pvd series, VTU snapshots and
// final checkpoint as the same run done in one go.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "regression/run_helpers.hpp"

using namespace wetdem::test;

namespace {

constexpr double T = 0.04;  // end time of the reference runs [s] (16000 steps)

std::vector<std::string> drum_args(const fs::path& out, double end_time,
                                   const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {"run",
                                "--out",
                                out.string(),
                                "--no-progress",
                                "--no-analyze",
                                "--threads",
                                "1",
                                "--set",
                                "particles.count=600",
                                "--set",
                                "drum.rotation_start=0.01",
                                "--set",
                                "output.vtu_interval=0.005",
                                "--set",
                                "output.interval=0.0025",
                                "--set",
                                "simulation.end_time=" + std::to_string(end_time)};
  for (const auto& e : extra) {
    a.push_back("--set");
    a.push_back(e);
  }
  return a;
}

std::vector<std::string> resume_args(const fs::path& out, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {"run",          "--resume",  out.string(), "--no-progress",
                                "--no-analyze", "--threads", "1"};
  for (const auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

std::vector<std::string> last_row(const fs::path& csv) {
  std::istringstream in(read_bytes(csv));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::vector<std::string> cells;
  std::istringstream row(last);
  std::string c;
  while (std::getline(row, c, ',')) cells.push_back(c);
  return cells;
}

// The uninterrupted run; checks it is a wet, turning drum with bridges at its end.
fs::path reference(const std::string& name, double end_time,
                   const std::vector<std::string>& extra = {}) {
  const fs::path dir = fresh_dir(name + "_full") / "run";
  const RunResult r = run_wetdem(drum_args(dir, end_time, extra));
  EXPECT_EQ(r.status, 0) << r.output;
  const auto row = last_row(dir / "timeseries.csv");
  EXPECT_EQ(row.size(), 15u);
  if (row.size() == 15u) {
    EXPECT_NEAR(std::stod(row[0]), end_time, 1e-9);
    EXPECT_GT(std::stod(row[7]), 0.0) << "the drum did not turn";
    EXPECT_GT(std::stoi(row[12]), 0) << "no capillary bridges";
  }
  return dir;
}

void corrupt_newest_and_resume(const std::string& name,
                               const std::function<void(std::string&)>& damage,
                               const std::string& reason) {
  const std::vector<std::string> every = {"checkpoint.every=0.01"};
  const fs::path full = reference(name, T, every);
  const fs::path dir = fresh_dir(name) / "pieces";
  ASSERT_EQ(run_wetdem(drum_args(dir, T / 2, every)).status, 0);
  const fs::path older = dir / "checkpoints" / "checkpoint_000000004000.bin";
  const fs::path newest = dir / "checkpoints" / "checkpoint_000000008000.bin";
  ASSERT_TRUE(fs::exists(older));
  ASSERT_TRUE(fs::exists(newest));
  std::string bytes = read_bytes(newest);
  damage(bytes);
  write_bytes(newest, bytes);

  const RunResult r = run_wetdem(resume_args(dir, {"simulation.end_time=" + std::to_string(T)}));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_has(r.output, {"skipping checkpoint '" + newest.string() + "' is unusable", reason,
                        "resumed from " + older.string() + " at t = 0.01 s (step 4000)"});
  expect_same_run(full, dir);
}

}  // namespace

TEST(Resume, HalfwayStopAndResumeIsBitwiseTheUninterruptedRun) {
  const fs::path full = reference("halfway", T);
  const fs::path dir = fresh_dir("halfway") / "pieces";
  RunResult r = run_wetdem(drum_args(dir, T / 2));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NEAR(std::stod(last_row(dir / "timeseries.csv")[0]), T / 2, 1e-9);
  EXPECT_TRUE(fs::exists(dir / "checkpoints" / "checkpoint_000000008000.bin"));
  r = run_wetdem(resume_args(dir, {"simulation.end_time=" + std::to_string(T)}));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_has(r.output, {"resumed from", "step 8000"});
  expect_same_run(full, dir);
  // resumed again at its end: nothing runs, and its files stay as they are
  const std::string run_json = read_bytes(dir / "run.json");
  const std::string series = read_bytes(dir / "timeseries.csv");
  r = run_wetdem(resume_args(dir, {}));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_has(r.output, {"is at its end time already", "nothing to run, no file changed",
                        "--set simulation.end_time="});
  EXPECT_EQ(read_bytes(dir / "run.json"), run_json);
  EXPECT_EQ(read_bytes(dir / "timeseries.csv"), series);
  expect_same_run(full, dir);
}

TEST(Resume, SigtermLeavesACheckpointAndTheResumedRunMatches) {
  constexpr double end = 0.1;  // long enough to be stopped early (40000 steps)
  const fs::path full = reference("sigterm", end);
  const fs::path dir = fresh_dir("sigterm") / "pieces";
  const fs::path log = dir.parent_path() / "stopped.log";
  const pid_t pid = spawn(drum_args(dir, end), log);
  // wait until the time loop writes rows (the handler is installed before the first step)
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (count_lines(dir / "timeseries.csv") < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const int status = wait_for(pid);
  const std::string out = read_bytes(log);
  ASSERT_EQ(status, 143) << out;
  expect_has(out, {"stopped by SIGTERM", "checkpoint written",
                   "Resume with: wetdem run --resume " + dir.string()});
  const fs::path ck = newest_checkpoint(dir);
  ASSERT_FALSE(ck.empty()) << "no checkpoint after SIGTERM";
  const std::size_t rows = count_lines(dir / "timeseries.csv");
  EXPECT_LT(rows, count_lines(full / "timeseries.csv")) << "the run was not stopped early";
  EXPECT_NE(read_bytes(dir / "run.json").find("\"finished\": false"), std::string::npos);

  const RunResult r = run_wetdem(resume_args(dir, {}));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_has(r.output, {"resumed from " + ck.string()});
  expect_same_run(full, dir);
}

TEST(Resume, SigintStopsWithExitCode130AndACheckpoint) {
  const fs::path dir = fresh_dir("sigint") / "run";
  const fs::path log = dir.parent_path() / "stopped.log";
  const pid_t pid = spawn(drum_args(dir, 0.1), log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (count_lines(dir / "timeseries.csv") < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int status = wait_for(pid);
  const std::string out = read_bytes(log);
  EXPECT_EQ(status, 130) << out;
  expect_has(out, {"stopped by SIGINT", "Resume with: wetdem run --resume " + dir.string()});
  EXPECT_FALSE(newest_checkpoint(dir).empty());
}

TEST(Resume, FlippedByteInTheNewestCheckpointFallsBackToTheOlderOne) {
  corrupt_newest_and_resume(
      "flipped",
      [](std::string& b) { b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x10); },
      "the checksum does not match");
}

TEST(Resume, NewestCheckpointTruncatedAtHalfFallsBackToTheOlderOne) {
  corrupt_newest_and_resume(
      "truncated", [](std::string& b) { b.resize(b.size() / 2); }, "(truncated or padded)");
}

TEST(Resume, NoValidCheckpointIsRefusedNamingEachFile) {
  const fs::path dir = fresh_dir("none_valid") / "run";
  ASSERT_EQ(run_wetdem(drum_args(dir, 0.01, {"checkpoint.every=0.005"})).status, 0);
  const auto files = files_under(dir / "checkpoints");
  ASSERT_EQ(files.size(), 2u);
  for (const auto& f : files) {
    std::string b = read_bytes(dir / "checkpoints" / f);
    b[0] = 'X';
    write_bytes(dir / "checkpoints" / f, b);
  }
  const std::string before = read_bytes(dir / "timeseries.csv");
  const RunResult r = run_wetdem(resume_args(dir, {"simulation.end_time=0.02"}));
  EXPECT_EQ(r.status, 3) << r.output;
  expect_has(r.output, {"no valid checkpoint", "not a wetdem checkpoint"});
  for (const auto& f : files) expect_has(r.output, {f});
  EXPECT_EQ(read_bytes(dir / "timeseries.csv"), before) << "a refused resume changed the output";
}

TEST(Resume, DirectoryWithoutCheckpointsIsRefused) {
  const fs::path dir = fresh_dir("no_checkpoints");
  const RunResult r = run_wetdem(resume_args(dir, {}));
  EXPECT_EQ(r.status, 2) << r.output;
  expect_has(r.output, {"cannot resume", dir.string(), "has no checkpoints"});
}

TEST(Resume, SetThatWouldChangeTheRunIsRefused) {
  const fs::path dir = fresh_dir("resume_set") / "run";
  ASSERT_EQ(run_wetdem(drum_args(dir, 0.005)).status, 0);
  const RunResult r = run_wetdem(resume_args(dir, {"simulation.end_time=0.01", "drum.rpm=45"}));
  EXPECT_EQ(r.status, 2) << r.output;
  expect_has(r.output, {"--set drum.rpm cannot be used with --resume", "simulation.end_time"});
  EXPECT_NEAR(std::stod(last_row(dir / "timeseries.csv")[0]), 0.005, 1e-9);
}

TEST(Resume, OutputChangedAfterTheStopIsRefused) {
  const fs::path dir = fresh_dir("resume_changed") / "run";
  ASSERT_EQ(run_wetdem(drum_args(dir, 0.005)).status, 0);
  const std::string ts = read_bytes(dir / "timeseries.csv");
  write_bytes(dir / "timeseries.csv", ts.substr(0, ts.size() - 10));
  const RunResult r = run_wetdem(resume_args(dir, {"simulation.end_time=0.01"}));
  EXPECT_EQ(r.status, 3) << r.output;
  expect_has(r.output, {"timeseries.csv", "shorter than at the checkpoint", "changed after"});
}

// run.json's state digest (io/state_digest.hpp): the same state on 1 and 2 threads and after a
// stop and resume, at the end and at every checkpoint (the resumed run keeps the earlier
// sessions' digests); another state (a run 0.0025 s shorter) another digest.
TEST(Resume, StateDigestIsTheSameOnAnyThreadCountAndAfterAResume) {
  auto run_json = [](const fs::path& dir) {
    return nlohmann::json::parse(read_bytes(dir / "run.json"));
  };
  const std::vector<std::string> every = {"checkpoint.every=0.01"};
  const fs::path one = fresh_dir("digest_one") / "run";
  ASSERT_EQ(run_wetdem(drum_args(one, T, every)).status, 0);
  std::vector<std::string> two_threads = drum_args(fresh_dir("digest_two") / "run", T, every);
  const fs::path two = two_threads[2];
  for (std::size_t k = 0; k + 1 < two_threads.size(); ++k)
    if (two_threads[k] == "--threads") two_threads[k + 1] = "2";
  ASSERT_EQ(run_wetdem(two_threads).status, 0);
  const fs::path pieces = fresh_dir("digest_pieces") / "run";
  ASSERT_EQ(run_wetdem(drum_args(pieces, T / 2, every)).status, 0);
  ASSERT_EQ(run_wetdem(resume_args(pieces, {"simulation.end_time=" + std::to_string(T)})).status,
            0);
  const fs::path shorter = fresh_dir("digest_shorter") / "run";
  ASSERT_EQ(run_wetdem(drum_args(shorter, T - 0.0025, every)).status, 0);
  const auto a = run_json(one), b = run_json(two), c = run_json(pieces), d = run_json(shorter);
  ASSERT_TRUE(a.contains("state_digest"));
  EXPECT_EQ(a["state_digest"].get<std::string>().size(), 16u);
  EXPECT_EQ(a["state_digest"], b["state_digest"]);
  EXPECT_EQ(a["state_digest"], c["state_digest"]);
  EXPECT_NE(a["state_digest"], d["state_digest"]);
  // checkpoints at 0.01, 0.02, 0.03 and the end: the same digests, step by step
  ASSERT_EQ(a["checkpoint_digests"].size(), 4u);
  EXPECT_EQ(a["checkpoint_digests"], b["checkpoint_digests"]);
  EXPECT_EQ(a["checkpoint_digests"], c["checkpoint_digests"]);
  EXPECT_EQ(a["checkpoint_digests"].back()["state_digest"], a["state_digest"]);
}

// --from: a new run from the state of another run's checkpoint. With the same case it ends in
// the state the resumed run ends in (the same state digest); with another time step it goes on
// from the checkpoint's time (its time series starts there) and the case's dt. The directory it
// starts from is refused as its own output.
TEST(Resume, FromACheckpointTheSameCaseEndsInTheResumedRunsState) {
  auto digest = [](const fs::path& dir) {
    return nlohmann::json::parse(read_bytes(dir / "run.json"))["state_digest"];
  };
  const fs::path first = fresh_dir("from_first") / "run";
  ASSERT_EQ(run_wetdem(drum_args(first, T / 2)).status, 0);
  const fs::path branch = fresh_dir("from_branch") / "run";
  std::vector<std::string> a = drum_args(branch, T);
  a.push_back("--from");
  a.push_back(first.string());
  const RunResult r = run_wetdem(a);
  ASSERT_EQ(r.status, 0) << r.output;
  expect_has(r.output, {"started from the state of " + first.string(), "at t = 0.02 s"});
  ASSERT_EQ(run_wetdem(resume_args(first, {"simulation.end_time=" + std::to_string(T)})).status, 0);
  EXPECT_EQ(digest(branch), digest(first));
  // another time step: from t = 0.02 s on, at dt = 2 us
  const fs::path finer = fresh_dir("from_finer") / "run";
  std::vector<std::string> b = drum_args(finer, T / 2 + 0.005, {"simulation.time_step=2e-6"});
  b.push_back("--from");
  b.push_back((first / "checkpoints" / "checkpoint_000000008000.bin").string());
  ASSERT_EQ(run_wetdem(b).status, 0);
  std::istringstream ts(read_bytes(finer / "timeseries.csv"));
  std::string header, row;
  std::getline(ts, header);
  std::getline(ts, row);
  EXPECT_EQ(std::stod(row.substr(0, row.find(','))), 0.02);
  EXPECT_NEAR(std::stod(last_row(finer / "timeseries.csv")[0]), 0.025, 1e-12);
  std::vector<std::string> same = drum_args(first, T);
  same.push_back("--from");
  same.push_back(first.string());
  const RunResult refused = run_wetdem(same);
  EXPECT_EQ(refused.status, 2) << refused.output;
  expect_has(refused.output, {"would start in the directory it starts from"});
}
