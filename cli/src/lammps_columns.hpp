#pragma once
// Column names of the LAMMPS dumps that `janssen import-lammps` reads and `janssen export --format
// lammps-dump` writes: those of validation/peers/lammps/silo_fill.in.
//   per-atom dump custom:  id x y radius [mass vx vy omegaz] and the wall arrays of
//     fix side  all wall/gran ... xplane -R R contacts   (f_side[1] contact flag, [2] fx, [3] fy)
//     fix floor all wall/gran ... yplane 0 NULL contacts (f_floor[1..3] likewise)
//   dump local of compute pairid all property/local patom1 patom2 cutoff radius and
//     compute pairforce all pair/local dist fx fy p1 p2 cutoff radius:
//     c_pairforce[1] centre distance, [2..3] normal force on patom1, [4..5] tangential force on it
//     (gran/hooke/history's single() extras p1, p2).
namespace janssen::cli::lammps {

inline constexpr const char* side_flag = "f_side[1]";
inline constexpr const char* side_fx = "f_side[2]";
inline constexpr const char* side_fy = "f_side[3]";
inline constexpr const char* floor_flag = "f_floor[1]";
inline constexpr const char* floor_fx = "f_floor[2]";
inline constexpr const char* floor_fy = "f_floor[3]";
inline constexpr const char* pair_id1 = "c_pairid[1]";
inline constexpr const char* pair_id2 = "c_pairid[2]";
inline constexpr const char* pair_dist = "c_pairforce[1]";
inline constexpr const char* pair_fnx = "c_pairforce[2]";
inline constexpr const char* pair_fny = "c_pairforce[3]";
inline constexpr const char* pair_ftx = "c_pairforce[4]";
inline constexpr const char* pair_fty = "c_pairforce[5]";

}  // namespace janssen::cli::lammps
