// The MPI side of `servosim sweep` (docs/sweeps.md, "On a cluster"): when
// the command was started by mpirun (OpenMPI from Debian, or any launcher
// that sets PMI / PMIx variables), rank r of K runs the samples whose index
// modulo K is r and rank 0 gathers every rank's rows, so that one
// results.csv, byte for byte the single-process one, is written. The only
// file that includes mpi.h; built without MPI (SERVOSIM_HAVE_MPI unset), a
// launch by mpirun is refused rather than run K times over.
#pragma once

#include <string>
#include <vector>

namespace servosim::cli {

// Whether the environment says an MPI launcher started this process with
// more than one rank.
bool launched_by_mpi();

class MpiSession {
 public:
  // MPI_Init when launched_by_mpi(); otherwise a session of one rank that
  // does nothing. Throws OutputError when launched by mpirun but built
  // without MPI.
  MpiSession();
  ~MpiSession();  // MPI_Finalize
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Every rank's `mine`, at rank 0 (in rank order); empty elsewhere.
  std::vector<std::string> gather(const std::string& mine) const;
  // The same value on every rank: rank 0's.
  int broadcast(int value) const;
  // Ends every rank at once (a rank that failed while the others would wait for it).
  [[noreturn]] void abort(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace servosim::cli
