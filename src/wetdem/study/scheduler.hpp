// Running a study: each point is an ordinary run directory DIR/points/<name>/, run by a child
// `wetdem run` (its own process and thread count; results never depend on either), at most
// `jobs` at a time. A second call skips finished points and resumes interrupted ones from their
// checkpoints; SIGINT or SIGTERM stops every running point with a checkpoint. At the end the
// study's table (DIR/study.csv; with replicates, DIR/study_replicates.csv too) and figures
// (DIR/figures/) are written.
#pragma once

#include <string>
#include <vector>

#include "wetdem/study/study.hpp"

namespace wetdem {

struct StudyOptions {
  std::string out_dir;  // empty: studies/<study name>
  int jobs = 1;         // points run at once
  int threads = 0;      // threads per point; 0: the study file's, else cores / jobs
  // Each point's run on this many MPI ranks (`mpirun -np R wetdem run ...`, mpirun from PATH;
  // docs/scaling.md), each rank of `threads` threads; 0: no mpirun. The bits are the same.
  int mpi_ranks = 0;
  bool progress = true;  // one progress line for the whole study on stderr
  bool figures = true;   // draw the points' and the study's figures
  std::string python = "/usr/bin/python3";
  std::string executable;   // the wetdem binary the points run with (default: this process)
  bool table_only = false;  // run nothing; write the table and figures of the finished points
  // Only the points whose names match one of these shell patterns (fnmatch: * ? [...]) run
  // this time, in the order of the first pattern each matches; empty: every point. A pattern
  // that matches no point is an InputError.
  std::vector<std::string> points;
};

// Runs every unfinished point; returns the exit status: 0 all finished, 1 a point failed,
// 128 + signal when stopped by a signal. Throws InputError before any point starts when the
// directory holds another study or a point's directory holds another case.
int run_study(const Study& study, const StudyOptions& options);

// The tables and figures of DIR again (study.csv, study_replicates.csv with replicates > 1,
// figures/), from what the points hold now.
void write_study_results(const Study& study, const std::string& dir, const StudyOptions& options);

// One line per point of the study in DIR: finished (angle of repose), how far a point got, or
// not started; returns the text.
std::string study_status(const std::string& dir);

// Strips the finished points of DIR to what study.csv and the figures need: summary.json,
// case.toml, run.json, wetdem.log, and gzipped timeseries.csv and analysis tables (maps.csv only
// of the points in [maps]); no snapshots, frames, checkpoints or per-point figures. Returns the
// bytes freed. A study continues from it.
std::uintmax_t compact_study(const std::string& dir);

// The study as its directory keeps it (DIR/study.toml with the original file's directory).
Study load_study_directory(const std::string& dir);

}  // namespace wetdem
