// The linked-cell search's candidate test, eight members at a time (neighbor/search_kernel.hpp).
// Built with AVX-512 flags (src/CMakeLists.txt) and called only where
// avx512_pair_kernel_supported() says so; nothing here but near_members_avx512 has external
// linkage. Compressing in a register and storing the whole register is used instead of a
// compress-store to memory, which costs about 4.5 TSC cycles on the AMD machine.
#include <immintrin.h>

#include "wetdem/neighbor/search_kernel.hpp"

namespace wetdem {

void near_members_avx512(const CellMembers& members, std::uint32_t m0, std::uint32_t m1,
                         std::uint32_t i, const double xi[3], double ri, double skin,
                         std::uint32_t* up, std::size_t& n_up, std::uint32_t* down,
                         std::size_t& n_down) {
  const __m512d x0 = _mm512_set1_pd(xi[0]), y0 = _mm512_set1_pd(xi[1]), z0 = _mm512_set1_pd(xi[2]),
                r0 = _mm512_set1_pd(ri), s = _mm512_set1_pd(skin);
  const __m256i self = _mm256_set1_epi32(static_cast<int>(i));
  for (std::uint32_t m = m0; m < m1; m += 8) {
    const unsigned left = m1 - m;
    const __mmask8 in =
        left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, members.x + m), x0);
    const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, members.y + m), y0);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(in, members.z + m), z0);
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __m512d reach =
        _mm512_add_pd(_mm512_add_pd(r0, _mm512_maskz_loadu_pd(in, members.r + m)), s);
    const __mmask8 near = _mm512_mask_cmp_pd_mask(in, d2, _mm512_mul_pd(reach, reach), _CMP_LE_OQ);
    const __m256i j = _mm256_maskz_loadu_epi32(in, members.index + m);
    const __mmask8 above = _mm256_mask_cmpgt_epu32_mask(near, j, self);
    const __mmask8 below = _mm256_mask_cmplt_epu32_mask(near, j, self);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(up + n_up),
                        _mm256_maskz_compress_epi32(above, j));
    n_up += static_cast<std::size_t>(__builtin_popcount(above));
    if (below != 0) {  // (rare: a particle that left the cell order since the last re-sort)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(down + n_down),
                          _mm256_maskz_compress_epi32(below, j));
      n_down += static_cast<std::size_t>(__builtin_popcount(below));
    }
  }
}

}  // namespace wetdem
