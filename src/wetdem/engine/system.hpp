// System: the state of a run (particles, contact table, walls, time) and one time step in the
// MercuryDPM order of SPEC section 3:
//   1 kick-drift; 2 neighbour/contact update (records with bridges are carried); 3 forces (contact,
//   friction, capillary with the bridge state of the previous step); 4 kick; 5 bridge stage.
// Every loop writes only its own slots and sums in a fixed order, so the trajectory is bitwise the
// same for any thread count.
#pragma once

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/contact/contact_table.hpp"
#include "wetdem/core/spin_barrier.hpp"
#include "wetdem/engine/model.hpp"
#include "wetdem/engine/pair_kernel.hpp"
#include "wetdem/engine/rank_exchange.hpp"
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
  // sum m v_x / sum m of the free particles: a layer flow's depth-averaged velocity U [m/s]
  double mean_velocity_x = 0;
};

// Wall time spent in each stage of the step [s], summed while System::profile is on.
struct StageTimes {
  double kick_drift = 0, neighbors = 0, force_pass = 0, bridge_stage = 0;
  std::uint64_t steps = 0;
};

// A particle that left through the outlet (or was put back at the top), for outflow.csv.
struct OutflowEvent {
  double time = 0;
  std::uint32_t id = 0;
  double mass = 0, liquid = 0;  // [kg], [m^3] (the liquid that left with it, or that it took)
  Vec3 position, velocity;      // where it left, and how fast
  bool reinserted = false;
};

// A formation or rupture candidate of the bridge stage, ordered by the ids of its two bodies
// (key_a < key_b; a wall's id is 2^32 + its index), then, for the several contacts of a particle
// with one mesh wall, by the contact's feature (key_c: mesh_feature_key, faces before edges before
// vertices, each by its index in the mesh; 0 for other walls and pairs).
struct BridgeEvent {
  std::uint64_t key_a, key_b;
  std::uint32_t index;  // pair index, or wall-table entry
  std::uint32_t key_c;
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
  // what left through the outlet (outflow.*): the liquid audit is initial = now + removed
  double removed_liquid = 0.0, removed_mass = 0.0;  // [m^3], [kg]
  std::uint64_t removed_count = 0, reinserted_count = 0;
  // pouring (pour.*): how many were poured, and the id of the first (ids after the setup's);
  // their liquid is added to initial_liquid (the audit's "everything that came in")
  std::uint64_t poured_count = 0;
  std::uint32_t pour_first_id = 0;
  std::vector<OutflowEvent> outflow_events;  // since the caller last took them
  // Mesh walls (contact/contact_table.hpp, WallTable): the touching contacts that found no free
  // slot in their pass (each had no force in it) since the start of this session, and whether
  // one did in the last pass, which makes the next step build the list (kept in checkpoints).
  std::uint64_t mesh_slot_overflows = 0;
  bool mesh_rebuild_due = false;
  // The servo walls' state (walls/wall_motion.hpp, WallServo), one per wall with a servo in the
  // order of model.walls (kept in checkpoints).
  std::vector<ServoState> servo_states;
  // Use the vector kernels (engine/pair_kernel_simd.cpp, on the target of core/simd.hpp; same
  // bits as the portable ones; tests switch them off to compare). WETDEM_SIMD=scalar turns them
  // off for the whole process.
  bool use_simd = true;
  static bool simd_available();
  // The kernels this model runs: the vector target's name (core/simd.hpp), or "portable" with
  // the reason (WETDEM_SIMD=scalar, no vector unit), and which walls run the portable loop.
  std::string kernels() const;
  // Particles per block of the force pass (System::force_pass). Any size gives the same bits;
  // tests make it small to cross many block boundaries.
  std::size_t force_block = 2048;
  // Pairs and wall entries from which the bridge stage finds its events on all threads (below,
  // a parallel region costs more than it saves). Any value gives the same bits; tests make it 0.
  std::size_t bridge_parallel_from = std::size_t{1} << 16;
  // A domain decomposition's other ranks (parallel/mpi_team.hpp), or none: this System is then
  // one rank's part of the run (its owned particles and their ghosts), stepped one unfused step
  // at a time, and asks them at each list build and after each step (engine/rank_exchange.hpp).
  RankExchange* ranks = nullptr;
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
  // `count` steps, every one but the last fused (as advance(true)), so the state can be looked
  // at after it: the same bits as advance(k + 1 < count) for k < count. It ends early, after a
  // step that is not fused, once `*stop` is nonzero; returns the steps taken. On more than one
  // thread the steps between list rebuilds run in one parallel region (System::team_steps):
  // starting a region costs about 3 us here (two system calls), two spinning barriers 0.4 us.
  std::uint64_t advance_many(std::uint64_t count, const volatile std::sig_atomic_t* stop = nullptr);

