// The AVX-512 pair kernel: sixteen list pairs at once (two groups of eight) through the lane law
// of engine/pair_lanes.hpp, with the same operations as the portable kernel and so the same bits;
// and the end of the force pass (finish_avx512: kick and drift) for eight particles at once, with
// the operations of the portable `finish` in System::force_pass. Built with AVX-512 flags
// (src/CMakeLists.txt) and called only where avx512_pair_kernel_supported() (engine/forces.cpp,
// portable) says so. Everything here but pair_kernel_avx512 and finish_avx512 has internal
// linkage and no library template is used, so no AVX-512 code can stand in for portable code at
// link time.
#include <immintrin.h>

#include <cmath>
#include <cstring>

#include "wetdem/engine/pair_kernel.hpp"

namespace wetdem {

namespace {

// The kernel works on P independent groups of eight pairs at once: the law is a long chain of
// dependent divisions and square roots, and two chains side by side keep the units busy.
constexpr int P = 2;

// A mask of 8 P lanes.
struct VM {
  __mmask8 m[P] = {};
  VM() = default;
  explicit VM(bool b) {
    for (int q = 0; q < P; ++q) m[q] = b ? 0xFF : 0;
  }
};
inline VM operator&(VM a, VM b) {
  for (int q = 0; q < P; ++q) a.m[q] = static_cast<__mmask8>(a.m[q] & b.m[q]);
  return a;
}
inline VM operator|(VM a, VM b) {
  for (int q = 0; q < P; ++q) a.m[q] = static_cast<__mmask8>(a.m[q] | b.m[q]);
  return a;
}
inline VM operator!(VM a) {
  for (int q = 0; q < P; ++q) a.m[q] = static_cast<__mmask8>(~a.m[q]);
  return a;
}

// 8 P doubles.
struct VD {
  __m512d v[P];
  VD() = default;
  explicit VD(double d) {  // a constant in every lane
    for (int q = 0; q < P; ++q) v[q] = _mm512_set1_pd(d);
  }
};
template <class F>
inline VD map2(const VD& a, const VD& b, F f) {
  VD r;
  for (int q = 0; q < P; ++q) r.v[q] = f(a.v[q], b.v[q]);
  return r;
}
template <class F>
inline VM compare(const VD& a, const VD& b, F f) {
  VM r;
  for (int q = 0; q < P; ++q) r.m[q] = f(a.v[q], b.v[q]);
  return r;
}
inline VD operator+(const VD& a, const VD& b) {
  return map2(a, b, [](__m512d x, __m512d y) { return _mm512_add_pd(x, y); });
}
inline VD operator-(const VD& a, const VD& b) {
  return map2(a, b, [](__m512d x, __m512d y) { return _mm512_sub_pd(x, y); });
}
inline VD operator*(const VD& a, const VD& b) {
  return map2(a, b, [](__m512d x, __m512d y) { return _mm512_mul_pd(x, y); });
}
inline VD operator/(const VD& a, const VD& b) {
  return map2(a, b, [](__m512d x, __m512d y) { return _mm512_div_pd(x, y); });
}
inline VD operator-(const VD& a) {  // exact negation (flips the sign bit), as -x for a double
  VD r;
  const __m512i sign = _mm512_set1_epi64(static_cast<long long>(1ULL << 63));
  for (int q = 0; q < P; ++q)
    r.v[q] = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a.v[q]), sign));
  return r;
}
inline VM operator<(const VD& a, const VD& b) {
  return compare(a, b, [](__m512d x, __m512d y) { return _mm512_cmp_pd_mask(x, y, _CMP_LT_OQ); });
}
inline VM operator<=(const VD& a, const VD& b) {
  return compare(a, b, [](__m512d x, __m512d y) { return _mm512_cmp_pd_mask(x, y, _CMP_LE_OQ); });
}
inline VM operator>(const VD& a, const VD& b) {
  return compare(a, b, [](__m512d x, __m512d y) { return _mm512_cmp_pd_mask(x, y, _CMP_GT_OQ); });
}
inline VM operator==(const VD& a, const VD& b) {
  return compare(a, b, [](__m512d x, __m512d y) { return _mm512_cmp_pd_mask(x, y, _CMP_EQ_OQ); });
}
inline VM operator>=(const VD& a, const VD& b) {
  return compare(a, b, [](__m512d x, __m512d y) { return _mm512_cmp_pd_mask(x, y, _CMP_GE_OQ); });
}
inline VD sqrt_(const VD& a) {
  VD r;
  for (int q = 0; q < P; ++q) r.v[q] = _mm512_maskz_sqrt_pd(0xFF, a.v[q]);  // (unmasked warns)
  return r;
}
inline VD abs_(const VD& a) {
  VD r;
  for (int q = 0; q < P; ++q) r.v[q] = _mm512_abs_pd(a.v[q]);
  return r;
}
inline VD select(const VM& m, const VD& a, const VD& b) {
  VD r;
  for (int q = 0; q < P; ++q) r.v[q] = _mm512_mask_blend_pd(m.m[q], b.v[q], a.v[q]);
  return r;
}

// Lane indices of the P groups: index[q] holds eight 32-bit indices.
struct VI {
  __m256i v[P];
};
inline VD gather(const VM& m, const VI& index, const double* base) {
  VD r;
  for (int q = 0; q < P; ++q)
    r.v[q] = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m.m[q], index.v[q], base, 8);
  return r;
}
inline void scatter(const VM& m, const VI& index, double* base, const VD& value) {
  for (int q = 0; q < P; ++q) _mm512_mask_i32scatter_pd(base, m.m[q], index.v[q], value.v[q], 8);
}

