// The registry of liquid-migration rules: the one list of them (MigrationRules), chosen by
// `liquid.migration_rule` (the rule's `name`) and resolved once at setup into
// MigrationRule::kind; the bridge stage (liquid/migration.cpp) calls the functions below, which
// branch on it. Each rule is one file: liquid/migration_thesis.hpp (default, the thesis' rule).
// Adding a rule: its file, its #include and its type in MigrationRules below (the schema's
// choices follow from the names); docs/architecture.md, "Adding a migration rule".
//
// A rule is a type with a `name` and the static functions that the dispatchers below call, of
// the same signatures as ThesisMigration's: pure functions of named inputs (films, bridge
// volumes, V_max, the rule's parameters) that return named results (liquid/migration_rule.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "wetdem/liquid/migration_rule.hpp"
#include "wetdem/liquid/migration_thesis.hpp"

namespace wetdem {

// The migration rules; a rule's index here is its MigrationRule::kind.
using MigrationRules = std::tuple<ThesisMigration>;
inline constexpr std::size_t migration_rule_count = std::tuple_size_v<MigrationRules>;

inline std::vector<std::string> migration_rule_names() {
  return std::apply([](auto... rule) { return std::vector<std::string>{decltype(rule)::name...}; },
                    MigrationRules{});
}

template <class F, std::size_t... I>
auto visit_migration_rule_of(std::uint8_t kind, F& f, std::index_sequence<I...>) {
  decltype(f(std::tuple_element_t<0, MigrationRules>{})) r{};
  ((kind == I ? (r = f(std::tuple_element_t<I, MigrationRules>{}), true) : false) || ...);
  return r;
}
// f(R{}) for the migration rule R of index `kind`; f returns a value.
template <class F>
auto visit_migration_rule(std::uint8_t kind, F&& f) {
  return visit_migration_rule_of(kind, f, std::make_index_sequence<migration_rule_count>{});
}

// Whether a contact counts as an existing bridge, one that receives a share of a rupture.
inline bool counts_as_bridge(const MigrationRule& rule, const BridgeState& b) {
  return visit_migration_rule(rule.kind,
                              [&](auto r) { return decltype(r)::counts_as_bridge(rule, b); });
}

// The bridge of a pair's first touch from the films V_f,i, V_f,j (i: the smaller id) and the
// pair's V_max.
inline PairFormation form_pair_bridge(const MigrationRule& rule, double film_i, double film_j,
                                      double max_volume) {
  return visit_migration_rule(rule.kind, [&](auto r) {
    return decltype(r)::form_pair_bridge(rule, film_i, film_j, max_volume);
  });
}

// The bridge of a particle's first touch of a wall from its film V_f and V_max.
inline WallFormation form_wall_bridge(const MigrationRule& rule, double film, double max_volume) {
  return visit_migration_rule(
      rule.kind, [&](auto r) { return decltype(r)::form_wall_bridge(rule, film, max_volume); });
}

// The liquid each of the two particles receives when their bridge of volume V_b ruptures.
inline double pair_rupture_release(const MigrationRule& rule, double bridge_volume) {
  return visit_migration_rule(
      rule.kind, [&](auto r) { return decltype(r)::pair_rupture_release(rule, bridge_volume); });
}

// The liquid the particle receives when its wall bridge of volume V_b ruptures.
inline double wall_rupture_release(const MigrationRule& rule, double bridge_volume) {
  return visit_migration_rule(
      rule.kind, [&](auto r) { return decltype(r)::wall_rupture_release(rule, bridge_volume); });
}

// Whether a particle's wall bridges are among the receivers of what a rupture of a pair bridge
// (wall_rupture false) or of a wall bridge (true) releases to it.
inline bool shares_with_wall_bridges(const MigrationRule& rule, bool wall_rupture) {
  return visit_migration_rule(
      rule.kind, [&](auto r) { return decltype(r)::shares_with_wall_bridges(rule, wall_rupture); });
}

// One particle's handling of the liquid released to it: the receivers' new volumes (in place)
// and its film after.
inline ParticleRelease release_to_particle(const MigrationRule& rule, double film, double released,
                                           std::span<ShareReceiver> receivers) {
  return visit_migration_rule(rule.kind, [&](auto r) {
    return decltype(r)::release_to_particle(rule, film, released, receivers);
  });
}

}  // namespace wetdem
