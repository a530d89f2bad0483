// wetdem: the command line. Thin: it reads options, builds a Config and calls the library.
//   wetdem run [CASE.toml] [--out DIR] [--set key=value ...] [--threads N]
//   wetdem info [CASE.toml] [--json] [--set key=value ...]
//   wetdem config
//   wetdem analyze DIR [--no-figures] [--python PATH]
//   wetdem study STUDY.toml [--out DIR] [--jobs N] [--threads N] | --check STUDY.toml
//   wetdem study --status DIR | --compact DIR
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "wetdem/analysis/analyze.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/build_info.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/core/simd.hpp"
#include "wetdem/run/info.hpp"
#include "wetdem/run/run.hpp"
#include "wetdem/scene/setup.hpp"
#include "wetdem/study/scheduler.hpp"
#ifdef WETDEM_MPI
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <thread>

#include "wetdem/parallel/mpi_team.hpp"
#endif

namespace {

#ifdef WETDEM_MPI
// MPI for `wetdem run` launched by mpirun (or srun): initialised here, finalised at the end. A
// run that fails on a rank while the others wait ends them all (MPI_Abort) with its exit code.
class MpiSession {
 public:
  MpiSession() {
    if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMI_SIZE") == nullptr &&
        std::getenv("PMIX_RANK") == nullptr)
      return;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    on_ = true;
  }
  ~MpiSession() {
    if (on_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  [[noreturn]] void abort(int code) const {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
  }

 private:
  bool on_ = false;
  int rank_ = 0, size_ = 1;
};
MpiSession* g_mpi = nullptr;
#endif

// The exit code of a failed command; on several ranks the failure ends every rank, and only
// rank 0 says why where all ranks found the same (`same_everywhere`: a bad case).
int failed(int code, const char* what, const char* message, bool same_everywhere) {
#ifdef WETDEM_MPI
  if (g_mpi != nullptr && g_mpi->size() > 1) {
    if (g_mpi->rank() == 0 || !same_everywhere)
      std::fprintf(stderr, "wetdem: %s%s\n", what, message);
    std::fflush(stderr);
    // (the others leave the ending to rank 0, which says why first; an abort from them could
    // end it before it has)
    if (g_mpi->rank() != 0 && same_everywhere) std::this_thread::sleep_for(std::chrono::seconds(5));
    g_mpi->abort(code);
  }
#endif
  (void)same_everywhere;
  std::fprintf(stderr, "wetdem: %s%s\n", what, message);
  return code;
}

int analyze(const std::string& dir, const wetdem::AnalyzeOptions& o) {
  const wetdem::AnalyzeResult r = wetdem::analyze_run(dir, o);
  if (!o.progress)
    for (const auto& n : r.notes) std::cout << "note: " << n << "\n";
  std::cout << fmt::format(
      "{}; summary {}/summary.json, data and figures in {}/analysis ({:.1f} s)\n",
      r.scene_line.empty()
          ? fmt::format("angle of repose {:.2f} +- {:.2f} deg", r.angle_mean, r.angle_std)
          : r.scene_line,
      dir, dir, r.seconds);
  return 0;
}

wetdem::Config load(const std::string& case_file, const std::vector<std::string>& sets) {
  wetdem::Config c = case_file.empty() ? wetdem::Config() : wetdem::Config::from_file(case_file);
  for (const auto& s : sets) c.set(s);
  return c;
}

int info(const wetdem::Config& c, bool json) {
  const wetdem::System s = wetdem::build_system(c);
  const auto& d = s.model.derived;
  const auto& m = s.model;
  nlohmann::ordered_json j = wetdem::derived_numbers(s);
  j.erase("warnings");
  std::string targets;
  for (const wetdem::SimdTarget t : wetdem::simd_targets())
    targets += (targets.empty() ? "" : ", ") + wetdem::simd_target_name(t);
  j["kernels"] = s.kernels();
  if (json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format(
      "particles            {}\n"
      "particle mass        {:.6g} kg (mean radius {:.6g} m)\n"
      "particle-particle    {}: k = {:.6g} N/m, gamma = {:.6g} kg/s, t_c = {:.6g} s\n"
      "particle-wall        {}: k = {:.6g} N/m, gamma = {:.6g} kg/s, t_c = {:.6g} s\n"
      "time step            dt = {:.6g} s = {:.3f} t_c\n"
      "neighbour range      skin {:.4g} m beyond contact (bridges carried to their rupture)\n"
      "kernels              {}\n"
      "vector targets       {} (this processor; WETDEM_SIMD chooses)\n",
      s.particles.size(), d.particle_mass, d.particle_radius, d.contact_law_pp, d.stiffness_pp,
      d.damping_pp, d.collision_time_pp, d.contact_law_pw, d.stiffness_pw, d.damping_pw,
      d.collision_time_pw, m.dt, d.dt_over_tc, d.neighbour_range, s.kernels(), targets);
  if (m.species.size() > 1) {
    // each species: its share of the particles, its material and its pairs' k and t_c
    std::vector<std::size_t> count(m.species.size(), 0);
    for (const std::uint8_t a : s.particles.species) ++count[a];
    for (std::size_t a = 0; a < m.species.size(); ++a) {
      const wetdem::SpeciesModel& sp = m.species[a];
      std::cout << fmt::format(
          "species {:<12} {} particles; rho = {:.6g} kg/m^3, r = {:.6g} m, Y = {:.6g} Pa, e = "
          "{:.4g}, mu_s = {:.4g}\n",
          sp.name, count[a], sp.density, sp.radius, sp.youngs_modulus, sp.restitution,
          sp.friction_static);
    }
    for (std::size_t a = 0; a < m.species.size(); ++a)
      for (std::size_t b = a; b < m.species.size(); ++b) {
        const wetdem::ContactParams& p = m.species_pairs[m.species.size() * a + b];
        std::cout << fmt::format(
            "  pair {}-{}: mu_s = {:.4g}, mu_d = {:.4g}{}\n", m.species[a].name, m.species[b].name,
            p.friction_static, p.friction_dynamic,
            p.law == 0
                ? fmt::format(", k = {:.6g} N/m, gamma = {:.6g} kg/s", p.stiffness, p.damping)
                : "");
      }
  }
  for (const wetdem::Wall& w : m.walls)
    if (w.top_speed > 0.0)
      std::cout << fmt::format(
          "moving wall {:<8} up to {:.4g} m/s{} from t = {:.6g} s (the list built at least every "
          "{} steps)\n",
          w.name, w.top_speed,
          w.turns_with_drum  ? ", turning with the drum"
          : w.motion.turns() ? ", turning"
          : w.servo.on()     ? fmt::format(", a servo holding {:.4g} N", w.servo.force)
                             : std::string(),
          w.turns_with_drum ? m.drum.rotation_start : w.motion.start, m.wall_rebuild_every);
  for (int a = 0; a < 3; ++a)
    if (m.periodic.periodic[a])
      std::cout << fmt::format("periodic along {}     period [{:.6g}, {:.6g}) m\n",
                               static_cast<char>('x' + a), m.periodic.lower[a],
                               m.periodic.upper(a));
  if (m.drum.enabled)
    std::cout << fmt::format(
        "Froude number        Fr = {:.4f}\n"
        "expected fill height {:.4g} m above the drum's lowest point\n",
        d.froude, d.fill_height);
  if (m.liquid.enabled)
    std::cout << fmt::format(
        "bridge law           {}\n"
        "migration rule       {}\n"
        "maximum bridge volume V_max = {:.6g} m^3 ({:.4g} nl)\n"
        "initial film volume  {:.6g} m^3 ({:.4g} nl) per particle\n"
        "liquid in the run    {:.6g} m^3: {:.6g} m^3 in the initial films, {:.6g} m^3 poured\n"
        "capillary force max  F_max = {:.6g} N\n"
        "rupture distance max S_c(V_max) = {:.6g} m\n"
        "Bond number          Bo = {:.4g}\n"
        "capillary number     Ca = {:.4g} (v_r = 2 m/s)\n",
        m.liquid.bridge_law, m.liquid.migration_rule, d.v_max, d.v_max * 1e12,
        d.film_volume_initial, d.film_volume_initial * 1e12, d.liquid_initial + d.liquid_poured,
        d.liquid_initial, d.liquid_poured, d.capillary_force_max, d.rupture_distance_max, d.bond,
        d.capillary_number);
  for (const auto& w : m.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wetdem: discrete element simulation of wet granular flow with liquid migration"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "wetdem " + wetdem::build_description(),
                       "print the version and the commit it was built from, then exit");
  std::string case_file, out_dir = "out";
  std::vector<std::string> sets;
  int threads = 0;
  bool json = false, no_progress = false;

  auto* run = app.add_subcommand("run", "run a case (no case file: the thesis' rotating drum)");
  run->add_option("case", case_file, "case file (TOML)")->check(CLI::ExistingFile);
  run->add_option("--out,-o", out_dir, "output directory")->capture_default_str();
  run->add_option("--set,-s", sets, "override a case key: key=value (repeatable)");
  run->add_option("--threads,-t", threads, "threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_flag("--no-progress", no_progress, "no progress output");
  bool fixed_threads = false;
  run->add_flag("--fixed-threads", fixed_threads,
                "keep the thread count (by default a run falls back to one thread while that is "
                "faster, e.g. when another process shares the cores; the same bits either way)");
  bool no_analyze = false;
  run->add_flag(
      "--no-analyze", no_analyze,
      "do not analyze the run directory at the end (analysis.at_end; wetdem analyze DIR)");
  std::string from;
  run->add_option(
      "--from", from,
      "start from the state of another run: a checkpoint file, or a run directory's "
      "newest valid checkpoint (positions, velocities, contacts, bridges, films, time); "
      "the case gives everything else (time step, drum speed, liquid, walls, outputs)");
  std::string resume_dir;
  run->add_option("--resume", resume_dir,
                  "continue the run in DIR from its newest valid checkpoint (--set may change "
                  "simulation.end_time, output.progress_interval, checkpoint.*)");

  auto* inf = app.add_subcommand("info", "print the derived numbers of a case");
  inf->add_option("case", case_file, "case file (TOML)")->check(CLI::ExistingFile);
  inf->add_option("--set,-s", sets, "override a case key: key=value (repeatable)");
  inf->add_flag("--json", json, "machine-readable output");

  app.add_subcommand("config", "print the default case file with every key documented");

  std::string analyze_dir;
  wetdem::AnalyzeOptions analyze_opt;
  bool no_figures = false;
  auto* ana = app.add_subcommand(
      "analyze",
      "the thesis' analysis of a run directory: angle of repose, maps, bridge PDF, "
      "summary.json, figures");
  ana->add_option("dir", analyze_dir, "run directory (wetdem run --out DIR)")->required();
  ana->add_flag("--no-figures", no_figures, "write the data only, no PNG figures");
  ana->add_option("--python", analyze_opt.python, "Python 3 with matplotlib for the figures")
      ->capture_default_str();
  ana->add_flag("--no-progress", no_progress, "no progress output");

  std::string study_file, study_out, status_dir, compact_dir, check_file;
  int jobs = 1;
  auto* stu = app.add_subcommand(
      "study",
      "run a study: every point of a study file (cases/studies/*.toml) as a run directory "
      "DIR/points/<name>/, then DIR/study.csv and DIR/figures/; run again to continue it");
  stu->add_option("study", study_file, "study file (TOML)")->check(CLI::ExistingFile);
  stu->add_option("--out,-o", study_out, "study directory (default: studies/<study name>)");
  stu->add_option("--jobs,-j", jobs, "points run at once")->check(CLI::Range(1, 256));
  stu->add_option("--threads,-t", threads,
                  "threads per point (default: the study file's, else cores / jobs)")
      ->check(CLI::Range(0, 1024));
  int study_mpi = 0;
  stu->add_option("--mpi", study_mpi,
                  "run each point on this many MPI ranks (mpirun -np N; --threads per rank; the "
                  "same bits as one rank)")
      ->check(CLI::Range(1, 4096));
  stu->add_option("--check", check_file, "validate every point of a study file without running it")
      ->check(CLI::ExistingFile);
  stu->add_option("--status", status_dir, "print how far the study in DIR got");
  stu->add_option("--compact", compact_dir,
                  "strip the finished points of DIR to what its table and figures need");
  std::vector<std::string> study_points;
  stu->add_option("--points", study_points,
                  "run only the points whose names match these shell patterns (* ? [...]), in "
                  "this order; the others wait for another call")
      ->delimiter(',');
  bool table_only = false;
  stu->add_flag(
      "--table", table_only,
      "run nothing: write DIR/study.csv and DIR/figures/ from the points finished so far");
  stu->add_flag("--no-figures", no_figures, "write the data only, no PNG figures");
  stu->add_flag("--no-progress", no_progress, "no progress output");
  run->add_flag("--no-figures", no_figures, "analyze at the end without drawing PNG figures");

  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand("study")) {
      const int given =
          !study_file.empty() + !check_file.empty() + !status_dir.empty() + !compact_dir.empty();
      if (given != 1)
        throw wetdem::InputError(
            "wetdem study takes one of: STUDY.toml (run it), --check STUDY.toml, --status DIR, "
            "--compact DIR");
      if (!status_dir.empty()) {
        std::cout << wetdem::study_status(status_dir);
        return 0;
      }
      if (!compact_dir.empty()) {
        const auto freed = wetdem::compact_study(compact_dir);
        std::cout << fmt::format("compacted {}: {:.1f} MB freed\n", compact_dir,
                                 static_cast<double>(freed) / 1e6);
        return 0;
      }
      if (!check_file.empty()) {
        const wetdem::Study st = wetdem::load_study(check_file);
        wetdem::check_study(st);
        std::cout << fmt::format("{}: study '{}', {} points, all valid\n", check_file, st.name,
                                 st.points.size());
        return 0;
      }
      const wetdem::Study st = wetdem::load_study(study_file);
      wetdem::check_study(st);
      wetdem::StudyOptions so;
      so.out_dir = study_out;
      so.jobs = jobs;
      so.threads = threads;
      so.mpi_ranks = study_mpi;
      so.progress = !no_progress;
      so.figures = !no_figures;
      so.python = analyze_opt.python;
      so.table_only = table_only;
      so.points = study_points;
      return wetdem::run_study(st, so);
    }
    if (app.got_subcommand("config")) {
      std::cout << wetdem::Config().to_string(true);
      return 0;
    }
    if (app.got_subcommand("analyze")) {
      analyze_opt.figures = !no_figures;
      analyze_opt.progress = !no_progress;
      return analyze(analyze_dir, analyze_opt);
    }
    wetdem::RunOptions opt;
#ifdef WETDEM_MPI
    if (app.got_subcommand("run")) {
      static MpiSession mpi;  // (static: finalised after main's locals, at exit)
      static std::unique_ptr<wetdem::RankTeam> team;
      g_mpi = &mpi;
      if (mpi.size() > 1) {
        team = wetdem::make_mpi_team(MPI_COMM_WORLD);
        opt.team = team.get();
        if (mpi.rank() != 0) no_progress = true;
      }
    }
#endif
    opt.threads = threads;
    opt.adaptive_threads = !fixed_threads;
    opt.progress = !no_progress;
    for (int i = 0; i < argc; ++i) opt.command_line += (i ? " " : "") + std::string(argv[i]);
    wetdem::RunResult result;
    if (!from.empty() && !resume_dir.empty())
      throw wetdem::InputError("--from starts a new run, --resume continues one: give one of them");
    if (app.got_subcommand("run") && !resume_dir.empty()) {
      if (!case_file.empty())
        throw wetdem::InputError(
            "--resume takes the case from the run's checkpoint; give no case file with it");
      opt.out_dir = resume_dir;
      opt.resume = true;
      opt.resume_sets = sets;
      result = wetdem::resume_run(opt);
    } else {
      const wetdem::Config c = load(case_file, sets);
      if (app.got_subcommand("info")) return info(c, json);
      opt.out_dir = out_dir;
      opt.start_from = from;
      result = wetdem::run_case(c, opt);
    }
    if (result.interrupted_by != 0) return 128 + result.interrupted_by;
    if (result.nothing_to_run) return 0;
    if (opt.team != nullptr && opt.team->rank() != 0) return 0;  // (rank 0 analyses)
    if (!no_analyze && wetdem::analysis_at_end(opt.out_dir)) {
      try {
        analyze_opt.progress = !no_progress;
        analyze_opt.figures = !no_figures;
        analyze(opt.out_dir, analyze_opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr,
                     "wetdem: the run finished, but its analysis failed: %s\n(rerun it with: "
                     "wetdem analyze %s)\n",
                     e.what(), opt.out_dir.c_str());
        return 5;
      }
    }
    return 0;
  } catch (const wetdem::InputError& e) {
    return failed(2, "error: ", e.what(), true);
  } catch (const wetdem::RunError& e) {
    return failed(3, "run stopped: ", e.what(), false);
  } catch (const std::exception& e) {
    return failed(4, "internal error: ", e.what(), false);
  }
}