// Three consecutive doubles per lane, as three gathers (scatters) would read (write) them, but by
// one masked load (store) of four doubles per lane and a transpose in registers. On the AMD
// machine (Zen 5) a gather of eight doubles costs about 11 TSC cycles of throughput whatever the
// data, and stage B made eighteen per eight pairs: without its twelve gathers of velocities it
// took 2.4 TSC cycles per list pair instead of 7.7, and 5.2-6.0 with them from a few hot lines.
// Lane l's vector is at base + stride index_l; lanes not in m read zero and write nothing (and
// use base itself as their address: a masked-off lane of a wild address faulted, below).
struct Transpose3 {
  __m512i pick_xy, pick_z, put_lo, put_hi;
  Transpose3() {
    // two lanes a register, [x y z - x y z -]: the x and y of four lanes, and their z
    pick_xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13);
    pick_z = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
    // back: from the x and y of four lanes and their z (low half), two lanes a register
    put_lo = _mm512_setr_epi64(0, 4, 8, 0, 1, 5, 9, 0);
    put_hi = _mm512_setr_epi64(2, 6, 10, 0, 3, 7, 11, 0);
  }
  static __mmask8 lane_mask(__mmask8 m, unsigned l) {
    return static_cast<__mmask8>(((m >> l) & 1u) * 7u);
  }
  void load(__mmask8 m, __m256i index, const double* base, std::size_t stride,
            __m512d out[3]) const {
    alignas(32) std::uint32_t at[8];  // (lanes not in m: at base itself, never beyond)
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), _mm256_maskz_mov_epi32(m, index));
    __m512d two[4];
    for (unsigned h = 0; h < 4; ++h) {
      const unsigned l = 2 * h;
      const __m256d a = _mm256_maskz_loadu_pd(lane_mask(m, l), base + stride * at[l]);
      const __m256d b = _mm256_maskz_loadu_pd(lane_mask(m, l + 1), base + stride * at[l + 1]);
      two[h] = _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(a), b, 1);
    }
    const __m512d xy0 = _mm512_permutex2var_pd(two[0], pick_xy, two[1]);
    const __m512d xy1 = _mm512_permutex2var_pd(two[2], pick_xy, two[3]);
    const __m512d z0 = _mm512_permutex2var_pd(two[0], pick_z, two[1]);
    const __m512d z1 = _mm512_permutex2var_pd(two[2], pick_z, two[3]);
    out[0] = _mm512_maskz_shuffle_f64x2(0xFF, xy0, xy1, 0x44);
    out[1] = _mm512_maskz_shuffle_f64x2(0xFF, xy0, xy1, 0xEE);
    out[2] = _mm512_maskz_shuffle_f64x2(0xFF, z0, z1, 0x44);
  }
  void store(__mmask8 m, __m256i index, double* base, std::size_t stride,
             const __m512d in[3]) const {
    alignas(32) std::uint32_t at[8];  // (lanes not in m: at base itself, never beyond)
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), _mm256_maskz_mov_epi32(m, index));
    const __m512d xy0 =
        _mm512_maskz_shuffle_f64x2(0xFF, in[0], in[1], 0x44);  // x and y of lanes 0-3
    const __m512d xy1 = _mm512_maskz_shuffle_f64x2(0xFF, in[0], in[1], 0xEE);  // of lanes 4-7
    const __m512d z_hi =
        _mm512_maskz_shuffle_f64x2(0xFF, in[2], in[2], 0x4E);  // z of lanes 4-7 low
    const __m512d two[4] = {
        _mm512_permutex2var_pd(xy0, put_lo, in[2]), _mm512_permutex2var_pd(xy0, put_hi, in[2]),
        _mm512_permutex2var_pd(xy1, put_lo, z_hi), _mm512_permutex2var_pd(xy1, put_hi, z_hi)};
    // (full-width masked stores: GCC turns a masked store of a register's upper half into
    // vextractf64x4 to memory with a mask, and on the AMD machine that instruction faults on
    // masked-out doubles beyond a mapped page, as a plain masked store does not; checked)
    for (unsigned h = 0; h < 4; ++h) {
      const unsigned l = 2 * h;
      const __m512d upper = _mm512_maskz_shuffle_f64x2(0xFF, two[h], two[h], 0x4E);
      _mm512_mask_storeu_pd(base + stride * at[l], lane_mask(m, l), two[h]);
      _mm512_mask_storeu_pd(base + stride * at[l + 1], lane_mask(m, l + 1), upper);
    }
  }
  // the same for the P groups of lanes
  void load(const VM& m, const VI& index, const double* base, std::size_t stride, VD out[3]) const {
    for (int q = 0; q < P; ++q) {
      __m512d o[3];
      load(m.m[q], index.v[q], base, stride, o);
      for (int c = 0; c < 3; ++c) out[c].v[q] = o[c];
    }
  }
  void store(const VM& m, const VI& index, double* base, std::size_t stride, const VD in[3]) const {
    for (int q = 0; q < P; ++q) {
      const __m512d v[3] = {in[0].v[q], in[1].v[q], in[2].v[q]};
      store(m.m[q], index.v[q], base, stride, v);
    }
  }
};

// Three consecutive fields, f0 to f0 + 2, of the records of eight consecutive pairs (the
// records are contiguous, pair_record_stride doubles each): six plain loads of the 48 doubles
// and, per field, a permutation of each of the three register pairs into the lanes whose value
// lies there. Lanes at or beyond `lanes` read zero. (Measured on the AMD machine, wet: the same
// by a masked load per lane and a transpose cost about 2 TSC cycles per list pair in stage A.)
struct RecordFields {
  static_assert(pair_record_stride == 6);
  __m512i index[3][3];  // [field][register pair]: each lane's place in the pair
  __mmask8 from[3][3];  // the lanes whose value lies in the register pair
  explicit RecordFields(int f0) {
    for (int c = 0; c < 3; ++c) {
      long long at[3][8] = {};
      unsigned m[3] = {0, 0, 0};
      for (int l = 0; l < 8; ++l) {
        const int place = 6 * l + f0 + c, t = place / 16;
        at[t][l] = place % 16;
        m[t] |= 1u << l;
      }
      for (int t = 0; t < 3; ++t) {
        index[c][t] = _mm512_loadu_si512(at[t]);
        from[c][t] = static_cast<__mmask8>(m[t]);
      }
    }
  }
  void load(const double* rec, unsigned lanes, __m512d out[3]) const {
    const unsigned doubles = 6 * lanes;
    __m512d r[6];
    for (unsigned t = 0; t < 6; ++t) {
      const unsigned first = 8 * t;
      r[t] = doubles > first
                 ? _mm512_maskz_loadu_pd(
                       static_cast<__mmask8>(doubles - first >= 8 ? 0xFFu
                                                                  : (1u << (doubles - first)) - 1u),
                       rec + first)
                 : _mm512_setzero_pd();
    }
    for (int c = 0; c < 3; ++c) {
      __m512d v = _mm512_setzero_pd();
      for (int t = 0; t < 3; ++t)
        v = _mm512_mask_mov_pd(v, from[c][t],
                               _mm512_permutex2var_pd(r[2 * t], index[c][t], r[2 * t + 1]));
      out[c] = v;
    }
  }
};

// Lanes of group q among n lanes.
inline unsigned lanes_left(unsigned n, int q) {
  const unsigned first = 8u * static_cast<unsigned>(q);
  return n > first ? (n - first < 8u ? n - first : 8u) : 0u;
}
// The first n of the 8 P lanes.
inline VM first_lanes(unsigned n) {
  VM m;
  for (int q = 0; q < P; ++q) m.m[q] = static_cast<__mmask8>((1u << lanes_left(n, q)) - 1u);
  return m;
}
// The 32-bit indices p[0, 8 P) of the lanes in m (0 in the others).
inline VI load_indices(const VM& m, const std::uint32_t* p) {
  VI r;
  for (int q = 0; q < P; ++q) r.v[q] = _mm256_maskz_loadu_epi32(m.m[q], p + 8 * q);
  return r;
}
// Each lane's index times a constant.
inline VI times(const VI& a, std::size_t factor) {
  VI r;
  for (int q = 0; q < P; ++q)
    r.v[q] = _mm256_mullo_epi32(a.v[q], _mm256_set1_epi32(static_cast<int>(factor)));
  return r;
}

