#include "ensemble_mpi.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <stdexcept>

#ifdef JANSSEN_HAVE_MPI
// The C API only (no deprecated C++ bindings, which would need libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace janssen::cli {

bool launched_by_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

bool mpi_wanted() {
  if (!launched_by_mpi_launcher()) return false;
  if (built_with_mpi()) return true;
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (size == nullptr) size = std::getenv("PMI_SIZE");
  if (size != nullptr && std::atoi(size) > 1) MpiSession refuse(true);  // throws
  return false;
}

#ifdef JANSSEN_HAVE_MPI

bool built_with_mpi() { return true; }

MpiSession::MpiSession(bool use_mpi) {
  if (!use_mpi) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised && MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed");
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (!active_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

long long MpiSession::sum(long long value) const {
  if (!active_) return value;
  long long total = 0;
  MPI_Allreduce(&value, &total, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

void MpiSession::sum(double* data, std::size_t n) const {
  if (!active_) return;
  constexpr std::size_t kPiece = std::size_t(1) << 26;
  for (std::size_t done = 0; done < n; done += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, n - done));
    if (MPI_Allreduce(MPI_IN_PLACE, data + done, count, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD) != MPI_SUCCESS)
      throw std::runtime_error("MPI_Allreduce (sum of " + std::to_string(count) + " doubles) failed");
  }
}

double MpiSession::max(double value) const {
  if (!active_) return value;
  double m = 0;
  MPI_Allreduce(&value, &m, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return m;
}

std::string MpiSession::library_version() const {
  char text[MPI_MAX_LIBRARY_VERSION_STRING];
  int len = 0;
  MPI_Get_library_version(text, &len);
  std::string s(text, std::size_t(len));
  const auto cut = s.find_first_of(",\n");
  return cut == std::string::npos ? s : s.substr(0, cut);
}

#else

bool built_with_mpi() { return false; }

MpiSession::MpiSession(bool use_mpi) {
  if (use_mpi)
    throw std::runtime_error(
        "this janssen was built without MPI (configure found no MPI, or -DJANSSEN_WITH_MPI=OFF); "
        "install libopenmpi-dev openmpi-bin and reconfigure, or run without mpirun");
}
MpiSession::~MpiSession() = default;
long long MpiSession::sum(long long value) const { return value; }
void MpiSession::sum(double*, std::size_t) const {}
double MpiSession::max(double value) const { return value; }
std::string MpiSession::library_version() const { return "no MPI"; }

#endif

}  // namespace janssen::cli
