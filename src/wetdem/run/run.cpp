#include "wetdem/run/run.hpp"

#include <fmt/format.h>
#include <malloc.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "wetdem/analysis/recorder.hpp"
#include "wetdem/core/build_info.hpp"
#include "wetdem/core/duration.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/io/state_digest.hpp"
#include "wetdem/io/vtu.hpp"
#include "wetdem/run/steady.hpp"
#include "wetdem/run/thread_governor.hpp"
#include "wetdem/scene/scene_kind.hpp"
#include "wetdem/scene/setup.hpp"

namespace fs = std::filesystem;

namespace wetdem {

namespace {
std::vector<std::string> species_names(const Model& m);
std::vector<double> species_liquid(const System& s);

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal != 0) _exit(128 + sig);  // a second signal: stop at once
  g_stop_signal = sig;
}

class SignalGuard {
 public:
  SignalGuard() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

class Log {
 public:
  explicit Log(const std::string& path) : file_(path, std::ios::app) {}
  template <class... A>
  void operator()(fmt::format_string<A...> f, A&&... args) {
    const std::string line = fmt::format(f, std::forward<A>(args)...);
    std::fprintf(stderr, "%s\n", line.c_str());
    file_ << line << "\n";
    file_.flush();
  }
  void file_only(const std::string& line) {
    file_ << line << "\n";
    file_.flush();
  }

 private:
  std::ofstream file_;
};

void prepare_directory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "snapshots", ec);
  if (!ec) fs::create_directories(fs::path(dir) / "checkpoints", ec);
  if (ec)
    throw InputError(
        fmt::format("the output directory '{}' cannot be created: {}", dir, ec.message()));
  const fs::path probe = fs::path(dir) / ".wetdem_write_test";
  {
    std::ofstream out(probe);
    out << "ok\n";
    out.flush();
    if (!out)
      throw InputError(
          fmt::format("the output directory '{}' is not writable: {}", dir, std::strerror(errno)));
  }
  fs::remove(probe, ec);
  if (fs::exists(probe))
    throw InputError(fmt::format("the output directory '{}' is not writable", dir));
}

// Rough bytes a run will write, to refuse a run that cannot fit before it starts.
double expected_output_bytes(const System& s, std::uint64_t steps) {
  const Model& m = s.model;
  const double n = static_cast<double>(s.particles.size());
  const double t = static_cast<double>(steps) * m.dt;
  const double rows = t / m.output.interval + 1;
  const double snaps = m.output.vtu_interval > 0 ? t / m.output.vtu_interval + 1 : 0;
  const double per_snap = n * 140.0 + (m.output.contacts ? n * 3.0 * 150.0 : 0.0);
  const double checkpoint = n * 700.0;
  const double frames = rows * n * 40.0;  // analysis frames (float32 by default)
  return rows * 400.0 + snaps * per_snap + 3 * checkpoint + frames;
}

std::vector<fs::path> list_checkpoints(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::exists(dir / "checkpoints", ec)) return out;
  for (const auto& e : fs::directory_iterator(dir / "checkpoints", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("checkpoint_", 0) == 0 && e.path().extension() == ".bin")
      out.push_back(e.path());
  }
  // newest (largest step) first; names carry the step zero-padded
  std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) { return a > b; });
  return out;
}

const char* const append_only_files[] = {"timeseries.csv", "frames.bin", "outflow.csv",
                                         "walls.csv"};

// outflow.csv: one row per particle that left through the outlet (or was put back at the top)
const char* const outflow_header =
    "# particles that left through the outlet (outflow.*): the time, id, mass, the liquid that "
    "left with it (reinserted: that it took along as its film), where it left (unwrapped) and "
    "its velocity; SI units\n"
    "time,id,mass,liquid,x,y,z,vx,vy,vz,reinserted\n";

class Runner {
 public:
  Runner(System sys, Config config, const RunOptions& opt)
      : sys_(std::move(sys)),
        config_(std::move(config)),
        opt_(opt),
        dir_(opt.out_dir),
        log_((dir_ / "wetdem.log").string()),
        vtu_zlib_(config_.get_string("output.vtu_compression") == "zlib"),
        threads_(omp_get_max_threads()),
        flow_column_(scene_kind(config_) == SceneKind::LayerFlow),
        steady_enabled_(config_.get_bool("steady.enabled")),
        steady_{config_.get_float("steady.window"), config_.get_float("steady.tolerance"),
                config_.get_float("steady.min_time")} {}

