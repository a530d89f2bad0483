#include "wetdem/study/scheduler.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fnmatch.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "wetdem/core/duration.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/run/run.hpp"
#include "wetdem_study_figures_script.hpp"

namespace fs = std::filesystem;

namespace wetdem {

namespace {

volatile std::sig_atomic_t g_study_signal = 0;
extern "C" void on_study_signal(int sig) {
  g_study_signal = sig;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The simulated time a run directory has reached: the first column of timeseries.csv's last row.
double time_reached(const fs::path& dir) {
  std::ifstream in(dir / "timeseries.csv", std::ios::binary | std::ios::ate);
  if (!in) return 0.0;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const auto nl = tail.rfind('\n');
  const std::string last = nl == std::string::npos ? tail : tail.substr(nl + 1);
  char* end = nullptr;
  const double t = std::strtod(last.c_str(), &end);
  return end != last.c_str() && std::isfinite(t) ? t : 0.0;
}

bool has_checkpoint(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "checkpoints", ec)) return false;
  for (const auto& e : fs::directory_iterator(dir / "checkpoints", ec))
    if (e.path().extension() == ".bin") return true;
  return false;
}

// A resolved case text without the keys that choose only what a run writes and how it reports
// (snapshots, their compression, the frames' compression, progress lines, checkpoints): a point
// run with other values of them computed the same results, so a study keeps it. (The default
// output.vtu_interval went from 0.1 to 0.5 s with studies half run.) output.interval and the
// frames' precision change the analysis, and stay.
std::string without_output_only_keys(const std::string& text) {
  static const std::set<std::string> keys = {
      "output.vtu_interval",      "output.contacts",     "output.vtu_compression",
      "output.progress_interval", "analysis.vtu_fields", "analysis.frame_compression",
      "checkpoint.interval",      "checkpoint.every",    "checkpoint.keep"};
  std::istringstream in(text);
  std::string out, section, line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '[') {
      section = line.substr(1, line.find(']') - 1);
    } else if (const auto eq = line.find(" = "); eq != std::string::npos) {
      if (keys.count(section + "." + line.substr(0, eq))) continue;
    }
    out += line + "\n";
  }
  return out;
}

// The first line where two case texts differ, for the message when a point's directory holds
// another case.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(sa, la));
    const bool gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga) la = "(nothing)";
    if (!gb) lb = "(nothing)";
    if (la != lb) return fmt::format("'{}' there, '{}' in the study", la, lb);
  }
}

// For --points: each point's rank, the index of the first pattern its name matches (fnmatch), or
// no_rank; every point rank 0 without patterns. A pattern that matches no point is an error.
constexpr std::size_t no_rank = static_cast<std::size_t>(-1);
std::vector<std::size_t> point_ranks(const Study& st, const std::vector<std::string>& patterns) {
  std::vector<std::size_t> rank(st.points.size(), patterns.empty() ? 0 : no_rank);
  for (std::size_t r = 0; r < patterns.size(); ++r) {
    bool any = false;
    for (std::size_t i = 0; i < st.points.size(); ++i) {
      if (fnmatch(patterns[r].c_str(), st.points[i].name.c_str(), 0) != 0) continue;
      any = true;
      rank[i] = std::min(rank[i], r);
    }
    if (!any) {
      std::string names;
      for (std::size_t i = 0; i < st.points.size() && i < 8; ++i)
        names += (i > 0 ? ", " : "") + st.points[i].name;
      if (st.points.size() > 8) names += fmt::format(", ... ({} in all)", st.points.size());
      throw InputError(fmt::format(
          "--points: '{}' matches no point of the study '{}' (shell patterns: * ? [...]); its "
          "points: {}",
          patterns[r], st.name, names));
    }
  }
  return rank;
}

nlohmann::json study_json(const Study& st, const std::vector<double>& end_times) {
  nlohmann::ordered_json j;
  j["study"] = st.name;
  j["title"] = st.title;
  j["thesis"] = st.thesis;
  j["source"] = fs::absolute(st.path).string();
  j["axes"] = st.axes;
  if (st.replicates > 1) j["replicates"] = st.replicates;  // (absent: 1)
  j["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < st.points.size(); ++i) {
    const auto& p = st.points[i];
    nlohmann::ordered_json pj;
    pj["name"] = p.name;
    pj["case"] = p.case_file;
    pj["set"] = p.sets;
    nlohmann::ordered_json v = nlohmann::ordered_json::object();
    for (const auto& c : p.values) v[c.axis] = c.text;
    pj["values"] = v;
    pj["end_time"] = end_times[i];
    j["points"].push_back(pj);
  }
  j["figures"] = st.figures.value("figures", nlohmann::json::array());
  if (st.figures.contains("maps")) j["maps"] = st.figures["maps"];
  return j;
}

