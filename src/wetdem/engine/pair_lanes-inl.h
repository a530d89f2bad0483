// The particle-particle force law written once for a "lane" type: T = double (one pair, the scalar
// kernel) or a SIMD vector of doubles (several pairs at once, engine/pair_kernel_simd.cpp, through
// Highway). Both kernels run this same sequence of IEEE operations (no fused multiply-add:
// -ffp-contract=off; square root and division are correctly rounded on every target), so they
// give the same bits.
//
// The law is that of contact/contact_law.hpp with the contact law of the pass (contact/
// contact_laws.hpp: its stiffnesses and dampings, contact_coefficients) and the bridge law of
// the run (liquid/bridge_laws.hpp: capillary_magnitude):
//   normal:  f_n = f_el(delta) - gamma v_n  (v_n = v_c . n; delta = -s > 0; linear: f_el = k delta)
//   sliding (Cundall & Strack 1979, Luding 2008): spring xi rotated into the tangent plane with
//     its length kept, xi += v_t dt, F_t = -k_t xi - gamma_t v_t, capped at mu_d |f_n| when
//     |F_t| > mu_s |f_n| (xi reset to match the capped force)
//   capillary (default Willett et al. 2000, thesis Eq. 4-6): along -n with the bridge's record
//     terms (pair radius r = 2 r*)
//   torques: tau_i = -a_i n x F_t, tau_j = -a_j n x F_t with a = r + s/2 (centre to contact point)
// Branches become selects: every lane computes every part and keeps the one its case needs. The
// laws are template parameters: a kernel is compiled once per pair of laws, and with_laws picks
// the one of the pass (one branch per call, not per pair).
//
// The laws' lane parts (one per law file) are included below inside this file's namespace, by
// including the two registries in lanes mode (WETDEM_LAW_LANES); their plain parts are included
// here first, outside any namespace.
//
// A Highway "-inl" header: the vector unit includes it once per target (foreach_target.h), each
// time into that target's namespace wetdem::HWY_NAMESPACE::lanes, so that the templates are
// compiled with the target's instructions. The portable kernel (engine/forces.cpp) defines
// WETDEM_LANES_PORTABLE and includes it once, without Highway, into wetdem::portable::lanes, and
// uses the templates with T = double: plain C++ for the baseline processor (a Highway namespace
// would carry its target's attributes, e.g. +crypto for NEON, which the portable code lacks).
#if defined(WETDEM_LANES_PORTABLE)
#ifndef WETDEM_ENGINE_PAIR_LANES_PORTABLE_H_
#define WETDEM_ENGINE_PAIR_LANES_PORTABLE_H_
#define WETDEM_LANES_INCLUDE 1
#endif
#elif defined(WETDEM_ENGINE_PAIR_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef WETDEM_ENGINE_PAIR_LANES_INL_H_
#undef WETDEM_ENGINE_PAIR_LANES_INL_H_
#else
#define WETDEM_ENGINE_PAIR_LANES_INL_H_
#endif
#define WETDEM_LANES_INCLUDE 1
#endif

#ifdef WETDEM_LANES_INCLUDE
#undef WETDEM_LANES_INCLUDE

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>

#include "wetdem/contact/contact_laws.hpp"
#include "wetdem/engine/pair_kernel.hpp"
#include "wetdem/liquid/bridge_laws.hpp"