  // from_state: the system holds another run's checkpoint state (--from), already restored
  void start_fresh(bool from_state = false) {
    const Model& m = sys_.model;
    log_(
        "wetdem {} | {} particles, {} walls{}, {} | dt = {:.4g} s = {:.3f} t_c, end {} s ({} "
        "steps), {} threads, {}",
        build_description(), sys_.particles.size(), m.walls.size(),
        m.periodic.any() ? ", periodic along " + m.periodic.axes() : std::string(),
        m.liquid.enabled ? "wet" : "dry", m.dt, m.derived.dt_over_tc, m.end_time, steps_total(),
        omp_get_max_threads(), sys_.kernels());
    if (!opt_.command_line.empty()) log_.file_only("command: " + opt_.command_line);
    for (const auto& w : m.warnings) log_("warning: {}", w);
    for (const auto& old : list_checkpoints(dir_)) fs::remove(old);
    write_case();
    if (from_state)
      log_("started from the state of {} at t = {} s (step {} of dt = {:.4g} s)", opt_.start_from,
           sys_.time, sys_.step, m.dt);
    else
      sys_.initialize();
    analysis_ = std::make_unique<AnalysisRecorder>(dir_.string(), config_);
    ts_.open((dir_ / "timeseries.csv").string(), std::ios::trunc);
    ts_ << timeseries_header(m.liquid.enabled, flow_column_, species_names(m));
    if (!m.walls.empty()) {
      walls_.open((dir_ / "walls.csv").string(), std::ios::trunc);
      walls_ << wall_loads_header();
    }
    if (m.outflow.enabled) {
      outflow_.open((dir_ / "outflow.csv").string(), std::ios::trunc);
      outflow_ << outflow_header;
      write_outflow();  // (the first list build may have removed some)
    }
    pvd_particles_ = PvdSeries((dir_ / "particles.pvd").string());
    pvd_contacts_ = PvdSeries((dir_ / "contacts.pvd").string());
    write_meshes(false);
    write_outputs();
    if (opt_.team != nullptr) attach_team();
  }