// Bytes <-> lane masks for the per-pair flag arrays (n lanes, n <= 8 P).
inline VM load_flags(const std::uint8_t* p, unsigned n) {
  VM m;
  for (int q = 0; q < P; ++q) {
    const unsigned nq = lanes_left(n, q);
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, p + 8 * q, nq);
    m.m[q] = static_cast<__mmask8>(_pext_u64(bytes, 0x0101010101010101ULL));
  }
  return m;
}
inline void store_flags(std::uint8_t* p, unsigned n, const VM& m) {
  for (int q = 0; q < P; ++q) {
    const unsigned nq = lanes_left(n, q);
    const std::uint64_t bytes = _pdep_u64(m.m[q], 0x0101010101010101ULL);
    std::memcpy(p + 8 * q, &bytes, nq);
  }
}

// Stores the 3-vectors (x, y, z) of the lanes in m to out[3 l + c] (lane l, component c) of
// eight consecutive pairs: the values interleaved in registers, then three masked stores (one
// scatter per component costs several times more).
struct Interleave3 {
  __m512i xy[3], z[3];
  __mmask8 from_z[3];
  Interleave3() {
    for (int o = 0; o < 3; ++o) {
      long long xy_index[8], z_index[8];
      unsigned zm = 0;
      for (int e = 0; e < 8; ++e) {
        const int g = 8 * o + e, l = g / 3, c = g % 3;
        xy_index[e] = c == 0 ? l : (c == 1 ? 8 + l : 0);
        z_index[e] = l;
        if (c == 2) zm |= 1u << e;
      }
      xy[o] = _mm512_loadu_si512(xy_index);
      z[o] = _mm512_loadu_si512(z_index);
      from_z[o] = static_cast<__mmask8>(zm);
    }
  }
  void store(double* out, __mmask8 m, __m512d x, __m512d y, __m512d zv) const {
    const std::uint64_t spread = _pdep_u64(m, 0x249249ULL);  // lane l -> bit 3 l
    const std::uint64_t m24 = spread | spread << 1 | spread << 2;
    for (int o = 0; o < 3; ++o) {
      const __m512d t = _mm512_permutex2var_pd(x, xy[o], y);
      const __m512d r = _mm512_mask_permutexvar_pd(t, from_z[o], z[o], zv);
      _mm512_mask_storeu_pd(out + 8 * o, static_cast<__mmask8>(m24 >> (8 * o)), r);
    }
  }
};

// The radii of the particles `index` of the lanes in m (zero in the others): where all particles
// have the same radius (the drums of the thesis), that radius, without a gather.
inline VD radii(const VM& m, const VI& index, const double* radius, double uniform) {
  if (uniform > 0.0) {
    VD r;
    for (int q = 0; q < P; ++q) r.v[q] = _mm512_maskz_mov_pd(m.m[q], _mm512_set1_pd(uniform));
    return r;
  }
  return gather(m, index, radius);
}

// The position (x, y, z) and radius of the `first` particle of each lane in m, for the pairs
// [k, k + 8 P) of stage A (i: their `first`, n of them), zero in the other lanes. The pairs are
// in row order, so the eight lanes of a group have `first` in a run of a few consecutive
// particles (3.2 pairs a row, dry): where the run spans at most eight particles, their
// positions and radii are loaded as one block (masked to the run) and handed to the lanes by
// permutations, elsewhere gathered; the same values either way. (Measured on the AMD machine: a
// gather of eight doubles 11 TSC cycles, a permutation 1.7; stage A gathered eight times per
// group, four of them for `first`.) In the flowing drums 99.7 % of the groups take the block
// path; in DrumRuns.VectorKernelMatchesPortableKernelBitwise 8 % take the gathers.
inline void load_first(const PairKernelData& d, std::size_t k, unsigned n, const VM& lanes_in,
                       const VI& i, VD xi[3], VD& ri) {
  auto first_lanes8 = [](unsigned count) {  // the first min(count, 8) of eight lanes
    return static_cast<__mmask8>(count >= 8 ? 0xFFu : (1u << count) - 1u);
  };
  for (int q = 0; q < P; ++q) {
    const unsigned nq = lanes_left(n, q);
    const __mmask8 m = lanes_in.m[q];
    const std::size_t at = k + 8 * static_cast<std::size_t>(q);
    const std::uint32_t lo = nq > 0 ? d.first[at] : 0;
    const std::uint32_t span = nq > 0 ? d.first[at + nq - 1] - lo + 1 : 0;  // particles
    if (span <= 8) {
      const double* x = d.position + 3 * static_cast<std::size_t>(lo);
      const unsigned doubles = 3 * span;
      const __m512d b0 = _mm512_maskz_loadu_pd(first_lanes8(doubles), x);
      // (no load where none of its doubles is in the run: it could lie beyond the array)
      const __m512d b1 = doubles > 8 ? _mm512_maskz_loadu_pd(first_lanes8(doubles - 8), x + 8)
                                     : _mm512_setzero_pd();
      const __m512d b2 = doubles > 16 ? _mm512_maskz_loadu_pd(first_lanes8(doubles - 16), x + 16)
                                      : _mm512_setzero_pd();
      // each lane's particle within the run (lanes not in m: any, zeroed below)
      const __m512i offset = _mm512_maskz_cvtepu32_epi64(  // (unmasked warns)
          0xFF, _mm256_sub_epi32(i.v[q], _mm256_set1_epi32(static_cast<int>(lo))));
      const __m512i offset3 = _mm512_add_epi64(_mm512_add_epi64(offset, offset), offset);
      for (int c = 0; c < 3; ++c) {
        const __m512i place = _mm512_add_epi64(offset3, _mm512_set1_epi64(c));  // 0-23
        const __m512d from01 = _mm512_permutex2var_pd(b0, place, b1);
        const __mmask8 in2 = _mm512_cmpge_epu64_mask(place, _mm512_set1_epi64(16));
        xi[c].v[q] = _mm512_maskz_mov_pd(m, _mm512_mask_permutexvar_pd(from01, in2, place, b2));
      }
      if (d.uniform_radius > 0.0) {
        ri.v[q] = _mm512_maskz_mov_pd(m, _mm512_set1_pd(d.uniform_radius));
      } else {
        const __m512d r = _mm512_maskz_loadu_pd(first_lanes8(span), d.radius + lo);
        ri.v[q] = _mm512_maskz_permutexvar_pd(m, offset, r);
      }
    } else {
      const __m256i i3 = _mm256_add_epi32(_mm256_add_epi32(i.v[q], i.v[q]), i.v[q]);
      for (int c = 0; c < 3; ++c)
        xi[c].v[q] = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, i3, d.position + c, 8);
      ri.v[q] = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, i.v[q], d.radius, 8);
    }
  }
}