enum class Action { Skip, Fresh, Resume, Analyze };

struct Job {
  std::size_t point = 0;
  Action action = Action::Fresh;
  pid_t pid = -1;
  bool signalled = false;
  double start_time = 0.0;  // simulated time reached when this session started the point
};

// Starts a child; -1 when fork fails. SIGINT, SIGTERM and SIGHUP are blocked across the fork, so
// a signal in that window reaches the study (which passes it on), not a child still holding the
// study's handler.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  sigset_t block, previous;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  sigprocmask(SIG_BLOCK, &block, &previous);
  const pid_t study = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // its own process group: a Ctrl-C on the terminal reaches the study only, which passes it on
    // once (a second SIGINT would stop a run at once, without its checkpoint); a study that dies
    // (even by SIGKILL) stops its points with a checkpoint
    ::setpgid(0, 0);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != study) ::_exit(130);
    sigprocmask(SIG_SETMASK, &previous, nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0 || ::dup2(fd, 1) < 0 || ::dup2(fd, 2) < 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  sigprocmask(SIG_SETMASK, &previous, nullptr);
  return pid;
}

std::string last_line(const fs::path& p) {
  std::istringstream in(read_text(p));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("cannot find the wetdem executable (/proc/self/exe)");
  return p.string();
}

}  // namespace

Study load_study_directory(const std::string& dir) {
  const fs::path f = fs::path(dir) / "study.json";
  if (!fs::exists(f))
    throw InputError(
        fmt::format("'{}' is not a study directory (no study.json; run wetdem study "
                    "STUDY.toml --out {} first)",
                    dir, dir));
  const auto j = nlohmann::json::parse(read_text(f), nullptr, false);
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array() ||
      !j.value("axes", nlohmann::json::array()).is_array())
    throw InputError(fmt::format("'{}' cannot be read as a study's description", f.string()));
  try {
    Study st;
    st.path = j.value("source", std::string());
    st.name = j.value("study", std::string());
    st.title = j.value("title", st.name);
    st.thesis = j.value("thesis", std::string());
    for (const auto& a : j.value("axes", nlohmann::json::array()))
      st.axes.push_back(a.get<std::string>());
    st.replicates = j.value("replicates", 1);
    for (const auto& pj : j.at("points")) {
      StudyPoint p;
      p.name = pj.value("name", std::string());
      const auto values = pj.value("values", nlohmann::json::object());
      for (const auto& a : st.axes) p.values.push_back({a, values.value(a, std::string())});
      st.points.push_back(std::move(p));
    }
    st.figures = nlohmann::json::object();
    st.figures["figures"] = j.value("figures", nlohmann::json::array());
    if (j.contains("maps")) st.figures["maps"] = j.at("maps");
    return st;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("'{}' is damaged: {}", f.string(), e.what()));
  }
}

void write_study_results(const Study& study, const std::string& dir, const StudyOptions& o) {
  const fs::path d(dir);
  write_file_atomic((d / "study.csv").string(), study_table(study, dir));
  if (study.replicates > 1)
    write_file_atomic((d / "study_replicates.csv").string(), study_replicate_table(study, dir));
  if (!o.figures) return;
  std::error_code ec;
  fs::create_directories(d / "figures", ec);
  const fs::path script = d / "figures" / "study_figures.py";
  write_file_atomic(script.string(), wetdem_study_figures_script);
  if (!fs::exists(o.python)) {
    std::fprintf(stderr,
                 "wetdem study: figures not drawn: %s was not found (Debian: apt install "
                 "python3-matplotlib); draw them later with: python3 %s %s\n",
                 o.python.c_str(), script.c_str(), dir.c_str());
    return;
  }
  const std::string cmd = "'" + o.python + "' '" + script.string() + "' '" + dir + "' > '" +
                          (d / "figures" / "figures.log").string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "wetdem study: the figures script failed; see %s\n",
                 (d / "figures" / "figures.log").c_str());
}