  // The mesh walls' triangles, each its part of meshes.pvd beside the particles' snapshots:
  // every mesh at every snapshot, where it is then and with the particles' load on each triangle
  // (snapshots/mesh_<wall>_<snapshot>.vtu, write_mesh_snapshots). A resumed run keeps the
  // entries up to its time.
  void write_meshes(bool resumed) {
    const Model& m = sys_.model;
    if (!(m.output.vtu_interval > 0)) return;
    pvd_meshes_ = PvdSeries((dir_ / "meshes.pvd").string());
    if (resumed && fs::exists(dir_ / "meshes.pvd")) {
      pvd_meshes_.load();
      pvd_meshes_.truncate_after(sys_.time);
    }
    int part = 0;
    for (const Wall& w : m.walls)
      if (w.shape == WallShape::Mesh) mesh_part_[w.name] = part++;
  }
  void write_mesh_snapshots() {
    const std::vector<Wall>& walls = sys_.model.walls;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (walls[w].shape != WallShape::Mesh) continue;
      const std::string name = fmt::format("snapshots/mesh_{}_{:06}.vtu", walls[w].name, snapshot_);
      const TriangleLoads loads = mesh_triangle_loads(sys_, w);
      write_vtu((dir_ / name).string(), wall_mesh(walls[w], &loads), vtu_zlib_);
      pvd_meshes_.add(sys_.time, name, mesh_part_.at(walls[w].name));
    }
  }

  void start_resumed(const CheckpointMeta& meta, const std::string& from) {
    const Model& m = sys_.model;
    log_("wetdem {} | resumed from {} at t = {} s (step {}), end {} s, {} threads",
         build_description(), from, sys_.time, sys_.step, m.end_time, omp_get_max_threads());
    if (!opt_.command_line.empty()) log_.file_only("command: " + opt_.command_line);
    write_case();
    for (const auto& [name, size] : meta.file_sizes) {
      const fs::path f = dir_ / name;
      std::error_code ec;
      const auto now = fs::file_size(f, ec);
      if (ec || now < size)
        throw RunError(fmt::format(
            "cannot resume: '{}' is {} than at the checkpoint ({} bytes); it was changed after the "
            "run stopped",
            f.string(), ec ? "missing, or unreadable," : "shorter", size));
      fs::resize_file(f, size);
    }
    snapshot_ = meta.snapshot;
    read_steady_history();
    // the digests of the checkpoints before this one (run.json of the earlier sessions)
    try {
      std::ifstream in(dir_ / "run.json");
      if (in) {
        const auto old = nlohmann::ordered_json::parse(in);
        for (const auto& e : old.value("checkpoint_digests", nlohmann::ordered_json::array()))
          if (e.value("step", std::uint64_t{0}) <= sys_.step) checkpoint_digests_.push_back(e);
      }
    } catch (const nlohmann::json::exception&) {
      // (a run.json that cannot be read only loses the earlier sessions' digests)
    }
    analysis_ = std::make_unique<AnalysisRecorder>(dir_.string(), config_, true);
    ts_.open((dir_ / "timeseries.csv").string(), std::ios::app);
    if (m.outflow.enabled) outflow_.open((dir_ / "outflow.csv").string(), std::ios::app);
    if (!m.walls.empty()) {
      const bool had = fs::exists(dir_ / "walls.csv");
      walls_.open((dir_ / "walls.csv").string(), std::ios::app);
      if (!had) walls_ << wall_loads_header();  // (a run from before walls.csv: from here on)
    }
    pvd_particles_ = PvdSeries((dir_ / "particles.pvd").string());
    pvd_contacts_ = PvdSeries((dir_ / "contacts.pvd").string());
    for (PvdSeries* p : {&pvd_particles_, &pvd_contacts_}) {
      p->load();
      p->truncate_after(sys_.time);
      p->write();
    }
    write_meshes(true);
    if (opt_.team != nullptr) attach_team();
  }

  // Several ranks: each takes its part of the state; this rank keeps the whole for the outputs
  // (gathered before each, `whole_at_`).
  void attach_team() {
    opt_.team->attach(sys_);
    attached_ = true;
    whole_at_ = sys_.step;
    log_("{} ranks (MPI), {} threads each on rank 0: slabs of space, the same bits as one rank",
         opt_.team->size(), omp_get_max_threads());
  }
  void gather() {
    if (!attached_ || whole_at_ == sys_.step) return;
    opt_.team->gather(sys_);
    whole_at_ = sys_.step;
  }

  RunResult loop() {
    const Model& m = sys_.model;
    SignalGuard signals;
    const std::uint64_t total = steps_total();
    const auto every = std::max<std::uint64_t>(1, std::llround(m.output.interval / m.dt));
    const double ck_every_s = config_.get_float("checkpoint.every");
    const std::uint64_t ck_every =
        ck_every_s > 0 ? std::max<std::uint64_t>(1, std::llround(ck_every_s / m.dt)) : 0;
    const double ck_interval = config_.get_float("checkpoint.interval");
    const bool tty = opt_.progress && isatty(fileno(stderr));
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    auto last_report = t0, last_checkpoint = t0;
    const std::uint64_t step0 = sys_.step;
    ThreadGovernor governor(threads_);
    // glibc keeps the heap memory that building the bed (or reading the checkpoint) freed;
    // handed back, the run's resident memory stays near its state (the bench's 1e6 drum: about
    // 200 bytes per particle less, docs/performance.md)
    malloc_trim(0);
    RunResult res;
    // several ranks: they follow until this loop ends, however it ends
    struct Finish {
      RankTeam* team;
      ~Finish() {
        if (team != nullptr) team->finish(std::uncaught_exceptions() > 0);
      }
    } finish{opt_.team};
    try {
      while (!ended_ && sys_.step < total) {
        // The state is looked at after a step that writes outputs or a checkpoint, reports
        // (every 100th), ends the run or stops it on a signal; every other step takes the first
        // half kick and drift of the next one in its force pass (System::advance_many, same
        // bits).
        auto to_multiple = [&](std::uint64_t of) { return of - sys_.step % of; };
        std::uint64_t count = std::min({to_multiple(every), to_multiple(100), total - sys_.step});
        if (ck_every) count = std::min(count, to_multiple(ck_every));
        omp_set_num_threads(governor.threads());
        const auto call_start = clock::now();
        if (opt_.team != nullptr) {
          const int stop = opt_.team->advance(sys_, count, g_stop_signal);
          if (stop != 0) g_stop_signal = stop;
        } else {
          sys_.advance_many(count, &g_stop_signal);
        }
        const auto call_end = clock::now();
        if (opt_.adaptive_threads &&
            governor.record(count, std::chrono::duration<double>(call_end - call_start).count(),
                            std::chrono::duration<double>(call_end - t0).count()))
          log_("threads: {}", governor.why());
        write_outflow();
        const bool output_step = sys_.step % every == 0 || sys_.step == total;
        if (output_step) write_outputs();
        if (output_step && steady_enabled_) check_steady();
        if (ended_) break;  // steady: the final checkpoint below, as at the end time
        if (g_stop_signal != 0) {
          res.interrupted_by = g_stop_signal;
          write_checkpoint();
          log_(
              "stopped by {} at t = {} s (step {}); checkpoint written. Resume with: wetdem run "
              "--resume {}",
              res.interrupted_by == SIGINT ? "SIGINT" : "SIGTERM", sys_.time, sys_.step,
              opt_.out_dir);
          break;
        }
        if (ck_every && sys_.step % ck_every == 0 && sys_.step != total) write_checkpoint();
        if (sys_.step % 100 == 0) {
          const auto now = clock::now();
          if (std::chrono::duration<double>(now - last_checkpoint).count() >= ck_interval &&
              sys_.step != total) {
            write_checkpoint();
            last_checkpoint = now;
          }
          const double since = std::chrono::duration<double>(now - last_report).count();
          if (opt_.progress && ((tty && since > 0.25) || since >= m.output.progress_interval)) {
            last_report = now;
            report(tty, t0, step0, total);
          }
        }
      }
      if (res.interrupted_by == 0) {
        write_checkpoint();
        if (opt_.progress) report(tty, t0, step0, total);
        if (tty && opt_.progress) std::fprintf(stderr, "\n");
      }
    } catch (const RunError& e) {
      const std::string where =
          last_checkpoint_.empty()
              ? std::string("no checkpoint was written yet")
              : fmt::format(
                    "the last checkpoint is {} (t = {} s); resume with: wetdem run "
                    "--resume {}",
                    last_checkpoint_, last_checkpoint_time_, opt_.out_dir);
      log_.file_only(std::string("error: ") + e.what() + "; " + where);
      throw RunError(std::string(e.what()) + ". Files written so far are kept; " + where);
    }
    if (!ended_) {
      ended_by_ = res.interrupted_by != 0 ? "signal" : "end_time";
      ended_at_ = sys_.time;
    }
    res.ended_by = ended_by_;
    res.ended_at = ended_at_;
    res.steps = sys_.step - step0;
    res.particles = sys_.particles.size();
    res.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    if (threads_ > 1 && opt_.adaptive_threads)
      log_.file_only(fmt::format("threads: {} calls on {} threads, {} on 1, {} comparisons",
                                 governor.calls(threads_), threads_, governor.calls(1),
                                 governor.comparisons()));
    // (no steps, no figure)
    res.ns_per_particle_step = res.steps == 0
                                   ? 0.0
                                   : res.wall_seconds * 1e9 /
                                         std::max(1.0, static_cast<double>(res.steps) *
                                                           static_cast<double>(res.particles));
    write_run_json(res);
    if (sys_.mesh_slot_overflows > 0)  // (engine/WallTable: rare; each its one step without force)
      log_(
          "note: {} touching mesh contacts found no free slot between list builds (each had no "
          "force for one step, and the list was built again at the next)",
          sys_.mesh_slot_overflows);
    if (res.interrupted_by == 0)
      log_("done: {} steps in {} ({:.1f} ns per particle-step); results in {}", res.steps,
           duration_text(res.wall_seconds), res.ns_per_particle_step, opt_.out_dir);
    return res;
  }

 private:
  // OpenMP threads spin at every barrier: on cores that other busy processes share, a run on
  // several threads can be many times slower than on one. Say so when it is likely.
  std::uint64_t steps_total() const {
    return static_cast<std::uint64_t>(std::llround(sys_.model.end_time / sys_.model.dt));
  }

  void write_case() {
    case_text_ = resolved_case_text(config_);
    write_file_atomic((dir_ / "case.toml").string(),
                      "# resolved by wetdem: every key of the run\n" + case_text_);
  }

  // The rows the steadiness criterion is taken on, read back from timeseries.csv as it was cut
  // back to the checkpoint (a resumed run decides on the values the run wrote, which read back to
  // the same doubles); a run of an older build has no depth_averaged_velocity column: it goes on
  // without. A run that was already steady at its checkpoint has ended.
  void read_steady_history() {
    if (!flow_column_) return;
    std::ifstream in(dir_ / "timeseries.csv");
    std::string line;
    std::getline(in, line);
    int ct = -1, cu = -1, col = 0;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ','); ++col) {
      if (!c.empty() && c.back() == '\r') c.pop_back();
      if (c == "time") ct = col;
      if (c == "depth_averaged_velocity") cu = col;
    }
    if (ct < 0 || cu < 0) {
      flow_column_ = false;
      if (steady_enabled_)
        throw InputError(fmt::format(
            "cannot resume with steady.enabled = true: '{}' has no depth_averaged_velocity "
            "column (a run of an older build); resume with --set steady.enabled=false",
            (dir_ / "timeseries.csv").string()));
      return;
    }
    while (std::getline(in, line)) {
      double t = 0.0, u = 0.0;
      const char* p = line.c_str();
      for (int k = 0; *p && k <= std::max(ct, cu); ++k) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);
        if (k == ct) t = v;
        if (k == cu) u = v;
        p = *end == ',' ? end + 1 : end;
      }
      steady_t_.push_back(t);
      steady_u_.push_back(u);
    }
    if (steady_enabled_) {
      check_steady();
      if (ended_) ended_at_ = sys_.time;
    }
  }

  // The steadiness criterion at the last row written (run/steady.hpp).
  void check_steady() {
    const SteadyCheck ch = steady_at_end(steady_t_, steady_u_, steady_);
    if (!ch.steady) return;
    ended_ = true;
    ended_by_ = "steady";
    ended_at_ = sys_.time;
    log_(
        "steady at t = {:.6g} s: the depth-averaged velocity {:.6g} m/s changed by {:.3g} % "
        "over the last {} s (steady.tolerance {:.3g} %); the run ends",
        steady_t_.back(), ch.mean, 100.0 * ch.relative_change, steady_.window,
        100.0 * steady_.tolerance);
  }

  void write_outputs() {
    gather();
    const Model& m = sys_.model;
    const Diagnostics d = sys_.diagnostics();
    ts_ << timeseries_row(d, m.drum.angle(sys_.time), m.liquid.enabled, analysis_->record(sys_),
                          flow_column_, species_liquid(sys_));
    if (flow_column_) {  // (the value written reads back to this double: fmt's shortest form)
      steady_t_.push_back(d.time);
      steady_u_.push_back(d.mean_velocity_x);
    }
    ts_.flush();
    if (!ts_)
      throw RunError(
          fmt::format("writing '{}' failed (disk full?)", (dir_ / "timeseries.csv").string()));
    if (walls_.is_open()) {
      walls_ << wall_loads_rows(sys_, wall_loads(sys_));
      walls_.flush();
      if (!walls_)
        throw RunError(
            fmt::format("writing '{}' failed (disk full?)", (dir_ / "walls.csv").string()));
    }
    const auto vtu_every =
        m.output.vtu_interval > 0
            ? std::max<std::uint64_t>(1, std::llround(m.output.vtu_interval / m.dt))
            : 0;
    if (vtu_every && sys_.step % vtu_every == 0) {
      const std::string pname = fmt::format("snapshots/particles_{:06}.vtu", snapshot_);
      write_vtu((dir_ / pname).string(), analysis_->particle_mesh(sys_), vtu_zlib_);
      pvd_particles_.add(sys_.time, pname);
      if (m.output.contacts) {
        const std::string cname = fmt::format("snapshots/contacts_{:06}.vtu", snapshot_);
        write_vtu((dir_ / cname).string(), contact_mesh(sys_), vtu_zlib_);
        pvd_contacts_.add(sys_.time, cname);
      }
      write_mesh_snapshots();
      ++snapshot_;
    }
  }

  void write_outflow() {
    if (sys_.outflow_events.empty()) return;
    for (const OutflowEvent& e : sys_.outflow_events)
      outflow_ << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", e.time, e.id, e.mass, e.liquid,
                              e.position.x, e.position.y, e.position.z, e.velocity.x, e.velocity.y,
                              e.velocity.z, e.reinserted ? 1 : 0);
    sys_.outflow_events.clear();
    outflow_.flush();
    if (!outflow_)
      throw RunError(
          fmt::format("writing '{}' failed (disk full?)", (dir_ / "outflow.csv").string()));
  }

  void write_checkpoint() {
    gather();
    ts_.flush();
    if (outflow_.is_open()) outflow_.flush();
    if (walls_.is_open()) walls_.flush();
    CheckpointMeta meta;
    meta.case_text = case_text_;
    meta.snapshot = snapshot_;
    for (const char* name : append_only_files) {
      std::error_code ec;
      const auto size = fs::file_size(dir_ / name, ec);
      if (!ec) meta.file_sizes[name] = size;
    }
    const fs::path path = dir_ / "checkpoints" / fmt::format("checkpoint_{:012}.bin", sys_.step);
    write_checkpoint_file(path.string(), encode_checkpoint(sys_, meta));
    // the state digest of every checkpoint, in the log and in run.json
    const std::string digest = state_digest_text(state_digest(sys_));
    log_.file_only(fmt::format("checkpoint at step {} (t = {} s): state digest {}", sys_.step,
                               sys_.time, digest));
    checkpoint_digests_.push_back(
        {{"step", sys_.step}, {"time", sys_.time}, {"state_digest", digest}});
    last_checkpoint_ = path.string();
    last_checkpoint_time_ = sys_.time;
    const auto keep = static_cast<std::size_t>(config_.get_int("checkpoint.keep"));
    const auto all = list_checkpoints(dir_);
    for (std::size_t k = keep; k < all.size(); ++k) fs::remove(all[k]);
  }

  void report(bool tty, std::chrono::steady_clock::time_point t0, std::uint64_t step0,
              std::uint64_t total) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double done = static_cast<double>(sys_.step - step0);
    const double rate = done / std::max(el, 1e-9);
    const double eta = static_cast<double>(total - sys_.step) / std::max(rate, 1e-9);
    const double frac = static_cast<double>(sys_.step) / static_cast<double>(total);
    const double nsps = el * 1e9 / std::max(done * static_cast<double>(sys_.particles.size()), 1.0);
    if (tty) {
      const int width = 30;
      const int fill = std::clamp(static_cast<int>(frac * width), 0, width);
      std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.3f / %.3f s  %.0f ns/particle-step  ETA %s   ",
                   std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - fill), '.').c_str(), 100 * frac,
                   sys_.time, sys_.model.end_time, nsps, duration_text(eta).c_str());
    } else {
      log_("progress {:5.1f}%  t = {:.3f} / {:.3f} s  {:.0f} ns/particle-step  ETA {}", 100 * frac,
           sys_.time, sys_.model.end_time, nsps, duration_text(eta));
    }
  }

  void write_run_json(const RunResult& res) {
    gather();
    RankTraffic traffic;
    if (attached_) {
      traffic = opt_.team->traffic();
      log_.file_only(fmt::format(
          "{} ranks: {:.0f} steps in {:.1f} s, {:.1f} % of it communicating (waits included); "
          "per step and rank {:.1f} messages to neighbours, {:.1f} collective calls, {:.0f} bytes "
          "sent (each the largest rank's)",
          traffic.ranks, traffic.steps, traffic.step_seconds,
          100.0 * traffic.communication_seconds / std::max(traffic.step_seconds, 1e-300),
          traffic.messages_per_step, traffic.collectives_per_step, traffic.bytes_per_step));
    }
    const Diagnostics d = sys_.diagnostics();
    nlohmann::ordered_json j;
    j["version"] = build_version();
    // the build that ended the run (a resumed run's earlier builds: wetdem.log)
    j["commit"] = build_commit();
    j["particles"] = res.particles;
    j["steps"] = res.steps;
    j["threads"] = threads_;
    j["ranks"] = opt_.team != nullptr ? opt_.team->size() : 1;
    if (attached_)
      j["rank_traffic"] = {{"steps", traffic.steps},
                           {"step_seconds", traffic.step_seconds},
                           {"communication_seconds", traffic.communication_seconds},
                           {"messages_per_step", traffic.messages_per_step},
                           {"collectives_per_step", traffic.collectives_per_step},
                           {"bytes_per_step", traffic.bytes_per_step}};
    j["wall_seconds"] = res.wall_seconds;
    j["ns_per_particle_step"] = res.ns_per_particle_step;
    j["time"] = sys_.time;
    j["finished"] = res.interrupted_by == 0;
    j["ended_by"] = res.ended_by;  // "end_time", "steady" (steady.*) or "signal"
    j["ended_at"] = res.ended_at;
    j["kinetic_energy"] = d.kinetic_energy;
    j["liquid_error"] = d.liquid_error;
    j["neighbour_rebuilds"] = sys_.rebuilds;
    if (!opt_.start_from.empty()) j["started_from"] = opt_.start_from;
    // a hash of the whole state in id order (io/state_digest.hpp): equal digests, equal states,
    // whatever the threads, the vector target or a resume
    j["state_digest"] = state_digest_text(state_digest(sys_));
    j["checkpoint_digests"] = checkpoint_digests_;
    write_file_atomic((dir_ / "run.json").string(), j.dump(2) + "\n");
  }

  System sys_;
  Config config_;
  RunOptions opt_;
  fs::path dir_;
  Log log_;
  std::ofstream ts_;
  std::ofstream outflow_;  // outflow.csv, when particles leave through an outlet
  std::ofstream walls_;    // walls.csv, the wall loads, when there are walls
  PvdSeries pvd_particles_, pvd_contacts_, pvd_meshes_;
  std::map<std::string, int> mesh_part_;        // a mesh wall's part in meshes.pvd
  std::unique_ptr<AnalysisRecorder> analysis_;  // angle of repose, frames.bin, VTU fields
  bool vtu_zlib_ = true;                        // output.vtu_compression
  int threads_;  // the run's thread count (the governor may run some steps on fewer)
  std::uint64_t snapshot_ = 0;
  std::string case_text_;
  std::string last_checkpoint_;
  double last_checkpoint_time_ = 0.0;
  nlohmann::ordered_json checkpoint_digests_ = nlohmann::ordered_json::array();
  // a layer flow's timeseries.csv has the depth_averaged_velocity column; the steadiness
  // criterion (steady.*) is taken on its rows
  bool flow_column_ = false;
  bool steady_enabled_ = false;
  SteadyCriterion steady_;
  std::vector<double> steady_t_, steady_u_;
  bool attached_ = false;       // several ranks: the team has its parts
  std::uint64_t whole_at_ = 0;  // the step of the whole state in sys_
  bool ended_ = false;          // ended early: steady
  std::string ended_by_;
  double ended_at_ = 0.0;
};

}  // namespace