// A pair that no longer has a force: its record holds no spring and its results are zero.
void end_pair(const PairKernelData& d, std::size_t k) {
  double* rec = d.record + pair_record_stride * k;
  rec[0] = rec[1] = rec[2] = 0.0;
  for (int c = 0; c < 3; ++c) d.table_force[3 * k + c] = 0.0;
  d.normal_force[k] = 0.0;
  d.capillary_force[k] = 0.0;
  d.active[k] = 0;
}

}  // namespace

namespace {

// Software prefetch (measured on the AMD machine, flowing drum of 1e6 particles, 2 threads: the
// force pass 65-72 -> 40-45 ns per particle-step; 6112 particles: within the noise). Stage A
// streams a dozen per-pair and per-particle arrays at once, more than the hardware prefetchers
// follow, so beyond the caches most of its lines came as demand misses. It asks for the lines of
// the pairs `stage_a_prefetch` ahead (64 was better than 32 or 128), and the finish for those of
// the particles `finish_prefetch` ahead.
constexpr std::size_t stage_a_prefetch = 64;
constexpr std::size_t finish_prefetch = 32;

inline void prefetch(const void* at) {
  _mm_prefetch(static_cast<const char*>(at), _MM_HINT_T0);
}

// Stage A over pairs [k0, k1): every gap; the touching pairs go to `work`, with their
// was_in_contact (0 or 1) in `bonded_work` at the same places, for stage B. Returns their count.
// (Stage B computes their d and |d| again, as here: passing them on took four more
// compress-stores per eight pairs, which cost more than the two transposed loads and the square
// root of the touching pairs there. Measured on the AMD machine: doubling stage A's seven
// compress-stores added 3.7-4 TSC cycles per list pair to its 10.5-11.5.)
std::size_t find_forces(const PairKernelData& d, std::size_t k0, std::size_t k1,
                        std::uint32_t* work, std::uint32_t* bonded_work, PairLists& lists) {
  constexpr std::size_t W = 8 * P;
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const VD zero(0.0);
  const Interleave3 interleave;
  const Transpose3 transpose;
  const RecordFields record_tail(3);
  std::size_t count = 0;
  for (std::size_t k = k0; k < k1; k += W) {
    const unsigned n = k1 - k < W ? static_cast<unsigned>(k1 - k) : static_cast<unsigned>(W);
    const VM lanes_in = first_lanes(n);
    if (k + stage_a_prefetch < k1) {
      // the lines of the W pairs stage_a_prefetch ahead: indices, gap, flags and, wet (where
      // most list pairs are bridged), the records (dry, only the few touching pairs read them).
      // (In the loop itself: GCC 12 dropped them when they were in a function of their own.)
      static_assert(W * sizeof(std::uint32_t) == 64 && W * sizeof(double) == 128);
      const std::size_t ahead = k + stage_a_prefetch;
      if (d.law.wet) {
        const double* rec = d.record + pair_record_stride * ahead;
        for (std::size_t l = 0; l < W * pair_record_stride / 8; ++l) prefetch(rec + 8 * l);
      }
      prefetch(d.first + ahead);
      prefetch(d.second + ahead);
      prefetch(d.gap + ahead);
      prefetch(d.gap + ahead + 8);
      prefetch(d.active + ahead);
      prefetch(d.was_in_contact + ahead);
      prefetch(d.event + ahead);
    }
    const VI i = load_indices(lanes_in, d.first + k), j = load_indices(lanes_in, d.second + k);
    VD xi[3], ri;
    load_first(d, k, n, lanes_in, i, xi, ri);
    VD dv[3];
    VD xj[3];
    transpose.load(lanes_in, j, d.position, 3, xj);
    for (int c = 0; c < 3; ++c) dv[c] = xi[c] - xj[c];
    VD dist;
    const VD rj = radii(lanes_in, j, d.radius, d.uniform_radius);
    const VD gap = lanes::gap_of(dv, ri, rj, dist);
    for (int q = 0; q < P; ++q) _mm512_mask_storeu_pd(d.gap + k + 8 * q, lanes_in.m[q], gap.v[q]);

    // which pairs have a force: touching, or with a record (was_in_contact implies active)
    const VM active = load_flags(d.active + k, n);
    VM bonded;  // (only a wet run forms records)
    if (d.law.wet) bonded = load_flags(d.was_in_contact + k, n) & active;
    const VM touching = (gap < zero) & lanes_in;
    const VM need = touching | bonded;
    bool any_apart = false;
    for (int q = 0; q < P; ++q) {
      for (unsigned ended = active.m[q] & static_cast<__mmask8>(~need.m[q]); ended != 0;
           ended &= ended - 1)
        end_pair(d, k + 8 * q + static_cast<unsigned>(__builtin_ctz(ended)));
      // the touching pairs get the whole law in stage B
      const __m256i index = _mm256_add_epi32(lane, _mm256_set1_epi32(static_cast<int>(k + 8 * q)));
      _mm256_mask_compressstoreu_epi32(work + count, touching.m[q], index);
      if (d.law.wet) {  // (dry, the pairs with a force are the touching ones: copied after)
        _mm256_mask_compressstoreu_epi32(
            bonded_work + count, touching.m[q],
            _mm256_mask_mov_epi32(_mm256_setzero_si256(), bonded.m[q], _mm256_set1_epi32(1)));
        _mm256_mask_compressstoreu_epi32(lists.with_force + lists.n_with_force, need.m[q], index);
        lists.n_with_force += static_cast<std::size_t>(__builtin_popcount(need.m[q]));
      }
      count += static_cast<std::size_t>(__builtin_popcount(touching.m[q]));
      any_apart = any_apart || (bonded.m[q] & ~touching.m[q]) != 0;
    }
    store_flags(d.active + k, n, need);
    VM event(false);
    if (any_apart) {  // records whose pairs are apart: the capillary force only, here
      const VM apart = bonded & !touching;
      double* rec = d.record + pair_record_stride * k;
      VD f[3], fcap;
      VD tail[3];  // S_c, F_max, sqrt(r / V_b)
      for (int q = 0; q < P; ++q) {
        __m512d o[3];
        record_tail.load(rec + pair_record_stride * 8 * static_cast<std::size_t>(q),
                         lanes_left(n, q), o);
        for (int c = 0; c < 3; ++c) tail[c].v[q] = o[c];
      }
      lanes::apart_force(dv, dist, gap, tail[1], tail[2], tail[0], f, fcap, event);
      event = event & apart;
      for (int q = 0; q < P; ++q)
        interleave.store(d.force + 3 * (k + 8 * q - d.force_first), apart.m[q], f[0].v[q],
                         f[1].v[q], f[2].v[q]);
      for (int q = 0; q < P && d.store_outputs; ++q) {
        _mm512_mask_storeu_pd(d.normal_force + k + 8 * q, apart.m[q], zero.v[q]);
        _mm512_mask_storeu_pd(d.capillary_force + k + 8 * q, apart.m[q], fcap.v[q]);
      }
    }
    store_flags(d.event + k, n, event);
  }
  return count;
}

// Stage B over the pairs in work[0, count): the whole law, results scattered to their pairs.
// Torques go to lists.torque at the work entry's place after lists.n_touching.
void evaluate_forces(const PairKernelData& d, const std::uint32_t* work,
                     const std::uint32_t* bonded_work, std::size_t count, const PairLists& lists) {
  constexpr std::size_t W = 8 * P;
  const Transpose3 transpose;
  for (std::size_t m = 0; m < count; m += W) {
    const unsigned n = count - m < W ? static_cast<unsigned>(count - m) : static_cast<unsigned>(W);
    const VM lanes_in = first_lanes(n);
    const VI kk = load_indices(lanes_in, work + m);
    VI i, j;
    for (int q = 0; q < P; ++q) {
      i.v[q] = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), lanes_in.m[q], kk.v[q],
                                            reinterpret_cast<const int*>(d.first), 4);
      j.v[q] = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), lanes_in.m[q], kk.v[q],
                                            reinterpret_cast<const int*>(d.second), 4);
    }
    VI kf;  // the pairs' places in d.force
    for (int q = 0; q < P; ++q)
      kf.v[q] = _mm256_sub_epi32(kk.v[q], _mm256_set1_epi32(static_cast<int>(d.force_first)));
    lanes::PairIn<VD, VM> in;
    in.ri = radii(lanes_in, i, d.radius, d.uniform_radius);
    in.rj = radii(lanes_in, j, d.radius, d.uniform_radius);
    VD xi[3], xj[3];  // d and |d| as stage A computes them
    transpose.load(lanes_in, i, d.position, 3, xi);
    transpose.load(lanes_in, j, d.position, 3, xj);
    for (int c = 0; c < 3; ++c) in.d[c] = xi[c] - xj[c];
    (void)lanes::gap_of(in.d, in.ri, in.rj, in.dist);
    VD vi[3], vj[3], tail[3];
    transpose.load(lanes_in, i, d.velocity, 3, vi);
    transpose.load(lanes_in, j, d.velocity, 3, vj);
    for (int c = 0; c < 3; ++c) in.vij[c] = vi[c] - vj[c];
    transpose.load(lanes_in, i, d.angular_velocity, 3, in.wi);
    transpose.load(lanes_in, j, d.angular_velocity, 3, in.wj);
    transpose.load(lanes_in, kk, d.record, pair_record_stride, in.spring);
    transpose.load(lanes_in, kk, d.record + 3, pair_record_stride, tail);
    in.rupture_distance = tail[0];
    in.capillary_max = tail[1];
    in.separation_scale = tail[2];
    for (int q = 0; q < P && d.law.wet; ++q) {  // (dry: none)
      const __m256i word = _mm256_maskz_loadu_epi32(
          lanes_in.m[q], bonded_work + m + 8 * static_cast<std::size_t>(q));
      in.bonded.m[q] = _mm256_mask_test_epi32_mask(lanes_in.m[q], word, word);
    }
    lanes::PairOut<VD, VM> out;
    lanes::pair_force(d.law, in, out);
    transpose.store(lanes_in, kk, d.record, pair_record_stride, out.spring);
    transpose.store(lanes_in, kf, d.force, 3, out.force);
    for (int c = 0; c < 3; ++c) {
      for (int q = 0; q < P; ++q) {
        const std::size_t at = lists.n_touching + m + 8 * static_cast<std::size_t>(q);
        _mm512_mask_storeu_pd(lists.torque[c] + at, lanes_in.m[q], out.torque_i[c].v[q]);
        _mm512_mask_storeu_pd(lists.torque[3 + c] + at, lanes_in.m[q], out.torque_j[c].v[q]);
      }
    }
    if (d.store_outputs) {
      scatter(lanes_in, kk, d.normal_force, out.normal_force);
      scatter(lanes_in, kk, d.capillary_force, out.capillary_force);
    }
    for (int q = 0; q < P; ++q)
      for (unsigned e = out.event.m[q] & lanes_in.m[q]; e != 0; e &= e - 1)
        d.event[work[m + 8 * q + static_cast<unsigned>(__builtin_ctz(e))]] = 1;
  }
}

}  // namespace

