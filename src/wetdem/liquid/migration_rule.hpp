// What every liquid-migration rule shares: its parameters (MigrationRule) and the named inputs
// and results of its functions. A rule decides where liquid goes when a bridge forms (films ->
// bridge) and when one ruptures (bridge -> the particles' films and other bridges), and which
// contacts count as bridges that may receive liquid. The rules, one file each, and their
// registry: liquid/migration_rules.hpp. The engine's bridge stage (liquid/migration.cpp) decides
// only which event is applied when, and writes the results back.
//
// Volumes are in m^3 throughout; V_max (thesis Eq. 3, LiquidModel::v_max) is an input.
#pragma once

#include <cstdint>

namespace wetdem {

struct MigrationRule {
  std::uint8_t kind = 0;                  // the rule: its index in MigrationRules (0: thesis)
  double distribution_coefficient = 0.5;  // C_D [-], in [0, 1]
  bool count_empty_contacts = true;       // the thesis' altered rule (section 2.3)
};

// A contact record as the rule sees it when it asks whether the record counts as a bridge.
struct BridgeState {
  double bridge_volume = 0.0;    // V_b [m^3]
  bool was_in_contact = false;   // the pair touched and has not ruptured since
  bool may_form_bridges = true;  // both bodies may hold bridges (a wall with `bridges`)
};

// A bridge formed at a pair's first touch (or an empty contact: no liquid in either film).
struct PairFormation {
  bool bridge = false;         // false: an empty contact, nothing changes
  double bridge_volume = 0.0;  // V_b [m^3]
  double film_i = 0.0;         // V_f,i after [m^3]
  double film_j = 0.0;         // V_f,j after [m^3]
};

// A bridge formed at a particle's first touch of a wall (the wall holds no film).
struct WallFormation {
  bool bridge = false;         // false: an empty contact, nothing changes
  double bridge_volume = 0.0;  // V_b [m^3]
  double film = 0.0;           // V_f after [m^3]
};

// One of a particle's bridges that may receive a share of the liquid released to the particle
// by a rupture; the share writes its new volume and whether it grew.
struct ShareReceiver {
  double bridge_volume = 0.0;  // V_b [m^3]: before the share, and after it
  double max_volume = 0.0;     // the bridge's V_max (Eq. 3) [m^3]
  bool grown = false;          // set by the share: V_b took liquid
};

// What became of the liquid released to one particle (the receivers hold the bridges' part).
struct ParticleRelease {
  double film = 0.0;      // V_f after [m^3]
  double overflow = 0.0;  // what the bridges' V_max left of their share (in `film`) [m^3]
};

}  // namespace wetdem