std::string resolved_case_text(const Config& config) {
  Config resolved = config;
  if (config.get_string("particles.source") == "file") {
    fs::path f = config.get_string("particles.file");
    if (f.is_relative()) f = fs::absolute(fs::path(config.base_dir()) / f);
    resolved.set("particles.file=" + fmt::format("\"{}\"", f.string()));
  }
  // (mesh walls' STL files and motion tables likewise: the case is read back from the run's
  // directory)
  auto absolute = [&](const std::string& file) {
    fs::path f = file;
    if (f.is_relative()) f = fs::absolute(fs::path(config.base_dir()) / f).lexically_normal();
    return f.string();
  };
  for (const WallSpec& w : config.walls()) {
    if (w.type == "mesh")
      resolved.set(fmt::format("wall.{}.file=\"{}\"", w.name, absolute(w.file)));
    if (!w.motion_table.empty())
      resolved.set(fmt::format("wall.{}.motion_table=\"{}\"", w.name, absolute(w.motion_table)));
  }
  return resolved.to_string(false);
}

bool resume_may_change(const std::string& key) {
  if (key.rfind("analysis.", 0) == 0)  // analysis settings, but not what the run records
    return key != "analysis.save_frames" && key != "analysis.frame_precision" &&
           key != "analysis.frame_compression" && key != "analysis.vtu_fields";
  // (steady.*, as the end time: when the run ends, not what it computes)
  return key == "simulation.end_time" || key.rfind("checkpoint.", 0) == 0 ||
         key.rfind("steady.", 0) == 0 || key == "output.progress_interval";
}