#ifdef WETDEM_LANES_PORTABLE
namespace wetdem {
namespace portable {
namespace lanes {
#else
#include "hwy/highway.h"
HWY_BEFORE_NAMESPACE();
namespace wetdem {
namespace HWY_NAMESPACE {
namespace lanes {
#endif

// The scalar lane (one pair). Declared before the templates so that they find them for double;
// the vector units never call these (their vector type brings its own, found by argument
// lookup).
inline double sqrt_(double x) {
  return std::sqrt(x);
}
inline double abs_(double x) {
  return std::fabs(x);
}
inline double select(bool m, double a, double b) {
  return m ? a : b;
}

using ::wetdem::lanes::PairLawParams;

// What a contact law gives for one touching contact (contact/contact_law.hpp, ContactStiffness):
// the elastic normal force, the dampings, the springs' stiffnesses and -1/k (0 where k = 0).
template <class T>
struct LawCoefficients {
  T elastic, damping;  // f_el(delta) [N], gamma [kg/s]
  T tangential_stiffness, tangential_damping, minus_inverse_tangential_stiffness;
  T rolling_stiffness, rolling_damping, minus_inverse_rolling_stiffness;
};

// The Coulomb limits' coefficients of a contact: mu_s, mu_d, mu_r [-] (the pass's, or with several
// species each lane's pair's).
template <class T>
struct Friction {
  T sliding_static, sliding_dynamic, rolling;
};
template <class T>
inline Friction<T> friction_of(const PairLawParams& p) {
  return {T(p.friction_static), T(p.friction_dynamic), T(p.rolling_friction)};
}

// The laws' lane parts: contact_coefficients(law, overlap, r*, m*, c) of each contact law,
// capillary_magnitude(law, gap, F at contact, scale, shape) of each bridge law.
#define WETDEM_LAW_LANES
#include "wetdem/contact/contact_laws.hpp"  // IWYU pragma: keep
#include "wetdem/liquid/bridge_laws.hpp"    // IWYU pragma: keep
#undef WETDEM_LAW_LANES

// f(type_identity<ContactLaw>{}, type_identity<BridgeLaw>{}) for the laws of indices `contact`
// (ContactLaws) and `bridge` (BridgeLaws): the kernels' one dispatch, once per call.
template <class F, std::size_t... C, std::size_t... B>
[[gnu::always_inline]] inline void with_laws_of(std::uint8_t contact, std::uint8_t bridge, F&& f,
                                                std::index_sequence<C...>,
                                                std::index_sequence<B...>) {
  auto with_bridge = [&](auto contact_law) {
    ((bridge == B
          ? (f(contact_law, std::type_identity<std::tuple_element_t<B, ::wetdem::BridgeLaws>>{}),
             true)
          : false) ||
     ...);
  };
  ((contact == C
        ? (with_bridge(std::type_identity<std::tuple_element_t<C, ::wetdem::ContactLaws>>{}), true)
        : false) ||
   ...);
}
template <class F>
[[gnu::always_inline]] inline void with_laws(std::uint8_t contact, std::uint8_t bridge, F&& f) {
  with_laws_of(contact, bridge, f, std::make_index_sequence<::wetdem::contact_law_count>{},
               std::make_index_sequence<::wetdem::bridge_law_count>{});
}

// One pair's inputs. d = x_i - x_j; v_ij = v_i - v_j.
template <class T, class M>
struct PairIn {
  T d[3], dist, ri, rj, vij[3], wi[3], wj[3], spring[3];  // dist = |d|, from gap_of
  T mass;  // m* [kg], for a law that needs it (Law::needs_mass), else unread
  T capillary_max, separation_scale, rupture_distance;  // of the bridge (ContactRecord)
  T capillary_shape;  // the bridge law's third term (Bridge::needs_shape), else unread
  M bonded;           // was_in_contact
};

template <class T, class M>
struct PairOut {
  T gap, force[3], torque_i[3], torque_j[3], normal_force, capillary_force, spring[3];
  M event;  // a formation or rupture candidate for the bridge stage
  // for the scalar kernel's optional parts (rolling resistance, lubrication)
  T normal[3], normal_force_abs, reduced_radius, normal_velocity;
  LawCoefficients<T> law;  // the contact law's coefficients (rolling resistance reads them)
};

// The distance part, the only one every list pair needs: gap s = |d| - r_i - r_j.
template <class T>
inline T gap_of(const T d[3], const T& ri, const T& rj, T& dist) {
  dist = sqrt_(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  return dist - ri - rj;
}

// Reduced mass m* = 1 / (1/m_i + 1/m_j) [kg] from the inverse masses (a wall: inv_j = 0); zero
// where both are fixed (1/m = 0: such a pair moves neither body, and gets no damping).
template <class T>
inline T reduced_mass(const T& inv_i, const T& inv_j) {
  const T sum = inv_i + inv_j;
  const auto moves = sum > T(0.0);
  return select(moves, T(1.0) / select(moves, sum, T(1.0)), T(0.0));
}

// Viscous lubrication of a bridge whose bodies are apart (not in the thesis; SPEC 3, off by
// default; Reynolds' squeeze film between spheres): F = -6 pi mu_l r*^2 v_n / s along n, the gap s
// held at r*/100 and above (a wall: r* = r_i). Added where V_b > 0 and s > 0.
template <class T>
inline T lubrication_force(double viscosity, const T& r_star, const T& gap, const T& vn) {
  const T least = T(0.01) * r_star;
  const T s = select(gap < least, least, gap);  // (std::max(gap, least))
  return T(-6.0 * 3.14159265358979323846) * T(viscosity) * r_star * r_star * vn / s;
}

// A pair with a record (a bridge, or an empty contact) that does not touch (s >= 0): only the
// capillary force along -n acts; no torque, and the sliding spring stays as it is. `dist` and
// `gap` from gap_of. Most pairs with a force in a flowing wet bed are of this kind.
template <class Bridge, class T, class M>
inline void apart_force(const T d[3], const T& dist, const T& gap, const T& capillary_max,
                        const T& separation_scale, const T& capillary_shape,
                        const T& rupture_distance, T force[3], T& capillary_force, M& event) {
  const T inv = T(1.0) / dist;
  capillary_force =
      capillary_magnitude(Bridge{}, gap, capillary_max, separation_scale, capillary_shape);
  const T along_n = -capillary_force;
  for (int c = 0; c < 3; ++c) force[c] = along_n * (inv * d[c]);
  event = gap >= rupture_distance;  // rupture
}

// A spring-dashpot-slider with history (contact/contact_law.hpp, detail::, operation for
// operation): the spring xi rotated into the plane normal to n with its length kept (left as it
// is when it is zero), xi += v dt, F = -k xi - gamma v, capped at limit_dynamic where
// |F| > limit_static (xi reset to match; minus_inv_k = -1 / k, used where k > 0). `spring` in
// and out; returns F in f.
template <class T, class M>
[[gnu::always_inline]] inline void spring_dashpot_slider(const T n[3], const T v[3], const T& k,
                                                         const T& gamma, const T& minus_inv_k,
                                                         const T& limit_static,
                                                         const T& limit_dynamic, const T& dt,
                                                         T spring[3], T f[3]) {
  const T before = spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2];
  const T along = spring[0] * n[0] + spring[1] * n[1] + spring[2] * n[2];
  T s[3] = {spring[0] - n[0] * along, spring[1] - n[1] * along, spring[2] - n[2] * along};
  const T after = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  const M turned = after > T(0.0);
  const T keep = sqrt_(before / select(turned, after, T(1.0)));
  const M unchanged = before == T(0.0);
  for (int c = 0; c < 3; ++c) {
    s[c] = select(turned, s[c] * keep, s[c]);
    s[c] = select(unchanged, spring[c], s[c]);
    s[c] = s[c] + v[c] * dt;
  }
  const T mk = -k;
  for (int c = 0; c < 3; ++c) f[c] = mk * s[c] - gamma * v[c];
  const T f2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
  const M slips = f2 > limit_static * limit_static;
  const T scale = limit_dynamic / sqrt_(select(slips, f2, T(1.0)));
  const M springs = k > T(0.0);
  for (int c = 0; c < 3; ++c) {
    const T capped = f[c] * scale;
    const T reset = select(springs, (capped + gamma * v[c]) * minus_inv_k, T(0.0));
    spring[c] = select(slips, reset, s[c]);
    f[c] = select(slips, capped, f[c]);
  }
}

// The whole law for a pair with a force (touching, or bridged / an empty contact while apart):
// contact law Law (its parameters `law`), bridge law Bridge.
// `law`: the contact law's numbers (Law, or Law::Of<T>: each lane its pair's where there are
// several species), `friction` the Coulomb limits' coefficients.
template <class Law, class Bridge, class LawNumbers, class T, class M>
[[gnu::always_inline]] inline void pair_force(const PairLawParams& p, const LawNumbers& law,
                                              const Friction<T>& friction, const PairIn<T, M>& in,
                                              PairOut<T, M>& out) {
  const T dist = in.dist;
  const T gap = dist - in.ri - in.rj;  // (as gap_of)
  out.gap = gap;
  const T inv = T(1.0) / dist;
  const T n[3] = {inv * in.d[0], inv * in.d[1], inv * in.d[2]};
  const T r_star = in.ri * in.rj / (in.ri + in.rj);
  const T ai = in.ri + T(0.5) * gap, aj = in.rj + T(0.5) * gap;
  // contact-point velocity of i relative to j: v_ij - (a_i w_i + a_j w_j) x n
  const T u[3] = {ai * in.wi[0] + aj * in.wj[0], ai * in.wi[1] + aj * in.wj[1],
                  ai * in.wi[2] + aj * in.wj[2]};
  const T vc[3] = {in.vij[0] - (u[1] * n[2] - u[2] * n[1]), in.vij[1] - (u[2] * n[0] - u[0] * n[2]),
                   in.vij[2] - (u[0] * n[1] - u[1] * n[0])};
  const M touching = gap < T(0.0);

  // the contact law's coefficients at this overlap, then the normal force (linear: Eq. 2)
  LawCoefficients<T>& co = out.law;
  contact_coefficients(law, -gap, r_star, in.mass, co);
  const T vn = vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
  const T fn = co.elastic - co.damping * vn;
  const T fn_abs = abs_(fn);
  for (int c = 0; c < 3; ++c) out.normal[c] = n[c];
  out.normal_force_abs = fn_abs;
  out.reduced_radius = r_star;
  out.normal_velocity = vn;
  const T vt[3] = {vc[0] - vn * n[0], vc[1] - vn * n[1], vc[2] - vn * n[2]};

  // sliding spring: rotated into the tangent plane, length kept (as spring_dashpot_slider, but a
  // spring whose square underflows to zero is projected too: measured 2-3 % faster on the portable
  // path, dry drum, than the shared law)
  const T* sp = in.spring;
  const T before = sp[0] * sp[0] + sp[1] * sp[1] + sp[2] * sp[2];
  const T along = sp[0] * n[0] + sp[1] * n[1] + sp[2] * n[2];
  T s[3] = {sp[0] - along * n[0], sp[1] - along * n[1], sp[2] - along * n[2]};
  const T after = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  const M turned = after > T(0.0);
  const T keep = select(turned, sqrt_(before / select(turned, after, T(1.0))), T(1.0));
  const T dt(p.dt);
  for (int k = 0; k < 3; ++k) s[k] = s[k] * keep + vt[k] * dt;
  // trial force and Coulomb cap
  const T kt = co.tangential_stiffness, gt = co.tangential_damping;
  T ft[3] = {(-kt) * s[0] - gt * vt[0], (-kt) * s[1] - gt * vt[1], (-kt) * s[2] - gt * vt[2]};
  const T f2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
  const T limit_static = friction.sliding_static * fn_abs;
  const M slips = f2 > limit_static * limit_static;
  const T scale = friction.sliding_dynamic * fn_abs / sqrt_(select(slips, f2, T(1.0)));
  const T inv_kt = co.minus_inverse_tangential_stiffness;
  for (int k = 0; k < 3; ++k) {
    const T capped = ft[k] * scale;
    s[k] = select(slips, inv_kt * (capped + gt * vt[k]), s[k]);
    ft[k] = select(slips, capped, ft[k]);
  }

  // only touching pairs have the contact force; a bridged pair apart keeps its spring
  const T zero(0.0);
  out.normal_force = select(touching, fn, zero);
  for (int k = 0; k < 3; ++k) {
    ft[k] = select(touching, ft[k], zero);
    out.spring[k] = select(touching, s[k], sp[k]);
    out.force[k] = out.normal_force * n[k] + ft[k];
  }
  const T cx[3] = {n[1] * ft[2] - n[2] * ft[1], n[2] * ft[0] - n[0] * ft[2],
                   n[0] * ft[1] - n[1] * ft[0]};
  const T mai = -ai, maj = -aj;
  for (int k = 0; k < 3; ++k) {
    out.torque_i[k] = mai * cx[k];
    out.torque_j[k] = maj * cx[k];
  }

  // capillary bridge (the bridge law), along -n, with the bridge state of the previous step
  out.capillary_force = zero;
  out.event = M(false);
  if (p.wet) {
    const M has = in.separation_scale > zero;  // V_b > 0
    const T fcap = capillary_magnitude(Bridge{}, gap, in.capillary_max, in.separation_scale,
                                       in.capillary_shape);
    out.capillary_force = fcap;
    const T along_n = -fcap;
    for (int k = 0; k < 3; ++k)
      out.force[k] = select(has, out.force[k] + along_n * n[k], out.force[k]);
    // formation: every pair with a force that has no record yet; rupture: apart beyond S_c
    out.event = (!in.bonded) | (gap >= in.rupture_distance);
  }
}

// Rolling resistance of a touching pair (Luding 2008; the law of contact/contact_law.hpp):
// v_r = -r* (w_i - w_j) x n through the spring-dashpot-slider above with k_r, gamma_r of the
// contact law (c) and the cap mu_r |f_n|; the torque pair tau_i -= r* n x F_r,
// tau_j += r* n x F_r. `spring` in and out; `torque` the r* n x F_r.
template <class T, class M>
inline void rolling_torque(const PairLawParams& p, const LawCoefficients<T>& c,
                           const T& rolling_friction, const T n[3], const T& r_star, const T wi[3],
                           const T wj[3], const T& normal_force_abs, T spring[3], T torque[3]) {
  const T wij[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
  const T mr = -r_star;
  const T vr[3] = {(wij[1] * n[2] - wij[2] * n[1]) * mr, (wij[2] * n[0] - wij[0] * n[2]) * mr,
                   (wij[0] * n[1] - wij[1] * n[0]) * mr};
  const T limit = rolling_friction * normal_force_abs;
  T f[3];
  spring_dashpot_slider<T, M>(n, vr, c.rolling_stiffness, c.rolling_damping,
                              c.minus_inverse_rolling_stiffness, limit, limit, T(p.dt), spring, f);
  torque[0] = (n[1] * f[2] - n[2] * f[1]) * r_star;
  torque[1] = (n[2] * f[0] - n[0] * f[2]) * r_star;
  torque[2] = (n[0] * f[1] - n[1] * f[0]) * r_star;
}

}  // namespace lanes
}  // namespace HWY_NAMESPACE (or portable)
}  // namespace wetdem
#ifndef WETDEM_LANES_PORTABLE
HWY_AFTER_NAMESPACE();
#endif

#endif  // WETDEM_LANES_INCLUDE