void pair_kernel_avx512(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists) {
  constexpr std::size_t block = 512;
  std::uint32_t work[block], bonded_work[block];
  for (std::size_t b = k0; b < k1; b += block) {
    const std::size_t count =
        find_forces(d, b, (b + block < k1 ? b + block : k1), work, bonded_work, lists);
    evaluate_forces(d, work, bonded_work, count, lists);
    if (!d.law.wet) {  // the pairs with a force: the touching ones (find_forces)
      std::memcpy(lists.with_force + lists.n_with_force, work, count * sizeof(std::uint32_t));
      lists.n_with_force += count;
    }
    std::memcpy(lists.touching + lists.n_touching, work, count * sizeof(std::uint32_t));
    lists.n_touching += count;
  }
}

namespace {
// Masks of the three registers that hold the 3-vectors (x, y, z) of eight particles, from the
// mask of the particles.
inline void flat_masks(__mmask8 m, __mmask8 out[3]) {
  const std::uint64_t spread = _pdep_u64(m, 0x249249ULL);  // particle l -> bit 3 l
  const std::uint64_t m24 = spread | spread << 1 | spread << 2;
  for (int r = 0; r < 3; ++r) out[r] = static_cast<__mmask8>(m24 >> (8 * r));
}

// Index vectors between the stored layout of eight 3-vectors (three registers: x0 y0 z0 x1 ...)
// and one register per particle value or per component.
struct Layout {
  __m512i expand[3];              // register r, place i: particle (8 r + i) / 3
  __m512i from_ab[3], from_c[3];  // component c of particle l: 3 l + c in registers 0-1, or 2
  __mmask8 in_c[3];
  Layout() {
    for (int r = 0; r < 3; ++r) {
      long long ix[8];
      for (int i = 0; i < 8; ++i) ix[i] = (8 * r + i) / 3;
      expand[r] = _mm512_loadu_si512(ix);
    }
    for (int c = 0; c < 3; ++c) {
      long long ab[8], cc[8];
      unsigned m = 0;
      for (int l = 0; l < 8; ++l) {
        const int f = 3 * l + c;
        ab[l] = f < 16 ? f : 0;
        cc[l] = f >= 16 ? f - 16 : 0;
        if (f >= 16) m |= 1u << l;
      }
      from_ab[c] = _mm512_loadu_si512(ab);
      from_c[c] = _mm512_loadu_si512(cc);
      in_c[c] = static_cast<__mmask8>(m);
    }
  }
  __m512d component(const __m512d v[3], int c) const {
    const __m512d t = _mm512_permutex2var_pd(v[0], from_ab[c], v[1]);
    return _mm512_mask_permutexvar_pd(t, in_c[c], from_c[c], v[2]);
  }
  // |v|^2 per particle, as norm2 computes it: (x x + y y) + z z
  __m512d norm2(const __m512d v[3]) const {
    const __m512d x = component(v, 0), y = component(v, 1), z = component(v, 2);
    return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y)),
                         _mm512_mul_pd(z, z));
  }
};

