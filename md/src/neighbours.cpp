// The neighbour search: a cell list sized for the longest particle, then the Verlet half list
// with cutoff a_i + a_j + skin; the contact records of pairs present before and after a rebuild
// are carried over.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "system_impl.hpp"

namespace janssen::md {

void System::Impl::rebuild() {
  const std::size_t n = p.size();
  // Scratch arrays are members swapped with the live ones, so a rebuild allocates nothing once
  // the sizes have been reached (frequent rebuilds otherwise cost page faults).
  std::vector<std::uint32_t>&nstart = sc_start, &nj = sc_j;
  nstart.assign(n + 1, 0);
  nj.clear();
  if (n > 0) {
    const std::size_t n0 = x_build.size();
    const bool have_list = n0 > 0 && n0 <= n && start.size() == n0 + 1 && build_skin == options.neighbour_skin;
    if (!have_list || !find_pairs_of_moved(nstart, nj)) {
      find_pairs(nstart, nj);
      map_old_pairs(nstart, nj);
    }
  } else {
    sc_old.clear();
  }
  carry_records(nstart, nj);
  index_partners();
  activity_valid = false;
  x_build = p.x;
  y_build = p.y;
  build_skin = options.neighbour_skin;
  max_disp2 = 0;
  neighbours_valid = true;
  wall_far_stale = true;
  ++rebuilds;
}

void System::Impl::mark_far_walls() {
  const std::size_t n = p.size(), nw = walls.size();
  const double skin = build_skin;
  const auto clear = [](double v) { return v == 0.0 && !std::signbit(v); };  // +0.0, as the kernels write
  wall_far.assign(n, 0);
  for (std::size_t q = 0; q < n; ++q) {
    bool far = true;
    for (std::size_t w = 0; w < nw && far; ++w) {
      const std::size_t slot = q * nw + w;
      const double dist = walls[w].nx * x_build[q] + walls[w].ny * y_build[q] - walls[w].offset;
      far = dist >= p.a[q] + skin && clear(wall_spring[slot]) && clear(wall_hist[slot]) && wall_touch[slot] == 0;
    }
    wall_far[q] = far ? 1 : 0;
  }
  wall_far_stale = false;
}

// The cell list of every particle, cells of side h >= 2 max a + skin (the longest cutoff): sc_cell_of,
// sc_cell_start (CSR over nx x ny cells), sc_items. Requires n > 0.
void System::Impl::build_cells(int& nx, int& ny) {
  const std::size_t n = p.size();
  const double skin = options.neighbour_skin;
  double amax = 0, xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  for (std::size_t i = 0; i < n; ++i) {
    amax = std::max(amax, p.a[i]);
    xmin = std::min(xmin, p.x[i]);
    xmax = std::max(xmax, p.x[i]);
    ymin = std::min(ymin, p.y[i]);
    ymax = std::max(ymax, p.y[i]);
  }
  double h = 2.0 * amax + skin;
  const double ex = xmax - xmin, ey = ymax - ymin;
  // Cap the grid at about 4n + 64 cells (a stray particle far away must not blow it up).
  const double cells_max = 4.0 * static_cast<double>(n) + 64.0;
  while ((std::floor(ex / h) + 1.0) * (std::floor(ey / h) + 1.0) > cells_max) h *= 1.5;
  nx = static_cast<int>(std::floor(ex / h)) + 1;
  ny = static_cast<int>(std::floor(ey / h)) + 1;
  std::vector<std::uint32_t>&cell_of = sc_cell_of, &cell_start = sc_cell_start, &items = sc_items;
  cell_of.resize(n);
  items.resize(n);
  cell_start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>((p.x[i] - xmin) / h));
    const int cy = std::min(ny - 1, static_cast<int>((p.y[i] - ymin) / h));
    cell_of[i] = static_cast<std::uint32_t>(cy * nx + cx);
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c + 1 < cell_start.size(); ++c) cell_start[c + 1] += cell_start[c];
  sc_fill.assign(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) items[sc_fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

// Calls f(j) for every particle j != i in the 3 x 3 cells around i's.
template <class F>
void System::Impl::for_cell_neighbours(std::size_t i, int nx, int ny, F&& f) const {
  const int cx = static_cast<int>(sc_cell_of[i] % static_cast<std::uint32_t>(nx)),
            cy = static_cast<int>(sc_cell_of[i] / static_cast<std::uint32_t>(nx));
  for (int yy = std::max(0, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
    for (int xx = std::max(0, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx) {
      const std::size_t c = static_cast<std::size_t>(yy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(xx);
      for (std::uint32_t q = sc_cell_start[c]; q < sc_cell_start[c + 1]; ++q)
        if (sc_items[q] != i) f(sc_items[q]);
    }
}

// The Verlet test of the pair (i, j), i < j: |r_j - r_i| < a_i + a_j + skin.
inline bool System::Impl::within_cutoff(std::uint32_t i, std::uint32_t j, double skin) const {
  const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], rc = p.a[i] + p.a[j] + skin;
  return dx * dx + dy * dy < rc * rc;
}

// Cell list, then for each i the partners j > i within the cutoff, ascending: nstart (n + 1) and
// nj in CSR form. Requires n > 0.
void System::Impl::find_pairs(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj) {
  const std::size_t n = p.size();
  const double skin = options.neighbour_skin;
  int nx = 0, ny = 0;
  build_cells(nx, ny);
  nj.reserve(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t first = nj.size();
    const auto ii = static_cast<std::uint32_t>(i);
    for_cell_neighbours(i, nx, ny, [&](std::uint32_t j) {
      if (j > ii && within_cutoff(ii, j, skin)) nj.push_back(j);
    });
    std::sort(nj.begin() + static_cast<std::ptrdiff_t>(first), nj.end());
    nstart[i + 1] = static_cast<std::uint32_t>(nj.size());
  }
}

// The list find_pairs would give, from the last one: a pair of two particles that have not moved
// since the last build (x, y equal to x_build, y_build) is in it iff it was in the last list (the
// same test on the same numbers); only the moved particles and those added since are searched.
// Returns false, leaving nstart and nj untouched, when more than half of the particles moved
// (find_pairs is then cheaper). Requires the last list to be of the first x_build.size() particles
// at x_build, y_build with the current skin.
bool System::Impl::find_pairs_of_moved(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj) {
  const std::size_t n = p.size(), n0 = x_build.size();
  std::vector<std::uint8_t>& moved = sc_moved;
  std::vector<std::uint32_t>& moved_list = sc_moved_list;
  moved.assign(n, 1);
  moved_list.clear();
  for (std::size_t i = 0; i < n0; ++i) moved[i] = !(p.x[i] == x_build[i] && p.y[i] == y_build[i]);
  for (std::size_t i = 0; i < n; ++i)
    if (moved[i]) moved_list.push_back(static_cast<std::uint32_t>(i));
  if (2 * moved_list.size() > n) return false;
  const double skin = options.neighbour_skin;
  int nx = 0, ny = 0;
  build_cells(nx, ny);
  // New pairs with a moved end, each found once (from its moved end, from the lower one if both
  // moved), binned by their lower index: rows in sc_found_start / sc_found.
  std::vector<std::uint32_t>&lo = sc_found_lo, &hi = sc_found_hi;
  lo.clear();
  hi.clear();
  for (const std::uint32_t m : moved_list)
    for_cell_neighbours(m, nx, ny, [&](std::uint32_t j) {
      if (moved[j] && j < m) return;
      const std::uint32_t i0 = std::min(m, j), j0 = std::max(m, j);
      if (within_cutoff(i0, j0, skin)) {
        lo.push_back(i0);
        hi.push_back(j0);
      }
    });
  std::vector<std::uint32_t>&fstart = sc_found_start, &found = sc_found;
  fstart.assign(n + 1, 0);
  for (const std::uint32_t i : lo) ++fstart[i + 1];
  for (std::size_t i = 0; i < n; ++i) fstart[i + 1] += fstart[i];
  found.resize(lo.size());
  sc_fill.assign(fstart.begin(), fstart.end() - 1);
  for (std::size_t e = 0; e < lo.size(); ++e) found[sc_fill[lo[e]]++] = hi[e];
  // Row i: the found partners merged with the old partners that did not move (none if i moved);
  // sc_old[k]: the old index of new pair k (absent_pair if new), from the same merge.
  std::vector<std::uint32_t>& old_of = sc_old;
  old_of.clear();
  nj.reserve(pair_j.size() + found.size());
  old_of.reserve(pair_j.size() + found.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto f0 = found.begin() + fstart[i], f1 = found.begin() + fstart[i + 1];
    if (f1 - f0 > 1) std::sort(f0, f1);
    auto f = f0;
    if (i < n0)
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = pair_j[k];
        for (; f != f1 && *f < j; ++f) {
          nj.push_back(*f);
          old_of.push_back(absent_pair);
        }
        if (f != f1 && *f == j) {  // a moved end, still within the cutoff
          nj.push_back(j);
          old_of.push_back(k);
          ++f;
        } else if (!moved[i] && !moved[j]) {
          nj.push_back(j);
          old_of.push_back(k);
        }
      }
    for (; f != f1; ++f) {
      nj.push_back(*f);
      old_of.push_back(absent_pair);
    }
    nstart[i + 1] = static_cast<std::uint32_t>(nj.size());
  }
  return true;
}

// sc_old for a list from find_pairs: the old index of each new pair (absent_pair if new), by merging
// the rows of the two lists.
void System::Impl::map_old_pairs(const std::vector<std::uint32_t>& nstart, const std::vector<std::uint32_t>& nj) {
  const std::size_t n = p.size();
  std::vector<std::uint32_t>& old_of = sc_old;
  old_of.assign(nj.size(), absent_pair);
  for (std::size_t i = 0; i < n && i + 1 < start.size(); ++i) {  // rows of particles added since: all new
    std::uint32_t o = start[i];
    const std::uint32_t oend = start[i + 1];
    for (std::uint32_t k = nstart[i]; k < nstart[i + 1] && o < oend; ++k) {
      while (o < oend && pair_j[o] < nj[k]) ++o;
      if (o < oend && pair_j[o] == nj[k]) old_of[k] = o;
    }
  }
}

// Makes (nstart, nj) the live pair list with fresh records (xi = 0, lambda = 0.5), carrying the
// records of the pairs in both lists over (sc_old); the scratch arrays take the old ones.
void System::Impl::carry_records(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj) {
  const std::size_t n = p.size(), np = nj.size();
  const std::vector<std::uint32_t>& old_of = sc_old;
  std::vector<std::uint32_t>& ni = sc_i;
  ni.resize(np);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = nstart[i]; k < nstart[i + 1]; ++k) ni[k] = static_cast<std::uint32_t>(i);
  std::vector<double>&nspring = sc_spring, &nhist = sc_hist, &nlambda = sc_lambda;
  // Frozen pairs (two sleepers) keep their at-rest force and view: re-evaluating them would give
  // the same bits (same positions, spring and lambda), so carrying them only saves the work.
  std::vector<PairForce>& nforce = sc_force;
  std::vector<ContactView>& nview = sc_view;
  std::vector<std::uint32_t>& ntouch = sc_touch;
  std::vector<std::uint8_t>& nfrozen = sc_frozen;
  nspring.resize(np);
  nhist.resize(np);
  nlambda.resize(np);
  nforce.resize(np);
  nview.resize(np);
  ntouch.resize(np);
  nfrozen.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t o = old_of[k];
    const bool carried = o != absent_pair;
    const bool frozen = carried && o < pair_frozen.size() && pair_frozen[o];
    nspring[k] = carried ? spring[o] : 0.0;
    nhist[k] = carried ? hist[o] : 0.0;
    nlambda[k] = carried ? lambda[o] : 0.5;
    nforce[k] = frozen ? pair_force[o] : PairForce{0, 0, 0, 0};
    nview[k] = frozen ? pair_view[o] : ContactView{0, 0, 0, 0, 0, 0, 0};
    ntouch[k] = frozen ? pair_touch[o] : 0;
    nfrozen[k] = frozen ? 1 : 0;
  }
  start.swap(nstart);
  pair_i.swap(ni);
  pair_j.swap(nj);
  spring.swap(nspring);
  hist.swap(nhist);
  lambda.swap(nlambda);
  pair_force.swap(nforce);
  pair_view.swap(nview);
  pair_touch.swap(ntouch);
  pair_frozen.swap(nfrozen);
}

// The reverse index: for each particle q the pairs (q', q) with q' < q, ascending in q'.
void System::Impl::index_partners() {
  const std::size_t n = p.size(), np = pair_j.size();
  rev_start.assign(n + 1, 0);
  for (std::size_t k = 0; k < np; ++k) ++rev_start[pair_j[k] + 1];
  for (std::size_t i = 0; i < n; ++i) rev_start[i + 1] += rev_start[i];
  rev_pair.resize(np);
  std::vector<std::uint32_t> fill(rev_start.begin(), rev_start.end() - 1);
  for (std::size_t k = 0; k < np; ++k) rev_pair[fill[pair_j[k]]++] = static_cast<std::uint32_t>(k);
  // Padding records after the pairs: x - (+0) = x and x + (-0) = x for every double x.
  pair_force.resize(np);
  pair_force.push_back(PairForce{0.0, 0.0, 0.0, -0.0});    // np: a partner below (fx, fy subtracted, tj added)
  pair_force.push_back(PairForce{-0.0, -0.0, -0.0, 0.0});  // np + 1: a partner above (fx, fy, ti added)
  const auto pad_below = static_cast<std::uint32_t>(np), pad_above = static_cast<std::uint32_t>(np + 1);
  gather_slots.resize(n * 2 * kGatherSlots);
  for (std::size_t q = 0; q < n; ++q) {
    std::uint32_t* slot = &gather_slots[q * 2 * kGatherSlots];
    for (std::uint32_t s = 0; s < kGatherSlots; ++s) {
      const std::uint32_t r = rev_start[q] + s, k = start[q] + s;
      slot[s] = r < rev_start[q + 1] ? rev_pair[r] : pad_below;
      slot[kGatherSlots + s] = k < start[q + 1] ? k : pad_above;
    }
  }
}

}  // namespace janssen::md