std::string timeseries_header(bool liquid, bool flow_velocity,
                              const std::vector<std::string>& species) {
  std::string h =
      "time,kinetic_energy,contacts,rotational_energy,wall_contacts,pairs,max_speed,drum_angle";
  if (liquid) h += ",film_volume,bridge_volume,liquid_total,liquid_error,bridges,empty_contacts";
  if (flow_velocity) h += ",depth_averaged_velocity";
  if (liquid && species.size() > 1)
    for (const std::string& name : species) h += ",liquid_" + name;
  return h + ",angle_of_repose\n";
}

std::string timeseries_row(const Diagnostics& d, double drum_angle, bool liquid,
                           double angle_of_repose, bool flow_velocity,
                           const std::vector<double>& species_liquid) {
  std::string r =
      fmt::format("{},{},{},{},{},{},{},{}", d.time, d.kinetic_energy, d.contacts,
                  d.rotational_energy, d.wall_contacts, d.pairs, d.max_speed, drum_angle);
  if (liquid)
    r += fmt::format(",{},{},{},{},{},{}", d.film_volume, d.bridge_volume, d.liquid_total,
                     d.liquid_error, d.bridges, d.empty_contacts);
  if (flow_velocity) r += fmt::format(",{}", d.mean_velocity_x);
  if (liquid)
    for (const double v : species_liquid) r += fmt::format(",{}", v);
  return r + fmt::format(",{}\n", angle_of_repose);
}

