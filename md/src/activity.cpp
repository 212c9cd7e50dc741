// Sleeping particles (docs/md.md, "Sleeping particles"): the lists that restrict the loops to the
// awake particles and the pairs touching them, and the engine's wake rules.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "force_kernels.hpp"

namespace janssen::md {

namespace {

constexpr std::uint32_t absent = 0xffffffffu;

// Puts i in or out of the unordered list `items`, pos[i] its position there (absent: not in it):
// O(1), the last item moving into the hole.
void set_member(std::vector<std::uint32_t>& items, std::vector<std::uint32_t>& pos, std::uint32_t i, bool on) {
  if (on) {
    if (pos[i] != absent) return;
    pos[i] = static_cast<std::uint32_t>(items.size());
    items.push_back(i);
  } else if (pos[i] != absent) {
    const std::uint32_t last = items.back();
    items[pos[i]] = last;
    pos[last] = pos[i];
    items.pop_back();
    pos[i] = absent;
  }
}

}  // namespace

// Rebuilds awake / active / border from asleep and the pair list, and evaluates at rest (dt = 0,
// on copies of the springs, lambda not written) every sleeping pair and sleeper's walls not yet
// frozen. Serial; O(n + pairs) plus the newly frozen evaluations. Also sets the counts and list
// positions that update_activity keeps.
template <class S>
void System::Impl::refresh_activity() {
  const std::size_t n = p.size(), np = pair_i.size();
  asleep.resize(n, 0);
  walls_frozen.resize(n, 0);
  pair_frozen.resize(np, 0);
  pair_awake_ends.resize(np);
  awake_partners.assign(n, 0);
  awake.clear();
  active.clear();
  border.clear();
  awake_pos.assign(n, absent);
  border_pos.assign(n, absent);
  active_pos.assign(np, absent);
  for (std::size_t i = 0; i < n; ++i)
    if (!asleep[i]) set_member(awake, awake_pos, static_cast<std::uint32_t>(i), true);
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t i = pair_i[k], j = pair_j[k];
    const bool awake_i = !asleep[i], awake_j = !asleep[j];
    pair_awake_ends[k] = static_cast<std::uint8_t>(awake_i + awake_j);
    awake_partners[i] += awake_j;
    awake_partners[j] += awake_i;
  }
  touched_pairs.resize(np);
  for (std::size_t k = 0; k < np; ++k) touched_pairs[k] = static_cast<std::uint32_t>(k);
  touched_particles.resize(n);
  for (std::size_t i = 0; i < n; ++i) touched_particles[i] = static_cast<std::uint32_t>(i);
  settle_touched<S>();
}

// After set_sleeping or wakes changed the particles in activity_changes (the pair list unchanged):
// the counts of their pairs and partners, then settle_touched on those alone. The lists, the frozen
// records and walls_frozen end as refresh_activity would leave them (the lists as sets: their order
// differs). O(changes x partners).
template <class S>
void System::Impl::update_activity() {
  touched_pairs.clear();
  touched_particles.clear();
  for (const std::uint32_t q : activity_changes) {
    const bool now_awake = !asleep[q];
    if (now_awake == (awake_pos[q] != absent)) continue;
    set_member(awake, awake_pos, q, now_awake);
    const int d = now_awake ? 1 : -1;
    for (std::uint32_t k = start[q]; k < start[q + 1]; ++k) {
      pair_awake_ends[k] = static_cast<std::uint8_t>(pair_awake_ends[k] + d);
      awake_partners[pair_j[k]] += d;
      touched_pairs.push_back(k);
      touched_particles.push_back(pair_j[k]);
    }
    for (std::uint32_t r = rev_start[q]; r < rev_start[q + 1]; ++r) {
      const std::uint32_t k = rev_pair[r];
      pair_awake_ends[k] = static_cast<std::uint8_t>(pair_awake_ends[k] + d);
      awake_partners[pair_i[k]] += d;
      touched_pairs.push_back(k);
      touched_particles.push_back(pair_i[k]);
    }
    touched_particles.push_back(q);
  }
  settle_touched<S>();
}

// For the touched pairs and particles (repeats allowed): active bit, frozen flag and the at-rest
// evaluation of pairs and walls that just froze, border membership.
template <class S>
void System::Impl::settle_touched() {
  const std::size_t nw = walls.size();
  for (const std::uint32_t k : touched_pairs) {
    const bool active_k = pair_awake_ends[k] > 0;
    set_member(active, active_pos, k, active_k);
    if (active_k) {
      pair_frozen[k] = 0;
    } else if (!pair_frozen[k]) {
      double xi = spring[k], h = hist[k];
      pair_kernel<S>(k, 0.0, &xi, &h, false);
      pair_frozen[k] = 1;
    }
  }
  std::vector<double>& ws = wall_scratch;
  std::vector<double>& wh = wall_hist_scratch;
  ws.resize(nw);
  wh.resize(nw);
  for (const std::uint32_t q : touched_particles) {
    if (!asleep[q]) {
      walls_frozen[q] = 0;
      set_member(border, border_pos, q, false);
      continue;
    }
    if (!walls_frozen[q] && nw > 0) {
      std::copy(wall_spring.begin() + q * nw, wall_spring.begin() + (q + 1) * nw, ws.begin());
      std::copy(wall_hist.begin() + q * nw, wall_hist.begin() + (q + 1) * nw, wh.begin());
      double fx, fy, t;
      particle_forces<S>(q, 0.0, ws.data(), wh.data(), fx, fy, t);
    }
    walls_frozen[q] = 1;
    set_member(border, border_pos, q, awake_partners[q] > 0);
  }
  activity_changes.clear();
  // written by wake_rule_scan for every entry before apply_wakes reads them
  wake_flag.resize(border.size());
  wake_fx.resize(border.size());
  wake_fy.resize(border.size());
  wake_t.resize(border.size());
  activity_valid = true;
}

