#include "wetdem/parallel/mpi_team.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include "wetdem/core/error.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/parallel/slabs.hpp"
#include "wetdem/parallel/state_packet.hpp"

namespace wetdem {

namespace {

// The bins of the histogram that cuts the slabs.
constexpr std::size_t slab_bins = 1024;
// What a ghost takes from its owner after each step, per particle.
constexpr std::size_t ghost_doubles = 18;

enum Command : long long { finish_run = 0, advance_steps = 1, gather_state = 2, tell_traffic = 3 };

class MpiTeam final : public RankTeam, public RankExchange {
 public:
  explicit MpiTeam(MPI_Comm comm) : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void attach(const System& whole) override {
    const std::string why = not_on_ranks(whole.model);
    if (!why.empty())
      throw InputError(fmt::format("this case cannot run on {} ranks yet: {}", size_, why));
    local_ = System{};
    local_.model = whole.model;
    local_.use_simd = whole.use_simd;
    copy_run_counters(whole, local_);
    copy_table_kinds(whole, local_);
    // the slabs of the positions at the last list build (as every rank has the whole state,
    // without a word between them)
    const auto& xb = whole.particles.position_at_build;
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& x : xb) {
      lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
      hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    // (along an axis that is not periodic: every rank then holds the whole period of the
    // others, and its list finds the images across them as one rank does)
    bool cut_along[3];
    for (int a = 0; a < 3; ++a) cut_along[a] = !whole.model.periodic.periodic[a];
    axis_ = xb.empty() ? 0 : longest_axis(lo, hi, cut_along);
    double r_max = 0.0;
    for (const double r : whole.particles.radius) r_max = std::max(r_max, r);
    std::vector<double> count(slab_bins, 0.0);
    const double a0 = xb.empty() ? 0.0 : axis_of(lo, axis_);
    const double a1 = xb.empty() ? 0.0 : axis_of(hi, axis_);
    for (const Vec3& x : xb) ++count[bin_of(axis_of(x, axis_), a0, a1)];
    slabs_ = balanced_slabs(axis_, a0, a1, count, size_,
                            ghost_width(r_max, whole.model.skin, longest_bridge(whole)));
    std::vector<std::uint8_t> take(xb.size()), take_pair(whole.pairs.size());
    for (std::size_t i = 0; i < xb.size(); ++i) take[i] = slabs_.reaches(rank_, xb[i]);
    for (std::size_t k = 0; k < whole.pairs.size(); ++k)
      take_pair[k] = take[whole.pairs.first[k]] && take[whole.pairs.second[k]];
    assemble_packets(local_, {extract_packet(whole, take, take_pair)});
    local_.restore();
    local_.ranks = this;
    after_rebuild(local_);
  }

  int advance(System& whole, std::uint64_t count, int stop_signal) override {
    command(advance_steps, static_cast<long long>(count));
    const int stop = run_steps(count, stop_signal);
    whole.time = local_.time;
    whole.step = local_.step;
    return stop;
  }

  void gather(System& whole) override {
    command(gather_state, 0);
    send_owned();
    std::vector<StatePacket> packets;
    for (int r = 0; r < size_; ++r) {
      const char* at = gathered_.data() + displacement_[static_cast<std::size_t>(r)];
      packets.push_back(decode_packet(at, static_cast<std::size_t>(sizes_[r])));
    }
    assemble_packets(whole, packets);
    copy_run_counters(local_, whole);
    // (a mesh contact without a slot asks every rank that holds its particle for a build: the
    // flag of the whole is any rank's; the count of such contacts, rank 0's)
    whole.mesh_rebuild_due = any_rebuild_due_;
  }

  void finish(bool failed) override { command(finish_run, failed ? 1 : 0); }

  RankTraffic traffic() override {
    command(tell_traffic, 0);
    return gather_traffic();
  }