namespace {
// The names of a run's species where it has several, else none (timeseries_header).
std::vector<std::string> species_names(const Model& m) {
  std::vector<std::string> names;
  if (m.species.size() > 1)
    for (const SpeciesModel& s : m.species) names.push_back(s.name);
  return names;
}
// The mean liquid per particle of each species where there are several (timeseries_row).
std::vector<double> species_liquid(const System& s) {
  const std::size_t n_species = s.model.species.size();
  if (n_species <= 1 || !s.model.liquid.enabled) return {};
  const ParticleLiquid liq = particle_liquid(s);
  std::vector<double> sum(n_species, 0.0), count(n_species, 0.0);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    sum[s.particles.species[i]] += liq.liquid[i];
    count[s.particles.species[i]] += 1.0;
  }
  for (std::size_t a = 0; a < n_species; ++a)
    sum[a] = count[a] > 0.0 ? sum[a] / count[a] : std::numeric_limits<double>::quiet_NaN();
  return sum;
}
}  // namespace

// --from: the state of a checkpoint (the file, or the newest valid one of a run directory) under
// the model of `config`. The particles, their films, contacts, bridges and springs, the time and
// the counters come from the checkpoint; everything else (time step, contact parameters, liquid
// and its laws, drum speed, walls, outputs) from the case. The time goes on from the
// checkpoint's, rounded to a whole number of the case's steps.
namespace {
// Several ranks: a case whose model they cannot run yet is refused before any file is touched.
void check_on_ranks(const System& sys, const RankTeam& team) {
  const std::string why = not_on_ranks(sys.model);
  if (!why.empty() && team.size() > 1)
    throw InputError(
        fmt::format("this case cannot run on {} ranks yet: {}; run it without mpirun (one rank)",
                    team.size(), why));
}

// A rank other than 0: its part of `whole`, then what rank 0 says, until the run ends.
RunResult follow_team(System& whole, RankTeam& team) {
  SignalGuard signals;
  team.attach(whole);
  whole = System{};  // (only rank 0 keeps the whole state)
  if (team.follow(&g_stop_signal)) throw RunError("the run failed on rank 0 (its log says why)");
  return {};
}
}  // namespace

