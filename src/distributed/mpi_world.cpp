#include "distributed/mpi_world.hpp"

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace mp::distributed {

namespace {

void check(int code, const char* what) {
    if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// MPI_Bcast without spinning: the nonblocking call, tested every 20 ms.
void politeBroadcast(void* data, int count, MPI_Datatype type) {
    MPI_Request request;
    check(MPI_Ibcast(data, count, type, 0, MPI_COMM_WORLD, &request), "broadcast");
    for (int done = 0;;) {
        check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "broadcast");
        if (done) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

}  // namespace

bool launchedByMpirun() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

MpiWorld::MpiWorld() {
    check(MPI_Init(nullptr, nullptr), "initialisation");
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "size");
}

MpiWorld::~MpiWorld() { MPI_Finalize(); }

gp::DataParallel MpiWorld::dataParallel() const {
    gp::DataParallel p;
    p.rank = rank_;
    p.ranks = size_;
    p.sum = [rank = rank_](double* values, size_t n) {
        const int count = static_cast<int>(n);
        if (static_cast<size_t>(count) != n) throw std::length_error("MPI: a sum of more than 2^31 values");
        check(MPI_Reduce(rank == 0 ? MPI_IN_PLACE : values, rank == 0 ? values : nullptr, count, MPI_DOUBLE, MPI_SUM,
                         0, MPI_COMM_WORLD),
              "reduce");
        check(MPI_Bcast(values, count, MPI_DOUBLE, 0, MPI_COMM_WORLD), "broadcast");
    };
    return p;
}

void MpiWorld::broadcast(std::vector<char>& bytes) const {
    uint64_t n = bytes.size();
    politeBroadcast(&n, 1, MPI_UINT64_T);
    if (rank_ != 0) bytes.resize(n);
    for (uint64_t done = 0; done < n;) {  // in pieces below MPI's int count
        const uint64_t piece = std::min<uint64_t>(n - done, uint64_t(1) << 30);
        politeBroadcast(bytes.data() + done, static_cast<int>(piece), MPI_CHAR);
        done += piece;
    }
}

void MpiWorld::abortAll(int code) {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();  // MPI_Abort does not return
}

}  // namespace mp::distributed
