// A run of a case: the output directory, the time loop with its output schedule, progress and
// the log. Output times are whole numbers of steps, so a run is the same however it is split.
#pragma once

#include <string>

#include "wetdem/sim/config.hpp"
#include "wetdem/sim/system.hpp"

namespace wetdem {

struct RunOptions {
  std::string out_dir = "out";
  int threads = 0;        // 0 = all cores
  bool progress = true;   // progress bar / lines on stderr
  std::string command_line;
};

struct RunResult {
  std::uint64_t steps = 0;
  double wall_seconds = 0.0;
  double ns_per_particle_step = 0.0;
  std::size_t particles = 0;
};

// Runs the case to its end time, writing every output into options.out_dir. Throws InputError
// (bad case, unusable directory, before any step) or RunError (blow-up, failed write; files
// written so far are kept).
RunResult run_case(const Config& config, const RunOptions& options);

// The header and one row of timeseries.csv.
std::string timeseries_header(bool liquid);
std::string timeseries_row(const Diagnostics& d, double drum_angle, bool liquid);

}  // namespace wetdem
