# src/distributed, native only: the MPI world (Debian's OpenMPI) for
# data-parallel training under mpirun. Its own library so that only the tool
# that trains links MPI.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(mp_distributed STATIC mpi_world.cpp)
target_link_libraries(mp_distributed PUBLIC mp_core PRIVATE MPI::MPI_CXX)
target_compile_options(mp_distributed PRIVATE -Wall -Wextra)
