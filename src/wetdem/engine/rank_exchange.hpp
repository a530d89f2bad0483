// What a System asks of the other ranks when it is one part of a domain decomposition
// (parallel/mpi_team.hpp implements it with MPI; a run on one rank has none). The System calls
// it at fixed points of its step, every rank at the same step, so that each rank's part of the
// state stays the part of the one-rank state that it owns, plus its ghosts, bit for bit.
#pragma once

#include <cstddef>

#include "wetdem/neighbor/linked_cells.hpp"

namespace wetdem {

class System;
struct Particles;

class RankExchange {
 public:
  virtual ~RankExchange() = default;
  // The largest of `local` over the ranks (the displacement that decides a list build, the
  // largest radius).
  virtual double max_over_ranks(double local) = 0;
  // The grid of the whole cloud for a re-sort (make_grid of every rank's owned particles).
  virtual CellGrid sort_grid(const System& s, double min_cell) = 0;
  // At a list build, before the search: hands each owned particle (with its pairs' and wall
  // entries' records) to the rank that owns it now and to those that hold it as a ghost; leaves
  // `s` with its new particles in the one order and its pair and wall tables (in the new
  // indices) as the old tables of the build.
  virtual void migrate(System& s) = 0;
  // At the end of a list build (the particles in their final order).
  virtual void after_rebuild(System& s) = 0;
  // Step 5, the bridge stage, in place of System::bridge_stage: the formations and ruptures of
  // every rank in their one order.
  virtual void bridge_stage(System& s) = 0;
  // At the end of every step: the ghosts take their owners' state.
  virtual void after_step(System& s) = 0;
};

}  // namespace wetdem
