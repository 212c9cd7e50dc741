#pragma once
// Crystallisation of a disk packing: the hexatic bond-orientational order psi6 and the share of
// 6-coordinated disks (Steinhardt, Nelson and Ronchetti 1983; Nelson and Halperin 1979).
//
// Neighbours of disk j: the disks k with |c_k - c_j| < cutoff_factor (r_j + r_k) (geometric, so a
// rattler without contacts still counts its touching-distance neighbours). theta_jk is the angle
// of c_k - c_j from +x.
//   psi6_j = (1/n_j) sum_k exp(6 i theta_jk)   (psi6_j = 0 when n_j = 0)
//   psi6_local  = (1/N) sum_j |psi6_j|          local order: 1 on any triangular lattice, 0 on a square one
//   psi6_global = |(1/N) sum_j psi6_j|          orientational coherence of the whole packing
//   six_coordinated = share of disks with n_j = 6
// Disks at walls or at the free surface have fewer neighbours: they count as they are.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace janssen::md {

struct CrystallinityOptions {
  // Neighbour cutoff in units of the touching distance r_j + r_k, in (1, sqrt(2)): 1.2 separates
  // the nearest neighbours (1) of triangular and square lattices from the next (sqrt(3), sqrt(2)).
  double cutoff_factor = 1.2;
  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

struct Crystallinity {
  double psi6_local = 0;
  double psi6_global = 0;
  double six_coordinated = 0;   // share of disks with exactly 6 neighbours
  double mean_neighbours = 0;   // (1/N) sum_j n_j
  std::size_t particles = 0;
};

// centre and radius of the N disks [m]. Throws std::invalid_argument for N = 0, sizes that differ,
// a non-finite centre or a radius that is not finite and > 0.
Crystallinity crystallinity(const std::vector<Eigen::Vector2d>& centre, const std::vector<double>& radius,
                            const CrystallinityOptions& options = {});

}  // namespace janssen::md
