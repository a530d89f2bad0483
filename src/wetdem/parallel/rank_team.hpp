// A run on several ranks, as the run loop (run/run.cpp) sees it: rank 0 runs the loop, writes
// every file and tells the other ranks what to do; they follow. Each rank steps its part of the
// state (parallel/slabs.hpp: its slab's particles and their ghosts); rank 0 gathers the whole
// state, as one rank would have it, bit for bit, for the outputs and checkpoints.
// The implementation with MPI is parallel/mpi_team.cpp (built where MPI is found).
#pragma once

#include <csignal>
#include <cstdint>
#include <string>

namespace wetdem {

class System;
struct Model;

// Why a run of `m` cannot go on several ranks yet (what is not built for them), or empty.
std::string not_on_ranks(const Model& m);

// What the ranks sent while they stepped (each: the largest over the ranks).
struct RankTraffic {
  int ranks = 1;
  double steps = 0, step_seconds = 0;  // steps taken, and their wall time [s]
  double communication_seconds = 0;    // of it in blocking MPI calls, waits included [s]
  double messages_per_step = 0;        // point-to-point messages sent (the ghosts)
  double collectives_per_step = 0;     // collective calls (reductions, all-to-all, all-gathers)
  double bytes_per_step = 0;           // bytes sent
};

class RankTeam {
 public:
  virtual ~RankTeam() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank, with the same whole state (built from the case, or read from a checkpoint):
  // takes its part of it.
  virtual void attach(const System& whole) = 0;
  // Rank 0: every rank steps `count` steps; `whole` gets the time and step (not the state).
  // Returns the stop signal seen on any rank (SIGINT, SIGTERM; 0 none). Throws RunError where
  // a rank's step failed (the same on every rank).
  virtual int advance(System& whole, std::uint64_t count, int stop_signal) = 0;
  // Rank 0: the whole state, gathered from the ranks, into `whole`.
  virtual void gather(System& whole) = 0;
  // Rank 0: what the ranks sent, since they attached.
  virtual RankTraffic traffic() = 0;
  // Rank 0: the run is over (failed: it ended with an error); the other ranks return from follow.
  virtual void finish(bool failed) = 0;
  // The other ranks: do what rank 0 says until it finishes; returns whether the run failed.
  virtual bool follow(const volatile std::sig_atomic_t* stop) = 0;
};

}  // namespace wetdem
