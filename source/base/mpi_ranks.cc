#include <pfem_cut/base/mpi_ranks.h>

namespace pfem_cut
{
  std::string
  first_message_across_ranks(const std::string &message, MPI_Comm comm)
  {
    const unsigned int n = dealii::Utilities::MPI::n_mpi_processes(comm);
    if (n == 1)
      return message;
    const unsigned int me     = dealii::Utilities::MPI::this_mpi_process(comm);
    const unsigned int first  = dealii::Utilities::MPI::min(message.empty() ? n : me, comm);
    if (first == n)
      return std::string();
    unsigned long length = message.size();
    MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG, first, comm);
    std::string text = me == first ? message : std::string(length, ' ');
    MPI_Bcast(text.data(), length, MPI_CHAR, first, comm);
    return text;
  }
} // namespace pfem_cut
