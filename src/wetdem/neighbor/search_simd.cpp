// The linked-cell search's candidate test (neighbor/search_kernel.hpp), a vector of cell members
// at a time, written once with Highway and dispatched at run time to the target core/simd.hpp
// chose (as the force kernels, engine/pair_kernel_simd.cpp). The near members are then listed
// in member order, as the portable loop lists them.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "wetdem/neighbor/search_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <cstring>

#include "hwy/highway.h"
#include "wetdem/neighbor/search_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace wetdem {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

void NearMembers(const CellMembers& members, std::uint32_t m0, std::uint32_t m1, std::uint32_t i,
                 const double xi[3], double ri, double skin, std::uint32_t* up, std::size_t& n_up,
                 std::uint32_t* down, std::size_t& n_down) {
  const hn::ScalableTag<double> d;
  constexpr std::size_t N = hn::MaxLanes(hn::ScalableTag<double>());
  const auto x0 = hn::Set(d, xi[0]), y0 = hn::Set(d, xi[1]), z0 = hn::Set(d, xi[2]),
             r0 = hn::Set(d, ri), s = hn::Set(d, skin);
  alignas(64) double tail[4][N];
  for (std::uint32_t m = m0; m < m1; m += N) {
    const std::size_t left = m1 - m < N ? m1 - m : N;
    // a whole vector from the arrays; the last members of a run through a padded buffer (the
    // arrays may end there), the padding far away
    auto load = [&](const double* from, int slot, double pad) {
      if (left == N) return hn::LoadU(d, from + m);
      for (std::size_t l = 0; l < N; ++l) tail[slot][l] = l < left ? from[m + l] : pad;
      return hn::Load(d, tail[slot]);
    };
    const auto dx = load(members.x, 0, INFINITY) - x0;
    const auto dy = load(members.y, 1, INFINITY) - y0;
    const auto dz = load(members.z, 2, INFINITY) - z0;
    const auto d2 = (dx * dx + dy * dy) + dz * dz;
    const auto reach = (r0 + load(members.r, 3, 0.0)) + s;
    std::uint8_t bits[8] = {};
    hn::StoreMaskBits(d, d2 <= reach * reach, bits);
    std::uint64_t near = 0;
    std::memcpy(&near, bits, (N + 7) / 8);
    for (; near != 0; near &= near - 1) {
      const std::uint32_t j = members.index[m + static_cast<unsigned>(__builtin_ctzll(near))];
      if (j > i) up[n_up++] = j;
      if (j < i) down[n_down++] = j;  // (rare: a particle that left the cell order)
    }
  }
}

}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace wetdem
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace wetdem {
HWY_EXPORT(NearMembers);
void near_members_simd(const CellMembers& members, std::uint32_t m0, std::uint32_t m1,
                       std::uint32_t i, const double xi[3], double ri, double skin,
                       std::uint32_t* up, std::size_t& n_up, std::uint32_t* down,
                       std::size_t& n_down) {
  HWY_DYNAMIC_DISPATCH(NearMembers)(members, m0, m1, i, xi, ri, skin, up, n_up, down, n_down);
}
}  // namespace wetdem
#endif
