// The liquid-migration rule of the thesis (Hagen 2020, section 2.2 and Figure 1: MercuryDPM's
// rule after Mani, Kadau & Herrmann 2013, Granular Matter 15, 447, and Roy, Luding & Weinhart
// 2018, Phys. Rev. E 98, 052906 - the thesis' refs. 16 and 26 - with the thesis' alteration of
// section 2.3), the default rule (`liquid.migration_rule = "thesis"`); SPEC section 3. Its
// parameters: C_D = liquid.distribution_coefficient, the altered rule =
// liquid.count_empty_contacts; V_max = beta r^3 (Eq. 3) comes in as an input.
//
// Formation (thesis 2.2; pair i, j first touching): V = V_f,i + V_f,j
//   V = 0:          no bridge (an empty contact)
//   V <= V_max:     V_b = V, both films emptied
//   V > V_max:      V_b = V_max, drawn from each film in proportion to it: i gives
//                   V_max V_f,i / V, j gives V_max V_f,j / V; the rest stays in the films
//   wall bridge:    the same with the particle's film alone: V_b = min(V_f, V_max)
// Rupture (at s >= S_c = (1 + theta/2) V_b^(1/3), thesis Eq. 7; liquid/bridge_law.hpp):
//   pair bridge:    each particle receives h = V_b / 2 ("divided equally between the two
//                   particles", thesis 2.2)
//   wall bridge:    the particle receives h = V_b (the wall keeps nothing; SPEC section 3)
//   each particle:  n = its other bridges that count (below): to pair bridges only for a pair
//                   rupture, to pair and wall bridges for a wall rupture; n = 0: all of h to the
//                   film; else each receives q = C_D h / n, capped at its V_max (it takes
//                   min(q, V_max - V_b)); what the caps leave (the overflow) and (1 - C_D) h go
//                   to the film. Overflow never cascades to further bridges.
// Which contacts count as bridges (thesis 2.3, Figure 3, Appendix A): V_b > 0; with the altered
//   rule (count_empty_contacts, the default, used for all the thesis' final results) also an
//   empty contact (was_in_contact, V_b = 0) between bodies that may form bridges, so liquid from
//   a rupture elsewhere forms a bridge at an ongoing dry contact. A wall without `bridges` holds
//   none.
// Every function moves liquid only: films + bridges keep their sum (to round-off).
//
// One file for the rule (docs/architecture.md, "Adding a migration rule"); its registry:
// liquid/migration_rules.hpp.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

#include "wetdem/liquid/migration_rule.hpp"

namespace wetdem {

struct ThesisMigration {
  static constexpr const char* name = "thesis";

  // A film volume after a change, never below zero: the shares of a rupture (q = C_D h / n each,
  // summed) and a formation's draw (V_max V_f / V) can round an ulp above what they split, which
  // with C_D = 1 (nothing else to the film) or a film drawn whole left -1 ulp of liquid; the
  // clamp adds that ulp back (the liquid error stays ~1e-13 relative) and changes nothing else.
  static double film_after(double film, double change) { return std::max(0.0, film + change); }

  // Whether a contact counts as an existing bridge (thesis 2.3, Appendix A's altered line:
  // V_b != 0 || (wasInContact && formBridges)); the original rule: V_b > 0 only.
  static bool counts_as_bridge(const MigrationRule& rule, const BridgeState& b) {
    return b.may_form_bridges &&
           (b.bridge_volume > 0.0 || (rule.count_empty_contacts && b.was_in_contact));
  }

  // Formation of a pair bridge from the films V_f,i, V_f,j with the pair's V_max (thesis 2.2,
  // after Eq. 3; SPEC section 3 "Formation").
  static PairFormation form_pair_bridge(const MigrationRule& /*rule*/, double film_i, double film_j,
                                        double max_volume) {
    const double v = film_i + film_j;
    if (v <= 0.0) return {false, 0.0, film_i, film_j};  // an empty contact
    if (v <= max_volume) return {true, v, 0.0, 0.0};
    const double take_i = max_volume * (film_i / v);
    const double take_j = max_volume * (film_j / v);
    return {true, take_i + take_j, film_after(film_i, -take_i), film_after(film_j, -take_j)};
  }

  // Formation of a wall bridge from the particle's film V_f with its V_max (r = r_i): V_b =
  // min(V_f, V_max) (SPEC section 3 "Formation", wall contact).
  static WallFormation form_wall_bridge(const MigrationRule& /*rule*/, double film,
                                        double max_volume) {
    if (film <= 0.0) return {false, 0.0, film};  // an empty contact
    const double take = std::min(film, max_volume);
    return {true, take, film - take};
  }

  // What each of the two particles receives of a ruptured pair bridge: h = V_b / 2 (thesis 2.2,
  // after Eq. 7).
  static double pair_rupture_release(const MigrationRule& /*rule*/, double bridge_volume) {
    return 0.5 * bridge_volume;
  }

  // What the particle receives of a ruptured wall bridge: h = V_b (SPEC section 3).
  static double wall_rupture_release(const MigrationRule& /*rule*/, double bridge_volume) {
    return bridge_volume;
  }

  // Whether the particle's wall bridges receive a share of the liquid a rupture releases to it:
  // not from a pair bridge (its n counts bridges to particles), from a wall bridge they do
  // (SPEC section 3 "Rupture").
  static bool shares_with_wall_bridges(const MigrationRule& /*rule*/, bool wall_rupture) {
    return wall_rupture;
  }

  // The share q of each of n receiving bridges: C_D h / n (thesis 2.2, Figure 1).
  static double share_per_bridge(double to_bridges, std::size_t n) {
    return to_bridges / static_cast<double>(n);
  }

  // What a bridge of volume V_b takes of a share q: at most up to its V_max (SPEC section 3).
  static double bridge_intake(double share, double bridge_volume, double max_volume) {
    return std::min(share, std::max(0.0, max_volume - bridge_volume));
  }

  // The share of `to_bridges` evenly over the receivers, each capped at its V_max (bridge_intake);
  // returns the overflow, what none took (all of it for n = 0).
  static double share_over_bridges(double to_bridges, std::span<ShareReceiver> receivers) {
    if (receivers.empty()) return to_bridges;
    const double q = share_per_bridge(to_bridges, receivers.size());
    double taken = 0.0;
    for (ShareReceiver& b : receivers) {
      const double add = bridge_intake(q, b.bridge_volume, b.max_volume);
      b.grown = add > 0.0;
      if (b.grown) b.bridge_volume = b.bridge_volume + add;
      taken += add;
    }
    return to_bridges - taken;
  }

  // One particle's handling of the liquid h released to it by a rupture, given its film V_f and
  // its receiving bridges (those that count, but the ruptured one): C_D h shared over the
  // bridges, the film gets (1 - C_D) h plus the overflow (thesis 2.2, Figure 1; SPEC section 3).
  static ParticleRelease release_to_particle(const MigrationRule& rule, double film,
                                             double released, std::span<ShareReceiver> receivers) {
    const double cd = rule.distribution_coefficient;
    const double overflow = share_over_bridges(cd * released, receivers);
    return {film_after(film, (1.0 - cd) * released + overflow), overflow};
  }
};

}  // namespace wetdem
