// The processes a sweep is shared across: the ranks of mpirun (Open MPI),
// or this process alone. MPI is initialised only here, only when the program
// was started by mpirun, so a plain `lockworm run` never pays for it.
#pragma once

#include <string>
#include <vector>

namespace lockworm::sweep {

class World {
 public:
  // Joins MPI when mpirun started this process (its environment says so)
  // and the build has MPI; a world of one otherwise. Started by mpirun in a
  // build without MPI, it is an error: every rank would run the whole sweep.
  World();
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Every rank's text, in rank order, on rank 0; nothing on the others.
  std::vector<std::string> gather(const std::string& text) const;
  // Rank 0's value, on every rank.
  long long broadcast(long long value) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  bool mpi_ = false;
};

}  // namespace lockworm::sweep
