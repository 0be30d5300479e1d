#pragma once

#include <deal.II/base/mpi.h>

#include <cstddef>
#include <string>

namespace pfem_cut
{
  /**
   * The ranks of a run (`mpirun -np N pfem_cut scene.prm`). Every rank holds
   * the whole particle cloud and mesh and takes the same decisions (the
   * remesh, Newton, the time step); the cells of the mechanical assembly and
   * the rows of the linear solve are divided among the ranks
   * (CellPartition, BlockSaddlePointSolver). Rank 0 writes the output.
   */
  inline MPI_Comm
  run_communicator()
  {
    return MPI_COMM_WORLD;
  }

  inline unsigned int
  n_ranks()
  {
    return dealii::Utilities::MPI::n_mpi_processes(run_communicator());
  }

  inline unsigned int
  this_rank()
  {
    return dealii::Utilities::MPI::this_mpi_process(run_communicator());
  }

  /// Whether this rank writes files and the terminal (rank 0).
  inline bool
  is_output_rank()
  {
    return this_rank() == 0;
  }

  /// values[0..n) summed over the ranks of `comm`, in place, on every rank
  /// (each rank assembled its own cells; the other slots hold zeros).
  inline void
  sum_over_ranks(double *values, std::size_t n, MPI_Comm comm)
  {
    MPI_Allreduce(MPI_IN_PLACE, values, int(n), MPI_DOUBLE, MPI_SUM, comm);
  }

  /**
   * The message of the lowest rank whose `message` is not empty, on every
   * rank (empty if none has one): a cell failure found by one rank's
   * assembly fails the iterate on all of them, with the same text.
   */
  std::string first_message_across_ranks(const std::string &message, MPI_Comm comm);
} // namespace pfem_cut