  Diagnostics diagnostics() const;
  // Bytes held by the state arrays (particles, pair and wall tables), by their capacities.
  std::size_t memory_bytes() const;
  double liquid_total() const;
  // Sets the wall surface velocities for time t (drum at rest before t_rot).
  void update_walls(double t);
  // A step of the servo walls: each one's speed from its load in the last force pass, and its
  // displacement by a step at that speed (before update_walls puts it there); and their loads,
  // measured after each pass.
  void update_servos();
  void measure_servo_loads();

  // Stages, public for tests.
  void rebuild_neighbors(bool sort);
  // The pair table's image shifts for the positions now (periodic boundaries; else none).
  void set_image_shifts();
  // Step 2's outlet (outflow.*): the particles in the outlet leave (their bridges given up as
  // OutflowModel says) or are put back; returns the old indices of those that stay, ascending.
  // Called by rebuild_neighbors.
  std::vector<std::uint32_t> apply_outflow();
  // Step 2's pouring (pour.*): appends the particles due by now that find a free place; returns
  // how many. Called by rebuild_neighbors, after the outlet.
  std::size_t apply_pour();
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
  // The bridge stage in two halves, for a domain decomposition (RankExchange::bridge_stage):
  // every formation and rupture candidate of this System's tables, in the order in which the
  // stage serves them; and the stage's application of such events, one by one in that order.
  std::vector<BridgeEvent> bridge_events();
  void apply_events(const std::vector<BridgeEvent>& events);

