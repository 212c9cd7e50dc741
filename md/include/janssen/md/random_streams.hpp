#pragma once
// Stream ids of every Philox (Random123) stream used by janssen::md and its users, in one place.
// A stream is keyed by (seed, stream id); the counter carries the particle / drop index.
#include <cstdint>

namespace janssen::md::streams {

constexpr std::uint32_t test_bed_jitter = 0x4D440001;       // tests: jittered lattice positions
constexpr std::uint32_t test_bed_velocity = 0x4D440002;     // tests: initial velocities
constexpr std::uint32_t benchmark_bed_jitter = 0x4D440003;  // md_benchmark bed
constexpr std::uint32_t benchmark_bed_velocity = 0x4D440004;
// 0x4D440100 and up: the silo filling protocol.
constexpr std::uint32_t silo_drop = 0x4D440100;  // release velocity, spin and orientation of drop k

}  // namespace janssen::md::streams