inline double lane_max(__m512d v) {
  alignas(64) double a[8];
  _mm512_store_pd(a, v);
  double m = a[0];
  for (int l = 1; l < 8; ++l) m = a[l] > m ? a[l] : m;
  return m;
}
}  // namespace

void finish_avx512(const FinishData& d, std::size_t b, std::size_t e, FinishResult& result) {
  const Layout layout;
  const __m512d half = _mm512_set1_pd(d.half_dt), dt = _mm512_set1_pd(d.dt);
  const __m512d zero = _mm512_setzero_pd(), infinity = _mm512_set1_pd(INFINITY);
  __m512d speed2 = zero, displacement2 = zero;
  std::uint64_t not_finite = 0;
  for (std::size_t p = b; p < e; p += 8) {
    const unsigned n = e - p < 8 ? static_cast<unsigned>(e - p) : 8u;
    const auto valid = static_cast<__mmask8>((1u << n) - 1u);
    if (p + finish_prefetch < e) {  // (software prefetch: see stage_a_prefetch)
      const std::size_t at = 3 * (p + finish_prefetch);
      for (std::size_t l = 0; l < 3; ++l) {
        prefetch(d.position_at_build + at + 8 * l);
        prefetch(d.velocity + at + 8 * l);
        prefetch(d.angular_velocity + at + 8 * l);
        prefetch(d.position + at + 8 * l);
      }
      prefetch(d.inv_mass + p + finish_prefetch);
      prefetch(d.inv_inertia + p + finish_prefetch);
    }
    const __mmask8 keep = valid;
    __mmask8 mk[3], mv[3];
    flat_masks(keep, mk);
    flat_masks(valid, mv);
    const std::size_t at = 3 * p;
    __m512d f[3], t[3], vp[3], wp[3], dv[3], dw[3];
    const __m512d hm = _mm512_mul_pd(half, _mm512_maskz_loadu_pd(keep, d.inv_mass + p));
    const __m512d hi = _mm512_mul_pd(half, _mm512_maskz_loadu_pd(keep, d.inv_inertia + p));
    for (int r = 0; r < 3; ++r) {
      const std::size_t o = at + 8 * static_cast<std::size_t>(r);
      const std::size_t of = o - 3 * d.force_first;  // (force and torque: from force_first)
      f[r] = _mm512_add_pd(_mm512_maskz_loadu_pd(mk[r], d.force + of),
                           _mm512_maskz_loadu_pd(mk[r], d.sum_force + o));
      t[r] = _mm512_add_pd(_mm512_maskz_loadu_pd(mk[r], d.torque + of),
                           _mm512_maskz_loadu_pd(mk[r], d.sum_torque + o));
      _mm512_mask_storeu_pd(d.force + of, mk[r], f[r]);
      _mm512_mask_storeu_pd(d.torque + of, mk[r], t[r]);
      _mm512_mask_storeu_pd(d.sum_force + o, mv[r], zero);
      _mm512_mask_storeu_pd(d.sum_torque + o, mv[r], zero);
      dv[r] = _mm512_mul_pd(_mm512_maskz_permutexvar_pd(0xFF, layout.expand[r], hm), f[r]);
      dw[r] = _mm512_mul_pd(_mm512_maskz_permutexvar_pd(0xFF, layout.expand[r], hi), t[r]);
      vp[r] = _mm512_add_pd(_mm512_maskz_loadu_pd(mk[r], d.velocity + o), dv[r]);
      wp[r] = _mm512_add_pd(_mm512_maskz_loadu_pd(mk[r], d.angular_velocity + o), dw[r]);
    }
    const __m512d v2 = layout.norm2(vp);
    speed2 = _mm512_mask_max_pd(speed2, keep, v2, speed2);  // (a NaN keeps the maximum so far)
    const __mmask8 finite =
        _mm512_cmp_pd_mask(_mm512_add_pd(v2, layout.norm2(wp)), infinity, _CMP_LT_OQ);
    not_finite += static_cast<std::uint64_t>(__builtin_popcount(keep & ~finite & 0xFFu));
    if (d.drift) {
      __m512d dx[3];
      for (int r = 0; r < 3; ++r) {
        const std::size_t o = at + 8 * static_cast<std::size_t>(r);
        vp[r] = _mm512_add_pd(vp[r], dv[r]);
        wp[r] = _mm512_add_pd(wp[r], dw[r]);
        const __m512d x =
            _mm512_add_pd(_mm512_maskz_loadu_pd(mk[r], d.position + o), _mm512_mul_pd(dt, vp[r]));
        _mm512_mask_storeu_pd(d.position + o, mk[r], x);
        dx[r] = _mm512_sub_pd(x, _mm512_maskz_loadu_pd(mk[r], d.position_at_build + o));
      }
      displacement2 = _mm512_mask_max_pd(displacement2, keep, layout.norm2(dx), displacement2);
    }
    for (int r = 0; r < 3; ++r) {
      const std::size_t o = at + 8 * static_cast<std::size_t>(r);
      _mm512_mask_storeu_pd(d.velocity + o, mk[r], vp[r]);
      _mm512_mask_storeu_pd(d.angular_velocity + o, mk[r], wp[r]);
    }
  }
  result.max_speed2 = lane_max(speed2);
  result.displacement2 = lane_max(displacement2);
  result.not_finite = not_finite;
}