// The wake rules (System::set_sleeping) on every border sleeper, shared among the threads of the
// enclosing parallel region: wake_flag and the net force now (wake_fx, wake_fy, wake_t) per entry.
// wake_g = wake_force_ratio g [m/s^2], wake_v2 = wake_speed^2 [m^2/s^2].
void System::Impl::wake_rule_scan(double wake_g, double wake_v2) {
  const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(border.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t bb = 0; bb < nb; ++bb) {
    const std::size_t b = static_cast<std::size_t>(bb), q = border[b];
    double fx, fy, t;
    stored_force(q, fx, fy, t);
    const double dfx = fx - p.fx[q], dfy = fy - p.fy[q], dt_ = t - p.torque[q];
    const double lim = wake_g * p.mass[q];
    bool wake = wake_g > 0 && (dfx * dfx + dfy * dfy > lim * lim || std::fabs(dt_) > lim * p.a[q]);
    if (wake_v2 > 0) {  // speed of a touching awake partner at the contact point (q is at rest)
      auto fast = [&](std::size_t k, std::size_t o) {
        if (!pair_touch[k] || asleep[o]) return false;
        const ContactView& v = pair_view[k];
        const double ux = p.vx[o] - p.omega[o] * (v.cy - p.y[o]), uy = p.vy[o] + p.omega[o] * (v.cx - p.x[o]);
        return ux * ux + uy * uy > wake_v2;
      };
      for (std::uint32_t r = rev_start[q]; r < rev_start[q + 1] && !wake; ++r)
        wake = fast(rev_pair[r], pair_i[rev_pair[r]]);
      for (std::uint32_t k = start[q]; k < start[q + 1] && !wake; ++k) wake = fast(k, pair_j[k]);
    }
    wake_flag[b] = wake ? 1 : 0;
    wake_fx[b] = fx;
    wake_fy[b] = fy;
    wake_t[b] = t;
  }
}

// One thread wakes the flagged sleepers (their net force becomes the stored force) and refreshes
// the lists; the others wait at the end of the single block.
template <class S>
void System::Impl::apply_wakes() {
#pragma omp single
  {
    bool any = false;
    for (std::size_t b = 0; b < border.size(); ++b) {
      if (!wake_flag[b]) continue;
      const std::size_t q = border[b];
      asleep[q] = 0;
      --sleepers;
      ++wakes;
      p.fx[q] = wake_fx[b];
      p.fy[q] = wake_fy[b];
      p.torque[q] = wake_t[b];
      activity_changes.push_back(static_cast<std::uint32_t>(q));
      any = true;
    }
    if (any) update_activity<S>();
  }
}

#define JANSSEN_MD_INSTANTIATE(K)                       \
  template void System::Impl::refresh_activity<K>(); \
  template void System::Impl::update_activity<K>();  \
  template void System::Impl::apply_wakes<K>();
JANSSEN_MD_FOR_EACH_KERNEL(JANSSEN_MD_INSTANTIATE)
#undef JANSSEN_MD_INSTANTIATE

void System::set_sleeping(std::size_t i, bool asleep) {
  Impl& m = *impl_;
  if (i >= size())
    throw std::invalid_argument("janssen::md::System::set_sleeping: argument i = " + std::to_string(i) +
                                " is invalid: expected < " + std::to_string(size()));
  if (bool(m.asleep[i]) == asleep) return;
  m.asleep[i] = asleep ? 1 : 0;
  if (asleep) {
    m.p.vx[i] = 0.0;
    m.p.vy[i] = 0.0;
    m.p.omega[i] = 0.0;
    ++m.sleepers;
  } else {
    --m.sleepers;
  }
  if (m.activity_valid && m.neighbours_valid) m.activity_changes.push_back(static_cast<std::uint32_t>(i));
  else m.activity_valid = false;
  m.view_fresh = false;
}
bool System::sleeping(std::size_t i) const { return i < size() && impl_->asleep[i] != 0; }
const std::vector<std::uint8_t>& System::sleeping_flags() const { return impl_->asleep; }
void System::wake_all() {
  Impl& m = *impl_;
  if (m.sleepers == 0) return;
  std::fill(m.asleep.begin(), m.asleep.end(), std::uint8_t(0));
  m.sleepers = 0;
  m.activity_valid = false;
  m.view_fresh = false;
}
std::size_t System::sleeping_count() const { return impl_->sleepers; }
std::uint64_t System::engine_wakes() const { return impl_->wakes; }

}  // namespace janssen::md