  bool follow(const volatile std::sig_atomic_t* stop) override {
    for (;;) {
      long long c[2] = {0, 0};
      MPI_Bcast(c, 2, MPI_LONG_LONG, 0, comm_);
      if (c[0] == finish_run) return c[1] != 0;
      if (c[0] == advance_steps) {
        run_steps(static_cast<std::uint64_t>(c[1]), stop != nullptr ? *stop : 0);
      } else if (c[0] == gather_state) {
        send_owned();
      } else if (c[0] == tell_traffic) {
        gather_traffic();
      }
    }
  }

  // RankExchange
  double max_over_ranks(double local) override {
    double all = local;
    collective([&] { MPI_Allreduce(&local, &all, 1, MPI_DOUBLE, MPI_MAX, comm_); });
    return all;
  }

  CellGrid sort_grid(const System& s, double min_cell) override {
    Vec3 lo, hi;
    double n = 0.0;
    owned_bounds(s.particles.position, lo, hi, n);
    return make_grid(lo, hi, static_cast<std::size_t>(n), min_cell);
  }

  void migrate(System& s) override {
    const auto& x = s.particles.position;
    const std::size_t n = x.size();
    // the new slabs: a histogram of the owned particles along the axis
    Vec3 lo, hi;
    double total = 0.0;
    owned_bounds(x, lo, hi, total);
    const double a0 = axis_of(lo, axis_), a1 = axis_of(hi, axis_);
    std::vector<double> count(slab_bins, 0.0), all(slab_bins, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (owned_[i]) ++count[bin_of(axis_of(x[i], axis_), a0, a1)];
    collective([&] {
      MPI_Allreduce(count.data(), all.data(), static_cast<int>(slab_bins), MPI_DOUBLE, MPI_SUM,
                    comm_);
    });
    double r_max = 0.0;
    for (const double r : s.particles.radius) r_max = std::max(r_max, r);
    const Slabs next = balanced_slabs(
        axis_, a0, a1, all, size_,
        ghost_width(max_over_ranks(r_max), s.model.skin, max_over_ranks(longest_bridge(s))));
    // to each rank: the owned particles it holds now, the pairs among those of which this rank
    // owns the first (every pair travels from one rank only), their wall entries
    // (this rank's own part stays a packet; the others' go as bytes, in buffers kept between
    // builds)
    std::vector<std::uint8_t> take(n), take_pair(s.pairs.size());
    std::vector<int> send_size(static_cast<std::size_t>(size_)), recv_size(send_size.size());
    std::vector<int> send_at(send_size.size() + 1, 0), recv_at(send_size.size() + 1, 0);
    std::string& send = send_buffer_;
    send.clear();
    StatePacket kept;
    for (int d = 0; d < size_; ++d) {
      for (std::size_t i = 0; i < n; ++i) take[i] = owned_[i] && next.reaches(d, x[i]);
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const std::uint32_t a = s.pairs.first[k], b = s.pairs.second[k];
        take_pair[k] = owned_[a] && next.reaches(d, x[a]) && next.reaches(d, x[b]);
      }
      if (d == rank_) {
        kept = extract_packet(s, take, take_pair);
        continue;
      }
      const std::size_t before = send.size();
      append_packet(extract_packet(s, take, take_pair), send);
      if (send.size() - before > static_cast<std::size_t>(INT32_MAX))
        throw RunError("a rank's part of the state exceeds 2 GB in one message");
      send_size[static_cast<std::size_t>(d)] = static_cast<int>(send.size() - before);
    }
    collective(
        [&] { MPI_Alltoall(send_size.data(), 1, MPI_INT, recv_size.data(), 1, MPI_INT, comm_); });
    for (std::size_t d = 0; d < send_size.size(); ++d) {
      send_at[d + 1] = send_at[d] + send_size[d];
      recv_at[d + 1] = recv_at[d] + recv_size[d];
    }
    std::string& received = receive_buffer_;
    received.resize(static_cast<std::size_t>(recv_at.back()));
    traffic_.bytes += static_cast<double>(send.size());
    collective([&] {
      MPI_Alltoallv(send.data(), send_size.data(), send_at.data(), MPI_BYTE, received.data(),
                    recv_size.data(), recv_at.data(), MPI_BYTE, comm_);
    });
    std::vector<StatePacket> packets;
    for (std::size_t d = 0; d < send_size.size(); ++d)
      packets.push_back(static_cast<int>(d) == rank_
                            ? std::move(kept)
                            : decode_packet(received.data() + recv_at[d],
                                            static_cast<std::size_t>(recv_size[d])));
    assemble_packets(s, packets);
    slabs_ = next;
    const auto& y = s.particles.position;
    owned_.assign(y.size(), 0);
    for (std::size_t i = 0; i < y.size(); ++i) owned_[i] = slabs_.owner(y[i]) == rank_;
  }

