#include <pfem_cut/mechanics/cell_partition.h>

#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>

#include <algorithm>

namespace pfem_cut
{
  template <int dim>
  void
  CellPartition::build(const dealii::Triangulation<dim> &tria, MPI_Comm c)
  {
    comm    = c;
    n_parts = dealii::Utilities::MPI::n_mpi_processes(comm);
    rank    = dealii::Utilities::MPI::this_mpi_process(comm);
    const unsigned int n_cells = tria.n_active_cells();

    std::vector<unsigned int> cell_rank(n_cells, 0);
    if (n_parts > 1 && n_cells >= n_parts)
      {
        if (rank == 0)
          {
            dealii::DynamicSparsityPattern connectivity;
            dealii::GridTools::get_face_connectivity_of_cells(tria, connectivity);
            dealii::SparsityPattern graph;
            graph.copy_from(connectivity);
            dealii::SparsityTools::partition(graph, n_parts, cell_rank, dealii::SparsityTools::Partitioner::metis);
          }
        MPI_Bcast(cell_rank.data(), n_cells, MPI_UNSIGNED, 0, comm);
      }

    cells_of_rank.assign(n_parts, {});
    for (unsigned int cell = 0; cell < n_cells; ++cell)
      cells_of_rank[cell_rank[cell]].push_back(cell);
    vertex_rank.clear();
    if (!distributed())
      return;
    vertex_rank.assign(tria.n_vertices(), n_parts);
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        {
          unsigned int &owner = vertex_rank[cell->vertex_index(v)];
          owner               = std::min(owner, cell_rank[cell->active_cell_index()]);
        }
    vertices_of_rank.assign(n_parts, {});
    for (unsigned int v = 0; v < vertex_rank.size(); ++v)
      {
        if (vertex_rank[v] == n_parts)
          vertex_rank[v] = 0; // an unused vertex: no DoFs, no rows
        vertices_of_rank[vertex_rank[v]].push_back(v);
      }
  }

  namespace
  {
    /// Each rank's items (`items_of_rank[r]`, `width` values of T at
    /// slot(item)), packed in its order and gathered by all: every rank ends
    /// with each item as its rank computed it.
    template <typename T, typename Slot>
    void
    gather_items(const std::vector<std::vector<unsigned int>> &items_of_rank, unsigned int rank, std::size_t width,
                 MPI_Datatype type, MPI_Comm comm, const Slot &slot)
    {
      const unsigned int n_parts = items_of_rank.size();
      std::vector<int>   counts(n_parts), offsets(n_parts + 1, 0);
      for (unsigned int r = 0; r < n_parts; ++r)
        {
          counts[r]      = int(items_of_rank[r].size() * width);
          offsets[r + 1] = offsets[r] + counts[r];
        }
      std::vector<T> mine(counts[rank]), all(offsets[n_parts]);
      for (std::size_t i = 0; i < items_of_rank[rank].size(); ++i)
        std::copy_n(slot(items_of_rank[rank][i]), width, &mine[i * width]);
      MPI_Allgatherv(mine.data(), counts[rank], type, all.data(), counts.data(), offsets.data(), type, comm);
      for (unsigned int r = 0; r < n_parts; ++r)
        if (r != rank)
          for (std::size_t i = 0; i < items_of_rank[r].size(); ++i)
            std::copy_n(&all[offsets[r] + i * width], width, slot(items_of_rank[r][i]));
    }
  } // namespace

  void
  CellPartition::share_vertex_values(double *rows, unsigned int row_length, unsigned int first, unsigned int n) const
  {
    if (distributed())
      gather_items<double>(vertices_of_rank, rank, n, MPI_DOUBLE, comm,
                           [&](unsigned int v) { return rows + std::size_t(v) * row_length + first; });
  }

  void
  CellPartition::share_bytes(char *data, std::size_t bytes_per_cell) const
  {
    gather_items<char>(cells_of_rank, rank, bytes_per_cell, MPI_CHAR, comm,
                       [&](unsigned int c) { return data + std::size_t(c) * bytes_per_cell; });
  }

  template void CellPartition::build(const dealii::Triangulation<2> &, MPI_Comm);
  template void CellPartition::build(const dealii::Triangulation<3> &, MPI_Comm);
} // namespace pfem_cut