System state_from_checkpoint(const Config& config, const std::string& from,
                             const std::string& out_dir) {
  std::error_code ec;
  // (a fresh run clears its directory's checkpoints: never the ones it starts from)
  const fs::path source_dir =
      fs::is_directory(from) ? fs::path(from) : fs::path(from).parent_path().parent_path();
  if (fs::exists(out_dir) && fs::equivalent(source_dir, fs::path(out_dir), ec))
    throw InputError(
        fmt::format("--from {}: the run would start in the directory it starts "
                    "from; choose another --out",
                    from));
  std::vector<fs::path> candidates;
  if (fs::is_directory(from))
    candidates = list_checkpoints(from);
  else if (fs::exists(from))
    candidates = {fs::path(from)};
  if (candidates.empty())
    throw InputError(
        fmt::format("--from {}: no checkpoint there (a checkpoint file, or a run "
                    "directory with checkpoints/)",
                    from));
  std::string problems;
  for (const auto& path : candidates) {
    try {
      const std::string bytes = read_file(path.string());
      System sys;
      sys.model = build_model(config);
      CheckpointMeta meta;
      decode_checkpoint(bytes, path.string(), sys, meta);
      if (sys.wall_table.walls != sys.model.walls.size())
        throw InputError(fmt::format(
            "--from {}: its state has {} walls, the case {}; the walls may change, their number "
            "not",
            path.string(), sys.wall_table.walls, sys.model.walls.size()));
      // rolling resistance switched on or off: the springs start at zero, or are dropped
      sys.pairs.rolling_spring.assign(sys.model.particle_particle.rolling ? sys.pairs.size() : 0,
                                      Vec3{});
      sys.wall_table.rolling_spring.assign(
          sys.model.particle_wall.rolling ? sys.wall_table.size() : 0, Vec3{});
      if (!(sys.time < sys.model.end_time))
        throw InputError(fmt::format(
            "--from {}: its state is at t = {} s, not before simulation.end_time = {} s",
            path.string(), sys.time, sys.model.end_time));
      sys.step = static_cast<std::uint64_t>(std::llround(sys.time / sys.model.dt));
      sys.time = static_cast<double>(sys.step) * sys.model.dt;
      sys.restore();
      return sys;
    } catch (const RunError& e) {
      if (std::string(e.what()).rfind("checkpoint '", 0) != 0) throw;
      problems += fmt::format("skipping {}\n", e.what());
    }
  }
  throw InputError(fmt::format("--from {}: no valid checkpoint.\n{}", from, problems));
}