  void after_rebuild(System& s) override {
    const auto& xb = s.particles.position_at_build;
    by_id_ = IdIndex(s.particles.id);
    owned_.assign(xb.size(), 0);
    private_.assign(xb.size(), 0);
    send_.assign(static_cast<std::size_t>(size_), {});
    recv_.assign(static_cast<std::size_t>(size_), {});
    for (std::size_t i = 0; i < xb.size(); ++i) {
      const int o = slabs_.owner(xb[i]);
      const auto k = static_cast<std::uint32_t>(i);
      if (o == rank_) {
        owned_[i] = 1;
        private_[i] = 1;
        for (int d = 0; d < size_; ++d)
          if (d != rank_ && slabs_.reaches(d, xb[i])) {
            send_[static_cast<std::size_t>(d)].push_back(k);
            private_[i] = 0;
          }
      } else {
        recv_[static_cast<std::size_t>(o)].push_back(k);
      }
    }
  }

  // The bridge stage reads and writes, for each event: the films of its bodies P (the two
  // particles; a wall event's one) and its own record; a rupture also every bridge of each
  // particle of P (its receiving bridges, whose partners are N(P)). One event may change what a
  // later one reads, so events that touch a datum in common must be applied in their order.
  //   Local events: those of a pair whose first particle this rank owns (or of its owned
  // particle's wall entry) whose whole footprint, P and (a rupture) N(P), are particles that this
  // rank owns and no other holds: their data lives here only. They are applied here, in their
  // order, on this System.
  //   Cross events: the others, and every local event that shares a datum with one (until none
  // does: a local event can only share one with a cross event of this rank, as its data lives
  // here only). Every rank learns every cross event; the owner of each particle of their P sends
  // it (with, for a rupture, all its pairs, their partners and its wall entries); every rank
  // applies the cross events in their order on one small System of these footprints
  // (System::apply_events, the one-rank code) and takes back what they can have changed and it
  // holds: the films of their P, their own records, a rupture's receiving bridges.
  // Local and cross events then touch no datum in common: applied apart, each datum sees its
  // events in the one-rank order.
  void bridge_stage(System& s) override {
    struct Key {
      std::uint64_t a, b;
      std::uint32_t c, flags;  // flags: 1 a wall event, 2 a rupture (the record exists)
    };
    const Particles& p = s.particles;
    const PairTable& pt = s.pairs;
    const WallTable& wt = s.wall_table;
    std::vector<BridgeEvent> local;
    std::vector<std::uint8_t> is_local;
    for (const BridgeEvent& e : s.bridge_events()) {
      const std::uint32_t q = e.wall ? wt.particle[e.index] : pt.first[e.index];
      if (owned_[q]) local.push_back(e);
    }
    auto bodies = [&](const BridgeEvent& e, std::uint32_t out[2]) -> int {
      if (e.wall) {
        out[0] = wt.particle[e.index];
        return 1;
      }
      out[0] = pt.first[e.index];
      out[1] = pt.second[e.index];
      return 2;
    };
    auto rupture = [&](const BridgeEvent& e) {
      return e.wall ? wt.record[e.index].was_in_contact != 0 : pt.was_in_contact[e.index] != 0;
    };
    // (1) local or cross by the footprint
    is_local.assign(local.size(), 1);
    for (std::size_t x = 0; x < local.size(); ++x) {
      std::uint32_t b[2];
      const int nb = bodies(local[x], b);
      bool all_private = true;
      for (int u = 0; u < nb; ++u) {
        all_private = all_private && private_[b[u]];
        if (rupture(local[x]))
          pt.for_each_pair(b[u], [&](std::uint32_t k) {
            all_private = all_private && private_[pt.first[k]] && private_[pt.second[k]];
          });
      }
      is_local[x] = all_private;
    }
    // (2) the local events that share a datum with a cross event become cross, until none does:
    // mark 1 on the P of cross events, 2 on the P of cross ruptures
    std::vector<std::uint8_t>& mark = mark_;
    mark.assign(p.size(), 0);
    auto mark_cross = [&](const BridgeEvent& e) {
      std::uint32_t b[2];
      const int nb = bodies(e, b);
      for (int u = 0; u < nb; ++u)
        mark[b[u]] = static_cast<std::uint8_t>(mark[b[u]] | (rupture(e) ? 3 : 1));
    };
    for (std::size_t x = 0; x < local.size(); ++x)
      if (!is_local[x]) mark_cross(local[x]);
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t x = 0; x < local.size(); ++x) {
        if (!is_local[x]) continue;
        std::uint32_t b[2];
        const int nb = bodies(local[x], b);
        bool shares = false;
        for (int u = 0; u < nb; ++u) {
          shares = shares || (mark[b[u]] & 1);
          if (rupture(local[x]))
            pt.for_each_pair(b[u], [&](std::uint32_t k) {
              shares = shares || (mark[pt.first[k]] & 2) || (mark[pt.second[k]] & 2);
            });
        }
        if (shares) {
          is_local[x] = 0;
          mark_cross(local[x]);
          changed = true;
        }
      }
    }
    std::vector<Key> mine;
    std::vector<BridgeEvent> here;
    for (std::size_t x = 0; x < local.size(); ++x) {
      const BridgeEvent& e = local[x];
      if (is_local[x])
        here.push_back(e);
      else
        mine.push_back({e.key_a, e.key_b, e.key_c, (e.wall ? 1u : 0u) | (rupture(e) ? 2u : 0u)});
    }
    // (3) the local events, here
    s.apply_events(here);
    // (4) the cross events, everywhere
    const std::vector<Key> keys = all_of(mine);
    if (keys.empty()) return;
    std::vector<Key> order = keys;
    std::sort(order.begin(), order.end(), [](const Key& x, const Key& y) {
      if (x.a != y.a) return x.a < y.a;
      return x.b != y.b ? x.b < y.b : x.c < y.c;
    });
    // the footprints of the cross events' particles this rank owns, and the pairs of those it
    // reports
    std::vector<std::uint8_t> take(p.size(), 0), take_pair(pt.size(), 0);
    auto footprint = [&](std::uint64_t id, bool ruptures) {
      const std::int64_t i = local_index(id);
      if (i < 0 || !owned_[static_cast<std::size_t>(i)]) return;
      const auto q = static_cast<std::uint32_t>(i);
      take[q] = 1;
      if (ruptures)
        pt.for_each_pair(q, [&](std::uint32_t k) {
          take_pair[k] = 1;
          take[pt.first[k]] = take[pt.second[k]] = 1;
        });
    };
    for (const Key& k : order) {
      footprint(k.a, k.flags & 2);
      if (!(k.flags & 1)) footprint(k.b, k.flags & 2);
    }
    for (std::size_t x = 0; x < local.size(); ++x)
      if (!is_local[x] && !local[x].wall) {
        const std::uint32_t k = local[x].index;
        take_pair[k] = 1;
        take[pt.first[k]] = take[pt.second[k]] = 1;
      }
    const std::vector<StatePacket> packets =
        all_packets(encode_packet(extract_packet(s, take, take_pair)));
    System mini;
    mini.model = s.model;
    copy_table_kinds(s, mini);
    assemble_packets(mini, packets, true);
    const IdIndex mini_index(mini.particles.id);
    // what the cross events can change: the films of their P (1), a rupture's receiving
    // bridges (2: its P's pairs and wall entries), their own records
    std::vector<std::uint8_t> touched(mini.particles.size(), 0), own_pair(mini.pairs.size(), 0),
        own_entry(mini.wall_table.size(), 0);
    std::vector<BridgeEvent> events;
    for (const Key& k : order) {
      const bool wall = k.flags & 1;
      const std::int64_t i = mini_index.find(k.a);
      const std::int64_t j = wall ? i : mini_index.find(k.b);
      std::int64_t at = -1;
      if (i >= 0 && j >= 0)
        at = wall ? wall_slot(mini.wall_table, static_cast<std::uint32_t>(i),
                              static_cast<std::uint32_t>(k.b - (std::uint64_t{1} << 32)), k.c)
                  : mini.pairs.find(static_cast<std::uint32_t>(std::min(i, j)),
                                    static_cast<std::uint32_t>(std::max(i, j)));
      if (at < 0)
        throw RunError(fmt::format(
            "the record of the bridge event of {} and {} did not reach rank {} ({} particles, {} "
            "pairs of the events' footprints)",
            k.a, k.b, rank_, mini.particles.size(), mini.pairs.size()));
      const std::uint8_t how = (k.flags & 2) ? 3 : 1;
      touched[static_cast<std::size_t>(i)] |= how;
      touched[static_cast<std::size_t>(j)] |= how;
      (wall ? own_entry : own_pair)[static_cast<std::size_t>(at)] = 1;
      events.push_back({k.a, k.b, static_cast<std::uint32_t>(at), k.c, wall});
    }
    mini.apply_events(events);
    // (5) what this rank holds of it
    Particles& to = s.particles;
    std::vector<std::int64_t> held(mini.particles.size());
    for (std::size_t i = 0; i < held.size(); ++i) {
      held[i] = local_index(mini.particles.id[i]);
      if (held[i] < 0 || !touched[i]) continue;
      const auto l = static_cast<std::size_t>(held[i]);
      to.film_volume[l] = mini.particles.film_volume[i];
      to.ruptures[l] = mini.particles.ruptures[i];
      to.released_liquid[l] = mini.particles.released_liquid[i];
    }
    const PairTable& mp = mini.pairs;
    for (std::size_t k = 0; k < mp.size(); ++k) {
      if (!own_pair[k] && !(touched[mp.first[k]] & 2) && !(touched[mp.second[k]] & 2)) continue;
      const std::int64_t a = held[mp.first[k]], b = held[mp.second[k]];
      if (a < 0 || b < 0) continue;
      const std::int64_t l = s.pairs.find(static_cast<std::uint32_t>(std::min(a, b)),
                                          static_cast<std::uint32_t>(std::max(a, b)));
      if (l < 0) continue;
      const auto q = static_cast<std::size_t>(l);
      s.pairs.record[q] = mp.record[k];
      s.pairs.bridge_volume[q] = mp.bridge_volume[k];
      s.pairs.was_in_contact[q] = mp.was_in_contact[k];
      if (s.pairs.rolling) s.pairs.rolling_spring[q] = mp.rolling_spring[k];
      if (s.pairs.shaped) s.pairs.capillary_shape[q] = mp.capillary_shape[k];
    }
    const WallTable& mw = mini.wall_table;
    for (std::size_t e = 0; e < mw.size(); ++e) {
      if (!own_entry[e] && !(touched[mw.particle[e]] & 2)) continue;
      const std::int64_t a = held[mw.particle[e]];
      if (a < 0) continue;
      // (a mesh's slots of one particle: the same place in the group here)
      const std::int64_t first = mw.find(mw.particle[e], mw.wall[e]);
      const std::int64_t group = s.wall_table.find(static_cast<std::uint32_t>(a), mw.wall[e]);
      if (group < 0) continue;
      const std::int64_t l = group + (static_cast<std::int64_t>(e) - first);
      const auto q = static_cast<std::size_t>(l);
      s.wall_table.record[q] = mw.record[e];
      if (s.wall_table.rolling) s.wall_table.rolling_spring[q] = mw.rolling_spring[e];
      if (s.wall_table.shaped) s.wall_table.capillary_shape[q] = mw.capillary_shape[e];
    }
  }

