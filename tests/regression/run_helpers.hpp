// Helpers of the end-to-end robustness tests: run the `wetdem` binary as a child process
// (fork/exec, so a test can signal it or limit the size of the files it writes), read and compare
// output directories byte for byte.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "support/messages.hpp"

namespace wetdem::test {

namespace fs = std::filesystem;

// A fresh, empty directory under the temp directory, unique to this test process.
inline fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("wetdem_robust_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

struct ChildOptions {
  long file_size_limit = -1;  // RLIMIT_FSIZE in bytes for the child (-1: none); SIGXFSZ ignored
};

// Starts `wetdem ARGS...` with stdout and stderr into the file descriptor `out`.
inline pid_t spawn_fd(const std::vector<std::string>& args, int out, const ChildOptions& o) {
  std::vector<std::string> argv_s = {WETDEM_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::dup2(out, 1) < 0 || ::dup2(out, 2) < 0) ::_exit(126);
    if (o.file_size_limit >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit lim{static_cast<rlim_t>(o.file_size_limit),
                       static_cast<rlim_t>(o.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Starts `wetdem ARGS...` with stdout and stderr into the file `log`.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
                   const ChildOptions& o = {}) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const pid_t pid = spawn_fd(args, fd, o);
  ::close(fd);
  return pid;
}

// The exit code of the child, or 128 + signal when a signal ended it.
inline int wait_for(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

struct RunResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Runs `wetdem ARGS...` to its end; the output comes through a pipe (no file-size limit on it).
inline RunResult run_wetdem(const std::vector<std::string>& args, const ChildOptions& o = {}) {
  int p[2];
  RunResult r;
  if (::pipe(p) != 0) return r;
  const pid_t pid = spawn_fd(args, p[1], o);
  ::close(p[1]);
  char buf[4096];
  for (;;) {
    const ssize_t k = ::read(p[0], buf, sizeof buf);
    if (k > 0) {
      r.output.append(buf, static_cast<std::size_t>(k));
    } else if (k == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(p[0]);
  r.status = wait_for(pid);
  return r;
}

inline std::size_t count_lines(const fs::path& p) {
  const std::string s = read_bytes(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// Every regular file under `dir`, relative to it.
inline std::set<std::string> files_under(const fs::path& dir) {
  std::set<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

// The newest checkpoint of a run directory ("" if none).
inline fs::path newest_checkpoint(const fs::path& dir) {
  fs::path best;
  for (const auto& f : files_under(dir / "checkpoints"))
    if (f.rfind("checkpoint_", 0) == 0 && fs::path(f).extension() == ".bin" &&
        (best.empty() || fs::path(f) > best.filename()))
      best = dir / "checkpoints" / f;
  return best;
}

// The run in `b` must have written exactly the files of the run in `a`, byte for byte: the
// resolved case, timeseries.csv, frames.bin, both .pvd series, every VTU snapshot and the final
// checkpoint. Only the log, run.json (wall time) and older checkpoints may differ.
inline void expect_same_run(const fs::path& a, const fs::path& b) {
  auto keep = [](const std::set<std::string>& all) {
    std::set<std::string> out;
    for (const auto& f : all)
      if (f != "wetdem.log" && f != "run.json" && f.rfind("checkpoints/", 0) != 0) out.insert(f);
    return out;
  };
  const auto fa = keep(files_under(a)), fb = keep(files_under(b));
  EXPECT_EQ(fa, fb) << "the two runs wrote different files";
  for (const char* must : {"timeseries.csv", "particles.pvd", "contacts.pvd", "case.toml"})
    EXPECT_TRUE(fa.count(must)) << must << " missing in " << a;
  std::size_t vtu = 0;
  for (const auto& f : fa) {
    if (!fb.count(f)) continue;
    vtu += fs::path(f).extension() == ".vtu";
    EXPECT_TRUE(read_bytes(a / f) == read_bytes(b / f))
        << f << " differs between " << a << " and " << b;
  }
  EXPECT_GE(vtu, 4u) << "too few VTU snapshots to compare";
  const fs::path ca = newest_checkpoint(a), cb = newest_checkpoint(b);
  ASSERT_FALSE(ca.empty());
  ASSERT_FALSE(cb.empty());
  EXPECT_EQ(ca.filename(), cb.filename());
  EXPECT_TRUE(read_bytes(ca) == read_bytes(cb)) << "final checkpoints differ: " << ca << " " << cb;
}

}  // namespace wetdem::test
