// wetdem_bench: the benchmark suite of docs/performance.md.
//
//   wetdem_bench [--cache DIR] [--steps N] [--repeats R] [--scaling] [--scaling-bed KIND]
//                [--min-particles N] [--max-particles N] [--rebuilds] [--flowing-time T]
//                [--case FILE]
//
// 1. The dry and the wet default drum (thesis Table 1, 25 RPM; wet: case 4, beta 0.6, C_D 0.5)
//    in steady flow, after settling and 1.5 s of rotation (t = 2 s). These states are simulated
//    once and cached as checkpoints in DIR (default: bench-cache in the build directory). From that
//    state, N steps are timed R times on 1 and on 2 threads; the median wall time gives ns per
//    particle-step. Also timed R times: two 1-thread runs side by side, which give the capacity
//    of two threads on this machine at the time (2.0: two cores of their own; see side_by_side),
//    the bound of the speed-up.
// 2. --scaling: larger drums of about 1e4, 1e5 and 1e6 particles: ns per particle-step (1 and 2
//    threads, or --threads N) and bytes per particle. Two series (--scaling-bed picks one):
//    drum: the flowing wet drum of 1. repeated along its axis in a longer drum (the same state
//    per particle at every size, the default drum itself the first row); lattice: drums scaled
//    in diameter and length around a dense lattice bed, just released.
//    With the machine's main-memory bandwidth (a triad a[i] = b[i] + s c[i] over 3 x 512 MB, best
//    of 5, on 1 and 2 threads), which bounds the largest drum.
// 3. --rebuilds: instead, the list build of the two drums part by part (rebuild_table).
// --case FILE: time FILE's case (a variant of the default drum: the mesh drum) from the same
// cached states.
// --flowing-time T: start from t = T instead of 2 s (cached beside; ctest's bench_smoke runs
// every part this way in seconds, so that the bench cannot break unseen).
// Prints a table in Markdown, ready for docs/performance.md.
#include <fmt/format.h>
#include <malloc.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "wetdem/case/config.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/scene/setup.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The median of a set of timings (the upper one of an even count).
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double resident_bytes() {
  malloc_trim(0);  // (memory freed but kept by the allocator is not the state's)
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// The peak resident memory (VmHWM) since the last restart_peak(), in bytes.
double peak_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  double kb = 0.0;
  while (in >> key) {
    if (key == "VmHWM:") {
      in >> kb;
      return kb * 1024.0;
    }
    in.ignore(4096, '\n');
  }
  rusage u{};  // (no /proc: the process's peak)
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

// Sets the peak to the resident memory now, after handing freed memory back (Linux: "5" to
// /proc/self/clear_refs): each drum's peak without what an earlier timing held.
void restart_peak() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

// --set KEY=VALUE: extra case keys for the timed runs (the cached settled states are shared, so
// only keys that leave a settled state valid make sense, such as neighbor.skin)
std::vector<std::string> g_settings;

Config drum_case(bool wet) {
  Config c;
  c.set("output.vtu_interval=0");
  if (!wet) c.set("liquid.enabled=false");
  return c;
}

// --species N: the timed runs with N species of the default material ([[species]] tables with no
// keys of their own): the kernels then take each pair's numbers from the table of the pair's type
// (engine/pair_kernel.hpp, SpeciesTypes), the cost of several species, in the bits of one (the
// cached state's particles are all of the first species; the numbers of every type are the same).
int g_species = 1;

// --case FILE: the timed runs are FILE's case (a variant of the default drum with the same
// number of walls, e.g. cases/mesh/drum_mesh_dry_25rpm.toml: its walls as meshes), started from
// the cached flowing state of the default drum, as `wetdem run FILE --from` it would be.
std::string g_case_file;

Config timed_case(bool wet) {
  if (!g_case_file.empty()) {
    Config c = Config::from_file(g_case_file);
    c.set("output.vtu_interval=0");
    if (!wet) c.set("liquid.enabled=false");
    for (const auto& s : g_settings) c.set(s);
    return c;
  }
  std::string species;
  for (int a = 0; g_species > 1 && a < g_species; ++a)
    species += fmt::format("[[species]]\nname = \"s{}\"\n", a);
  Config c = Config::from_string(species, "<bench --species>");
  c.set("output.vtu_interval=0");
  if (!wet) c.set("liquid.enabled=false");
  for (const auto& s : g_settings) c.set(s);
  return c;
}

// The drum state at t = flowing_time, simulated once and cached: the drum has turned for 1.5 s,
// the bed flows steadily and, wet, the bridges per particle have levelled off (3.8 at 2 s in the
// full default run, where the settled bed at 0.55 s had 1.0): the state a run spends its time in.
// (--flowing-time: another time, for a quick check that the bench runs; cached beside.)
constexpr double default_flowing_time = 2.0;
double flowing_time = default_flowing_time;

// A run re-sorts its particles every sort_interval-th list build, so the state it spends its time
// in is in the order of its neighbor.sort_order: the cached state (written by whichever build
// came first) is re-sorted that way before it is timed. Only the particles' order in memory
// changes (and the list, rebuilt at the same positions), not the physical state.
void sort_as_timed(System& s) {
  if (s.model.sort_interval > 0) s.rebuild_neighbors(true);
}

System settled_drum(bool wet, const std::string& cache) {
  const Config c = drum_case(wet);
  const std::string name = wet ? "wet" : "dry";
  const fs::path file =
      fs::path(cache) / (flowing_time == default_flowing_time
                             ? name + "_flowing.ckpt"
                             : fmt::format("{}_flowing_{}s.ckpt", name, flowing_time));
  System s;
  s.model = build_model(c);
  if (fs::exists(file)) {
    try {
      CheckpointMeta meta;
      decode_checkpoint(read_file(file.string()), file.string(), s, meta);
      s.restore();
    } catch (const std::exception& e) {  // an older format: settle again
      fmt::print(stderr, "{}\n", e.what());
      s = System{};
    }
    if (s.particles.size() > 0) {
      s.model = build_model(timed_case(wet));  // the settings were checked in main
      s.restore();
      sort_as_timed(s);
      return s;
    }
  }
  fmt::print(stderr, "running the {} drum to t = {} s (once; cached in {}) ...\n",
             wet ? "wet" : "dry", flowing_time, cache);
  s = build_system(c);
  s.initialize();
  const auto steps = static_cast<std::uint64_t>(std::llround(flowing_time / s.model.dt));
  s.advance_many(steps - s.step);
  fs::create_directories(cache);
  CheckpointMeta meta;
  meta.case_text = c.to_string(false);
  write_checkpoint_file(file.string(), encode_checkpoint(s, meta));
  s.model = build_model(timed_case(wet));
  s.restore();
  sort_as_timed(s);
  return s;
}

struct Timing {
  double ns_per_particle_step = 0;
};

bool g_profile = false;  // --profile: print the time per stage of each timing

// A digest of the whole state (its checkpoint encoding): equal digests, equal bits. Printed so that
// two builds can be checked bitwise against each other from the same cached start state.
std::size_t state_digest(const System& s) {
  return std::hash<std::string>{}(encode_checkpoint(s, CheckpointMeta{}));
}

// Median of `repeats` timings of `steps` steps, each from the same start state; `digest` gets
// the state digest after the steps (the bench stops if the repeats do not agree on it).
double time_steps(const System& start, int threads, std::uint64_t steps, int repeats,
                  std::size_t& digest) {
  omp_set_num_threads(threads);
  std::vector<double> ns;
  for (int r = 0; r < repeats; ++r) {
    System s = start;
    s.profile = g_profile;
    s.stage_times = {};
    rusage u0{};
    getrusage(RUSAGE_SELF, &u0);
    const double t0 = now();
    s.advance_many(steps);
    const double t1 = now();
    rusage u1{};
    getrusage(RUSAGE_SELF, &u1);
    const double per = 1e9 / (static_cast<double>(steps) * static_cast<double>(s.particles.size()));
    ns.push_back((t1 - t0) * per);
    if (g_profile) {
      const StageTimes& st = s.stage_times;
      fmt::print(stderr,
                 "  {} threads, ns/particle-step: kick-drift {:.1f}, neighbours {:.1f}, force pass "
                 "{:.1f}, bridge stage {:.1f}; list pairs/particle {:.2f}, wall entries/particle "
                 "{:.2f}, rebuilds {}, page faults/step "
                 "{:.0f}\n",
                 threads, st.kick_drift * per, st.neighbors * per, st.force_pass * per,
                 st.bridge_stage * per,
                 static_cast<double>(s.pairs.size()) / static_cast<double>(s.particles.size()),
                 static_cast<double>(s.wall_table.size()) / static_cast<double>(s.particles.size()),
                 s.rebuilds - start.rebuilds,
                 static_cast<double>(u1.ru_minflt - u0.ru_minflt) / static_cast<double>(steps));
    }
    const std::size_t h = state_digest(s);
    if (r > 0 && h != digest)
      throw std::runtime_error("two repeats of the same steps ended in different states");
    digest = h;
  }
  return median(ns);
}

// Two runs of the same steps side by side, one thread each (their own copies of the state, on
// two std::threads): the median over `repeats` of the slower one's ns per particle-step. What
// two threads can do at best on this machine at this moment, for this work: where the two
// cores share their caches, memory or (on a virtual machine) a physical core, the runs slow
// each other down and 2 t1 / t_side, the capacity, falls below 2.
double side_by_side(const System& start, std::uint64_t steps, int repeats) {
  std::vector<double> ns;
  for (int r = 0; r < repeats; ++r) {
    double seconds[2] = {0.0, 0.0};
    std::vector<System> copies(2, start);
    auto run = [&](int c) {
      omp_set_num_threads(1);
      System& s = copies[static_cast<std::size_t>(c)];
      const double t0 = now();
      s.advance_many(steps);
      seconds[c] = now() - t0;
    };
    std::thread other(run, 1);
    run(0);
    other.join();
    if (state_digest(copies[0]) != state_digest(copies[1]))
      throw std::runtime_error("two runs side by side ended in different states");
    ns.push_back(std::max(seconds[0], seconds[1]) * 1e9 /
                 (static_cast<double>(steps) * static_cast<double>(start.particles.size())));
  }
  return median(ns);
}

void drum_table(const std::string& cache, std::uint64_t steps, int repeats, const std::string& only,
                std::vector<int> threads) {
  const bool pair = threads.size() > 1;
  fmt::print(
      "| case | particles | contacts/particle | bridges/particle | 1 thread ns/particle-step | "
      "2 threads ns/particle-step | speed-up (rounds: lowest-highest) |{} peak memory |\n",
      pair ? " 2 runs side by side, ns/particle-step | capacity |" : "");
  fmt::print("|---|---|---|---|---|---|---|---|{}\n", pair ? "---|---|" : "");
  for (const bool wet : {false, true}) {
    if (!only.empty() && only != (wet ? "wet" : "dry")) continue;
    const System s = settled_drum(wet, cache);
    const Diagnostics d = s.diagnostics();
    const double n = static_cast<double>(s.particles.size());
    // the repeats of the three timings taken in turn (the machine's state drifts; the three
    // medians then come from the same minutes)
    restart_peak();
    std::vector<double> t1s, t2s, tss;
    std::size_t h1 = 0, h2 = 0;
    double peak = 0.0;
    for (int r = 0; r < repeats; ++r) {
      t1s.push_back(time_steps(s, threads[0], steps, 1, h1));
      if (!pair) continue;
      t2s.push_back(time_steps(s, threads[1], steps, 1, h2));
      if (h1 != h2)
        throw std::runtime_error(
            fmt::format("{} and {} threads ended in different states", threads[0], threads[1]));
      if (r == 0) peak = peak_bytes();  // (before the side-by-side runs and their two copies)
      tss.push_back(side_by_side(s, steps, 1));
    }
    if (!pair) peak = peak_bytes();
    const double t1 = median(t1s), t2 = pair ? median(t2s) : t1;
    // the speed-ups of the rounds, each from its two timings taken one after the other (the
    // machine's speed drifts between rounds): their range beside the ratio of the medians
    std::string rounds;
    if (pair && repeats > 1) {
      double lo = INFINITY, hi = 0.0;
      for (int r = 0; r < repeats; ++r) {
        lo = std::min(lo, t1s[static_cast<std::size_t>(r)] / t2s[static_cast<std::size_t>(r)]);
        hi = std::max(hi, t1s[static_cast<std::size_t>(r)] / t2s[static_cast<std::size_t>(r)]);
      }
      rounds = fmt::format(" ({:.2f}-{:.2f})", lo, hi);
    }
    fmt::print(stderr, "{} drum after {} steps: state digest {:016x}\n", wet ? "wet" : "dry", steps,
               h1);
    std::string side;
    if (pair) {
      const double ts = median(tss);
      side = fmt::format(" {:.1f} | {:.2f} |", ts, 2.0 * t1 / ts);
    }
    fmt::print("| {} drum | {} | {:.2f} | {:.2f} | {:.1f} | {:.1f} | {:.2f}{} |{} {:.0f} MB |\n",
               wet ? "wet" : "dry", s.particles.size(), static_cast<double>(d.contacts) / n,
               static_cast<double>(d.bridges) / n, t1, t2, t1 / t2, rounds, side, peak / 1e6);
    std::fflush(stdout);
  }
}

// --rebuilds: the list build of the flowing drums, part by part, in ms per build (median of
// `repeats` rounds of `builds` builds each) on each thread count: the linked-cell search, the
// pair table rebuilt in place, the wall table, and whole builds without and with the re-sort
// (System::rebuild_neighbors). Every build is from the same positions, so each part does the
// work of a real build (the same list, the same records).
void rebuild_table(const std::string& cache, int repeats, const std::string& only,
                   const std::vector<int>& threads) {
  constexpr int builds = 20;
  fmt::print(
      "\n| case | threads | search ms | pair table ms | wall table ms | build ms | sorted build "
      "ms |\n|---|---|---|---|---|---|---|\n");
  for (const bool wet : {false, true}) {
    if (!only.empty() && only != (wet ? "wet" : "dry")) continue;
    const System start = settled_drum(wet, cache);
    for (const int th : threads) {
      omp_set_num_threads(th);
      System s = start;
      std::vector<std::uint32_t> cand_start, partner;
      auto median_ms = [&](auto&& build) {
        std::vector<double> ms;
        for (int r = 0; r < repeats; ++r) {
          const double t0 = now();
          for (int b = 0; b < builds; ++b) build();
          ms.push_back((now() - t0) * 1e3 / builds);
        }
        return median(ms);
      };
      const double search = median_ms([&] {
        find_pairs(s.particles.position, s.particles.radius, s.model.skin, cand_start, partner);
      });
      const double table = median_ms(
          [&] { rebuild_pair_table_in_place(s.pairs, cand_start, partner, s.particles.size()); });
      std::vector<std::uint32_t> order(s.particles.size());
      std::iota(order.begin(), order.end(), 0u);
      const double walls = median_ms([&] {
        WallTable fresh;
        rebuild_wall_table(fresh, s.model.walls, s.particles.position, s.particles.radius,
                           s.model.skin, s.wall_table, order);
        s.wall_table = std::move(fresh);
      });
      const double whole = median_ms([&] { s.rebuild_neighbors(false); });
      const double sorted = median_ms([&] { s.rebuild_neighbors(true); });
      fmt::print("| {} drum | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n",
                 wet ? "wet" : "dry", th, search, table, walls, whole, sorted);
      std::fflush(stdout);
    }
  }
}

// A drum scaled by `scale` in diameter and length with a dense bed: a simple cubic lattice of
// touching spheres filling the lower part of the cross-section.
System scaled_drum(double scale, bool wet) {
  Config c = drum_case(wet);
  const double r = 1.25e-3;
  const double d = 0.121 * scale, l = 0.022 * scale;
  c.set(fmt::format("drum.diameter={}", d));
  c.set(fmt::format("drum.length={}", l));
  c.set("drum.rotation_start=0");
  System s;
  s.model = build_model(c);
  const double a = 2.0 * r * 0.9995;  // slightly overlapping: every lattice bond a contact
  const double big_r = 0.5 * d;
  const double fill_top = -big_r + 0.75 * big_r;  // bed up to a quarter of D above the bottom
  std::uint32_t id = 0;
  const double film = wet ? 6.54e-10 : 0.0;
  for (double z = r * 1.01; z <= l - r * 1.01; z += a)
    for (double y = -big_r + r * 1.01; y <= fill_top; y += a)
      for (double x = -big_r + r; x <= big_r - r; x += a) {
        if (std::sqrt(x * x + y * y) > big_r - r * 1.01) continue;
        s.particles.add(id++, {x, y, z}, {}, {}, r, 2500.0, film);
      }
  return s;
}

// The flowing drum repeated `copies` times along its axis, in a drum as many times as long:
// every copy's particles keep their state (kinematics, films) and their pair and wall records
// (springs, bridges), so each particle starts where it would in the default drum. Only the
// end plates between the copies are gone (their records with them); the list rebuild after the
// copy finds the pairs across the former plates. The same physics per particle at any size: the
// cost per particle-step can only change with the size.
System tiled_drum(const System& drum, int copies, bool wet) {
  const auto m = static_cast<std::size_t>(copies);
  const std::size_t n = drum.particles.size();
  const std::uint32_t id_step =
      *std::max_element(drum.particles.id.begin(), drum.particles.id.end()) + 1;
  if (static_cast<double>(id_step) * static_cast<double>(copies) >= 4294967296.0)
    throw std::runtime_error("the tiled drum would need particle ids beyond 2^32");
  Config c = timed_case(wet);
  const double length = drum.model.drum.length;
  c.set(fmt::format("drum.length={}", length * copies));
  System s;
  s.model = build_model(c);
  s.time = drum.time;
  s.step = drum.step;
  s.rebuilds = drum.rebuilds;
  // particles: copy k shifted by k L along z, ids shifted by k (max id + 1)
  const Particles& p = drum.particles;
  Particles& q = s.particles;
  for (std::size_t k = 0; k < m; ++k) {
    const Vec3 shift{0.0, 0.0, length * static_cast<double>(k)};
    for (std::size_t i = 0; i < n; ++i) {
      q.id.push_back(p.id[i] + id_step * static_cast<std::uint32_t>(k));
      q.position.push_back(p.position[i] + shift);
      q.position_at_build.push_back(p.position_at_build[i] + shift);
    }
    auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
    append(q.velocity, p.velocity);
    append(q.angular_velocity, p.angular_velocity);
    append(q.force, p.force);
    append(q.torque, p.torque);
    append(q.radius, p.radius);
    append(q.inv_mass, p.inv_mass);
    append(q.inv_inertia, p.inv_inertia);
    append(q.film_volume, p.film_volume);
    append(q.image, p.image);
    append(q.ruptures, p.ruptures);
    append(q.released_liquid, p.released_liquid);
    append(q.species, p.species);
  }
  q.order_code.resize(q.size());
  q.number_in_order();  // (the copies in their order: the one order of the tiled run)
  auto repeat = [m](auto& to, const auto& from) {
    to.clear();
    for (std::size_t k = 0; k < m; ++k) to.insert(to.end(), from.begin(), from.end());
  };
  // pair table: the rows of copy k are the drum's, with the particle indices shifted by k n
  const PairTable& a = drum.pairs;
  PairTable& b = s.pairs;
  b.rolling = a.rolling;
  b.row_start.assign(1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    const auto base = static_cast<std::uint32_t>(k * n), pair_base = b.row_start.back();
    for (std::size_t i = 0; i < n; ++i) b.row_start.push_back(pair_base + a.row_start[i + 1]);
    for (std::size_t e = 0; e < a.size(); ++e) {
      b.first.push_back(a.first[e] + base);
      b.second.push_back(a.second[e] + base);
    }
  }
  repeat(b.record, a.record);
  repeat(b.bridge_volume, a.bridge_volume);
  repeat(b.was_in_contact, a.was_in_contact);
  repeat(b.force, a.force);
  repeat(b.gap, a.gap);
  repeat(b.normal_force, a.normal_force);
  repeat(b.capillary_force, a.capillary_force);
  repeat(b.event, a.event);
  repeat(b.active, a.active);
  repeat(b.rolling_spring, a.rolling_spring);
  b.build_incidence(m * n);
  // wall table: the cylinder's entries of every copy, the front plate's of the first copy and
  // the back plate's of the last (walls 0, 1, 2: cylinder, front plate, back plate)
  const WallTable& wa = drum.wall_table;
  WallTable& wb = s.wall_table;
  wb.walls = wa.walls;
  wb.rolling = wa.rolling;
  wb.start.assign(1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t e = wa.start[i]; e < wa.start[i + 1]; ++e) {
        const std::uint32_t w = wa.wall[e];
        if ((w == 1 && k != 0) || (w == 2 && k + 1 != m)) continue;
        wb.particle.push_back(static_cast<std::uint32_t>(k * n + i));
        wb.wall.push_back(w);
        wb.record.push_back(wa.record[e]);
        wb.gap.push_back(wa.gap[e]);
        wb.normal_force.push_back(wa.normal_force[e]);
        wb.capillary_force.push_back(wa.capillary_force[e]);
        wb.tangential_force.push_back(wa.tangential_force[e]);
        wb.event.push_back(wa.event[e]);
        wb.active.push_back(wa.active[e]);
        if (wa.rolling) wb.rolling_spring.push_back(wa.rolling_spring[e]);
      }
      wb.start.push_back(static_cast<std::uint32_t>(wb.wall.size()));
    }
  }
  s.restore();
  s.initial_liquid = s.liquid_total();
  s.rebuild_neighbors(s.model.sort_interval > 0);
  return s;
}