  void after_step(System& s) override {
    Particles& p = s.particles;
    std::vector<MPI_Request> requests;
    std::vector<std::vector<double>>& out = ghost_out_;
    std::vector<std::vector<double>>& in = ghost_in_;
    out.resize(static_cast<std::size_t>(size_));
    in.resize(static_cast<std::size_t>(size_));
    for (int d = 0; d < size_; ++d) {
      const auto& list = recv_[static_cast<std::size_t>(d)];
      if (list.empty()) continue;
      auto& buf = in[static_cast<std::size_t>(d)];
      buf.resize(ghost_doubles * list.size());
      requests.emplace_back();
      MPI_Irecv(buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, d, 7, comm_,
                &requests.back());
    }
    for (int d = 0; d < size_; ++d) {
      const auto& list = send_[static_cast<std::size_t>(d)];
      if (list.empty()) continue;
      auto& buf = out[static_cast<std::size_t>(d)];
      buf.clear();
      buf.reserve(ghost_doubles * list.size());
      for (const std::uint32_t i : list) {
        for (const Vec3* v :
             {&p.position[i], &p.velocity[i], &p.angular_velocity[i], &p.force[i], &p.torque[i]})
          buf.insert(buf.end(), {v->x, v->y, v->z});
        buf.push_back(p.film_volume[i]);
        buf.push_back(p.released_liquid[i]);
        buf.push_back(static_cast<double>(p.ruptures[i]));
      }
      requests.emplace_back();
      MPI_Isend(buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, d, 7, comm_,
                &requests.back());
      ++traffic_.messages;
      traffic_.bytes += static_cast<double>(buf.size() * sizeof(double));
    }
    {
      const double since = MPI_Wtime();
      MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
      traffic_.seconds += MPI_Wtime() - since;
    }
    for (int d = 0; d < size_; ++d) {
      const auto& list = recv_[static_cast<std::size_t>(d)];
      const double* q = in[static_cast<std::size_t>(d)].data();
      for (const std::uint32_t i : list) {
        for (Vec3* v :
             {&p.position[i], &p.velocity[i], &p.angular_velocity[i], &p.force[i], &p.torque[i]}) {
          *v = {q[0], q[1], q[2]};
          q += 3;
        }
        p.film_volume[i] = q[0];
        p.released_liquid[i] = q[1];
        p.ruptures[i] = static_cast<std::uint32_t>(q[2]);
        q += 3;
      }
    }
  }

