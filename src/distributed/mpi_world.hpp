#pragma once
// The MPI world of a process that mpirun started (native, OpenMPI): rank,
// size, the sum across ranks the data-parallel GP code calls, and a broadcast
// from rank 0. A process not started by mpirun has no world and never
// initialises MPI, so the plain tool does not depend on a launcher.
#include <vector>

#include "gp/data_parallel.hpp"

namespace mp::distributed {

// True when a launcher (mpirun, mpiexec, srun with PMI) started this process.
bool launchedByMpirun();

class MpiWorld {
public:
    MpiWorld();  // MPI_Init; throws std::runtime_error if MPI is unavailable
    ~MpiWorld();  // MPI_Finalize
    MpiWorld(const MpiWorld&) = delete;
    MpiWorld& operator=(const MpiWorld&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }

    // Sums through rank 0 (reduce, then broadcast), so every rank gets the
    // same bits and the ranks' optimisers stay in lockstep.
    gp::DataParallel dataParallel() const;

    // Rank 0's bytes to every rank. A rank waiting here sleeps between polls:
    // the others may be busy for minutes (rank 0 trains the encoder first)
    // and MPI's blocking calls would spin a core.
    void broadcast(std::vector<char>& bytes) const;

    // Ends every rank (after one of them failed, so that none waits forever).
    [[noreturn]] static void abortAll(int code);

private:
    int rank_ = 0, size_ = 1;
};

}  // namespace mp::distributed