 private:
  // The parts of force_pass: the serial preparation, then each thread's share (the threads of
  // a region of the pass's own or of team_steps), whose results the caller combines.
  struct alignas(64) PassPart {  // (a cache line of its own: the threads write theirs)
    double max_speed2 = 0.0, displacement2 = 0.0;
    std::uint64_t not_finite = 0;
    // the thread's pairs [pair_begin, pair_end) and wall entries [wall_begin, wall_end): the
    // rows of its particles, whose flags it set
    std::size_t pair_begin = 0, pair_end = 0, wall_begin = 0, wall_end = 0;
    std::size_t range[2] = {0, 0};    // its particles [range[0], range[1])
    std::uint64_t mesh_overflow = 0;  // touching mesh contacts without a slot (WallTable)
  };
  void note_mesh_overflow(std::uint64_t contacts) {
    mesh_slot_overflows += contacts;
    if (contacts > 0) mesh_rebuild_due = true;
  }
  bool simd_pass() const;  // the vector kernels, for this model and processor
  // bodies_as_before: no one can have changed radii, masses or gravity since the last pass
  // (team_steps)
  void prepare_force_pass(bool bodies_as_before = false);
  PassPart force_pass_part(bool kick, bool drift);
  // The parts of bridge_stage: each thread finds the events of its chunk of the tables (pairs
  // [k0, k1), wall entries [w0, w1)), then they are applied in order on one thread
  // (apply_bridge_events), or in team_steps, where the chunks are the threads' particles
  // `range`, on all threads (apply_bridge_events_team, called by every thread).
  struct BridgeScratch;
  void prepare_bridge_events(std::size_t threads);
  void find_bridge_events(std::size_t t, std::size_t k0, std::size_t k1, std::size_t w0,
                          std::size_t w1, const std::size_t* range = nullptr);
  void apply_bridge_events(std::size_t parts);
  void apply_bridge_events_team(std::size_t t, std::size_t threads);
  void apply_bridge_event(const BridgeEvent& e, BridgeScratch& scratch);
  void release_liquid(BridgeScratch& scratch, std::uint32_t p, double released,
                      std::int64_t skip_pair, std::int64_t skip_wall, bool with_walls);
  void check_liquid_kept(double liquid_before) const;  // (debug builds)
  // Steps 3 to 5 of advance() for a state that needs no kick-drift and no rebuild (drifted,
  // the list good): fused steps, up to `count` of them, in one parallel region, until one needs
  // a rebuild, is the last or `*stop` is set (the last step taken is then not fused).
  std::uint64_t team_steps(std::uint64_t count, const volatile std::sig_atomic_t* stop);
  // Throws RunError for a pass that made a velocity non-finite or too fast.
  void check_kick(const KickResult& k) const;
  bool rebuild_due(double displacement2) const {
    return displacement2 > 0.25 * model.skin * model.skin || mesh_rebuild_due ||
           (model.pour.enabled && pour_due_now()) ||
           (model.wall_rebuild_every > 0 && step % model.wall_rebuild_every == 0);
  }
  // A particle of the pour fell due since the last step (from the time and the count alone, so
  // a resumed run rebuilds at the same steps).
  bool pour_due_now() const;
  void check_blow_up() const;
  bool liquid_walls_ = false;
  bool drifted_ = false;      // advance(true): step 1 of the next step is done
  double drift_disp2_ = 0.0;  // its largest squared displacement since the list build
  // bridge-stage scratch, per thread (kept between steps: no allocation per step)
  struct alignas(64) BridgeScratch {
    std::vector<BridgeEvent> events;    // those it found (team_steps: those local to its range)
    std::vector<BridgeEvent> cross;     // team_steps: those that reach beyond its range
    std::vector<BridgeEvent> crossing;  // team_steps: every thread's cross events, merged
    std::vector<std::uint32_t> share_pairs, share_walls;  // a rupture's receiving bridges
    std::vector<ShareReceiver> share_receivers;           // and what the rule sees of them
  };
  std::vector<BridgeScratch> bridge_scratch_;
  std::vector<std::size_t> event_next_;  // where the merge of the threads' events is in each
  std::vector<double> wall_params_;      // force-pass scratch: the walls for the vector wall kernel
  // several species: the numbers of each species pair and of each species at the walls, as the
  // kernels read them (SpeciesTypes; prepare_species_types)
  std::vector<lanes::PairLawParams> pair_type_laws_, wall_type_laws_;
  std::vector<double> pair_type_numbers_, wall_type_numbers_;
  void prepare_species_types();
  // The bridge law of pair k and of wall entry s: the run's, or with several species that of
  // the pair's species (LiquidModel::species_pair_laws, species_wall_laws).
  const BridgeLaw& pair_bridge_law_of(std::size_t k) const {
    const auto s = static_cast<std::uint32_t>(model.species.size());
    if (s <= 1 || model.liquid.species_pair_laws.empty()) return model.liquid.pair_law;
    return model.liquid.species_pair_laws[s * particles.species[pairs.first[k]] +
                                          particles.species[pairs.second[k]]];
  }
  const BridgeLaw& wall_bridge_law_of(std::size_t s) const {
    const std::uint32_t w = wall_table.wall[s];
    if (model.species.size() <= 1 || model.liquid.species_wall_laws.empty())
      return model.walls[w].bridge_law;
    return model.liquid
        .species_wall_laws[model.walls.size() * particles.species[wall_table.particle[s]] + w];
  }
  SpeciesTypes species_types(bool pairs_of_particles) const;
  bool other_wall_shapes_ = false;    // an orifice, cone or box (WallKernelData::other_shapes)
  double pass_uniform_radius_ = 0.0;  // the radius of all particles, or 0 (PairKernelData)
  bool pass_uniform_mass_ = false;    // all particles of one mass, whose weight is pass_weight_
  Vec3 pass_weight_;
  std::vector<PassPart> pass_parts_;  // per thread, in team_steps
  SpinBarrier pass_barrier_;          // (an omp barrier costs a system call here)
  // force-pass scratch, per thread: the pairs of a block with a force and the touching ones,
  // their torques and (between outputs) forces; one set for the blocks, one for the region
  // (force_pass_part)
  struct PairScratch {
    std::vector<std::uint32_t> with_force, touching;
    std::vector<double> torque;  // six columns (PairLists::torque)
    std::vector<Vec3> force;     // the pair forces between outputs (PairKernelData::force)
  };
  struct alignas(64) ForceScratch {  // (a cache line of its own: the threads write theirs)
    PairScratch block, region;
    std::vector<Vec3> particle_force;  // a block's particles' forces, then torques (FinishData)
    MeshMatchScratch mesh;             // the mesh walls' contacts of its particles
  };
  std::vector<ForceScratch> scratch_;
  // per thread: its region's terms for later threads' particles are in their sums (the pass's
  // number, pass_sequence_)
  std::vector<SpinFlag> region_ready_;
  std::uint64_t pass_sequence_ = 0;
  struct LoadBalance {
    std::vector<double> seconds;  // per thread: its time for its part of the last pass
    std::vector<double> share;    // cumulative pair fractions of the threads' ranges
    std::vector<double> speed;    // rebalance()'s scratch
    void prepare(std::size_t threads);
    void update();
    void rebalance(std::vector<double>& cumulative, const std::vector<double>& time);
  };
  LoadBalance balance_;
  std::vector<Vec3> pair_sums_;  // per particle: pair force and torque sums (zero between)
};

}  // namespace wetdem