 private:
  // Every rank's counters since it attached, at rank 0 (each field: the largest rank's).
  RankTraffic gather_traffic() {
    const Counters& c = traffic_;
    const double per = 1.0 / std::max(c.steps, 1.0);
    double mine[6] = {c.steps,          c.step_seconds,      c.seconds,
                      c.messages * per, c.collectives * per, c.bytes * per};
    double most[6] = {};
    MPI_Reduce(mine, most, 6, MPI_DOUBLE, MPI_MAX, 0, comm_);
    RankTraffic t;
    t.ranks = size_;
    t.steps = most[0];
    t.step_seconds = most[1];
    t.communication_seconds = most[2];
    t.messages_per_step = most[3];
    t.collectives_per_step = most[4];
    t.bytes_per_step = most[5];
    return t;
  }

  // The wall entry of particle p with wall w whose event key is `feature` (a mesh's slot by its
  // contact's feature, BridgeEvent::key_c; another wall's one entry), or -1.
  static std::int64_t wall_slot(const WallTable& t, std::uint32_t p, std::uint32_t w,
                                std::uint32_t feature) {
    if (static_cast<std::size_t>(p) + 1 >= t.start.size()) return -1;
    for (std::uint32_t q = t.start[p]; q < t.start[p + 1]; ++q)
      if (t.wall[q] == w && (!t.meshes || t.mesh_feature[q] == feature)) return q;
    return -1;
  }

