// The linked-cell search's candidate test (neighbor/search_kernel.hpp), a vector of cell members
// at a time, written once with Highway and dispatched at run time to the target core/simd.hpp
// chose (as the force kernels, engine/pair_kernel_simd.cpp). The near members are then listed
// in member order, as the portable loop lists them. On 64-bit Arm this file is also compiled once
// per fixed SVE vector length, as engine/pair_kernel_simd.cpp (its head says how); the arithmetic
// is written with Highway's named operations, as SVE's sizeless vectors take no operators.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "wetdem/neighbor/search_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/highway.h"
#include "wetdem/core/simd.hpp"
#include "wetdem/neighbor/search_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace wetdem {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;
// (a unit of one SVE length: that target's test only, not the baseline's again)
#if !defined(WETDEM_SVE_BITS) || HWY_TARGET != HWY_STATIC_TARGET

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
    const auto dx = hn::Sub(hn::LoadU(d, members.x + m), x0);
    const auto dy = hn::Sub(hn::LoadU(d, members.y + m), y0);
    const auto dz = hn::Sub(hn::LoadU(d, members.z + m), z0);
    const auto d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
    const auto reach = hn::Add(hn::Add(r0, hn::LoadU(d, members.r + m)), s);
    std::uint8_t bits[8] = {};  // (the doubles' mask as the indices': through its bits)
    hn::StoreMaskBits(d, hn::And(in, hn::Le(d2, hn::Mul(reach, reach))), bits);
    const auto near = hn::LoadMaskBits(du, bits);
    const auto j = hn::LoadU(du, members.index + m);
    n_up += hn::CompressStore(j, hn::And(near, hn::Gt(j, self)), du, up + n_up);
    const auto below = hn::And(near, hn::Lt(j, self));
    if (!hn::AllFalse(du, below))  // (rare: a particle that left the cell order)
      n_down += hn::CompressStore(j, below, du, down + n_down);
  }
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
extern const NearMembersKernel near_members = &wetdem::N_SVE_256::NearMembers;
#else
extern const NearMembersKernel near_members = &wetdem::N_SVE2_128::NearMembers;
#endif
}  // namespace WETDEM_SVE_NAMESPACE
#else
HWY_EXPORT(NearMembers);
void near_members_simd(const CellMembers& members, std::uint32_t m0, std::uint32_t m1,
                       std::uint32_t i, const double xi[3], double ri, double skin,
                       std::uint32_t* up, std::size_t& n_up, std::uint32_t* down,
                       std::size_t& n_down) {
#ifdef WETDEM_SVE_UNITS  // a fixed SVE length, where core/simd.hpp chose one
  const NearMembersKernel sve = simd_target() == HWY_SVE_256    ? sve256::near_members
                                : simd_target() == HWY_SVE2_128 ? sve2_128::near_members
                                                                : nullptr;
  if (sve != nullptr) return sve(members, m0, m1, i, xi, ri, skin, up, n_up, down, n_down);
#endif
  HWY_DYNAMIC_DISPATCH(NearMembers)(members, m0, m1, i, xi, ri, skin, up, n_up, down, n_down);
}
#endif
}  // namespace wetdem
#endif
