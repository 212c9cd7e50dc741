#pragma once
// The only MPI code of the project (docs/ensemble.md): an RAII session for `janssen ensemble` and
// `janssen simulate` under mpirun. Built without MPI (JANSSEN_WITH_MPI=OFF or MPI not found) it is a one-rank session.
#include <string>

namespace janssen::cli {

// True when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
// PMIX_RANK in the environment).
bool launched_by_mpi_launcher();

// Whether this executable was built with MPI.
bool built_with_mpi();

// Whether to start an MpiSession: launched by an MPI launcher and built with MPI. Throws
// std::runtime_error when a launcher started more than one rank of a build without MPI (every
// rank would do all the work); one rank of such a build runs as a plain process.
bool mpi_wanted();

class MpiSession {
 public:
  // Initialises MPI when `use_mpi` (MPI_Init; finalised by the destructor). Throws std::runtime_error
  // when use_mpi but the executable was built without MPI.
  explicit MpiSession(bool use_mpi);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  // Sum of `value` over the ranks, returned on every rank (a barrier as well).
  long long sum(long long value) const;
  // data[0..n) replaced by its elementwise sum over the ranks, on every rank (MPI_Allreduce in
  // place, in pieces of at most 2^26 values).
  void sum(double* data, std::size_t n) const;
  // Largest `value` over the ranks, on every rank.
  double max(double value) const;
  // "Open MPI v4.1.4, ..." or "no MPI".
  std::string library_version() const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace janssen::cli
