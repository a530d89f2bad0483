// A run of a case: the output directory, the time loop with its output schedule, checkpoints,
// signals, progress and the log. Output times are whole numbers of steps, so a run is the same
// however it is split by checkpoints and resumes.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "wetdem/case/config.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/parallel/rank_team.hpp"

namespace wetdem {

struct RunOptions {
  std::string out_dir = "out";
  int threads = 0;  // 0 = all cores
  // between calls of System::advance_many, fall back to one thread while it is faster (another
  // process on the cores; run/thread_governor.hpp), and come back; false: keep `threads`
  bool adaptive_threads = true;
  bool progress = true;  // progress bar / lines on stderr
  bool resume = false;   // continue the run in out_dir from its newest valid checkpoint
  std::vector<std::string> resume_sets;  // --set on resume (only keys that keep the run the same)
  // --from: a new run that starts from the state of another run's checkpoint (a file, or a run
  // directory's newest valid one) instead of the case's particles; the case gives the rest
  std::string start_from;
  std::string command_line;
  // A run on several ranks (mpirun; parallel/rank_team.hpp): rank 0 runs the loop and writes
  // every file, the others follow it. None: one rank.
  RankTeam* team = nullptr;
};

struct RunResult {
  std::uint64_t steps = 0;
  double wall_seconds = 0.0;
  double ns_per_particle_step = 0.0;
  std::size_t particles = 0;
  int interrupted_by = 0;  // signal number when SIGINT/SIGTERM stopped the run
  // what ended it: "end_time", "steady" (steady.*: a layer flow that stopped changing) or
  // "signal"; and the simulated time it ended at [s]
  std::string ended_by;
  double ended_at = 0.0;
  // a resumed run already at its end time: nothing was run and no file was touched
  bool nothing_to_run = false;
};

// Runs the case to its end time, writing every output into options.out_dir. Throws InputError
// (bad case, unusable directory: before any step) or RunError (blow-up, failed write; the files
// written so far and the last checkpoint are kept).
RunResult run_case(const Config& config, const RunOptions& options);
// Continues the run in options.out_dir from its newest valid checkpoint.
RunResult resume_run(const RunOptions& options);

// The header and one row of timeseries.csv; a layer flow's (flow_velocity) has the column
// depth_averaged_velocity (Diagnostics::mean_velocity_x) before the last.
// With several species and liquid: liquid_<name> columns before the last, the mean liquid per
// particle of each species [m^3] (its film and half of each of its bridges: the VTU's `liquid`),
// where the liquid goes (the more wettable, or the smaller beads).
std::string timeseries_header(bool liquid, bool flow_velocity = false,
                              const std::vector<std::string>& species = {});
// angle_of_repose [deg] (thesis 2.7.1) is the last column, NaN when there is no surface.
std::string timeseries_row(const Diagnostics& d, double drum_angle, bool liquid,
                           double angle_of_repose = std::numeric_limits<double>::quiet_NaN(),
                           bool flow_velocity = false,
                           const std::vector<double>& species_liquid = {});

// The case text a run of `config` writes to its case.toml (after one comment line): every key,
// a particle file's path made absolute. A study compares it with a point's directory.
std::string resolved_case_text(const Config& config);

// Keys that may change on resume: they do not change the trajectory.
bool resume_may_change(const std::string& key);

}  // namespace wetdem