// Main-memory bandwidth of a triad a = b + s c on `threads` threads, in GB/s, counting the 24
// bytes an element reads and writes (not the cache lines the write also reads): best of 5.
double triad_bandwidth(int threads) {
  const std::size_t n = std::size_t{1} << 26;  // 512 MB per array
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
  double best = INFINITY;
  for (int r = 0; r < 5; ++r) {
    const double t0 = now();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 1.5 * c[i];
    best = std::min(best, now() - t0);
  }
  if (a[n / 2] != 6.5) throw std::runtime_error("the bandwidth triad computed a wrong sum");
  return 24.0 * static_cast<double>(n) / best / 1e9;
}

// One row of a scaling table: the bed timed on each thread count (both must end in the same
// state), with its state and resident bytes per particle. With a reference bed (the default
// drum), the repeats of the row and of the reference are taken in turn, and the row's growth
// against it (the ratio of their medians, per thread count) comes from the same minutes: the
// machine's speed drifts more between the rows of a table than the rows differ.
void scaling_row(System& s, const std::string& label, double resident_before, std::uint64_t steps,
                 const std::vector<int>& threads, System* reference) {
  const double bytes =
      (resident_bytes() - resident_before) / static_cast<double>(s.particles.size());
  omp_set_num_threads(threads.back());
  for (int k = 0; k < 20; ++k) s.advance();  // warm up
  const std::uint64_t timed = std::max<std::uint64_t>(10, steps / 10);
  std::vector<double> t, growth;
  std::size_t first_digest = 0;
  for (const int th : threads) {
    std::size_t digest = 0, reference_digest = 0;
    std::vector<double> row, ref;
    for (int r = 0; r < 3; ++r) {
      row.push_back(time_steps(s, th, timed, 1, digest));
      if (reference != nullptr)
        ref.push_back(time_steps(*reference, th, timed, 1, reference_digest));
    }
    t.push_back(median(row));
    if (reference != nullptr) growth.push_back(median(row) / median(ref));
    if (t.size() == 1) first_digest = digest;
    if (digest != first_digest)
      throw std::runtime_error(
          fmt::format("{} and {} threads ended in different states", threads.front(), th));
  }
  const double state =
      static_cast<double>(s.memory_bytes()) / static_cast<double>(s.particles.size());
  fmt::print("| {} | {} |", label, s.particles.size());
  for (const double x : t) fmt::print(" {:.1f} |", x);
  if (reference != nullptr) {
    std::string g;
    for (const double x : growth) g += fmt::format("{}{:.2f}", g.empty() ? "" : " / ", x);
    fmt::print(" {} |", g);
  }
  // (a bed that fits in memory an earlier, larger one freed adds little or nothing: "-")
  fmt::print(" {:.0f} | {} |\n", state, bytes > 0.0 ? fmt::format("{:.0f}", bytes) : "-");
  std::fflush(stdout);
}