  // A blocking collective call, counted and timed (traffic_).
  template <class F>
  void collective(F&& call) {
    const double since = MPI_Wtime();
    call();
    traffic_.seconds += MPI_Wtime() - since;
    ++traffic_.collectives;
  }

  // Every rank's bytes, in rank order; at[r]: where rank r's begin (at[ranks]: the end).
  std::string all_bytes(const char* mine, int bytes, std::vector<int>& at) {
    traffic_.bytes += bytes;
    std::vector<int> size(static_cast<std::size_t>(size_));
    at.assign(size.size() + 1, 0);
    std::string all;
    const double since = MPI_Wtime();
    MPI_Allgather(&bytes, 1, MPI_INT, size.data(), 1, MPI_INT, comm_);
    for (std::size_t r = 0; r < size.size(); ++r) at[r + 1] = at[r] + size[r];
    all.resize(static_cast<std::size_t>(at.back()));
    MPI_Allgatherv(mine, bytes, MPI_BYTE, all.data(), size.data(), at.data(), MPI_BYTE, comm_);
    traffic_.seconds += MPI_Wtime() - since;
    traffic_.collectives += 2;
    return all;
  }
  // Every rank's items, in rank order.
  template <class T>
  std::vector<T> all_of(const std::vector<T>& mine) {
    std::vector<int> at;
    const std::string all = all_bytes(reinterpret_cast<const char*>(mine.data()),
                                      static_cast<int>(mine.size() * sizeof(T)), at);
    std::vector<T> items(all.size() / sizeof(T));
    if (!items.empty()) std::memcpy(items.data(), all.data(), items.size() * sizeof(T));
    return items;
  }
  // Every rank's packet.
  std::vector<StatePacket> all_packets(const std::string& mine) {
    std::vector<int> at;
    const std::string all = all_bytes(mine.data(), checked_size(mine), at);
    std::vector<StatePacket> packets;
    for (std::size_t r = 0; r + 1 < at.size(); ++r)
      packets.push_back(
          decode_packet(all.data() + at[r], static_cast<std::size_t>(at[r + 1] - at[r])));
    return packets;
  }
  // The local index of the particle of this id, or -1.
  std::int64_t local_index(std::uint64_t id) const { return by_id_.find(id); }

