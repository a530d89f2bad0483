// The vector target of the kernels (engine/pair_kernel_simd.cpp, neighbor/search_simd.cpp): one
// Highway target for the whole process, the best this processor has unless the environment
// variable WETDEM_SIMD names another:
//   WETDEM_SIMD=scalar   the portable kernels of engine/forces.cpp (also: 0)
//   WETDEM_SIMD=avx512 | avx2 | sse4 | sve_256 | sve2_128 | neon | hwy_scalar | ...   that
//   Highway target
//   unset, empty, 1 or best: the best with vectors of four doubles or more (AVX2, AVX-512,
//   SVE_256) or NEON; without them the portable kernels (SSE4 measured slower than those,
//   core/simd.cpp).
// Every choice gives the same bits (the kernels run the portable law's operations in its order).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wetdem {

// A Highway target bit (HWY_AVX3, HWY_AVX2, ...), or 0: the portable scalar path.
using SimdTarget = std::int64_t;

// The chosen target; the first call reads WETDEM_SIMD and throws InputError for a name that is
// unknown or not available on this processor (the message lists those that are).
SimdTarget simd_target();
// Chooses the target for what runs next (tests and benchmarks compare the targets in one
// process); it must be one of simd_targets().
void set_simd_target(SimdTarget target);
// The targets this processor runs, best first, ending with 0 (scalar).
const std::vector<SimdTarget>& simd_targets();
// The name WETDEM_SIMD takes: "avx512", "avx2", "sse4", "emu128", "neon", ..., "scalar".
std::string simd_target_name(SimdTarget target);

}  // namespace wetdem