void scaling_header(const std::string& first_column, const std::vector<int>& threads, bool growth) {
  fmt::print("\n| {} | particles |", first_column);
  for (const int t : threads) fmt::print(" {} thread{} ns/particle-step |", t, t > 1 ? "s" : "");
  if (growth) {
    std::string counts;
    for (const int t : threads) counts += fmt::format("{}{}", counts.empty() ? "" : " / ", t);
    fmt::print(" growth against 1 copy, same minutes ({} threads) |", counts);
  }
  fmt::print(" state bytes/particle | resident bytes/particle |\n|---|---|");
  for (std::size_t u = 0; u < threads.size() + (growth ? 1 : 0); ++u) fmt::print("---|");
  fmt::print("---|---|\n");
}

constexpr double scaling_targets[] = {6.1e3, 1.0e4, 1.0e5, 1.0e6};

// The flowing wet drum repeated along its axis (tiled_drum): 1 copy is the default drum itself.
void tiled_scaling_table(const std::string& cache, std::uint64_t steps, double min_particles,
                         double max_particles, const std::vector<int>& threads) {
  const System drum = settled_drum(true, cache);
  const double n = static_cast<double>(drum.particles.size());
  fmt::print("\nflowing wet drum (t = {} s) repeated along its axis:\n", flowing_time);
  scaling_header("copies of the drum", threads, true);
  System reference = tiled_drum(drum, 1, true);  // the default drum, timed beside every row
  omp_set_num_threads(threads.back());
  for (int k = 0; k < 20; ++k) reference.advance();  // warm up, as scaling_row does
  for (const double target : scaling_targets) {
    const int copies = std::max(1, static_cast<int>(std::lround(target / n)));
    if (copies * n > max_particles) break;
    if (copies * n < min_particles) continue;
    const double before = resident_bytes();
    System s = tiled_drum(drum, copies, true);
    scaling_row(s, fmt::format("{}", copies), before, steps, threads, &reference);
  }
}

