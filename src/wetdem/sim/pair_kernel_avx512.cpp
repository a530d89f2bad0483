// The AVX-512 pair kernel: eight list pairs at once through the lane law of sim/pair_lanes.hpp,
// with the same operations as the portable kernel and so the same bits. Built with AVX-512 flags
// (src/CMakeLists.txt) and called only where avx512_pair_kernel_supported() says so. Everything
// here has internal linkage, so no AVX-512 code leaks into the portable build.
#include <immintrin.h>

#include <cstring>

#include "wetdem/sim/pair_kernel.hpp"

namespace wetdem {

namespace {

// A mask of eight lanes.
struct VM {
  __mmask8 m = 0;
  VM() = default;
  explicit VM(bool b) : m(b ? 0xFF : 0) {}
  explicit VM(__mmask8 x) : m(x) {}
};
inline VM operator&(VM a, VM b) {
  return VM(static_cast<__mmask8>(a.m & b.m));
}
inline VM operator|(VM a, VM b) {
  return VM(static_cast<__mmask8>(a.m | b.m));
}
inline VM operator!(VM a) {
  return VM(static_cast<__mmask8>(~a.m));
}

// Eight doubles.
struct VD {
  __m512d v;
  VD() = default;
  VD(__m512d x) : v(x) {}                          // NOLINT: implicit by design
  explicit VD(double d) : v(_mm512_set1_pd(d)) {}  // a constant in every lane
};
inline VD operator+(VD a, VD b) {
  return _mm512_add_pd(a.v, b.v);
}
inline VD operator-(VD a, VD b) {
  return _mm512_sub_pd(a.v, b.v);
}
inline VD operator*(VD a, VD b) {
  return _mm512_mul_pd(a.v, b.v);
}
inline VD operator/(VD a, VD b) {
  return _mm512_div_pd(a.v, b.v);
}
inline VD operator-(VD a) {  // exact negation (flips the sign bit), as -x for a double
  return _mm512_castsi512_pd(_mm512_xor_si512(
      _mm512_castpd_si512(a.v), _mm512_set1_epi64(static_cast<long long>(1ULL << 63))));
}
inline VM operator<(VD a, VD b) {
  return VM(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ));
}
inline VM operator<=(VD a, VD b) {
  return VM(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ));
}
inline VM operator>(VD a, VD b) {
  return VM(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ));
}
inline VM operator>=(VD a, VD b) {
  return VM(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ));
}
inline VD sqrt_(VD a) {
  return _mm512_maskz_sqrt_pd(0xFF, a.v);  // (the unmasked form warns in g++ 12)
}
inline VD abs_(VD a) {
  return _mm512_abs_pd(a.v);
}
inline VD select(VM m, VD a, VD b) {
  return _mm512_mask_blend_pd(m.m, b.v, a.v);
}

inline VD gather(__mmask8 m, __m256i index, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, index, base, 8);
}
inline void scatter(__mmask8 m, __m256i index, double* base, VD value) {
  _mm512_mask_i32scatter_pd(base, m, index, value.v, 8);
}

// Bytes <-> lane masks for the per-pair flag arrays (n lanes, n <= 8).
inline __mmask8 load_flags(const std::uint8_t* p, unsigned n) {
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, p, n);
  return static_cast<__mmask8>(_pext_u64(bytes, 0x0101010101010101ULL));
}
inline void store_flags(std::uint8_t* p, unsigned n, __mmask8 m) {
  const std::uint64_t bytes = _pdep_u64(m, 0x0101010101010101ULL);
  std::memcpy(p, &bytes, n);
}

// A pair that no longer has a force: its record holds no spring and its results are zero.
void end_pair(const PairKernelData& d, std::size_t k) {
  double* rec = d.record + pair_record_stride * k;
  rec[0] = rec[1] = rec[2] = 0.0;
  for (int c = 0; c < 3; ++c) d.force[3 * k + c] = 0.0;
  for (int c = 0; c < 6; ++c) d.torque[6 * k + c] = 0.0;
  d.normal_force[k] = 0.0;
  d.capillary_force[k] = 0.0;
  d.active[k] = 0;
}

}  // namespace