// The wall kernel in two stages over chunks of up to wall_chunk entries: stage A gives every
// entry its gap and flags and ends the records of idle entries; the entries that need the law
// (touching, or with a record: 45 % of them in the flowing wet drum, but at least one in 97 % of
// the sixteen-entry groups) go, in order, to a list, and stage B evaluates the law sixteen of
// them at a time. The law for every entry of a group with one such entry cost 56-81 thousand
// TSC cycles per 1-thread pass of the wet drum on the AMD machine.
void wall_kernel_avx512(const WallKernelData& d, std::size_t s0, std::size_t s1) {
  constexpr std::size_t W = 8 * P;
  constexpr std::size_t wall_chunk = 512;
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  VI bonded_lane;  // the was_in_contact byte of entry s + 8 q + l from the record of entry s
  for (int q = 0; q < P; ++q)
    bonded_lane.v[q] = _mm256_add_epi32(
        _mm256_mullo_epi32(_mm256_add_epi32(lane, _mm256_set1_epi32(8 * q)),
                           _mm256_set1_epi32(static_cast<int>(8 * wall_record_stride))),
        _mm256_set1_epi32(static_cast<int>(wall_record_bonded_offset)));
  const VD zero(0.0), one(1.0), half(0.5), infinity(INFINITY);
  const VD k(d.stiffness), gamma(d.damping), gt(d.tangential_damping), mu_s(d.friction_static),
      mu_d(d.friction_dynamic), dt(d.dt);
  const VD minus_kt(-d.tangential_stiffness);
  const VD inv_kt(-1.0 / d.tangential_stiffness);
  const bool kt_positive = d.tangential_stiffness > 0.0;
  const Interleave3 interleave;
  const Transpose3 transpose;
  // Up to eight walls: each parameter of the walls in one register (column[f], lane u: wall u),
  // handed to the lanes by permutations instead of gathers (measured on the AMD machine: 1.7 TSC
  // cycles against 11; the law reads 15 parameters per lane).
  const bool few_walls = d.wall_count <= 8;
  __m512d column[wall_param_stride];
  for (std::size_t f = 0; f < wall_param_stride; ++f) {
    alignas(64) double v[8] = {};
    for (std::size_t u = 0; few_walls && u < d.wall_count; ++u)
      v[u] = d.walls[wall_param_stride * u + f];
    column[f] = _mm512_load_pd(v);
  }
  // The geometry of the entries (particle p, wall wall_index) of the lanes in `in`:
  // Wall::gap, a plane or the inside of a cylinder (a sphere on its axis: no contact).
  struct Geometry {
    __m512i column_index[P];
    VI wi;
    VD xp[3], point[3], rp, gap, nrm[3];
  };
  auto param = [&](const Geometry& g, const VM& m, int f) {
    // wall parameter f of each lane in m (zero in the others): from the columns by a
    // permutation where there are at most eight walls, else gathered
    VD r;
    for (int q = 0; q < P; ++q)
      r.v[q] = few_walls ? _mm512_maskz_permutexvar_pd(m.m[q], g.column_index[q], column[f])
                         : _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m.m[q], g.wi.v[q],
                                                    d.walls + f, 8);
    return r;
  };
  // (stage A reads the gap only: with_normal false leaves nrm undefined)
  auto geometry = [&](const VM& in, const VI& p, const VI& wall_index, Geometry& g,
                      bool with_normal) {
    g.wi = times(wall_index, wall_param_stride);
    for (int q = 0; q < P; ++q)
      g.column_index[q] = _mm512_maskz_cvtepu32_epi64(0xFF, wall_index.v[q]);  // (unmasked warns)
    VD normal[3];
    transpose.load(in, p, d.position, 3, g.xp);
    for (int c = 0; c < 3; ++c) {
      g.point[c] = param(g, in, 1 + c);
      normal[c] = param(g, in, 4 + c);
    }
    g.rp = radii(in, p, d.radius, d.uniform_radius);
    const VM plane = param(g, in, 0) < half;
    const VD dd[3] = {g.xp[0] - g.point[0], g.xp[1] - g.point[1], g.xp[2] - g.point[2]};
    const VD along = dd[0] * normal[0] + dd[1] * normal[1] + dd[2] * normal[2];
    const VD radial[3] = {dd[0] - along * normal[0], dd[1] - along * normal[1],
                          dd[2] - along * normal[2]};
    const VD rho = sqrt_(radial[0] * radial[0] + radial[1] * radial[1] + radial[2] * radial[2]);
    const VM on_axis = (!plane) & (rho == zero);
    g.gap = select(plane, along - g.rp, (param(g, in, 7) - rho) - g.rp);
    g.gap = select(on_axis, infinity, g.gap);
    if (!with_normal) return;
    const VD inv_rho = VD(-1.0) / select(on_axis, one, rho);
    for (int c = 0; c < 3; ++c)
      g.nrm[c] = select(plane, normal[c], select(on_axis, zero, inv_rho * radial[c]));
  };
  alignas(64) std::uint32_t go_entry[wall_chunk], go_particle[wall_chunk], go_wall[wall_chunk],
      go_bonded[wall_chunk];
  for (std::size_t c0 = s0; c0 < s1; c0 += wall_chunk) {
    const std::size_t chunk_end = s1 - c0 < wall_chunk ? s1 : c0 + wall_chunk;
    // stage A: every entry's gap; entries with nothing to do (apart, and no record: a dry
    // record ends here) are idle, the others go to stage B
    std::size_t n_go = 0;
    for (std::size_t s = c0; s < chunk_end; s += W) {
      const unsigned n =
          chunk_end - s < W ? static_cast<unsigned>(chunk_end - s) : static_cast<unsigned>(W);
      const VM in = first_lanes(n);
      const VI p = load_indices(in, d.particle + s);
      const VI wall_index = load_indices(in, d.wall + s);
      Geometry g;
      geometry(in, p, wall_index, g, false);
      for (int q = 0; q < P; ++q) _mm512_mask_storeu_pd(d.gap + s + 8 * q, in.m[q], g.gap.v[q]);
      const VM active = load_flags(d.active + s, n);
      const char* rec_bytes = reinterpret_cast<const char*>(d.record + wall_record_stride * s);
      VM bonded;
      for (int q = 0; q < P; ++q) {
        const __m256i word = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), in.m[q],
                                                          bonded_lane.v[q], rec_bytes, 1);
        bonded.m[q] = _mm256_mask_test_epi32_mask(in.m[q], word, _mm256_set1_epi32(0xFF));
      }
      const VM touching = (g.gap < zero) & in;
      const VM idle = in & (!touching) & ((!active) | (!bonded));
      const VM go = in & !idle;
      const VM ended = idle & active;
      const VI entry = {{_mm256_add_epi32(lane, _mm256_set1_epi32(static_cast<int>(s))),
                         _mm256_add_epi32(lane, _mm256_set1_epi32(static_cast<int>(s + 8)))}};
      bool any_ended = false;  // (rare: a few entries a step)
      for (int q = 0; q < P; ++q) any_ended = any_ended || ended.m[q] != 0;
      if (any_ended) {
        const VD zeros[3] = {zero, zero, zero};
        transpose.store(ended, entry, d.record, wall_record_stride, zeros);
        for (int q = 0; q < P; ++q) {
          const std::size_t at = s + 8 * static_cast<std::size_t>(q);
          _mm512_mask_storeu_pd(d.normal_force + at, ended.m[q], zero.v[q]);
          _mm512_mask_storeu_pd(d.capillary_force + at, ended.m[q], zero.v[q]);
          interleave.store(d.tangential_force + 3 * at, ended.m[q], zero.v[q], zero.v[q],
                           zero.v[q]);
        }
      }
      for (int q = 0; q < P; ++q) {
        _mm256_mask_compressstoreu_epi32(go_entry + n_go, go.m[q], entry.v[q]);
        _mm256_mask_compressstoreu_epi32(go_particle + n_go, go.m[q], p.v[q]);
        _mm256_mask_compressstoreu_epi32(go_wall + n_go, go.m[q], wall_index.v[q]);
        _mm256_mask_compressstoreu_epi32(
            go_bonded + n_go, go.m[q],
            _mm256_mask_mov_epi32(_mm256_setzero_si256(), bonded.m[q], _mm256_set1_epi32(1)));
        n_go += static_cast<std::size_t>(__builtin_popcount(go.m[q]));
      }
      store_flags(d.active + s, n, (active & !ended) | go);
      store_flags(d.event + s, n, VM(false));
    }

    // stage B: the law (wall_entry, evaluate_contact) for the listed entries
    for (std::size_t m = 0; m < n_go; m += W) {
      const unsigned n = n_go - m < W ? static_cast<unsigned>(n_go - m) : static_cast<unsigned>(W);
      const VM go = first_lanes(n);
      const VI e = load_indices(go, go_entry + m);
      const VI p = load_indices(go, go_particle + m);
      const VI wall_index = load_indices(go, go_wall + m);
      VM bonded;
      for (int q = 0; q < P; ++q)
        bonded.m[q] = _mm256_mask_test_epi32_mask(
            go.m[q], _mm256_maskz_loadu_epi32(go.m[q], go_bonded + m + 8 * q),
            _mm256_set1_epi32(1));
      Geometry g;
      geometry(go, p, wall_index, g, true);
      const VD& gap = g.gap;
      const VD* nrm = g.nrm;
      const VM touching = (gap < zero) & go;
      VD sp[3], vp[3], wp[3], wall_v[3], wall_w[3], terms[3];
      transpose.load(go, e, d.record, wall_record_stride, sp);
      transpose.load(go, p, d.velocity, 3, vp);
      transpose.load(go, p, d.angular_velocity, 3, wp);
      for (int c = 0; c < 3; ++c) {
        wall_v[c] = param(g, go, 8 + c);
        wall_w[c] = param(g, go, 11 + c);
      }
      transpose.load(go, e, d.record + 3, wall_record_stride, terms);  // V_b, S_c, F_max
      const VD vb = terms[0], sc = terms[1], capmax = terms[2];
      const VD sep = gather(go, times(e, wall_record_stride), d.record + 6);
      const VM bridges = param(g, go, 14) > half;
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
      const VD fn_touch = k * (-gap) - gamma * vn;
      const VD fn_abs = abs_(fn_touch);
      const VD vt[3] = {vc[0] - vn * nrm[0], vc[1] - vn * nrm[1], vc[2] - vn * nrm[2]};
      // the sliding spring into the tangent plane, its length kept (none: as it is)
      const VD before = sp[0] * sp[0] + sp[1] * sp[1] + sp[2] * sp[2];
      const VD s_along = sp[0] * nrm[0] + sp[1] * nrm[1] + sp[2] * nrm[2];
      VD spring[3] = {sp[0] - s_along * nrm[0], sp[1] - s_along * nrm[1], sp[2] - s_along * nrm[2]};
      const VD after = spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2];
      const VM turned = after > zero;
      const VD keep = sqrt_(before / select(turned, after, one));
      const VM unchanged = before == zero;
      for (int c = 0; c < 3; ++c) {
        spring[c] = select(turned, spring[c] * keep, spring[c]);
        spring[c] = select(unchanged, sp[c], spring[c]);
        spring[c] = spring[c] + vt[c] * dt;  // spring-dashpot-slider
      }
      VD ft[3] = {minus_kt * spring[0] - gt * vt[0], minus_kt * spring[1] - gt * vt[1],
                  minus_kt * spring[2] - gt * vt[2]};
      const VD f2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
      const VD limit_static = mu_s * fn_abs;
      const VM slips = f2 > limit_static * limit_static;
      const VD scale = (mu_d * fn_abs) / sqrt_(select(slips, f2, one));
      for (int c = 0; c < 3; ++c) {
        const VD capped = ft[c] * scale;
        const VD reset = kt_positive ? (capped + gt * vt[c]) * inv_kt : zero;
        spring[c] = select(slips, reset, spring[c]);
        ft[c] = select(slips, capped, ft[c]);
        ft[c] = select(touching, ft[c], zero);
      }
      const VD fn = select(touching, fn_touch, zero);
      transpose.store(touching, e, d.record, wall_record_stride, spring);
      // the wall bridge (Eq. 4-6), with the record's F_max and sqrt(r / V_b)
      const VM has_bridge = VM(d.wet) & go & (vb > zero);
      const VD fcap = select(has_bridge, lanes::capillary_magnitude(gap, capmax, sep), zero);
      const VD f_along = -fcap;
      const VM event = VM(d.wet) & go & bridges & ((!bonded) | (gap >= sc));
      alignas(32) std::uint32_t at_entry[W];
      for (int q = 0; q < P; ++q) {
        _mm256_store_si256(reinterpret_cast<__m256i*>(at_entry + 8 * q), e.v[q]);
        for (unsigned b = event.m[q]; b != 0; b &= b - 1)
          d.event[at_entry[8 * q + static_cast<unsigned>(__builtin_ctz(b))]] = 1;
      }
      if (d.store_outputs) {
        const VI e3 = times(e, 3);
        scatter(go, e, d.normal_force, fn);
        scatter(go, e, d.capillary_force, fcap);
        for (int c = 0; c < 3; ++c) scatter(go, e3, d.tangential_force + c, ft[c]);
      }
      // the entries' force and torque onto their particles, in the order of the entries
      alignas(64) double f_contact[3][W], t_contact[3][W], f_bridge[3][W];
      for (int c = 0; c < 3; ++c) {
        const VD fc = nrm[c] * fn + ft[c];
        const VD fb = nrm[c] * f_along;
        const int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        const VD tc = arm[c1] * ft[c2] - arm[c2] * ft[c1];
        for (int q = 0; q < P; ++q) {
          _mm512_store_pd(f_contact[c] + 8 * q, fc.v[q]);
          _mm512_store_pd(f_bridge[c] + 8 * q, fb.v[q]);
          _mm512_store_pd(t_contact[c] + 8 * q, tc.v[q]);
        }
      }
      for (int q = 0; q < P; ++q) {
        for (unsigned b = go.m[q]; b != 0; b &= b - 1) {
          const unsigned l = static_cast<unsigned>(__builtin_ctz(b));
          const unsigned at_lane = l + 8u * static_cast<unsigned>(q);
          const std::size_t at =
              3 * (static_cast<std::size_t>(go_particle[m + at_lane]) - d.force_first);
          if ((touching.m[q] >> l) & 1u) {
            for (int c = 0; c < 3; ++c) d.force[at + c] += f_contact[c][at_lane];
            for (int c = 0; c < 3; ++c) d.torque[at + c] += t_contact[c][at_lane];
          }
          if ((has_bridge.m[q] >> l) & 1u)
            for (int c = 0; c < 3; ++c) d.force[at + c] += f_bridge[c][at_lane];
        }
      }
    }
  }
}

}  // namespace wetdem
