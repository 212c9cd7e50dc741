#pragma once
// The one registry of random stream ids used by janssen's Monte Carlo. A Philox stream is keyed by
// (seed, stream id) and counted by (path index, substream, block), so path i of stream s draws the
// same numbers whatever the thread count. New consumers add an id here; ids are never reused.
#include <cstdint>

namespace janssen::streams {

enum StreamId : std::uint64_t {
  kJumpSeries = 1,        // mc::JumpSeriesSolver: jump positions and sizes
  kJumpSeriesLevel = 2,   // mc::JumpSeriesSolver::solve_path_levels (randomized truncation)
  kGrid = 3,              // mc::GridSolver, mc::run_richardson: cell increments
  kMultilevel = 4,        // mc::run_mlmc: substream = level
  kCvode = 5,             // mc::CvodeSolver: cell increments of the noise field
  kTestGamma = 100,       // tests of the gamma variate generator
  kTestStreams = 101,     // tests of the streams themselves
};

}  // namespace janssen::streams
