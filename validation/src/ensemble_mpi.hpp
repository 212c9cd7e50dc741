#pragma once
// The only MPI code of the project (docs/ensemble.md): an RAII session for `janssen ensemble` under
// mpirun. Built without MPI (JANSSEN_WITH_MPI=OFF or MPI not found) it is a one-rank session.
#include <string>

namespace janssen::cli {

// True when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
// PMIX_RANK in the environment).
bool launched_by_mpi_launcher();

// Whether this executable was built with MPI.
bool built_with_mpi();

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
  // Largest `value` over the ranks, on every rank.
  double max(double value) const;
  // "Open MPI v4.1.4, ..." or "no MPI".
  std::string library_version() const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace janssen::cli
