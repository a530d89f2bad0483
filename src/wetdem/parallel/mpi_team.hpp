// RankTeam with MPI (parallel/rank_team.hpp): slabs of space (parallel/slabs.hpp), re-cut at
// every list build from a histogram of the particles; at a build each rank hands its owned
// particles, with their pair and wall records (parallel/state_packet.hpp), to the ranks that
// own or hold them now (all to all); after each step the ghosts take their owners' state
// (positions, velocities, forces, torques, films), neighbour to neighbour. Every rank computes
// the pairs of its owned particles with their ghosts itself, so no force travels back, and the
// sums over a particle's pairs run in the one order of the run: the bits of one rank.
// Not yet on several ranks (refused with a message): periodic boundaries, the outlet and
// pouring.
#pragma once

#include <mpi.h>

#include <memory>

#include "wetdem/parallel/rank_team.hpp"

namespace wetdem {

// The team of `comm` (MPI initialised by the caller).
std::unique_ptr<RankTeam> make_mpi_team(MPI_Comm comm);

}  // namespace wetdem
