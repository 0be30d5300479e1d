// pfem_cut: the thin application. Everything else lives in libpfem_cut_core.
#include <pfem_cut/core/command_line.h>

#include <deal.II/base/mpi.h>

int
main(int argc, char **argv)
{
  // One MPI rank or several (mpirun; base/mpi_ranks.h); the thread count
  // is set from Solver/Threads.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return pfem_cut::main_program(argc, argv);
}