int run_study(const Study& study, const StudyOptions& opt) {
  const std::string dir = opt.out_dir.empty() ? "studies/" + study.name : opt.out_dir;
  const fs::path d(dir);
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  if (opt.jobs < 1 || opt.jobs > 256)
    throw InputError(fmt::format("--jobs {}: allowed 1 to 256 points at once", opt.jobs));
  // --points: the rank of the first pattern a point's name matches (none: not run this time)
  const std::vector<std::size_t> rank = point_ranks(study, opt.points);
  int threads = opt.threads > 0 ? opt.threads : study.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1L, cores / opt.jobs));
  if (static_cast<long>(threads) * opt.jobs > cores)
    std::fprintf(stderr,
                 "wetdem study: warning: %d jobs x %d threads exceed the %ld cores; the points "
                 "will wait for each other (results are the same)\n",
                 opt.jobs, threads, cores);

  // --- the directory: this study's or new
  std::error_code ec;
  fs::create_directories(d / "points", ec);
  if (!ec) fs::create_directories(d / "logs", ec);
  if (ec)
    throw InputError(
        fmt::format("the study directory '{}' cannot be created: {}", dir, ec.message()));
  if (fs::exists(d / "study.json")) {
    const Study old = load_study_directory(dir);
    if (old.name != study.name)
      throw InputError(fmt::format("'{}' holds the study '{}', not '{}'; choose another --out", dir,
                                   old.name, study.name));
  }

  // --- what each point needs; a directory of another case stops the study before it starts
  std::vector<Action> actions(study.points.size(), Action::Fresh);
  std::vector<double> end_times, weights;
  for (std::size_t i = 0; i < study.points.size(); ++i) {
    const auto& p = study.points[i];
    const double end = p.config.get_float("simulation.end_time");
    end_times.push_back(end);
    weights.push_back(end / p.config.get_float("simulation.time_step"));
    const fs::path pd = d / "points" / p.name;
    if (!fs::exists(pd / "case.toml")) continue;
    const std::string want = without_output_only_keys(resolved_case_text(p.config));
    std::string have;
    try {
      have = without_output_only_keys(
          resolved_case_text(Config::from_file((pd / "case.toml").string())));
    } catch (const InputError& e) {
      throw InputError(
          fmt::format("point '{}': its directory {} holds a case.toml that cannot "
                      "be read ({}); move the directory away to run the point anew",
                      p.name, pd.string(), e.what()));
    }
    if (have != want)
      throw InputError(fmt::format(
          "point '{}': its directory {} holds a run of another case ({}); the study file "
          "changed? Move the directory away to run the point anew",
          p.name, pd.string(), first_difference(have, want)));
    if (point_finished(pd))
      actions[i] = Action::Skip;
    else if (run_finished(pd))
      actions[i] = Action::Analyze;
    else if (has_checkpoint(pd))
      actions[i] = Action::Resume;
  }
  write_file_atomic((d / "study.toml").string(), study.text);
  write_file_atomic((d / "study.json").string(), study_json(study, end_times).dump(2) + "\n");

  if (opt.table_only) {
    write_study_results(study, dir, opt);
    std::fprintf(stderr, "wetdem study %s: table %s written from the finished points\n",
                 study.name.c_str(), (d / "study.csv").c_str());
    return 0;
  }
  const std::string exe = opt.executable.empty() ? self_executable() : opt.executable;
  // --mpi R: the runs under mpirun (found in PATH before any point starts)
  std::vector<std::string> launcher;
  if (opt.mpi_ranks > 0) {
    std::string mpirun;
    const char* path = std::getenv("PATH");
    for (std::string rest = path != nullptr ? path : ""; mpirun.empty();) {
      const auto colon = rest.find(':');
      const fs::path candidate = fs::path(rest.substr(0, colon)) / "mpirun";
      if (!rest.empty() && ::access(candidate.c_str(), X_OK) == 0) mpirun = candidate.string();
      if (colon == std::string::npos) break;
      rest = rest.substr(colon + 1);
    }
    if (mpirun.empty())
      throw InputError(fmt::format(
          "--mpi {}: no mpirun in PATH (scripts/setup.sh installs OpenMPI's)", opt.mpi_ranks));
    launcher = {mpirun, "-np", std::to_string(opt.mpi_ranks), "--bind-to", "none"};
    if (::geteuid() == 0) launcher.push_back("--allow-run-as-root");
    if (static_cast<long>(opt.mpi_ranks) * threads * opt.jobs > cores)
      launcher.push_back("--oversubscribe");
  }
  std::vector<std::size_t> queue;
  double work_total = 0.0, work_done_before = 0.0;
  std::size_t finished = 0, left_out = 0;
  for (std::size_t i = 0; i < study.points.size(); ++i) {
    if (actions[i] == Action::Skip) {
      ++finished;
    } else if (rank[i] == no_rank) {
      ++left_out;
      continue;
    } else {
      queue.push_back(i);
    }
    work_total += weights[i];
    if (actions[i] == Action::Skip)
      work_done_before += weights[i];
    else if (actions[i] != Action::Fresh)
      work_done_before +=
          weights[i] * std::min(1.0, time_reached(d / "points" / study.points[i].name) /
                                         std::max(end_times[i], 1e-300));
  }
  std::stable_sort(queue.begin(), queue.end(),
                   [&](std::size_t a, std::size_t b) { return rank[a] < rank[b]; });
  std::fprintf(stderr,
               "wetdem study %s: %zu points (%zu finished, %zu to run%s), %d at a time x %d "
               "threads, in %s\n",
               study.name.c_str(), study.points.size(), finished, queue.size(),
               left_out > 0 ? fmt::format(", {} left out by --points", left_out).c_str() : "",
               opt.jobs, threads, dir.c_str());

  struct sigaction sa {
  }, old_int{}, old_term{}, old_hup{};
  g_study_signal = 0;
  sa.sa_handler = on_study_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  sigaction(SIGHUP, &sa, &old_hup);

  std::vector<Job> running;
  std::vector<std::string> failures;
  std::size_t next = 0;
  int forwarded = 0;
  const bool tty = opt.progress && isatty(fileno(stderr));
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_report = t0 - std::chrono::hours(1);
  const double done_at_start = work_done_before;

  while (true) {
    if (g_study_signal != 0 && forwarded == 0) {
      forwarded = g_study_signal;
      for (auto& j : running) {
        ::kill(j.pid, SIGINT);
        j.signalled = true;
      }
    }
    while (forwarded == 0 && next < queue.size() &&
           running.size() < static_cast<std::size_t>(opt.jobs)) {
      Job j;
      j.point = queue[next++];
      j.action = actions[j.point];
      const auto& p = study.points[j.point];
      const fs::path pd = d / "points" / p.name;
      std::vector<std::string> args = {exe};
      if (j.action == Action::Analyze) {
        args.insert(args.end(), {"analyze", pd.string(), "--no-progress"});
        if (!opt.figures) args.push_back("--no-figures");
      } else if (j.action == Action::Resume) {
        args.insert(args.end(), {"run", "--resume", pd.string()});
      } else {
        args.push_back("run");
        if (!p.case_file.empty()) args.push_back(p.case_file);
        for (const auto& s : study.points[j.point].sets) args.insert(args.end(), {"--set", s});
        args.insert(args.end(), {"--out", pd.string()});
      }
      if (j.action != Action::Analyze) {
        args.insert(args.end(), {"--threads", std::to_string(threads), "--no-progress"});
        if (!opt.figures) args.push_back("--no-figures");
        if (!launcher.empty()) args.insert(args.begin(), launcher.begin(), launcher.end());
      }
      j.start_time = j.action == Action::Fresh ? 0.0 : time_reached(pd);
      std::error_code removed;
      fs::remove(pd / "failed.txt", removed);  // (a failure of an earlier try)
      j.pid = spawn(args, d / "logs" / (p.name + ".txt"));
      if (j.pid < 0) {
        failures.push_back(fmt::format("point '{}' could not be started: fork failed: {}", p.name,
                                       std::strerror(errno)));
        std::fprintf(stderr, "\nwetdem study: %s\n", failures.back().c_str());
        continue;
      }
      running.push_back(j);
    }
    if (running.empty()) break;

    // collect the points that ended
    for (std::size_t k = 0; k < running.size();) {
      int st = 0;
      const pid_t r = ::waitpid(running[k].pid, &st, WNOHANG);
      if (r == running[k].pid || (r < 0 && errno != EINTR)) {
        const auto& p = study.points[running[k].point];
        const int code = r < 0 ? -1 : (WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st));
        // (mpirun ends with 1 where its ranks stopped on the signal: the run says so last)
        const bool stopped =
            running[k].signalled &&
            (code == 128 + SIGINT || code == 128 + SIGTERM ||
             (!launcher.empty() &&
              last_line(d / "logs" / (p.name + ".txt")).find("checkpoint written") !=
                  std::string::npos));
        if (code == 0 && point_finished(d / "points" / p.name)) {
          ++finished;
        } else if (code == 0) {
          failures.push_back(
              fmt::format("point '{}' ended without a summary (analysis.at_end = "
                          "false?); analyze it with wetdem analyze {}",
                          p.name, (d / "points" / p.name).string()));
        } else if (!stopped) {
          failures.push_back(fmt::format("point '{}' failed (exit {}): {}", p.name, code,
                                         last_line(d / "logs" / (p.name + ".txt"))));
          // the table says "failed" and the published point keeps why
          std::error_code made;
          fs::create_directories(d / "points" / p.name, made);
          write_file_atomic((d / "points" / p.name / "failed.txt").string(),
                            failures.back() + "\n");
          std::fprintf(stderr, "\nwetdem study: %s\n", failures.back().c_str());
        }
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }

    const auto now = clock::now();
    const double since = std::chrono::duration<double>(now - last_report).count();
    if (opt.progress && (since >= (tty ? 1.0 : 30.0))) {
      last_report = now;
      double done = 0.0;
      for (std::size_t i = 0; i < study.points.size(); ++i) {
        const fs::path pd = d / "points" / study.points[i].name;
        if (point_finished(pd) || actions[i] == Action::Skip)
          done += weights[i];
        else
          done += weights[i] * std::min(1.0, time_reached(pd) / std::max(end_times[i], 1e-300));
      }
      const double el = std::chrono::duration<double>(now - t0).count();
      const double rate = (done - done_at_start) / std::max(el, 1e-9);
      const double eta = rate > 0 ? (work_total - done) / rate : NAN;
      std::string names;
      for (const auto& j : running) {
        const auto& p = study.points[j.point];
        names += fmt::format(" {} {:.0f}%", p.name,
                             100 * std::min(1.0, time_reached(d / "points" / p.name) /
                                                     std::max(end_times[j.point], 1e-300)));
      }
      const std::string line =
          fmt::format("study {}: {:5.1f}%  {}/{} points finished, running:{}  ETA {}", study.name,
                      100 * done / std::max(work_total, 1e-300), finished, study.points.size(),
                      names.empty() ? " -" : names, duration_text(eta));
      if (tty)
        std::fprintf(stderr, "\r%s   ", line.c_str());
      else
        std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (tty) std::fprintf(stderr, "\n");
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGHUP, &old_hup, nullptr);

  StudyOptions results = opt;
  results.figures = forwarded == 0 && opt.figures;  // no figures of a study stopped half-way
  write_study_results(study, dir, results);
  if (forwarded != 0) {
    std::fprintf(stderr,
                 "wetdem study: stopped by %s; the running points wrote checkpoints. Continue "
                 "with the same command (finished points are kept).\n",
                 forwarded == SIGINT ? "SIGINT" : "SIGTERM");
    return 128 + forwarded;
  }
  std::fprintf(stderr, "wetdem study %s: %zu of %zu points finished in %s; table %s\n",
               study.name.c_str(), finished, study.points.size(),
               duration_text(std::chrono::duration<double>(clock::now() - t0).count()).c_str(),
               (d / "study.csv").c_str());
  for (const auto& f : failures) std::fprintf(stderr, "wetdem study: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}

std::string study_status(const std::string& dir) {
  const Study st = load_study_directory(dir);
  const auto j = nlohmann::json::parse(read_text(fs::path(dir) / "study.json"));
  std::string out = fmt::format("study {} ({}) in {}\n", st.name, st.title, dir);
  std::size_t done = 0, failed = 0, partial = 0;
  for (std::size_t i = 0; i < st.points.size(); ++i) {
    const fs::path pd = fs::path(dir) / "points" / st.points[i].name;
    const double end = j["points"][i].value("end_time", 0.0);
    std::string state;
    if (point_finished(pd)) {
      const auto s = nlohmann::json::parse(read_text(pd / "summary.json"), nullptr, false);
      ++done;
      state = s.is_object() && s["angle_of_repose_mean"].is_number()
                  ? fmt::format("finished  angle of repose {:.2f} +- {:.2f} deg",
                                s["angle_of_repose_mean"].get<double>(),
                                s.value("angle_of_repose_std", 0.0))
                  : "finished";
    } else if (point_failed(pd)) {
      ++failed;
      std::string why = read_text(pd / "failed.txt");
      while (!why.empty() && why.back() == '\n') why.pop_back();
      state = "failed  " + why;
    } else if (fs::exists(pd / "case.toml")) {
      ++partial;
      state = fmt::format("unfinished  t = {:.3f} of {} s{}", time_reached(pd), end,
                          has_checkpoint(pd) ? " (resumes from its checkpoint)" : "");
    } else {
      state = "not started";
    }
    out += fmt::format("  {:<28} {}\n", st.points[i].name, state);
  }
  out += fmt::format("{} of {} points finished, {} failed, {} unfinished, {} not started\n", done,
                     st.points.size(), failed, partial, st.points.size() - done - failed - partial);
  return out;
}

std::uintmax_t compact_study(const std::string& dir) {
  const Study st = load_study_directory(dir);
  std::uintmax_t freed = 0;
  auto remove = [&](const fs::path& p) {
    std::error_code ec;
    if (!fs::exists(p, ec)) return;
    if (fs::is_directory(p, ec)) {
      for (const auto& e : fs::recursive_directory_iterator(p, ec))
        if (e.is_regular_file(ec)) freed += e.file_size(ec);
    } else {
      freed += fs::file_size(p, ec);
    }
    fs::remove_all(p, ec);
    if (ec)
      throw RunError(fmt::format("compacting: cannot remove '{}': {}", p.string(), ec.message()));
  };
  std::set<std::string> map_points;
  if (st.figures.contains("maps"))
    for (const auto& n : st.figures["maps"]["points"]) map_points.insert(n.get<std::string>());
  for (const auto& p : st.points) {
    const fs::path pd = fs::path(dir) / "points" / p.name;
    if (!point_finished(pd)) continue;  // unfinished points keep what they resume from
    for (const char* name :
         {"snapshots", "checkpoints", "frames.bin", "particles.pvd", "contacts.pvd",
          "analysis/figures", "analysis/maps.vti", "analysis/figures.py"})
      remove(pd / name);
    // the maps only where the study's map panels show them
    if (!map_points.count(p.name)) remove(pd / "analysis" / "maps.csv");
    // the tables kept, gzipped (numpy.loadtxt and pandas read .csv.gz as they are)
    std::vector<fs::path> tables = {pd / "timeseries.csv"};
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(pd / "analysis", ec))
      if (e.path().extension() == ".csv") tables.push_back(e.path());
    for (const auto& t : tables) {
      if (!fs::exists(t)) continue;
      const std::string text = read_text(t);
      if (text.size() != fs::file_size(t))
        throw RunError(fmt::format("compacting: cannot read '{}'", t.string()));
      const std::string gz = t.string() + ".gz", tmp = gz + ".tmp";
      gzFile out = gzopen(tmp.c_str(), "wb9");
      bool ok = out != nullptr;
      for (std::size_t at = 0; ok && at < text.size(); at += std::size_t{1} << 24) {
        const auto n =
            static_cast<unsigned>(std::min<std::size_t>(std::size_t{1} << 24, text.size() - at));
        ok = gzwrite(out, text.data() + at, n) == static_cast<int>(n);
      }
      if (out && gzclose(out) != Z_OK) ok = false;
      std::error_code rename_ec;
      if (ok) fs::rename(tmp, gz, rename_ec);
      if (!ok || rename_ec) {
        fs::remove(tmp, rename_ec);
        throw RunError(fmt::format("compacting: cannot write '{}'", gz));
      }
      freed += text.size() - std::min<std::uintmax_t>(text.size(), fs::file_size(gz));
      fs::remove(t);
    }
  }
  return freed;
}

}  // namespace wetdem
