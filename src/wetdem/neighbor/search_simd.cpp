// The linked-cell search's candidate test (neighbor/search_kernel.hpp), a vector of cell members
// at a time, written once with Highway and dispatched at run time to the target core/simd.hpp
// chose (as the force kernels, engine/pair_kernel_simd.cpp). The near members are then listed
// in member order, as the portable loop lists them.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "wetdem/neighbor/search_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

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
  const hn::Rebind<std::uint32_t, decltype(d)> du;  // the members' indices, as many lanes
  constexpr std::size_t N = hn::MaxLanes(hn::ScalableTag<double>());
  static_assert(N <= member_padding);
  const auto x0 = hn::Set(d, xi[0]), y0 = hn::Set(d, xi[1]), z0 = hn::Set(d, xi[2]),
             r0 = hn::Set(d, ri), s = hn::Set(d, skin);
  const auto self = hn::Set(du, i);
  for (std::uint32_t m = m0; m < m1; m += N) {
    // whole vectors (the arrays are padded), the lanes beyond the run left out
    const auto in = hn::FirstN(d, m1 - m);
    const auto dx = hn::LoadU(d, members.x + m) - x0;
    const auto dy = hn::LoadU(d, members.y + m) - y0;
    const auto dz = hn::LoadU(d, members.z + m) - z0;
    const auto d2 = (dx * dx + dy * dy) + dz * dz;
    const auto reach = (r0 + hn::LoadU(d, members.r + m)) + s;
    std::uint8_t bits[8] = {};  // (the doubles' mask as the indices': through its bits)
    hn::StoreMaskBits(d, hn::And(in, d2 <= reach * reach), bits);
    const auto near = hn::LoadMaskBits(du, bits);
    const auto j = hn::LoadU(du, members.index + m);
    n_up += hn::CompressStore(j, hn::And(near, j > self), du, up + n_up);
    const auto below = hn::And(near, j < self);
    if (!hn::AllFalse(du, below))  // (rare: a particle that left the cell order)
      n_down += hn::CompressStore(j, below, du, down + n_down);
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
