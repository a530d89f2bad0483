// The vector kernels of the force pass, written once with Highway (github.com/google/highway) and
// compiled for every x86 and Arm target it has (SSE4, AVX2, AVX-512, NEON; EMU128, its portable
// fallback), chosen at run time by core/simd.hpp:
//   * the pair kernel: two vectors of list pairs at once through the lane law of
//     engine/pair_lanes-inl.h (stage A: every gap, the capillary force of bridged pairs apart;
//     stage B: the whole law for the touching pairs, with rolling resistance, and with
//     lubrication for the bridged pairs apart);
//   * the wall kernel: the particle-wall entries (stage A: gaps and flags; stage B: the law for
//     the entries that need it), the gaps of planes and cylinders in vectors, those of the other
//     shapes (orifice, cone, box) lane by lane by Wall::gap, as the portable loop computes them;
//   * the end of the force pass (finish_simd: kick and drift), a vector of particles at a time.
// The pair and the wall kernel are templates over the contact law and the bridge law (their lane
// parts, engine/pair_lanes-inl.h), compiled once per pair of laws of the registries
// (contact/contact_laws.hpp, liquid/bridge_laws.hpp); PairKernel and WallKernel pick the pass's
// pair once per call (lanes::with_laws).
// Every lane runs the operations of the portable kernels (engine/forces.cpp) in their order, with
// no fused multiply-add and correctly rounded division and square root, so every target gives the
// same bits as the portable path (tests: VectorTargets.* in tests/physics/test_drum_runs.cpp).
// Lanes that are not in use read particle 0 (a valid address) and are never stored.
//
// On 64-bit Arm this file is also compiled once per fixed SVE vector length (WETDEM_SVE_BITS:
// SVE_256, SVE2_128; src/CMakeLists.txt), each such unit for that target only: its kernels are
// `WETDEM_SVE_NAMESPACE::kernels`, which the dispatch at the end calls where that target was
// chosen. The length-agnostic SVE targets are not compiled (sizeless types cannot be members of
// the lane law's structs: engine/simd_lanes-inl.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "wetdem/engine/pair_kernel_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <cmath>
#include <cstring>

#include "hwy/cache_control.h"
#include "hwy/highway.h"
#include "wetdem/core/simd.hpp"
#include "wetdem/engine/pair_kernel.hpp"
#include "wetdem/engine/pair_lanes-inl.h"
#include "wetdem/engine/simd_lanes-inl.h"
#include "wetdem/walls/wall.hpp"

