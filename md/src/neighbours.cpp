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
  if (n > 0) find_pairs(nstart, nj);
  carry_records(nstart, nj);
  index_partners();
  activity_valid = false;
  x_build = p.x;
  y_build = p.y;
  max_disp2 = 0;
  neighbours_valid = true;
  ++rebuilds;
}

// Cell list, then for each i the partners j > i within the cutoff, ascending: nstart (n + 1) and
// nj in CSR form. Requires n > 0.
void System::Impl::find_pairs(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj) {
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
  const int nx = static_cast<int>(std::floor(ex / h)) + 1, ny = static_cast<int>(std::floor(ey / h)) + 1;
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
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  nj.reserve(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = static_cast<int>(cell_of[i] % nx), cy = static_cast<int>(cell_of[i] / nx);
    const std::size_t first = nj.size();
    for (int yy = std::max(0, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
      for (int xx = std::max(0, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx) {
        const std::size_t c = static_cast<std::size_t>(yy) * nx + xx;
        for (std::uint32_t q = cell_start[c]; q < cell_start[c + 1]; ++q) {
          const std::uint32_t j = items[q];
          if (j <= i) continue;
          const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], rc = p.a[i] + p.a[j] + skin;
          if (dx * dx + dy * dy < rc * rc) nj.push_back(j);
        }
      }
    std::sort(nj.begin() + static_cast<std::ptrdiff_t>(first), nj.end());
    nstart[i + 1] = static_cast<std::uint32_t>(nj.size());
  }
}

// Makes (nstart, nj) the live pair list with fresh records (xi = 0, lambda = 0.5), carrying the
// records of pairs in both lists over; the scratch arrays take the old ones.
void System::Impl::carry_records(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj) {
  const std::size_t n = p.size(), np = nj.size();
  std::vector<std::uint32_t>& ni = sc_i;
  ni.resize(np);
  std::vector<double>&nspring = sc_spring, &nhist = sc_hist, &nlambda = sc_lambda;
  nspring.assign(np, 0.0);
  nhist.assign(np, 0.0);
  nlambda.assign(np, 0.5);
  // Frozen pairs (two sleepers) keep their at-rest force and view: re-evaluating them would give
  // the same bits (same positions, spring and lambda), so carrying them only saves the work.
  std::vector<PairForce>& nforce = sc_force;
  std::vector<ContactView>& nview = sc_view;
  std::vector<std::uint32_t>& ntouch = sc_touch;
  std::vector<std::uint8_t>& nfrozen = sc_frozen;
  nforce.assign(np, PairForce{0, 0, 0, 0});
  nview.assign(np, ContactView{0, 0, 0, 0, 0, 0, 0});
  ntouch.assign(np, 0);
  nfrozen.assign(np, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = nstart[i]; k < nstart[i + 1]; ++k) ni[k] = static_cast<std::uint32_t>(i);
    if (i + 1 >= start.size()) continue;  // particle added since the last build
    std::uint32_t o = start[i];
    const std::uint32_t oend = start[i + 1];
    for (std::uint32_t k = nstart[i]; k < nstart[i + 1] && o < oend; ++k) {
      while (o < oend && pair_j[o] < nj[k]) ++o;
      if (o < oend && pair_j[o] == nj[k]) {
        nspring[k] = spring[o];
        nhist[k] = hist[o];
        nlambda[k] = lambda[o];
        if (o < pair_frozen.size() && pair_frozen[o]) {
          nforce[k] = pair_force[o];
          nview[k] = pair_view[o];
          ntouch[k] = pair_touch[o];
          nfrozen[k] = 1;
        }
      }
    }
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
}

}  // namespace janssen::md
