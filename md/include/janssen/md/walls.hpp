#pragma once
// Walls: infinite straight lines n . p = offset, n the unit normal pointing into the domain.
// The signed distance of a point p from the wall is n . p - offset (positive inside).
#include <cstdint>
#include <vector>

namespace janssen::md {

struct Wall {
  double nx = 0, ny = 1;  // unit normal into the domain
  double offset = 0;      // [m]
};

// Wall ids of silo_walls(): index into the vector.
constexpr std::uint32_t silo_floor = 0;
constexpr std::uint32_t silo_left_wall = 1;
constexpr std::uint32_t silo_right_wall = 2;

// Flat-bottomed silo of width 2R: floor y = 0 (id 0), left wall x = -R (id 1), right wall x = +R
// (id 2). Throws std::invalid_argument unless R is finite and > 0.
std::vector<Wall> silo_walls(double half_width);

}  // namespace janssen::md