  void command(long long what, long long value) {
    long long c[2] = {what, value};
    MPI_Bcast(c, 2, MPI_LONG_LONG, 0, comm_);
  }

  // Steps every rank; returns the signal seen on any rank. A step that fails on a rank (a
  // numeric blow-up) ends the whole run there (the other ranks are inside the step's exchanges,
  // past where they could hear of it): the files written so far and the last checkpoint stay.
  int run_steps(std::uint64_t count, int stop_signal) {
    const double start = MPI_Wtime();
    try {
      local_.advance_many(count);
    } catch (const RunError& e) {
      std::fprintf(stderr, "wetdem: error on rank %d at step %llu: %s\n", rank_,
                   static_cast<unsigned long long>(local_.step), e.what());
      std::fflush(stderr);
      MPI_Abort(comm_, 3);
    }
    traffic_.steps += static_cast<double>(count);
    traffic_.step_seconds += MPI_Wtime() - start;
    int stop = stop_signal;
    collective([&] { MPI_Allreduce(&stop_signal, &stop, 1, MPI_INT, MPI_MAX, comm_); });
    return stop;
  }

  // This rank's owned particles and the pairs whose first it owns, to rank 0.
  void send_owned() {
    int due = local_.mesh_rebuild_due ? 1 : 0, any = 0;
    MPI_Reduce(&due, &any, 1, MPI_INT, MPI_MAX, 0, comm_);
    any_rebuild_due_ = any != 0;
    std::vector<std::uint8_t> take_pair(local_.pairs.size());
    for (std::size_t k = 0; k < take_pair.size(); ++k) take_pair[k] = owned_[local_.pairs.first[k]];
    const std::string bytes = encode_packet(extract_packet(local_, owned_, take_pair));
    int size = checked_size(bytes);
    sizes_.assign(static_cast<std::size_t>(size_), 0);
    MPI_Gather(&size, 1, MPI_INT, sizes_.data(), 1, MPI_INT, 0, comm_);
    displacement_.assign(static_cast<std::size_t>(size_) + 1, 0);
    for (std::size_t r = 0; r < sizes_.size(); ++r)
      displacement_[r + 1] = displacement_[r] + sizes_[r];
    if (rank_ == 0) gathered_.assign(static_cast<std::size_t>(displacement_.back()), '\0');
    MPI_Gatherv(bytes.data(), size, MPI_BYTE, gathered_.data(), sizes_.data(), displacement_.data(),
                MPI_BYTE, 0, comm_);
  }

