#pragma once
// The SGPLVM stage of `mouthpiece train` across the ranks of `mpirun -np K`:
// rank 0, which does every other stage, sends the GPs' inputs (the sequences,
// the encoder's latent points, the configuration) to the other ranks, and all
// of them fit the model data-parallel (gp/data_parallel.hpp), rank 0 keeping
// it. The ranks wait without spinning until then.
#include "distributed/mpi_world.hpp"
#include "train/train_model.hpp"

namespace mp::train {

// For rank 0's TrainOptions::fitSgplvm.
TrainOptions::SgplvmFit fitOnRanks(const distributed::MpiWorld& world);

// What every other rank runs instead of the training: returns once the fit is done.
void serveSgplvmRank(const distributed::MpiWorld& world);

}  // namespace mp::train
