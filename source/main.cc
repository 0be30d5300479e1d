// pfem_cut: the thin application. Everything else lives in libpfem_cut_core.
#include <pfem_cut/core/command_line.h>

#include <deal.II/base/mpi.h>

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return pfem_cut::main_program(argc, argv);
}
