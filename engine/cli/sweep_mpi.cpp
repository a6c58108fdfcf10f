#include "sweep_mpi.hpp"

#include <cstdlib>
#include <string>

#include "output_dir.hpp"

#ifdef SERVOSIM_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no C++ bindings to link
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace servosim::cli {

bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {  // OpenMPI, MPICH / Slurm, PMIx
    const char* value = std::getenv(var);
    if (value != nullptr && std::atoi(value) > 1) return true;
  }
  return false;
}

#ifdef SERVOSIM_HAVE_MPI

MpiSession::MpiSession() {
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // MPI calls from the main thread only
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  active_ = true;
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

std::vector<std::string> MpiSession::gather(const std::string& mine) const {
  if (!active_) return {mine};
  const int length = static_cast<int>(mine.size());
  std::vector<int> lengths(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank_ == 0) {
    long total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += lengths[static_cast<std::size_t>(r)];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(mine.data(), length, MPI_CHAR, rank_ == 0 ? all.data() : nullptr, lengths.data(), offsets.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (rank_ == 0)
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                               static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
  return out;
}

int MpiSession::broadcast(int value) const {
  if (active_) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return value;
}

void MpiSession::abort(int code) const {
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else  // built without MPI

MpiSession::MpiSession() {
  if (launched_by_mpi())
    throw OutputError(
        "this servosim was built without MPI (libopenmpi-dev was missing when it was built: cmake/setup-debian.sh "
        "installs it), so under mpirun every rank would run the whole sweep; rebuild it, or run without mpirun");
}
MpiSession::~MpiSession() = default;
std::vector<std::string> MpiSession::gather(const std::string& mine) const { return {mine}; }
int MpiSession::broadcast(int value) const { return value; }
void MpiSession::abort(int code) const { std::exit(code); }

#endif

}  // namespace servosim::cli