HWY_BEFORE_NAMESPACE();
namespace wetdem {
namespace HWY_NAMESPACE {
namespace {
// (a unit of one SVE length: that target's kernels only, not the baseline's again)
#if !defined(WETDEM_SVE_BITS) || HWY_TARGET != HWY_STATIC_TARGET

// The positions (x, y, z) and radii of the `first` particles of the W lanes (their indices in
// `first`, n of them). The pairs are in row order, so the lanes of a vector have `first` in a run
// of a few consecutive particles (3.2 pairs a row, dry): where the run spans at most a vector's
// lanes, their positions are loaded as one block and handed to the lanes by a table lookup,
// elsewhere gathered; the same values either way.
[[gnu::always_inline]] inline void load_first(const PairKernelData& d, const std::uint32_t* first,
                                              std::size_t n, VD xi[3], VD& ri) {
  const D dd;
  const DI di;
  for (int q = 0; q < P; ++q) {
    const std::size_t nq = lanes_left(n, q), at = N * static_cast<std::size_t>(q);
    const std::uint32_t lo = nq > 0 ? first[at] : 0;
    const bool block = nq > 0 && first[at + nq - 1] - lo < N && lo + N <= d.particle_count;
    if (block) {
      hn::Vec<D> bx, by, bz;
      hn::LoadInterleaved3(dd, d.position + 3 * static_cast<std::size_t>(lo), bx, by, bz);
      const auto valid = hn::RebindMask(di, hn::FirstN(dd, nq));
      const auto offset = hn::IfThenElseZero(
          valid,
          hn::Sub(hn::PromoteTo(
                      di, hn::LoadU(DI32(), reinterpret_cast<const std::int32_t*>(first + at))),
                  hn::Set(di, static_cast<std::int64_t>(lo))));
      const auto lanes = hn::IndicesFromVec(dd, offset);
      xi[0].v[q] = hn::TableLookupLanes(bx, lanes);
      xi[1].v[q] = hn::TableLookupLanes(by, lanes);
      xi[2].v[q] = hn::TableLookupLanes(bz, lanes);
      ri.v[q] = d.uniform_radius > 0.0 ? hn::Set(dd, d.uniform_radius)
                                       : hn::TableLookupLanes(hn::LoadU(dd, d.radius + lo), lanes);
    } else {
#if HWY_MAX_BYTES >= 32 && HWY_TARGET != HWY_SCALAR
      // (the lanes beyond n have index 0: valid addresses)
      load3_vector(d.position, 3, first + at, xi[0].v[q], xi[1].v[q], xi[2].v[q]);
      if (d.uniform_radius > 0.0) {
        ri.v[q] = hn::Set(dd, d.uniform_radius);
      } else {
        const auto index =
            hn::PromoteTo(di, hn::LoadU(DI32(), reinterpret_cast<const std::int32_t*>(first + at)));
        ri.v[q] = hn::GatherIndex(dd, d.radius, index);
      }
#else
      alignas(64) double c[4][N];
      for (std::size_t l = 0; l < N; ++l) {
        const std::size_t p = first[at + l];
        c[0][l] = d.position[3 * p];
        c[1][l] = d.position[3 * p + 1];
        c[2][l] = d.position[3 * p + 2];
        c[3][l] = d.uniform_radius > 0.0 ? d.uniform_radius : d.radius[p];
      }
      for (int k = 0; k < 3; ++k) xi[k].v[q] = hn::Load(dd, c[k]);
      ri.v[q] = hn::Load(dd, c[3]);
#endif
    }
  }
}

// Fields 3-5 of the records of the pairs k, k + 1, ... of the W lanes (S_c, F_max,
// sqrt(r / V_b)): the records are contiguous, pair_record_stride = 6 doubles each, so for whole
// vectors they are loaded as 3-vectors (the spring, then these) and the odd ones kept; the
// lanes beyond n (the last pairs of a range) read theirs one by one, as zero beyond.
[[gnu::always_inline]] inline void load_record_tails(const PairKernelData& d, std::size_t k,
                                                     std::size_t n, VD tail[3]) {
  static_assert(pair_record_stride == 6);
  const D dd;
  const double* rec = d.record + pair_record_stride * k;
  for (int q = 0; q < P; ++q) {
    const std::size_t nq = lanes_left(n, q), at = N * static_cast<std::size_t>(q);
#if HWY_TARGET != HWY_SCALAR  // (one lane: no odd lanes to pick)
    if (nq == N) {
      hn::Vec<D> lo0, lo1, lo2, hi0, hi1, hi2;
      const double* r = rec + pair_record_stride * at;
      hn::LoadInterleaved3(dd, r, lo0, lo1, lo2);
      hn::LoadInterleaved3(dd, r + 3 * N, hi0, hi1, hi2);
      tail[0].v[q] = hn::ConcatOdd(dd, hi0, lo0);
      tail[1].v[q] = hn::ConcatOdd(dd, hi1, lo1);
      tail[2].v[q] = hn::ConcatOdd(dd, hi2, lo2);
      continue;
    }
#endif
    alignas(64) double c3[3][N];
    for (std::size_t l = 0; l < N; ++l)
      for (int c = 0; c < 3; ++c)
        c3[c][l] =
            l < nq ? rec[pair_record_stride * (at + l) + 3 + static_cast<std::size_t>(c)] : 0.0;
    for (int c = 0; c < 3; ++c) tail[c].v[q] = hn::Load(dd, c3[c]);
  }
}

// A pair that no longer has a force: its record holds no spring and its results are zero.
[[gnu::always_inline]] inline void end_pair(const PairKernelData& d, std::size_t k) {
  double* rec = d.record + pair_record_stride * k;
  rec[0] = rec[1] = rec[2] = 0.0;
  if (d.rolling_spring != nullptr)
    for (int c = 0; c < 3; ++c) d.rolling_spring[3 * k + c] = 0.0;
  for (int c = 0; c < 3; ++c) d.table_force[3 * k + c] = 0.0;
  d.normal_force[k] = 0.0;
  d.capillary_force[k] = 0.0;
  d.active[k] = 0;
}

// Software prefetch (measured on the AMD machine with the hand-written kernel before, flowing drum
// of 1e6 particles, 2 threads: the force pass 65-72 -> 40-45 ns per particle-step; 6112
// particles: within the noise). Stage A streams a dozen per-pair and per-particle arrays at once,
// more than the hardware prefetchers follow, so beyond the caches most of its lines came as
// demand misses. It asks for the lines of the pairs `stage_a_prefetch` ahead, and the finish for
// those of the particles `finish_prefetch` ahead.
constexpr std::size_t stage_a_prefetch = 64;
constexpr std::size_t finish_prefetch = 32;

// Stage A over pairs [k0, k1): every gap; the touching pairs go to `work`, with their
// was_in_contact (0 or 1) in `bonded_work` at the same places, for stage B. Returns their count.
// Bridged pairs apart get their capillary force here (most pairs with a force in a wet bed), or,
// with lubrication, go to `apart_work` (*apart_count of them) for stage B's whole law, as the
// portable kernel has them.
template <class Bridge>
std::size_t find_forces(const PairKernelData& d, std::size_t k0, std::size_t k1,
                        std::uint32_t* work, std::uint32_t* bonded_work, std::uint32_t* apart_work,
                        std::size_t& apart_count, PairLists& lists) {
  const VD zero(0.0);
  const hn::Rebind<std::uint32_t, D> du;
  std::size_t count = 0;
  alignas(64) std::uint32_t first[W], second[W];
  for (std::size_t k = k0; k < k1; k += W) {
    const unsigned n = k1 - k < W ? static_cast<unsigned>(k1 - k) : static_cast<unsigned>(W);
    if (k + stage_a_prefetch < k1) {
      // the lines of the pairs stage_a_prefetch ahead: indices, gap, flags and, wet (where most
      // list pairs are bridged), the records (dry, only the few touching pairs read them)
      const std::size_t ahead = k + stage_a_prefetch;
      if (d.law.wet) {
        const double* rec = d.record + pair_record_stride * ahead;
        for (std::size_t l = 0; l < W * pair_record_stride; l += 8) hwy::Prefetch(rec + l);
      }
      for (std::size_t l = 0; l < W; l += 16) {
        hwy::Prefetch(d.first + ahead + l);
        hwy::Prefetch(d.second + ahead + l);
      }
      for (std::size_t l = 0; l < W; l += 8) hwy::Prefetch(d.gap + ahead + l);
      hwy::Prefetch(d.active + ahead);
      hwy::Prefetch(d.was_in_contact + ahead);
      hwy::Prefetch(d.event + ahead);
    }
    // the pairs' indices (where the range ends within the lanes: copied, the rest zero)
    const bool whole = n == W;
    if (!whole) {
      copy_indices(d.first + k, n, first);
      copy_indices(d.second + k, n, second);
    }
    const std::uint32_t* fi = whole ? d.first + k : first;
    const std::uint32_t* se = whole ? d.second + k : second;
    const VI j = load_indices(se, W, const_cast<std::uint32_t*>(se));
    VD xi[3], xj[3], dv[3], ri;
    load_first(d, fi, n, xi, ri);
    load3(d.position, 3, se, xj);
    for (int c = 0; c < 3; ++c) dv[c] = xi[c] - xj[c];
    if (d.image_shift != nullptr) {  // across a periodic boundary: the pair's minimum image
      VD shift[3];
      load_consecutive3(d.image_shift + 3 * k, n, shift);
      for (int c = 0; c < 3; ++c) dv[c] = dv[c] + shift[c];
    }
    VD dist;
    const VD rj = radii(j, d.radius, d.uniform_radius);
    const VD gap = lanes::gap_of(dv, ri, rj, dist);
    store_lanes(gap, d.gap + k, n);

    // which pairs have a force: touching, or with a record (was_in_contact implies active)
    const std::uint64_t active = load_flags(d.active + k, n);
    const std::uint64_t bonded = d.law.wet ? load_flags(d.was_in_contact + k, n) & active : 0;
    const std::uint64_t touching = bits_of(gap < zero) & first_bits(n);
    const std::uint64_t need = touching | bonded;
    for (std::uint64_t ended = active & ~need; ended != 0; ended &= ended - 1)
      end_pair(d, k + static_cast<unsigned>(__builtin_ctzll(ended)));
    // the touching pairs get the whole law in stage B (their bonded flags beside); wet, the
    // pairs with a force are listed here (dry: the touching ones, copied after)
    for (int q = 0; q < P; ++q) {
      const std::size_t shift = N * static_cast<std::size_t>(q);
      const auto base = lane_numbers(du, static_cast<std::uint32_t>(k + shift));
      if (const std::uint64_t t = (touching >> shift) & first_bits(N); t != 0) {
        const auto flags =
            hn::IfThenElseZero(mask_bits(du, (bonded >> shift) & first_bits(N)), hn::Set(du, 1u));
        compress_store(du, flags, t, bonded_work + count);
        count += compress_store(du, base, t, work + count);
      }
      if (const std::uint64_t w = (need >> shift) & first_bits(N); d.law.wet && w != 0)
        lists.n_with_force += compress_store(du, base, w, lists.with_force + lists.n_with_force);
    }
    store_flags(d.active + k, n, need);
    std::uint64_t event = 0;
    const std::uint64_t apart = bonded & ~touching;
    if (apart != 0 && d.law.lubrication) {
      for (int q = 0; q < P; ++q) {
        const std::size_t shift = N * static_cast<std::size_t>(q);
        if (const std::uint64_t a = (apart >> shift) & first_bits(N); a != 0) {
          apart_count += compress_store(du, lane_numbers(du, static_cast<std::uint32_t>(k + shift)),
                                        a, apart_work + apart_count);
        }
      }
    } else if (apart != 0) {  // records whose pairs are apart: the capillary force only, here
      VD tail[3];             // S_c, F at contact, the law's scale of s
      load_record_tails(d, k, n, tail);
      VD shape = zero;  // the bridge law's third term, where it has one
      if constexpr (Bridge::needs_shape) shape = load_lanes(d.capillary_shape + k, n);
      VD f[3], fcap;
      VM rupture;
      lanes::apart_force<Bridge>(dv, dist, gap, tail[1], tail[2], shape, tail[0], f, fcap, rupture);
      event = bits_of(rupture) & apart;
      // the forces of the n pairs in one pass: the others' places get zero (a pair without a
      // force has none; a touching pair's, stage B writes after)
      const VM is_apart = mask_of(apart);
      for (int c = 0; c < 3; ++c) f[c] = select(is_apart, f[c], zero);
      store_consecutive3(f, d.force + 3 * (k - d.force_first), n);
      if (d.store_outputs) {
        alignas(64) double fc[W];
        store_all(fcap, fc);
        for (std::uint64_t b = apart; b != 0; b &= b - 1) {
          const unsigned l = static_cast<unsigned>(__builtin_ctzll(b));
          d.normal_force[k + l] = 0.0;
          d.capillary_force[k + l] = fc[l];
        }
      }
    }
    store_flags(d.event + k, n, event);
  }
  return count;
}

// The numbers of a contact law as vectors: every lane the same (one species), or each lane those of
// its contact's type (several species: SpeciesTypes, gathered from the type table). Law's fields
// are all doubles and LawNumbers' all VD, in the same order (contact/contact_laws.hpp).
template <class Law>
using LawNumbers = typename Law::template Of<VD>;
template <class Law>
[[gnu::always_inline]] inline LawNumbers<Law> broadcast_law(const Law& law) {
  constexpr std::size_t fields = law_field_count<Law>;
  static_assert(sizeof(LawNumbers<Law>) == fields * sizeof(VD), "a law of doubles only");
  double q[fields];
  std::memcpy(q, &law, sizeof(Law));
  LawNumbers<Law> r;
  for (std::size_t f = 0; f < fields; ++f) {
    const VD v(q[f]);
    std::memcpy(reinterpret_cast<char*>(&r) + f * sizeof(VD), &v, sizeof(VD));
  }
  return r;
}
// The numbers of every type as columns where there are at most a vector's lanes of types (lane u
// of column f: number f of type u), handed to the lanes by a table lookup instead of a gather
// (as the wall kernel's walls): two species have four pair types.
// (A plain array of vectors in the caller, not a struct holding them: a struct's implicit
// constructor lies outside the target's attributes, which g++ refuses for NEON.)
template <class Law>
constexpr std::size_t type_column_count = law_field_count<Law> + 3;
// Fills column[0, type_column_count<Law>) and says whether the lookup is used.
template <class Law>
[[gnu::always_inline]] inline bool load_type_columns(const SpeciesTypes& t, std::size_t types,
                                                     VecD* column) {
  if (!(t.count > 1 && types <= N)) return false;
  const D dd;
  for (std::size_t f = 0; f < type_column_count<Law>; ++f) {
    alignas(64) double v[N] = {};
    for (std::size_t u = 0; u < types; ++u) v[u] = t.numbers[type_stride<Law> * u + f];
    column[f] = hn::Load(dd, v);
  }
  return true;
}
// The numbers of the types type[0, W) of the lanes (indices into t.numbers).
template <class Law>
[[gnu::always_inline]] inline void type_numbers(const SpeciesTypes& t, bool few, const VecD* column,
                                                std::uint32_t* type, LawNumbers<Law>& law,
                                                lanes::Friction<VD>& friction) {
  constexpr std::size_t fields = law_field_count<Law>;
  const VI index = load_indices(type, W, type);
  auto number = [&](std::size_t f) {
    if (!few) return gather(times(index, type_stride<Law>), t.numbers + f);
    const D dd;
    VD r;
    for (int q = 0; q < P; ++q)
      r.v[q] = hn::TableLookupLanes(column[f], hn::IndicesFromVec(dd, hn::Vec<DI>(index.v[q])));
    return r;
  };
  for (std::size_t f = 0; f < fields; ++f) {
    const VD v = number(f);
    std::memcpy(reinterpret_cast<char*>(&law) + f * sizeof(VD), &v, sizeof(VD));
  }
  friction.sliding_static = number(fields);
  friction.sliding_dynamic = number(fields + 1);
  friction.rolling = number(fields + 2);
}

// Stage B over the pairs in work[0, count): the whole law, results stored to their pairs.
// Touching pairs (apart false): torques go to lists.torque at the work entry's place after
// lists.n_touching. Bridged pairs apart (apart true, bonded_work unread): no torques, and the
// lubrication force where V_b > 0 and s > 0.
template <class Law, class Bridge>
void evaluate_forces(const PairKernelData& d, const std::uint32_t* work,
                     const std::uint32_t* bonded_work, std::size_t count, const PairLists& lists,
                     bool apart) {
  const LawNumbers<Law> pass_law = broadcast_law(std::get<Law>(d.law.laws));
  const lanes::Friction<VD> pass_friction = lanes::friction_of<VD>(d.law);
  LawNumbers<Law> typed_law;
  lanes::Friction<VD> typed_friction;
  const bool typed = d.types.count > 1;  // several species: each pair its type's numbers
  VecD type_column[type_column_count<Law>];
  const bool few_types =
      load_type_columns<Law>(d.types, std::size_t{d.types.count} * d.types.count, type_column);
  alignas(64) std::uint32_t first[W], second[W], pair[W], type[W];
  for (std::size_t m = 0; m < count; m += W) {
    const unsigned n = count - m < W ? static_cast<unsigned>(count - m) : static_cast<unsigned>(W);
    if constexpr (N >= 8) {
      // the pairs and their particles gathered a vector at a time (the lanes beyond n: pair 0,
      // a valid one, never stored): AVX-512 dry 3 % faster; with four lanes 1 % slower
      const hn::Rebind<std::uint32_t, D> du;
      for (int q = 0; q < P; ++q) {
        const std::size_t at = N * static_cast<std::size_t>(q);
        const auto k = hn::MaskedLoad(hn::FirstN(du, lanes_left(n, q)), du, work + m + at);
        hn::Store(k, du, pair + at);
        hn::Store(hn::GatherIndex(du, d.first, hn::BitCast(DI32(), k)), du, first + at);
        hn::Store(hn::GatherIndex(du, d.second, hn::BitCast(DI32(), k)), du, second + at);
      }
    } else {
      for (unsigned l = 0; l < W; ++l) {
        const std::uint32_t k = l < n ? work[m + l] : 0;
        pair[l] = k;
        first[l] = l < n ? d.first[k] : 0;
        second[l] = l < n ? d.second[k] : 0;
      }
    }
    const VI i = load_indices(first, W, first), j = load_indices(second, W, second);
    lanes::PairIn<VD, VM> in;
    in.ri = radii(i, d.radius, d.uniform_radius);
    in.rj = radii(j, d.radius, d.uniform_radius);
    VD xi[3], xj[3];  // d and |d| as stage A computes them
    load3(d.position, 3, first, xi);
    load3(d.position, 3, second, xj);
    for (int c = 0; c < 3; ++c) in.d[c] = xi[c] - xj[c];
    if (d.image_shift != nullptr) {
      VD shift[3];
      load3(d.image_shift, 3, pair, shift);
      for (int c = 0; c < 3; ++c) in.d[c] = in.d[c] + shift[c];
    }
    (void)lanes::gap_of(in.d, in.ri, in.rj, in.dist);
    VD vi[3], vj[3];
    load3(d.velocity, 3, first, vi);
    load3(d.velocity, 3, second, vj);
    for (int c = 0; c < 3; ++c) in.vij[c] = vi[c] - vj[c];
    load3(d.angular_velocity, 3, first, in.wi);
    load3(d.angular_velocity, 3, second, in.wj);
    load3(d.record, pair_record_stride, pair, in.spring);
    VD tail[3];  // S_c, F at contact, the law's scale of s
    load3(d.record + 3, pair_record_stride, pair, tail);
    in.rupture_distance = tail[0];
    in.capillary_max = tail[1];
    in.separation_scale = tail[2];
    in.capillary_shape = VD(0.0);
    if constexpr (Bridge::needs_shape)
      in.capillary_shape = gather(load_indices(pair, W, pair), d.capillary_shape);
    in.mass = VD(0.0);
    if constexpr (Law::needs_mass)
      in.mass = lanes::reduced_mass(gather(i, d.inv_mass), gather(j, d.inv_mass));
    in.bonded = VM(apart);
    if (d.law.wet && !apart) {
      std::uint64_t bonded = 0;
      for (unsigned l = 0; l < n; ++l)
        bonded |= static_cast<std::uint64_t>(bonded_work[m + l]) << l;
      in.bonded = mask_of(bonded);
    }
    if (typed) {
      for (unsigned l = 0; l < W; ++l)
        type[l] = d.types.count * d.types.species[first[l]] + d.types.species[second[l]];
      type_numbers<Law>(d.types, few_types, type_column, type, typed_law, typed_friction);
    }
    const LawNumbers<Law>& law = typed ? typed_law : pass_law;
    const lanes::Friction<VD>& friction = typed ? typed_friction : pass_friction;
    lanes::PairOut<VD, VM> out;
    lanes::pair_force<Law, Bridge>(d.law, law, friction, in, out);
    if (apart) {  // lubrication: F_l n (engine/pair_lanes-inl.h)
      alignas(64) double vb[W];
      for (unsigned l = 0; l < W; ++l) vb[l] = l < n ? d.bridge_volume[pair[l]] : 0.0;
      const VD volume = load_all(vb);
      const VD zero(0.0);
      const VM lubricated = (volume > zero) & (out.gap > zero);
      const VD fl = lanes::lubrication_force(d.law.viscosity, out.reduced_radius, out.gap,
                                             out.normal_velocity);
      for (int c = 0; c < 3; ++c)
        out.force[c] = select(lubricated, out.force[c] + fl * out.normal[c], out.force[c]);
    } else if (d.law.rolling) {  // rolling resistance (every pair here touches)
      VD xr[3], tr[3];
      load3(d.rolling_spring, 3, pair, xr);
      lanes::rolling_torque<VD, VM>(d.law, out.law, friction.rolling, out.normal,
                                    out.reduced_radius, in.wi, in.wj, out.normal_force_abs, xr, tr);
      for (int c = 0; c < 3; ++c) {
        out.torque_i[c] = out.torque_i[c] - tr[c];
        out.torque_j[c] = out.torque_j[c] + tr[c];
      }
      store3(xr, d.rolling_spring, 3, pair, n);
    }
    // the springs to the pairs' records, the forces to their places
    store3(out.spring, d.record, pair_record_stride, pair, n);
    alignas(64) std::uint32_t force_at[W];
    for (unsigned l = 0; l < n; ++l)
      force_at[l] = pair[l] - static_cast<std::uint32_t>(d.force_first);
    store3(out.force, d.force, 3, force_at, n);
    for (int c = 0; c < 3 && !apart; ++c) {
      const std::size_t at_torque = lists.n_touching + m;
      store_lanes(out.torque_i[c], lists.torque[c] + at_torque, n);
      store_lanes(out.torque_j[c], lists.torque[3 + c] + at_torque, n);
    }
    if (d.store_outputs) {
      alignas(64) double fn[W], fcap[W];
      store_all(out.normal_force, fn);
      store_all(out.capillary_force, fcap);
      for (unsigned l = 0; l < n; ++l) {
        d.normal_force[pair[l]] = fn[l];
        d.capillary_force[pair[l]] = fcap[l];
      }
    }
    for (std::uint64_t e = bits_of(out.event) & first_bits(n); e != 0; e &= e - 1)
      d.event[pair[__builtin_ctzll(e)]] = 1;
  }
}

template <class Law, class Bridge>
void PairKernelOf(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists) {
  constexpr std::size_t block = 512;
  // (room for a whole vector's store)
  std::uint32_t work[block + W], bonded_work[block + W], apart_work[block + W];
  for (std::size_t b = k0; b < k1; b += block) {
    std::size_t apart_count = 0;
    const std::size_t count = find_forces<Bridge>(d, b, (b + block < k1 ? b + block : k1), work,
                                                  bonded_work, apart_work, apart_count, lists);
    evaluate_forces<Law, Bridge>(d, work, bonded_work, count, lists, false);
    if (apart_count > 0)
      evaluate_forces<Law, Bridge>(d, apart_work, nullptr, apart_count, lists, true);
    if (!d.law.wet) {  // the pairs with a force: the touching ones (find_forces)
      std::memcpy(lists.with_force + lists.n_with_force, work, count * sizeof(std::uint32_t));
      lists.n_with_force += count;
    }
    std::memcpy(lists.touching + lists.n_touching, work, count * sizeof(std::uint32_t));
    lists.n_touching += count;
  }
}

// The pair kernel of the pass's laws (the one dispatch: lanes::with_laws).
void PairKernel(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists) {
  lanes::with_laws(d.law.contact_law, d.law.bridge_law, [&](auto cl, auto bl) {
    PairKernelOf<typename decltype(cl)::type, typename decltype(bl)::type>(d, k0, k1, lists);
  });
}

// The end of the force pass for particles [b, e), a vector of them at a time: as the portable
// `finish` of System::force_pass, operation for operation.
void Finish(const FinishData& d, std::size_t b, std::size_t e, FinishResult& result) {
  const D dd;
  const VecD half = hn::Set(dd, d.half_dt), dt = hn::Set(dd, d.dt);
  const VecD zero = hn::Zero(dd), infinity = hn::Set(dd, INFINITY);
  VecD speed2 = zero, displacement2 = zero;
  std::uint64_t not_finite = 0;
  alignas(64) double buffer[11][3 * N];  // a tail's vectors, padded with zeros
  for (std::size_t p = b; p < e; p += N) {
    const std::size_t n = e - p < N ? e - p : N;
    const bool whole = n == N;
    if (p + finish_prefetch < e) {  // (software prefetch: see stage_a_prefetch)
      const std::size_t ahead = 3 * (p + finish_prefetch);
      for (std::size_t l = 0; l < 3 * N; l += 8) {
        hwy::Prefetch(d.position_at_build + ahead + l);
        hwy::Prefetch(d.velocity + ahead + l);
        hwy::Prefetch(d.angular_velocity + ahead + l);
        hwy::Prefetch(d.position + ahead + l);
      }
      hwy::Prefetch(d.inv_mass + p + finish_prefetch);
      hwy::Prefetch(d.inv_inertia + p + finish_prefetch);
    }
    // 3-vectors of the n particles: straight from the arrays, or through the padded buffer
    auto in3 = [&](const double* from, int slot) {
      if (whole) return from;
      std::memset(buffer[slot], 0, sizeof(buffer[slot]));
      std::memcpy(buffer[slot], from, 3 * n * sizeof(double));
      return static_cast<const double*>(buffer[slot]);
    };
    auto in1 = [&](const double* from, int slot) -> VecD {
      if (whole) return hn::LoadU(dd, from);
      std::memset(buffer[slot], 0, sizeof(buffer[slot]));
      std::memcpy(buffer[slot], from, n * sizeof(double));
      return hn::LoadU(dd, buffer[slot]);
    };
    auto out3 = [&](double* to, const VecD v[3]) {
      if (whole) {
        hn::StoreInterleaved3(v[0], v[1], v[2], dd, to);
        return;
      }
      alignas(64) double t[3 * N];
      hn::StoreInterleaved3(v[0], v[1], v[2], dd, t);
      std::memcpy(to, t, 3 * n * sizeof(double));
    };
    auto load3 = [&](const double* from, int slot, VecD v[3]) {
      hn::Vec<D> x, y, z;  // (Highway's types: references to the lanes' would not bind on SVE)
      hn::LoadInterleaved3(dd, in3(from, slot), x, y, z);
      v[0] = x;
      v[1] = y;
      v[2] = z;
    };
    const std::size_t at = 3 * p, at_force = 3 * (p - d.force_first);
    VecD f[3], t[3], sf[3], st[3], vp[3], wp[3], dv[3], dw[3];
    load3(d.force + at_force, 0, f);
    load3(d.sum_force + at, 1, sf);
    load3(d.torque + at_force, 2, t);
    load3(d.sum_torque + at, 3, st);
    load3(d.velocity + at, 4, vp);
    load3(d.angular_velocity + at, 5, wp);
    const VecD hm = half * in1(d.inv_mass + p, 6), hi = half * in1(d.inv_inertia + p, 7);
    const VecD zeros[3] = {zero, zero, zero};
    for (int c = 0; c < 3; ++c) {
      f[c] = f[c] + sf[c];
      t[c] = t[c] + st[c];
      dv[c] = hm * f[c];
      dw[c] = hi * t[c];
      vp[c] = vp[c] + dv[c];
      wp[c] = wp[c] + dw[c];
    }
    out3(d.force + at_force, f);
    out3(d.torque + at_force, t);
    out3(d.sum_force + at, zeros);
    out3(d.sum_torque + at, zeros);
    const VecD v2 = (vp[0] * vp[0] + vp[1] * vp[1]) + vp[2] * vp[2];
    const VecD w2 = (wp[0] * wp[0] + wp[1] * wp[1]) + wp[2] * wp[2];
    const auto valid = hn::FirstN(dd, n);
    speed2 = hn::IfThenElse(hn::And(valid, hn::Lt(speed2, v2)), v2, speed2);
    not_finite += hn::CountTrue(dd, hn::AndNot(hn::Lt(v2 + w2, infinity), valid));
    if (d.drift) {
      VecD x[3], xb[3], dx[3];
      load3(d.position + at, 8, x);
      load3(d.position_at_build + at, 9, xb);
      for (int c = 0; c < 3; ++c) {
        vp[c] = vp[c] + dv[c];
        wp[c] = wp[c] + dw[c];
        x[c] = x[c] + dt * vp[c];
        dx[c] = x[c] - xb[c];
      }
      out3(d.position + at, x);
      const VecD x2 = (dx[0] * dx[0] + dx[1] * dx[1]) + dx[2] * dx[2];
      displacement2 = hn::IfThenElse(hn::And(valid, hn::Lt(displacement2, x2)), x2, displacement2);
    }
    out3(d.velocity + at, vp);
    out3(d.angular_velocity + at, wp);
  }
  alignas(64) double s[N], x[N];
  hn::Store(speed2, dd, s);
  hn::Store(displacement2, dd, x);
  for (std::size_t l = 0; l < N; ++l) {
    result.max_speed2 = result.max_speed2 < s[l] ? s[l] : result.max_speed2;
    result.displacement2 = result.displacement2 < x[l] ? x[l] : result.displacement2;
  }
  result.not_finite = not_finite;
}

// The wall kernel in two stages over chunks of up to wall_chunk entries: stage A gives every
// entry its gap and flags and ends the records of idle entries; the entries that need the law
// (touching, or with a record) go, in order, to a list, and stage B evaluates the law for them.
// Each entry's force and torque are then added to its particle's in the order of the entries.
template <class Law, class Bridge>
void WallKernelOf(const WallKernelData& d, std::size_t s0, std::size_t s1) {
  constexpr std::size_t wall_chunk = 512;
  const VD zero(0.0), one(1.0), half(0.5), infinity(INFINITY);
  const LawNumbers<Law> pass_law = broadcast_law(std::get<Law>(d.law.laws));
  const lanes::Friction<VD> pass_friction = lanes::friction_of<VD>(d.law);
  LawNumbers<Law> typed_law;
  lanes::Friction<VD> typed_friction;
  const bool typed = d.types.count > 1;  // several species: each entry its species' numbers
  VecD type_column[type_column_count<Law>];
  const bool few_types = load_type_columns<Law>(d.types, d.types.count, type_column);
  alignas(64) std::uint32_t type[W];
  const VD dt(d.law.dt);
  // Up to a vector's lanes of walls: each wall parameter in one vector (lane u: wall u), handed
  // to the lanes by a table lookup instead of a gather
  const D dd;
  const bool few_walls = d.wall_count <= N;
  VecD column[wall_param_stride];
  for (std::size_t f = 0; f < wall_param_stride; ++f) {
    alignas(64) double v[N] = {};
    for (std::size_t u = 0; few_walls && u < d.wall_count; ++u)
      v[u] = d.walls[wall_param_stride * u + f];
    column[f] = hn::Load(dd, v);
  }
  alignas(64) std::uint32_t lane_particle[W], lane_wall[W], lane_entry[W];
  struct Geometry {
    VI wall, wall_at;
    VD xp[3], point[3], rp, gap, nrm[3];
  };
  auto param = [&](const Geometry& g, int f) {
    VD r;
    for (int q = 0; q < P; ++q)
      r.v[q] = few_walls ? hn::TableLookupLanes(column[f],
                                                hn::IndicesFromVec(dd, hn::Vec<DI>(g.wall.v[q])))
                         : hn::GatherIndex(dd, d.walls + f, g.wall_at.v[q]);
    return r;
  };
  // Wall::gap of a plane or the inside of a cylinder (a sphere on its axis: no contact); stage
  // A reads the gap only (with_normal false leaves nrm undefined)
  // (lane_particle, lane_wall and, where there are other shapes, lane_entry hold the n lanes'
  // particles, walls and entries)
  auto geometry = [&](const VI& p, const VI& wall, unsigned n, Geometry& g, bool with_normal)
      __attribute__((always_inline)) {
    g.wall = wall;
    g.wall_at = times(wall, wall_param_stride);
    VD normal[3];
    gather3(p, d.position, g.xp);
    for (int c = 0; c < 3; ++c) {
      g.point[c] = param(g, 1 + c);
      normal[c] = param(g, 4 + c);
    }
    g.rp = radii(p, d.radius, d.uniform_radius);
    const VM plane = param(g, 0) < half;
    const VD dd3[3] = {g.xp[0] - g.point[0], g.xp[1] - g.point[1], g.xp[2] - g.point[2]};
    const VD along = dd3[0] * normal[0] + dd3[1] * normal[1] + dd3[2] * normal[2];
    const VD radial[3] = {dd3[0] - along * normal[0], dd3[1] - along * normal[1],
                          dd3[2] - along * normal[2]};
    const VD rho = sqrt_(radial[0] * radial[0] + radial[1] * radial[1] + radial[2] * radial[2]);
    const VM on_axis = (!plane) & (rho == zero);
    g.gap = select(plane, along - g.rp, (param(g, 7) - rho) - g.rp);
    g.gap = select(on_axis, infinity, g.gap);
    if (with_normal) {
      const VD inv_rho = VD(-1.0) / select(on_axis, one, rho);
      for (int c = 0; c < 3; ++c)
        g.nrm[c] = select(plane, normal[c], select(on_axis, zero, inv_rho * radial[c]));
    }
    if (!d.other_shapes) return;
    // the lanes of other shapes: Wall::gap, one lane at a time (where it finds no contact, an
    // infinite gap and a zero normal, as the portable loop's)
    const VM other = param(g, 0) > VD(1.5);
    const std::uint64_t lanes_other = bits_of(other) & first_bits(n);
    if (lanes_other == 0) return;
    alignas(64) double gap_lanes[W], nrm_lanes[3][W];
    store_all(g.gap, gap_lanes);
    if (with_normal)
      for (int c = 0; c < 3; ++c) store_all(g.nrm[c], nrm_lanes[c]);
    for (std::uint64_t b = lanes_other; b != 0; b &= b - 1) {
      const unsigned l = static_cast<unsigned>(__builtin_ctzll(b));
      double s;
      Vec3 nrm;
      const Wall& wall_object = d.wall_objects[lane_wall[l]];
      if (wall_object.shape == WallShape::Mesh) {
        // a mesh slot: this pass's contact, from the table (match_mesh_contacts)
        const std::size_t entry = lane_entry[l];
        s = d.mesh_gap[entry];
        nrm = {d.mesh_normal[3 * entry], d.mesh_normal[3 * entry + 1],
               d.mesh_normal[3 * entry + 2]};
      } else {
        const double* xp = d.position + 3 * static_cast<std::size_t>(lane_particle[l]);
        const double rp = d.uniform_radius > 0.0 ? d.uniform_radius : d.radius[lane_particle[l]];
        wall_object.gap({xp[0], xp[1], xp[2]}, rp, s, nrm);
      }
      gap_lanes[l] = s;
      nrm_lanes[0][l] = nrm.x;
      nrm_lanes[1][l] = nrm.y;
      nrm_lanes[2][l] = nrm.z;
    }
    g.gap = load_all(gap_lanes);
    if (with_normal)
      for (int c = 0; c < 3; ++c) g.nrm[c] = load_all(nrm_lanes[c]);
  };
  auto bonded_of = [&](std::size_t entry) {  // the record's was_in_contact byte
    const char* rec = reinterpret_cast<const char*>(d.record + wall_record_stride * entry);
    return rec[wall_record_bonded_offset] != 0;
  };
  alignas(64) std::uint32_t go_entry[wall_chunk], go_particle[wall_chunk], go_wall[wall_chunk];
  alignas(64) std::uint8_t go_bonded[wall_chunk];
  for (std::size_t c0 = s0; c0 < s1; c0 += wall_chunk) {
    const std::size_t chunk_end = s1 - c0 < wall_chunk ? s1 : c0 + wall_chunk;
    // stage A: every entry's gap; entries with nothing to do (apart, and no record: a dry
    // record ends here) are idle, the others go to stage B
    std::size_t n_go = 0;
    for (std::size_t s = c0; s < chunk_end; s += W) {
      const unsigned n =
          chunk_end - s < W ? static_cast<unsigned>(chunk_end - s) : static_cast<unsigned>(W);
      const VI p = load_indices(d.particle + s, n, lane_particle);
      const VI wall = load_indices(d.wall + s, n, lane_wall);
      if (d.other_shapes)
        for (unsigned l = 0; l < n; ++l) lane_entry[l] = static_cast<std::uint32_t>(s + l);
      Geometry g;
      geometry(p, wall, n, g, false);
      store_lanes(g.gap, d.gap + s, n);
      const std::uint64_t active = load_flags(d.active + s, n);
      std::uint64_t bonded = 0;
      for (unsigned l = 0; l < n; ++l) bonded |= static_cast<std::uint64_t>(bonded_of(s + l)) << l;
      const std::uint64_t touching = bits_of(g.gap < zero) & first_bits(n);
      const std::uint64_t idle = first_bits(n) & ~touching & (~active | ~bonded);
      const std::uint64_t go = first_bits(n) & ~idle;
      const std::uint64_t ended = idle & active;
      for (std::uint64_t b = ended; b != 0; b &= b - 1) {  // (rare: a few entries a step)
        const std::size_t at = s + static_cast<unsigned>(__builtin_ctzll(b));
        double* rec = d.record + wall_record_stride * at;
        rec[0] = rec[1] = rec[2] = 0.0;
        if (d.law.rolling)
          for (int c = 0; c < 3; ++c) d.rolling_spring[3 * at + c] = 0.0;
        d.normal_force[at] = 0.0;
        d.capillary_force[at] = 0.0;
        for (int c = 0; c < 3; ++c) d.tangential_force[3 * at + c] = 0.0;
      }
      for (std::uint64_t b = go; b != 0; b &= b - 1) {
        const unsigned l = static_cast<unsigned>(__builtin_ctzll(b));
        go_entry[n_go] = static_cast<std::uint32_t>(s + l);
        go_particle[n_go] = lane_particle[l];
        go_wall[n_go] = lane_wall[l];
        go_bonded[n_go++] = static_cast<std::uint8_t>((bonded >> l) & 1u);
      }
      store_flags(d.active + s, n, (active & ~ended) | go);
      store_flags(d.event + s, n, 0);
    }

    // stage B: the law (wall_entry, evaluate_contact) for the listed entries
    for (std::size_t m = 0; m < n_go; m += W) {
      const unsigned n = n_go - m < W ? static_cast<unsigned>(n_go - m) : static_cast<unsigned>(W);
      const VI e = load_indices(go_entry + m, n, lane_entry);
      const VI p = load_indices(go_particle + m, n, lane_particle);
      const VI wall = load_indices(go_wall + m, n, lane_wall);
      std::uint64_t bonded_bits = 0;
      for (unsigned l = 0; l < n; ++l)
        bonded_bits |= static_cast<std::uint64_t>(go_bonded[m + l]) << l;
      const VM bonded = mask_of(bonded_bits), go = first_lanes(n);
      Geometry g;
      geometry(p, wall, n, g, true);
      const VD& gap = g.gap;
      const VD* nrm = g.nrm;
      const VM touching = (gap < zero) & go;
      const VI rec_at = times(e, wall_record_stride);
      VD sp[3], vp[3], wp[3], wall_v[3], wall_w[3];
      for (int c = 0; c < 3; ++c) sp[c] = gather(rec_at, d.record + c);
      gather3(p, d.velocity, vp);
      gather3(p, d.angular_velocity, wp);
      for (int c = 0; c < 3; ++c) {
        wall_v[c] = param(g, 8 + c);
        wall_w[c] = param(g, 11 + c);
      }
      const VD vb = gather(rec_at, d.record + 3), sc = gather(rec_at, d.record + 4),
               capmax = gather(rec_at, d.record + 5), sep = gather(rec_at, d.record + 6);
      const VM bridges = param(g, 14) > half;
      const VD a = g.rp + half * gap;
      const VD ma = -a;
      const VD arm[3] = {ma * nrm[0], ma * nrm[1], ma * nrm[2]};
      const VD y[3] = {(g.xp[0] + arm[0]) - g.point[0], (g.xp[1] + arm[1]) - g.point[1],
                       (g.xp[2] + arm[2]) - g.point[2]};
      const VD sv[3] = {wall_v[0] + (wall_w[1] * y[2] - wall_w[2] * y[1]),
                        wall_v[1] + (wall_w[2] * y[0] - wall_w[0] * y[2]),
                        wall_v[2] + (wall_w[0] * y[1] - wall_w[1] * y[0])};
      const VD vc[3] = {(vp[0] + (wp[1] * arm[2] - wp[2] * arm[1])) - sv[0],
                        (vp[1] + (wp[2] * arm[0] - wp[0] * arm[2])) - sv[1],
                        (vp[2] + (wp[0] * arm[1] - wp[1] * arm[0])) - sv[2]};
      const VD vn = vc[0] * nrm[0] + vc[1] * nrm[1] + vc[2] * nrm[2];
      // the contact law's coefficients (r* = r_p, m* = m_p), then the normal force
      if (typed) {
        for (unsigned l = 0; l < W; ++l) type[l] = d.types.species[lane_particle[l]];
        type_numbers<Law>(d.types, few_types, type_column, type, typed_law, typed_friction);
      }
      const LawNumbers<Law>& law = typed ? typed_law : pass_law;
      const lanes::Friction<VD>& friction = typed ? typed_friction : pass_friction;
      const VD& mu_s = friction.sliding_static;
      const VD& mu_d = friction.sliding_dynamic;
      lanes::LawCoefficients<VD> co;
      VD mass = zero;
      if constexpr (Law::needs_mass) mass = lanes::reduced_mass(gather(p, d.inv_mass), zero);
      lanes::contact_coefficients(law, -gap, g.rp, mass, co);
      const VD fn_touch = co.elastic - co.damping * vn;
      const VD fn_abs = abs_(fn_touch);
      const VD vt[3] = {vc[0] - vn * nrm[0], vc[1] - vn * nrm[1], vc[2] - vn * nrm[2]};
      // the sliding spring (contact/contact_law.hpp), only touching entries keep its force
      VD spring[3] = {sp[0], sp[1], sp[2]}, ft[3];
      lanes::spring_dashpot_slider<VD, VM>(nrm, vt, co.tangential_stiffness, co.tangential_damping,
                                           co.minus_inverse_tangential_stiffness, mu_s * fn_abs,
                                           mu_d * fn_abs, dt, spring, ft);
      for (int c = 0; c < 3; ++c) ft[c] = select(touching, ft[c], zero);
      const VD fn = select(touching, fn_touch, zero);
      // rolling resistance (engine/pair_lanes-inl.h): r* = r_p, the wall not turning
      alignas(64) double new_rolling[3][W], t_rolling[3][W];
      if (d.law.rolling) {
        VD rolling_spring[3], rolling[3];
        gather3(e, d.rolling_spring, rolling_spring);
        const VD still[3] = {zero, zero, zero};
        lanes::rolling_torque<VD, VM>(d.law, co, friction.rolling, nrm, g.rp, wp, still, fn_abs,
                                      rolling_spring, rolling);
        for (int c = 0; c < 3; ++c) {
          store_all(rolling_spring[c], new_rolling[c]);
          store_all(rolling[c], t_rolling[c]);
        }
      }
      // the wall bridge (the bridge law), with the record's terms
      const VM has_bridge = VM(d.law.wet) & go & (vb > zero);
      VD shape = zero;
      if constexpr (Bridge::needs_shape) shape = gather(e, d.capillary_shape);
      const VD fcap =
          select(has_bridge, lanes::capillary_magnitude(Bridge{}, gap, capmax, sep, shape), zero);
      VD f_along = -fcap;
      if (d.law.lubrication)  // the viscous force of a wall bridge apart (engine/pair_lanes-inl.h)
        f_along =
            select(has_bridge & (gap > zero),
                   f_along + lanes::lubrication_force(d.law.viscosity, g.rp, gap, vn), f_along);
      const std::uint64_t event = d.law.wet ? bits_of(go & bridges & ((!bonded) | (gap >= sc))) : 0;
      const std::uint64_t touching_bits = bits_of(touching), bridge_bits = bits_of(has_bridge);
      alignas(64) double f_contact[3][W], t_contact[3][W], f_bridge[3][W], new_spring[3][W],
          out_ft[3][W], out_fn[W], out_fcap[W];
      for (int c = 0; c < 3; ++c) {
        const int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        store_all(nrm[c] * fn + ft[c], f_contact[c]);
        store_all(nrm[c] * f_along, f_bridge[c]);
        store_all(arm[c1] * ft[c2] - arm[c2] * ft[c1], t_contact[c]);
        store_all(spring[c], new_spring[c]);
        store_all(ft[c], out_ft[c]);
      }
      store_all(fn, out_fn);
      store_all(fcap, out_fcap);
      // the entries' results, and their force and torque onto their particles, in order
      for (unsigned l = 0; l < n; ++l) {
        const std::size_t entry = lane_entry[l];
        if ((event >> l) & 1u) d.event[entry] = 1;
        if (d.store_outputs) {
          d.normal_force[entry] = out_fn[l];
          d.capillary_force[entry] = out_fcap[l];
          for (int c = 0; c < 3; ++c) d.tangential_force[3 * entry + c] = out_ft[c][l];
        }
        const std::size_t at = 3 * (static_cast<std::size_t>(lane_particle[l]) - d.force_first);
        if ((touching_bits >> l) & 1u) {
          double* rec = d.record + wall_record_stride * entry;
          for (int c = 0; c < 3; ++c) rec[c] = new_spring[c][l];
          for (int c = 0; c < 3; ++c) d.force[at + c] += f_contact[c][l];
          for (int c = 0; c < 3; ++c) d.torque[at + c] += t_contact[c][l];
          if (d.law.rolling) {
            for (int c = 0; c < 3; ++c) d.rolling_spring[3 * entry + c] = new_rolling[c][l];
            for (int c = 0; c < 3; ++c) d.torque[at + c] -= t_rolling[c][l];
          }
        }
        if ((bridge_bits >> l) & 1u)
          for (int c = 0; c < 3; ++c) d.force[at + c] += f_bridge[c][l];
      }
    }
  }
}

// The wall kernel of the pass's laws (the one dispatch: lanes::with_laws).
void WallKernel(const WallKernelData& d, std::size_t s0, std::size_t s1) {
  lanes::with_laws(d.law.contact_law, d.law.bridge_law, [&](auto cl, auto bl) {
    WallKernelOf<typename decltype(cl)::type, typename decltype(bl)::type>(d, s0, s1);
  });
}

#endif  // this unit's targets
}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace wetdem
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace wetdem {
#ifdef WETDEM_SVE_BITS
namespace WETDEM_SVE_NAMESPACE {
#if WETDEM_SVE_BITS == 256
namespace target = wetdem::N_SVE_256;
#else
namespace target = wetdem::N_SVE2_128;
#endif
extern const VectorKernels kernels = {&target::PairKernel, &target::WallKernel, &target::Finish};
}  // namespace WETDEM_SVE_NAMESPACE
#else

HWY_EXPORT(PairKernel);
HWY_EXPORT(WallKernel);
HWY_EXPORT(Finish);

namespace {
// The kernels of a fixed SVE length, where core/simd.hpp chose one; else null (Highway's dispatch)
const VectorKernels* fixed_length_kernels() {
#ifdef WETDEM_SVE_UNITS
  if (simd_target() == HWY_SVE_256) return &sve256::kernels;
  if (simd_target() == HWY_SVE2_128) return &sve2_128::kernels;
#endif
  return nullptr;
}
}  // namespace

void pair_kernel_simd(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists) {
  if (const VectorKernels* sve = fixed_length_kernels()) return sve->pair(d, k0, k1, lists);
  HWY_DYNAMIC_DISPATCH(PairKernel)(d, k0, k1, lists);
}
void wall_kernel_simd(const WallKernelData& d, std::size_t s0, std::size_t s1) {
  if (const VectorKernels* sve = fixed_length_kernels()) return sve->wall(d, s0, s1);
  HWY_DYNAMIC_DISPATCH(WallKernel)(d, s0, s1);
}
void finish_simd(const FinishData& d, std::size_t b, std::size_t e, FinishResult& result) {
  if (const VectorKernels* sve = fixed_length_kernels()) return sve->finish(d, b, e, result);
  HWY_DYNAMIC_DISPATCH(Finish)(d, b, e, result);
}

#endif
}  // namespace wetdem
#endif