  // The bounds and the number of the owned particles of every rank.
  void owned_bounds(const std::vector<Vec3>& x, Vec3& lo, Vec3& hi, double& n) {
    double v[7] = {INFINITY, INFINITY, INFINITY, INFINITY, INFINITY, INFINITY, 0.0};
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!owned_[i]) continue;
      v[0] = std::min(v[0], x[i].x);
      v[1] = std::min(v[1], x[i].y);
      v[2] = std::min(v[2], x[i].z);
      v[3] = std::min(v[3], -x[i].x);
      v[4] = std::min(v[4], -x[i].y);
      v[5] = std::min(v[5], -x[i].z);
      v[6] -= 1.0;
    }
    double all[7];
    collective([&] { MPI_Allreduce(v, all, 7, MPI_DOUBLE, MPI_MIN, comm_); });
    double count = -v[6], sum = 0.0;
    collective([&] { MPI_Allreduce(&count, &sum, 1, MPI_DOUBLE, MPI_SUM, comm_); });
    lo = {all[0], all[1], all[2]};
    hi = {-all[3], -all[4], -all[5]};
    n = sum;
    if (sum == 0.0) lo = hi = Vec3{};
  }

  static std::size_t bin_of(double a, double a0, double a1) {
    if (!(a1 > a0)) return 0;
    const double b = std::floor((a - a0) / (a1 - a0) * static_cast<double>(slab_bins));
    return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(slab_bins - 1)));
  }
  // Every particle that a pair of an owned particle can reach: within the list's skin (a pair's
  // centres are at most 2 r_max + skin apart when its gap is within the skin), or bridged, with
  // a gap below its rupture distance S_c at the last bridge stage (plus a skin for the motion
  // since), with a margin for the rounding of the coordinates.
  static double ghost_width(double r_max, double skin, double longest_bridge) {
    return (2.0 * r_max + skin + longest_bridge) * (1.0 + 1e-6);
  }
  // The largest rupture distance of a record kept beyond the skin (a bridge, an empty contact).
  static double longest_bridge(const System& s) {
    double d = 0.0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
      if (s.pairs.was_in_contact[k]) d = std::max(d, s.pairs.record[k].rupture_distance);
    return d;
  }
  static int checked_size(const std::string& s) {
    if (s.size() > static_cast<std::size_t>(INT32_MAX))
      throw RunError("a rank's part of the state exceeds 2 GB in one message");
    return static_cast<int>(s.size());
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1, axis_ = 0;
  System local_;
  Slabs slabs_;
  std::vector<std::uint8_t> owned_;
  std::vector<std::vector<std::uint32_t>> send_, recv_;
  IdIndex by_id_;  // the local index of each particle by its id
  // owned here and held by no other rank (no ghost elsewhere): its data lives here only
  std::vector<std::uint8_t> private_, mark_;
  std::vector<int> sizes_, displacement_;
  bool any_rebuild_due_ = false;              // gather: any rank's System::mesh_rebuild_due
  std::string send_buffer_, receive_buffer_;  // migrate's
  std::vector<std::vector<double>> ghost_out_, ghost_in_;  // after_step's
  // this rank's communication in the steps (not the gathers for outputs): the wall time in
  // blocking MPI calls (waits included), point-to-point messages sent, collective calls, bytes
  // it sent, and the steps and their wall time
  struct Counters {
    double seconds = 0, messages = 0, collectives = 0, bytes = 0, steps = 0, step_seconds = 0;
  } traffic_;
  std::string gathered_;
};

}  // namespace

std::unique_ptr<RankTeam> make_mpi_team(MPI_Comm comm) {
  return std::make_unique<MpiTeam>(comm);
}

}  // namespace wetdem
