// Whether the AVX-512 code paths may run: the processor has the instructions they use (checked
// by their callers) and the environment does not turn them off (WETDEM_SIMD=0, which makes
// every kernel and the neighbour search take their portable paths; the same bits either way).
#pragma once

#include <cstdlib>
#include <string_view>

namespace wetdem {

inline bool simd_allowed_by_environment() {
  const char* env = std::getenv("WETDEM_SIMD");
  return !(env != nullptr && std::string_view(env) == "0");
}

}  // namespace wetdem