// Drums scaled in diameter and length around a dense lattice bed (scaled_drum), just released.
void lattice_scaling_table(std::uint64_t steps, double min_particles, double max_particles,
                           const std::vector<int>& threads) {
  fmt::print("\nlattice beds in drums scaled in diameter and length:\n");
  scaling_header("drum scale", threads, false);
  for (const double target : scaling_targets) {
    if (target > max_particles) break;
    if (target < min_particles) continue;
    // particles grow as scale^3 (diameter^2 x length); this lattice bed holds ~4490 particles
    // at scale 1 (the thesis drum)
    const double scale = std::cbrt(target / 4490.0);
    const double before = resident_bytes();
    System s = scaled_drum(scale, true);
    s.initialize();
    scaling_row(s, fmt::format("{:.3f}", scale), before, steps, threads, nullptr);
  }
}

void print_bandwidth() {
  fmt::print(
      "\nmain-memory bandwidth (triad, 24 bytes per element): {:.1f} GB/s on 1 thread, "
      "{:.1f} GB/s on 2\n",
      triad_bandwidth(1), triad_bandwidth(2));
}

}  // namespace

int main(int argc, char** argv) {
  // default cache beside the build's bin/ directory
  std::string cache =
      (fs::absolute(fs::path(argv[0])).parent_path().parent_path() / "bench-cache").string();
  std::uint64_t steps = 2000;
  int repeats = 3;
  std::string scaling;  // "", "drum", "lattice" or "both"
  bool rebuilds = false;
  double min_particles = 0.0, max_particles = 1.1e6;
  std::string only;
  std::vector<int> threads = {1, 2};
  std::string option;  // the option being read, for the error message
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      option = a;
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) {
          fmt::print(stderr, "wetdem_bench: {} needs a value\n", a);
          std::exit(2);
        }
        return argv[++i];
      };
      if (a == "--cache")
        cache = next();
      else if (a == "--steps")
        steps = std::stoull(next());
      else if (a == "--repeats")
        repeats = std::stoi(next());
      else if (a == "--scaling")
        scaling = "both";
      else if (a == "--scaling-bed")
        scaling = next();
      else if (a == "--min-particles")
        min_particles = std::stod(next());
      else if (a == "--max-particles")
        max_particles = std::stod(next());
      else if (a == "--set")
        g_settings.push_back(next());
      else if (a == "--species")
        g_species = std::stoi(next());
      else if (a == "--case")
        g_case_file = next();
      else if (a == "--profile")
        g_profile = true;
      else if (a == "--rebuilds")
        rebuilds = true;
      else if (a == "--only")
        only = next();
      else if (a == "--threads")
        threads = {std::stoi(next())};
      else if (a == "--flowing-time")
        flowing_time = std::stod(next());
      else {
        fmt::print(stderr,
                   "usage: wetdem_bench [--cache DIR] [--steps N] [--repeats R] [--scaling] "
                   "[--scaling-bed drum|lattice|both] [--min-particles N] [--max-particles N] "
                   "[--only wet|dry] [--threads N] "
                   "[--profile] [--rebuilds] [--set KEY=VALUE] [--species N] [--case FILE] "
                   "[--flowing-time SECONDS]\n");
        return 2;
      }
    }
  } catch (const std::logic_error&) {  // std::stoi and friends: not a number, or out of range
    fmt::print(stderr, "wetdem_bench: {} needs a number\n", option);
    return 2;
  }
  if (!g_case_file.empty() && g_species > 1) {
    fmt::print(stderr, "wetdem_bench: --case and --species exclude each other\n");
    return 2;
  }
  if (g_species < 1 || g_species > 255) {
    fmt::print(stderr, "wetdem_bench: --species must be in [1, 255], got {}\n", g_species);
    return 2;
  }
  if (steps < 1 || repeats < 1 || threads[0] < 1 || !(max_particles >= 1.0)) {
    fmt::print(stderr,
               "wetdem_bench: --steps, --repeats, --threads and --max-particles must be at least 1 "
               "(got {}, {}, {}, {})\n",
               steps, repeats, threads[0], max_particles);
    return 2;
  }
  if (!(flowing_time > 0.0 && flowing_time <= 100.0)) {
    fmt::print(stderr, "wetdem_bench: --flowing-time must be in (0, 100] s, got {}\n",
               flowing_time);
    return 2;
  }
  if (!scaling.empty() && scaling != "both" && scaling != "drum" && scaling != "lattice") {
    fmt::print(stderr, "wetdem_bench: --scaling-bed must be drum, lattice or both, got '{}'\n",
               scaling);
    return 2;
  }
  if (!(min_particles >= 0.0) || min_particles > max_particles) {
    fmt::print(stderr,
               "wetdem_bench: --min-particles must be between 0 and --max-particles ({}), got {}\n",
               max_particles, min_particles);
    return 2;
  }
  try {  // bad --set keys or values: the message names them, before any drum is run
    for (const bool wet : {false, true}) build_model(timed_case(wet));
  } catch (const std::exception& e) {
    fmt::print(stderr, "wetdem_bench: {}\n", e.what());
    return 2;
  }
  if (rebuilds) {
    rebuild_table(cache, repeats, only, threads);
    return 0;
  }
  drum_table(cache, steps, repeats, only, threads);
  if (!scaling.empty()) {
    print_bandwidth();
    if (scaling != "lattice")
      tiled_scaling_table(cache, steps, min_particles, max_particles, threads);
    if (scaling != "drum") lattice_scaling_table(steps, min_particles, max_particles, threads);
  }
  return 0;
}
