#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/grid/tria.h>

#include <type_traits>
#include <vector>

namespace pfem_cut
{
  /**
   * Which MPI rank integrates each cell of the mesh, and which rank owns
   * the rows of each vertex in the linear solve.
   *
   * The cells are divided by METIS on their face graph (deal.II's
   * SparsityTools), computed on rank 0 and broadcast, so that every rank
   * holds the same partition. A vertex belongs to the lowest rank among its
   * cells. On one rank every cell and vertex is that rank's.
   *
   * The partition is made anew for every mesh (after each remesh): the
   * remeshed triangulation is replicated, only the work on it is divided.
   */
  class CellPartition
  {
  public:
    template <int dim>
    void build(const dealii::Triangulation<dim> &tria, MPI_Comm comm);

    bool                             distributed() const { return n_parts > 1; }
    unsigned int                     n_ranks() const { return n_parts; }
    /// Active cell indices this rank integrates, ascending (on one rank:
    /// every cell).
    const std::vector<unsigned int> &my_cells() const { return cells_of_rank[rank]; }
    bool owns_vertex(unsigned int v) const { return !distributed() || vertex_rank[v] == rank; }
    MPI_Comm                         communicator() const { return comm; }

    /**
     * Per-cell data (`n_per_cell` consecutive T per active cell): every
     * rank's cells get the values their rank computed. T is copied as
     * bytes (the material states and yield memos are plain doubles).
     */
    template <typename T>
    void share_cell_data(std::vector<T> &data, unsigned int n_per_cell) const;

    /**
     * Per-vertex rows (`row_length` doubles per vertex, flat, vertex-major):
     * the `n` values from `first` of every vertex's row get the values its
     * owner rank computed: each rank fills the rows of the vertices it
     * owns, and this completes the rest.
     */
    void share_vertex_values(double *rows, unsigned int row_length, unsigned int first, unsigned int n) const;

  private:
    void share_bytes(char *data, std::size_t bytes_per_cell) const;

    MPI_Comm                               comm    = MPI_COMM_SELF;
    unsigned int                           n_parts = 1, rank = 0;
    std::vector<std::vector<unsigned int>> cells_of_rank;
    std::vector<unsigned int>              vertex_rank;
    std::vector<std::vector<unsigned int>> vertices_of_rank;
  };

  template <typename T>
  void
  CellPartition::share_cell_data(std::vector<T> &data, unsigned int n_per_cell) const
  {
    static_assert(std::is_trivially_copyable_v<T>, "CellPartition::share_cell_data copies bytes");
    if (distributed())
      share_bytes(reinterpret_cast<char *>(data.data()), sizeof(T) * n_per_cell);
  }
} // namespace pfem_cut
