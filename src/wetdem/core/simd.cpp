#include "wetdem/core/simd.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <mutex>
#include <string_view>

#include "hwy/highway.h"
#include "hwy/targets.h"
#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {
SimdTarget chosen = -1;  // -1: not chosen yet

// The default: the best target of this processor with vectors of at least four doubles (AVX2,
// AVX-512, SVE_256) or NEON. Narrower x86 targets were measured slower than the portable kernels
// here (SSE4: 1.0-1.1 x the portable time, docs/performance.md), so without AVX2 the portable path
// runs unless WETDEM_SIMD asks for them.
SimdTarget best_target() {
  for (const SimdTarget t : simd_targets()) {
#if HWY_ARCH_X86
    if (t == HWY_AVX3_DL || t == HWY_AVX3 || t == HWY_AVX2) return t;
#elif HWY_ARCH_ARM
    if (t == HWY_SVE_256 || t == HWY_NEON) return t;
#endif
  }
  return 0;
}

SimdTarget from_environment() {
  const char* env = std::getenv("WETDEM_SIMD");
  const std::string_view want = env == nullptr ? "" : env;
  const std::vector<SimdTarget>& have = simd_targets();
  if (want.empty() || want == "1" || want == "best") return best_target();
  if (want == "0") return 0;
  std::string names;
  for (const SimdTarget t : have) {
    if (simd_target_name(t) == want) return t;
    names += (names.empty() ? "" : ", ") + simd_target_name(t);
  }
  throw InputError(fmt::format(
      "WETDEM_SIMD = \"{}\" is not a vector target of this processor; allowed: {} (or best, the "
      "default: {})",
      want, names, simd_target_name(best_target())));
}
}  // namespace

const std::vector<SimdTarget>& simd_targets() {
  // (read before any choice: set_simd_target narrows what Highway reports as supported)
  static const std::vector<SimdTarget> list = [] {
    std::vector<SimdTarget> out;
#ifdef WETDEM_SVE_UNITS
    // the SVE lengths compiled in units of their own (engine/pair_kernel_simd.cpp), best first
    for (const std::int64_t t : {HWY_SVE_256, HWY_SVE2_128})
      if ((hwy::SupportedTargets() & t) != 0) out.push_back(t);
#endif
    for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) out.push_back(t);
    out.push_back(0);
    return out;
  }();
  return list;
}

std::string simd_target_name(SimdTarget target) {
  switch (target) {
    case 0:
      return "scalar";
#if HWY_ARCH_X86
    case HWY_AVX3_DL:
      return "avx512_dl";
    case HWY_AVX3:
      return "avx512";
    case HWY_AVX2:
      return "avx2";
    case HWY_SSE4:
      return "sse4";
    case HWY_SSSE3:
      return "ssse3";
#endif
#if HWY_ARCH_ARM
    case HWY_SVE_256:
      return "sve_256";
    case HWY_SVE2_128:
      return "sve2_128";
    case HWY_NEON:
      return "neon";
#endif
    case HWY_EMU128:
      return "emu128";
    case HWY_SCALAR:
      return "hwy_scalar";
    default:
      return fmt::format("target_{:#x}", static_cast<unsigned long long>(target));
  }
}

void set_simd_target(SimdTarget target) {
  bool known = false;
  for (const SimdTarget t : simd_targets()) known = known || t == target;
  if (!known)
    throw InputError(fmt::format("the vector target {} is not available on this processor",
                                 simd_target_name(target)));
  simd_targets();  // (the list first, from the real processor)
  chosen = target;
  // Highway's dispatch then takes this target (0: the kernels are not called)
  hwy::SetSupportedTargetsForTest(target == 0 ? 0 : target);
}

SimdTarget simd_target() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (chosen < 0) set_simd_target(from_environment());
  });
  return chosen;
}

}  // namespace wetdem
