// System: the state of a run (particles, contact table, walls, time) and one time step in the
// MercuryDPM order of SPEC section 3:
//   1 kick-drift; 2 neighbour/contact update (records with bridges are carried); 3 forces (contact,
//   friction, capillary with the bridge state of the previous step); 4 kick; 5 bridge stage.
// Every loop writes only its own slots and sums in a fixed order, so the trajectory is bitwise the
// same for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/contact/contact_table.hpp"
#include "wetdem/sim/model.hpp"
#include "wetdem/state/particles.hpp"

namespace wetdem {

// Loops over fewer items than this run on one thread: forking costs more than it saves, and the
// results are the same bits either way.
inline constexpr std::size_t parallel_threshold = 1024;

struct Diagnostics {
  double time = 0;
  double kinetic_energy = 0;     // sum 1/2 m v^2 [J]
  double rotational_energy = 0;  // sum 1/2 I w^2 [J]
  std::int64_t contacts = 0;     // touching particle-particle and particle-wall pairs
  std::int64_t wall_contacts = 0;
  std::int64_t pairs = 0;  // pairs in the Verlet list
  double max_speed = 0;    // [m/s]
  double film_volume = 0, bridge_volume = 0, liquid_total = 0, liquid_error = 0;  // [m^3], [-]
  std::int64_t bridges = 0, empty_contacts = 0;
};

// Wall time spent in each stage of the step [s], summed while System::profile is on.
struct StageTimes {
  double kick_drift = 0, neighbors = 0, force_pass = 0, bridge_stage = 0;
  std::uint64_t steps = 0;
};

// A formation or rupture candidate of the bridge stage, ordered by the ids of its two bodies.
struct BridgeEvent {
  std::uint64_t key_a, key_b;
  std::uint32_t index;  // pair index, or particle * walls + wall
  bool wall;
};

class System {
 public:
  Model model;
  Particles particles;
  PairTable pairs;
  WallTable wall_table;
  double time = 0.0;
  std::uint64_t step = 0;
  std::uint64_t rebuilds = 0;
  double initial_liquid = 0.0;  // sum V_f + sum V_b at the start [m^3]
  // Use the AVX-512 pair kernel where the processor has it (same bits as the portable one;
  // tests switch it off to compare). The environment variable WETDEM_SIMD=0 turns it off too.
  bool use_simd = true;
  static bool simd_available();
  // Particles per block of the force pass (System::force_pass). Any size gives the same bits;
  // tests make it small to cross many block boundaries.
  std::size_t force_block = 2048;
  // Pairs and wall entries from which the bridge stage finds its events on all threads (below,
  // a parallel region costs more than it saves). Any value gives the same bits; tests make it 0.
  std::size_t bridge_parallel_from = std::size_t{1} << 16;
  // Per-stage wall times (for `wetdem_bench --profile`); off by default.
  bool profile = false;
  StageTimes stage_times;

  // Builds the neighbour list and the forces of the initial state.
  void initialize();
  // After the state arrays were read from a checkpoint: checks them against the model and
  // prepares the walls; the list, forces and records are used as they were saved.
  void restore();
  // One time step. Throws RunError on a numeric blow-up (non-finite or too fast).
  // With `fuse_next` the step also takes the first half kick and the drift of the next step
  // inside its force pass (the same operations, so the same bits, one sweep fewer over the
  // particles): the state is then between steps (positions at step + 1, velocities at the half
  // step) until the next advance(). Only callers that do not look at the state before the next
  // advance() pass true; drifted() says whether the state is in between.
  void advance(bool fuse_next = false);
  bool drifted() const { return drifted_; }

  Diagnostics diagnostics() const;
  // Bytes held by the state arrays (particles, pair and wall tables), by their capacities.
  std::size_t memory_bytes() const;
  double liquid_total() const;
  // Sets the wall surface velocities for time t (drum at rest before t_rot).
  void update_walls(double t);

  // Stages, public for tests.
  void rebuild_neighbors(bool sort);
  void compute_forces();  // pair pass + particle pass, no kick

  struct KickResult {
    double max_speed2 = 0.0;
    bool finite = true;
    double displacement2 = 0.0;  // with drift: the largest squared displacement since the build
  };
  // Step 3 (+ 4 when kick): the pair kernel over every list pair (3a), then per particle gravity,
  // its walls and the fixed-order sums of its pair forces and torques (3b); with kick also the
  // second half kick; with drift also step 1 of the next step (kick and drift).
  KickResult force_pass(bool kick, bool drift = false);
  void bridge_stage();

 private:
  void check_blow_up() const;
  bool liquid_walls_ = false;
  bool drifted_ = false;      // advance(true): step 1 of the next step is done
  double drift_disp2_ = 0.0;  // its largest squared displacement since the list build
  // bridge-stage scratch: the events each thread found, and where the merge is in each
  std::vector<std::vector<BridgeEvent>> event_parts_;
  std::vector<std::size_t> event_next_;
  std::vector<double> wall_params_;  // force-pass scratch: the walls for the AVX-512 wall kernel
  // force-pass scratch, per thread: the particles that wait for the barrier, and a block's pairs
  // with a force and touching ones
  struct alignas(64) ForceScratch {  // (a cache line of its own: the threads write theirs)
    std::vector<std::uint32_t> waiting, with_force, touching;
    std::vector<double> torque;  // six columns (PairLists::torque)
    std::vector<Vec3> force;     // a block's pair forces between outputs (PairKernelData::force)
    std::vector<Vec3> particle_force;  // and its particles' forces, then torques (FinishData)
  };
  std::vector<ForceScratch> scratch_;
  std::vector<std::uint8_t> wait_flag_;  // per particle: gathered after the barrier
  struct LoadBalance {
    std::vector<double> seconds;  // per thread: time to the barrier in the last pass
    std::vector<double> share;    // cumulative pair fractions of the threads' ranges
    void prepare(std::size_t threads);
    void update();
  };
  LoadBalance balance_;
  std::vector<Vec3> pair_sums_;  // per particle: pair force and torque sums (zero between)
};

}  // namespace wetdem