bool avx512_pair_kernel_supported() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("bmi2");
}

void pair_kernel_avx512(const PairKernelData& d, std::size_t k0, std::size_t k1) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i lane3 = _mm256_mullo_epi32(lane, _mm256_set1_epi32(3));
  const __m256i lane6 = _mm256_mullo_epi32(lane, _mm256_set1_epi32(6));
  const __m256i lane_bonded = _mm256_add_epi32(
      _mm256_mullo_epi32(lane, _mm256_set1_epi32(static_cast<int>(8 * pair_record_stride))),
      _mm256_set1_epi32(static_cast<int>(pair_record_bonded_offset)));
  const VD zero(0.0);
  for (std::size_t k = k0; k < k1; k += 8) {
    const unsigned n = k1 - k < 8 ? static_cast<unsigned>(k1 - k) : 8u;
    const __mmask8 lanes_in = static_cast<__mmask8>((1u << n) - 1u);
    const __m256i i = _mm256_maskz_loadu_epi32(lanes_in, d.first + k);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes_in, d.second + k);
    const __m256i i3 = _mm256_add_epi32(_mm256_add_epi32(i, i), i);
    const __m256i j3 = _mm256_add_epi32(_mm256_add_epi32(j, j), j);

    // every pair: the gap
    lanes::PairIn<VD, VM> in;
    for (int c = 0; c < 3; ++c)
      in.d[c] = gather(lanes_in, i3, d.position + c) - gather(lanes_in, j3, d.position + c);
    in.ri = gather(lanes_in, i, d.radius);
    in.rj = gather(lanes_in, j, d.radius);
    VD dist;
    const VD gap = lanes::gap_of(in.d, in.ri, in.rj, dist);
    _mm512_mask_storeu_pd(d.gap + k, lanes_in, gap.v);

    // which pairs have a force: touching, or with a record (was_in_contact implies active)
    const __mmask8 active = load_flags(d.active + k, n);
    const char* rec_bytes = reinterpret_cast<const char*>(d.record + pair_record_stride * k);
    const __m256i bonded_word =
        _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), active, lane_bonded, rec_bytes, 1);
    in.bonded = VM(_mm256_mask_test_epi32_mask(active, bonded_word, _mm256_set1_epi32(0xFF)));
    const VM touching = VM(static_cast<__mmask8>((gap < zero).m & lanes_in));
    const __mmask8 need = (touching | in.bonded).m;
    for (unsigned ended = active & static_cast<__mmask8>(~need); ended != 0; ended &= ended - 1)
      end_pair(d, k + static_cast<unsigned>(__builtin_ctz(ended)));
    store_flags(d.active + k, n, need);
    if (need == 0) {
      store_flags(d.event + k, n, 0);
      continue;
    }

    // pairs with a force: the whole law
    for (int c = 0; c < 3; ++c) {
      in.vij[c] = gather(need, i3, d.velocity + c) - gather(need, j3, d.velocity + c);
      in.wi[c] = gather(need, i3, d.angular_velocity + c);
      in.wj[c] = gather(need, j3, d.angular_velocity + c);
    }
    double* rec = d.record + pair_record_stride * k;
    for (int c = 0; c < 3; ++c) in.spring[c] = gather(need, lane6, rec + c);
    in.bridge_volume = gather(need, lane6, rec + 3);
    in.rupture_distance = gather(need, lane6, rec + 4);
    lanes::PairOut<VD, VM> out;
    lanes::pair_force(d.law, in, out);
    for (int c = 0; c < 3; ++c) {
      scatter(need, lane6, rec + c, out.spring[c]);
      scatter(need, lane3, d.force + 3 * k + c, out.force[c]);
      scatter(need, lane6, d.torque + 6 * k + c, out.torque_i[c]);
      scatter(need, lane6, d.torque + 6 * k + 3 + c, out.torque_j[c]);
    }
    _mm512_mask_storeu_pd(d.normal_force + k, need, out.normal_force.v);
    _mm512_mask_storeu_pd(d.capillary_force + k, need, out.capillary_force.v);
    store_flags(d.event + k, n, static_cast<__mmask8>(need & out.event.m));
  }
}

}  // namespace wetdem
