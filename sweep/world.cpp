#include "sweep/world.hpp"

#include <cstdlib>
#include <stdexcept>

#ifdef LOCKWORM_HAVE_MPI
#include <mpi.h>
#endif

namespace lockworm::sweep {

namespace {

// How many processes mpirun started, from the environment it gives each
// (Open MPI, then MPICH's Hydra); 0 when not started by mpirun.
int launched_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return 0;
}

}  // namespace

World::World() {
  const int launched = launched_size();
  if (launched == 0) return;
#ifdef LOCKWORM_HAVE_MPI
  // Funneled: the pool's threads start and wait for processes, only this
  // one calls MPI.
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("sweep: MPI_Init failed under mpirun");
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
  if (launched > 1)
    throw std::runtime_error("sweep: started by mpirun with " + std::to_string(launched) +
                             " ranks, but this lockworm was built without MPI, so each rank would run the whole "
                             "sweep; install libopenmpi-dev (scripts/install-deps.sh) and configure again");
#endif
}

World::~World() {
#ifdef LOCKWORM_HAVE_MPI
  if (mpi_) MPI_Finalize();
#endif
}

std::vector<std::string> World::gather(const std::string& text) const {
  if (!mpi_) return {text};
#ifdef LOCKWORM_HAVE_MPI
  const int length = static_cast<int>(text.size());
  std::vector<int> lengths(rank_ == 0 ? size_ : 0), offsets(lengths.size());
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = static_cast<int>(all.size());
    all.resize(all.size() + static_cast<std::size_t>(lengths[r]));
  }
  MPI_Gatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (std::size_t r = 0; r < lengths.size(); ++r)
    out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
  return out;
#else
  return {text};
#endif
}

long long World::broadcast(long long value) const {
#ifdef LOCKWORM_HAVE_MPI
  if (mpi_) MPI_Bcast(&value, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
#endif
  return value;
}

}  // namespace lockworm::sweep