RunResult run_case(const Config& config, const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const bool from_state = !opt.start_from.empty();
  // validates everything before a file is touched
  System sys = from_state ? state_from_checkpoint(config, opt.start_from, opt.out_dir)
                          : build_system(config);
  if (opt.team != nullptr) check_on_ranks(sys, *opt.team);
  if (opt.team != nullptr && opt.team->rank() != 0) {  // (rank 0 writes every file)
    if (!from_state) sys.initialize();
    return follow_team(sys, *opt.team);
  }
  prepare_directory(opt.out_dir);
  const auto steps = static_cast<std::uint64_t>(std::llround(sys.model.end_time / sys.model.dt));
  std::error_code ec;
  const auto space = fs::space(opt.out_dir, ec);
  const double need = expected_output_bytes(sys, steps);
  if (!ec && static_cast<double>(space.available) < need)
    throw InputError(fmt::format(
        "the output directory '{}' has {:.0f} MB free, but this run writes about {:.0f} MB; free "
        "some space, choose another --out, or raise output.vtu_interval",
        opt.out_dir, static_cast<double>(space.available) / 1e6, need / 1e6));
  Runner runner(std::move(sys), config, opt);
  runner.start_fresh(from_state);
  return runner.loop();
}

// Whether the run directory's run.json records a finished run.
static bool recorded_finished(const fs::path& dir) {
  std::ifstream in(dir / "run.json");
  if (!in) return false;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("finished", false);
}

RunResult resume_run(const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const fs::path dir(opt.out_dir);
  const auto candidates = list_checkpoints(dir);
  if (candidates.empty())
    throw InputError(fmt::format("cannot resume: '{}' has no checkpoints (looked in {})",
                                 opt.out_dir, (dir / "checkpoints").string()));
  std::string problems;
  for (const auto& path : candidates) {
    try {
      const std::string bytes = read_file(path.string());
      Config config =
          Config::from_string(checkpoint_case_text(bytes, path.string()), path.string());
      for (const auto& s : opt.resume_sets) {
        const std::string key = s.substr(0, s.find('='));
        if (!resume_may_change(key))
          throw InputError(fmt::format(
              "--set {} cannot be used with --resume: it would change the run; allowed on "
              "resume: simulation.end_time, output.progress_interval, checkpoint.*, steady.*, "
              "analysis.* (except save_frames, frame_precision, frame_compression, vtu_fields)",
              key));
        config.set(s);
      }
      System sys;
      sys.model = build_model(config);
      CheckpointMeta meta;
      decode_checkpoint(bytes, path.string(), sys, meta);
      sys.restore();
      // a run that finished (run.json says so) and whose last checkpoint is its end: its files
      // stand as they are (a longer end time goes on; `wetdem analyze` analyses it again). One
      // stopped between its last checkpoint and run.json runs its zero steps to finish.
      if (sys.step >= static_cast<std::uint64_t>(std::llround(sys.model.end_time / sys.model.dt)) &&
          recorded_finished(dir)) {
        if (opt.team == nullptr || opt.team->rank() == 0)
          std::fprintf(stderr,
                       "wetdem: %s is at its end time already (t = %g s, step %llu): nothing to "
                       "run, no file changed. To go on: --set simulation.end_time=T (> %g); to "
                       "analyse it again: wetdem analyze %s\n",
                       opt.out_dir.c_str(), sys.time, static_cast<unsigned long long>(sys.step),
                       sys.model.end_time, opt.out_dir.c_str());
        RunResult done;
        done.nothing_to_run = true;
        done.particles = sys.particles.size();
        done.ended_at = sys.time;
        return done;
      }
      if (opt.team != nullptr) check_on_ranks(sys, *opt.team);
      if (opt.team != nullptr && opt.team->rank() != 0) return follow_team(sys, *opt.team);
      if (!problems.empty()) std::fprintf(stderr, "wetdem: %s", problems.c_str());
      prepare_directory(opt.out_dir);
      Runner runner(std::move(sys), config, opt);
      runner.start_resumed(meta, path.string());
      return runner.loop();
    } catch (const RunError& e) {
      if (std::string(e.what()).rfind("checkpoint '", 0) != 0) throw;
      problems += fmt::format("skipping {}\n", e.what());
    }
  }
  throw RunError(
      fmt::format("cannot resume from '{}': no valid checkpoint.\n{}", opt.out_dir, problems));
}

}  // namespace wetdem
