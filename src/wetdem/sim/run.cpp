#include "wetdem/sim/run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "wetdem/core/error.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/io/vtu.hpp"
#include "wetdem/sim/setup.hpp"

namespace fs = std::filesystem;

namespace wetdem {

namespace {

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

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

void prepare_directory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "snapshots", ec);
  if (ec)
    throw InputError(fmt::format("the output directory '{}' cannot be created: {}", dir, ec.message()));
  const fs::path probe = fs::path(dir) / ".wetdem_write_test";
  {
    std::ofstream out(probe);
    out << "ok\n";
    out.flush();
    if (!out)
      throw InputError(fmt::format("the output directory '{}' is not writable: {}", dir,
                                   std::strerror(errno)));
  }
  fs::remove(probe, ec);
}

}  // namespace

std::string timeseries_header(bool liquid) {
  std::string h =
      "time,kinetic_energy,contacts,rotational_energy,wall_contacts,pairs,max_speed,drum_angle";
  if (liquid) h += ",film_volume,bridge_volume,liquid_total,liquid_error,bridges,empty_contacts";
  return h + "\n";
}

std::string timeseries_row(const Diagnostics& d, double drum_angle, bool liquid) {
  std::string r = fmt::format("{},{},{},{},{},{},{},{}", d.time, d.kinetic_energy, d.contacts,
                              d.rotational_energy, d.wall_contacts, d.pairs, d.max_speed, drum_angle);
  if (liquid)
    r += fmt::format(",{},{},{},{},{},{}", d.film_volume, d.bridge_volume, d.liquid_total,
                     d.liquid_error, d.bridges, d.empty_contacts);
  return r + "\n";
}

RunResult run_case(const Config& config, const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  System sys = build_system(config);  // validates everything before a file is touched
  prepare_directory(opt.out_dir);
  const fs::path dir(opt.out_dir);
  Log log((dir / "wetdem.log").string());
  const Model& m = sys.model;
  const bool liquid = m.liquid.enabled;

  // the fully resolved case: any run can be repeated from it
  {
    Config resolved = config;
    if (config.get_string("particles.source") == "file") {
      fs::path f = config.get_string("particles.file");
      if (f.is_relative()) f = fs::absolute(fs::path(config.base_dir()) / f);
      resolved.set("particles.file=" + fmt::format("\"{}\"", f.string()));
    }
    write_file_atomic((dir / "case.toml").string(),
                      "# resolved by wetdem: every key of the run\n" + resolved.to_string(false));
  }

  const auto steps_total = static_cast<std::uint64_t>(std::llround(m.end_time / m.dt));
  const auto every = std::max<std::uint64_t>(1, std::llround(m.output.interval / m.dt));
  const auto vtu_every =
      m.output.vtu_interval > 0 ? std::max<std::uint64_t>(1, std::llround(m.output.vtu_interval / m.dt)) : 0;
  log("wetdem {} | {} particles, {} walls, {} | dt = {:.4g} s = {:.3f} t_c, end {} s ({} steps), "
      "{} threads",
      "0.1.0", sys.particles.size(), m.walls.size(), liquid ? "wet" : "dry", m.dt,
      m.derived.dt_over_tc, m.end_time, steps_total, omp_get_max_threads());
  if (!opt.command_line.empty()) log.file_only("command: " + opt.command_line);
  for (const auto& w : m.warnings) log("warning: {}", w);

  sys.initialize();

  std::ofstream ts((dir / "timeseries.csv").string(), std::ios::trunc);
  ts << timeseries_header(liquid);
  PvdSeries pvd_particles((dir / "particles.pvd").string());
  PvdSeries pvd_contacts((dir / "contacts.pvd").string());
  std::uint64_t snapshot = 0;
  auto write_outputs = [&]() {
    const Diagnostics d = sys.diagnostics();
    ts << timeseries_row(d, m.drum.angle(sys.time), liquid);
    ts.flush();
    if (!ts) throw RunError(fmt::format("writing '{}' failed (disk full?)", (dir / "timeseries.csv").string()));
    if (vtu_every && sys.step % vtu_every == 0) {
      const std::string pname = fmt::format("snapshots/particles_{:06}.vtu", snapshot);
      write_vtu((dir / pname).string(), particle_mesh(sys));
      pvd_particles.add(sys.time, pname);
      if (m.output.contacts) {
        const std::string cname = fmt::format("snapshots/contacts_{:06}.vtu", snapshot);
        write_vtu((dir / cname).string(), contact_mesh(sys));
        pvd_contacts.add(sys.time, cname);
      }
      ++snapshot;
    }
  };
  write_outputs();

  const bool tty = opt.progress && isatty(fileno(stderr));
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_report = t0;
  const std::uint64_t step0 = sys.step;
  while (sys.step < steps_total) {
    sys.advance();
    if (sys.step % every == 0 || sys.step == steps_total) write_outputs();
    if (opt.progress && (sys.step % 200 == 0 || sys.step == steps_total)) {
      const auto now = clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if ((tty && since > 0.25) || since >= m.output.progress_interval || sys.step == steps_total) {
        last_report = now;
        const double el = std::chrono::duration<double>(now - t0).count();
        const double done = static_cast<double>(sys.step - step0);
        const double rate = done / std::max(el, 1e-9);
        const double eta = static_cast<double>(steps_total - sys.step) / std::max(rate, 1e-9);
        const double frac = static_cast<double>(sys.step) / static_cast<double>(steps_total);
        const double nsps = el * 1e9 / std::max(done * static_cast<double>(sys.particles.size()), 1.0);
        if (tty) {
          const int width = 30;
          const int fill = static_cast<int>(frac * width);
          std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.3f / %.3f s  %.0f ns/particle-step  ETA %s   ",
                       std::string(static_cast<std::size_t>(fill), '#').c_str(),
                       std::string(static_cast<std::size_t>(width - fill), '.').c_str(), 100 * frac,
                       sys.time, m.end_time, nsps, duration(eta).c_str());
          if (sys.step == steps_total) std::fprintf(stderr, "\n");
        } else {
          log("progress {:5.1f}%  t = {:.3f} / {:.3f} s  {:.0f} ns/particle-step  ETA {}", 100 * frac,
              sys.time, m.end_time, nsps, duration(eta));
        }
      }
    }
  }
  RunResult res;
  res.steps = sys.step - step0;
  res.particles = sys.particles.size();
  res.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  res.ns_per_particle_step =
      res.wall_seconds * 1e9 / std::max(1.0, static_cast<double>(res.steps) * static_cast<double>(res.particles));
  const Diagnostics d = sys.diagnostics();
  nlohmann::ordered_json j;
  j["version"] = "0.1.0";
  j["particles"] = res.particles;
  j["steps"] = res.steps;
  j["threads"] = omp_get_max_threads();
  j["wall_seconds"] = res.wall_seconds;
  j["ns_per_particle_step"] = res.ns_per_particle_step;
  j["time"] = sys.time;
  j["kinetic_energy"] = d.kinetic_energy;
  j["liquid_error"] = d.liquid_error;
  j["neighbour_rebuilds"] = sys.rebuilds;
  write_file_atomic((dir / "run.json").string(), j.dump(2) + "\n");
  log("done: {} steps in {} ({:.1f} ns per particle-step); results in {}", res.steps,
      duration(res.wall_seconds), res.ns_per_particle_step, opt.out_dir);
  return res;
}

}  // namespace wetdem
