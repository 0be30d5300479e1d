#include <pfem_cut/linear_algebra/p1_csr_layout.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/parallel.h>

#include <deal.II/base/utilities.h>

#include <Epetra_CrsGraph.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_Map.h>

#include <algorithm>
#include <string>

namespace pfem_cut
{
  template <int dim>
  void
  P1CsrLayout::build(const DoFHandler<dim>            &dof_handler,
                     const std::vector<unsigned int> &component,
                     const std::vector<unsigned int> &node,
                     bool                             with_gather)
  {
    const auto        &fe = dof_handler.get_fe();
    const unsigned int nc = fe.n_components();
    const unsigned int nv = dim + 1;
    AssertThrow(fe.n_dofs_per_vertex() == nc && fe.n_dofs_per_cell() == nc * nv,
                ExcMessage("P1CsrLayout: not a P1 system with one DoF per component and vertex"));
    const auto        &tria       = dof_handler.get_triangulation();
    const unsigned int n_vertices = tria.n_vertices();

    // First DoF of each vertex; the others follow consecutively.
    first.assign(n_vertices, numbers::invalid_dof_index);
    cell_vertices.resize(std::size_t(tria.n_active_cells()) * nv);
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (unsigned int a = 0; a < nv; ++a)
        {
          const unsigned int v = cell->vertex_index(a);
          cell_vertices[std::size_t(cell->active_cell_index()) * nv + a] = v;
          if (first[v] == numbers::invalid_dof_index)
            {
              first[v] = cell->vertex_dof_index(a, 0);
              for (unsigned int c = 1; c < nc; ++c)
                AssertThrow(cell->vertex_dof_index(a, c) == first[v] + c,
                            ExcMessage("P1CsrLayout: the DoFs of vertex " + std::to_string(v) +
                                       " are not consecutive"));
            }
        }
    vertices_per_cell = nv;
    build_from(n_vertices, nc, component, node, with_gather);
  }

  void
  P1CsrLayout::predict(unsigned int                     n_vertices,
                       const std::vector<unsigned int> &cells,
                       unsigned int                     n_components,
                       const std::vector<unsigned int> &component,
                       const std::vector<unsigned int> &node,
                       bool                             with_gather)
  {
    vertices_per_cell = component.size() / n_components;
    AssertThrow(vertices_per_cell * n_components == component.size() && cells.size() % vertices_per_cell == 0,
                ExcMessage("P1CsrLayout::predict: inconsistent sizes"));
    cell_vertices = cells;
    first.assign(n_vertices, numbers::invalid_dof_index);
    types::global_dof_index next = 0;
    for (const unsigned int v : cell_vertices)
      if (first[v] == numbers::invalid_dof_index)
        {
          first[v] = next;
          next += n_components;
        }
    build_from(n_vertices, n_components, component, node, with_gather);
  }

  template <int dim>
  bool
  P1CsrLayout::matches(const DoFHandler<dim> &dof_handler) const
  {
    const unsigned int nv = dim + 1;
    if (vertices_per_cell != nv || dof_handler.get_triangulation().n_active_cells() * nv != cell_vertices.size() ||
        dof_handler.get_triangulation().n_vertices() != first.size() || dof_handler.n_dofs() != n_rows())
      return false;
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (unsigned int a = 0; a < nv; ++a)
        {
          const unsigned int v = cell->vertex_index(a);
          if (cell_vertices[std::size_t(cell->active_cell_index()) * nv + a] != v ||
              cell->vertex_dof_index(a, 0) != first[v])
            return false;
        }
    return true;
  }

  void
  P1CsrLayout::build_from(unsigned int                     n_vertices,
                          unsigned int                     nc,
                          const std::vector<unsigned int> &component,
                          const std::vector<unsigned int> &node,
                          bool                             with_gather)
  {
    dofs_per_cell                 = nc * vertices_per_cell;
    const Adjacency    adjacency  = vertex_adjacency(n_vertices);
    const unsigned int n_dofs     = build_rows(n_vertices, nc, adjacency);
    build_positions(nc, component, node, adjacency);
    entry_start.clear();
    row_start.clear();
    if (with_gather)
      build_gathers(n_dofs, component, node);
  }

  P1CsrLayout::Adjacency
  P1CsrLayout::vertex_adjacency(unsigned int n_vertices) const
  {
    const unsigned int nv      = vertices_per_cell;
    const unsigned int n_cells = cell_vertices.size() / nv;
    std::vector<unsigned int> count(n_vertices + 1, 0);
    for (const unsigned int v : cell_vertices)
      count[v + 1] += nv;
    const auto coupled = [this](unsigned int a, unsigned int b) {
      return a != b && a < first.size() && b < first.size() && first[a] != numbers::invalid_dof_index && first[b] != numbers::invalid_dof_index;
    };
    for (const auto &[a, b] : couplings)
      if (coupled(a, b))
        {
          ++count[a + 1];
          ++count[b + 1];
        }

    // The first DoFs of the neighbour vertices (self included) of every
    // vertex, sorted, so that a row's columns come out sorted.
    for (unsigned int v = 0; v < n_vertices; ++v)
      count[v + 1] += count[v];
    Adjacency adjacency;
    adjacency.first_dofs.resize(count[n_vertices]);
    {
      std::vector<unsigned int> fill(count.begin(), count.end() - 1);
      for (unsigned int c = 0; c < n_cells; ++c)
        for (unsigned int a = 0; a < nv; ++a)
          for (unsigned int b = 0; b < nv; ++b)
            adjacency.first_dofs[fill[cell_vertices[c * nv + a]]++] = first[cell_vertices[c * nv + b]];
      for (const auto &[a, b] : couplings)
        if (coupled(a, b))
          {
            adjacency.first_dofs[fill[a]++] = first[b];
            adjacency.first_dofs[fill[b]++] = first[a];
          }
    }
    adjacency.begin.resize(n_vertices);
    adjacency.size.assign(n_vertices, 0);
    for (unsigned int v = 0; v < n_vertices; ++v)
      {
        const auto begin = adjacency.first_dofs.begin() + count[v], end = adjacency.first_dofs.begin() + count[v + 1];
        std::sort(begin, end);
        adjacency.begin[v] = count[v];
        adjacency.size[v]  = std::unique(begin, end) - begin;
      }
    return adjacency;
  }

  unsigned int
  P1CsrLayout::position(unsigned int row, types::global_dof_index col) const
  {
    const auto begin = cols.begin() + row_ptr[row], end = cols.begin() + row_ptr[row + 1];
    const auto it    = std::lower_bound(begin, end, col);
    return (it != end && *it == col) ? static_cast<unsigned int>(it - cols.begin()) : numbers::invalid_unsigned_int;
  }

  unsigned int
  P1CsrLayout::build_rows(unsigned int n_vertices, unsigned int nc, const Adjacency &adjacency)
  {
    // Rows: the DoFs of vertex v all have the columns of v's neighbours.
    constexpr auto invalid = numbers::invalid_dof_index;
    unsigned int   n_dofs  = 0;
    for (unsigned int v = 0; v < n_vertices; ++v)
      if (first[v] != invalid)
        n_dofs = std::max<unsigned int>(n_dofs, first[v] + nc);
    row_ptr.assign(n_dofs + 1, 0);
    unsigned int n_used = 0;
    for (unsigned int v = 0; v < n_vertices; ++v)
      if (first[v] != invalid)
        {
          ++n_used;
          for (unsigned int c = 0; c < nc; ++c)
            row_ptr[first[v] + c + 1] = adjacency.size[v] * nc;
        }
    AssertThrow(n_used * nc == n_dofs, ExcMessage("P1CsrLayout: DoFs that belong to no vertex"));
    std::vector<unsigned int> row_vertex(n_dofs);
    for (unsigned int v = 0; v < n_vertices; ++v)
      if (first[v] != invalid)
        for (unsigned int c = 0; c < nc; ++c)
          row_vertex[first[v] + c] = v;
    for (unsigned int r = 0; r < n_dofs; ++r)
      row_ptr[r + 1] += row_ptr[r];
    cols.resize(row_ptr[n_dofs]);
    diagonal_position.resize(n_dofs);
    for (unsigned int r = 0; r < n_dofs; ++r)
      {
        const unsigned int v = row_vertex[r];
        unsigned int       p = row_ptr[r];
        for (unsigned int k = 0; k < adjacency.size[v]; ++k)
          {
            const unsigned int n_first = adjacency.first_dofs[adjacency.begin[v] + k];
            if (n_first == first[v])
              diagonal_position[r] = p + (r - first[v]);
            for (unsigned int e = 0; e < nc; ++e)
              cols[p++] = n_first + e;
          }
      }
    return n_dofs;
  }

  void
  P1CsrLayout::build_positions(unsigned int                     nc,
                               const std::vector<unsigned int> &component,
                               const std::vector<unsigned int> &node,
                               const Adjacency                 &adjacency)
  {
    // Local entry (i, j) of a cell: row of (node i, component i), block k of
    // node j among node i's neighbours, column offset = component j.
    const unsigned int nv      = vertices_per_cell;
    const unsigned int n_cells = cell_vertices.size() / nv;
    positions.resize(std::size_t(n_cells) * dofs_per_cell * dofs_per_cell);
    unsigned int block[4][4]; // nv ≤ 4 (tetrahedra)
    for (unsigned int c = 0; c < n_cells; ++c)
      {
        const unsigned int *cv = &cell_vertices[std::size_t(c) * nv];
        for (unsigned int a = 0; a < nv; ++a)
          for (unsigned int b = 0; b < nv; ++b)
            {
              const unsigned int *nb = &adjacency.first_dofs[adjacency.begin[cv[a]]];
              block[a][b]            = std::find(nb, nb + adjacency.size[cv[a]], first[cv[b]]) - nb;
            }
        unsigned int *pos = &positions[std::size_t(c) * dofs_per_cell * dofs_per_cell];
        for (unsigned int i = 0; i < dofs_per_cell; ++i)
          {
            const unsigned int row = first[cv[node[i]]] + component[i];
            for (unsigned int j = 0; j < dofs_per_cell; ++j)
              pos[i * dofs_per_cell + j] = row_ptr[row] + block[node[i]][node[j]] * nc + component[j];
          }
      }
  }

  void
  P1CsrLayout::build_gathers(unsigned int                     n_dofs,
                             const std::vector<unsigned int> &component,
                             const std::vector<unsigned int> &node)
  {
    // The inverse maps for the gathers, in cell order.
    auto invert = [](const std::vector<unsigned int> &target_of, unsigned int n_targets, std::vector<unsigned int> &start,
                     std::vector<unsigned int> &source) {
      start.assign(n_targets + 1, 0);
      for (const unsigned int t : target_of)
        ++start[t + 1];
      for (unsigned int t = 0; t < n_targets; ++t)
        start[t + 1] += start[t];
      source.resize(target_of.size());
      std::vector<unsigned int> fill(start.begin(), start.end() - 1);
      for (unsigned int k = 0; k < target_of.size(); ++k)
        source[fill[target_of[k]]++] = k;
    };
    invert(positions, cols.size(), entry_start, entry_source);
    const unsigned int        nv      = vertices_per_cell;
    const unsigned int        n_cells = cell_vertices.size() / nv;
    std::vector<unsigned int> row_of(std::size_t(n_cells) * dofs_per_cell);
    for (unsigned int c = 0; c < n_cells; ++c)
      for (unsigned int i = 0; i < dofs_per_cell; ++i)
        row_of[c * dofs_per_cell + i] = first[cell_vertices[c * nv + node[i]]] + component[i];
    invert(row_of, n_dofs, row_start, row_source);
  }

  namespace
  {
    /// out[t] = Σ_k in[source[start[t] .. start[t+1])], in parallel over t.
    void
    gather(const std::vector<unsigned int> &start, const std::vector<unsigned int> &source, const double *in,
           double *out)
    {
      const unsigned int n = start.size() - 1;
      parallel::apply_to_subranges(
        0u, n,
        [&](const unsigned int begin, const unsigned int end) {
          for (unsigned int t = begin; t < end; ++t)
            {
              double sum = 0.0;
              for (unsigned int k = start[t]; k < start[t + 1]; ++k)
                sum += in[source[k]];
              out[t] = sum;
            }
        },
        /*grainsize=*/512);
    }
  } // namespace

  void
  P1CsrLayout::restrict_gathers_to_cells(const std::vector<char> &mine)
  {
    // The sources are slots of the cells in cell order: keep those of `mine`.
    auto restrict = [&](std::vector<unsigned int> &start, std::vector<unsigned int> &source, unsigned int per_cell) {
      unsigned int kept = 0, begin = 0;
      for (unsigned int t = 0; t + 1 < start.size(); ++t)
        {
          const unsigned int end = start[t + 1];
          for (unsigned int k = begin; k < end; ++k)
            if (mine[source[k] / per_cell])
              source[kept++] = source[k];
          begin        = end;
          start[t + 1] = kept;
        }
      source.resize(kept);
    };
    restrict(entry_start, entry_source, dofs_per_cell * dofs_per_cell);
    restrict(row_start, row_source, dofs_per_cell);
  }

  void
  P1CsrLayout::gather_matrix(const double *cell_matrices, double *values) const
  {
    Assert(!entry_start.empty(), ExcMessage("P1CsrLayout: built without the gather maps"));
    gather(entry_start, entry_source, cell_matrices, values);
  }

  void
  P1CsrLayout::gather_vector(const double *cell_vectors, double *out) const
  {
    Assert(!row_start.empty(), ExcMessage("P1CsrLayout: built without the gather maps"));
    gather(row_start, row_source, cell_vectors, out);
  }

  void
  P1CsrLayout::reinit_matrix(TrilinosWrappers::SparseMatrix &matrix) const
  {
    // The Epetra graph straight from our CSR arrays (its rows are already
    // sorted and unique). This costs the same as deal.II's reinit from a
    // sparsity pattern (1.41 against 1.40 ms on cut2d,
    // doc/performance_kernels.md); the layout pays through its gather maps,
    // which scatter the cell matrices 4–8× faster than SparseMatrix::add.
    const int                  n = n_rows();
    const Epetra_Map           map(n, 0, Utilities::Trilinos::comm_self());
    std::vector<int>           row_length(n), row_cols;
    for (int r = 0; r < n; ++r)
      row_length[r] = row_ptr[r + 1] - row_ptr[r];
    Epetra_CrsGraph graph(Copy, map, row_length.data(), /*StaticProfile=*/true);
    for (int r = 0; r < n; ++r)
      {
        row_cols.assign(cols.begin() + row_ptr[r], cols.begin() + row_ptr[r + 1]);
        graph.InsertGlobalIndices(r, row_length[r], row_cols.data());
      }
    graph.FillComplete();
    graph.OptimizeStorage();
    matrix.clear();
    matrix.reinit(Epetra_CrsMatrix(Copy, graph), /*copy_values=*/false);

    Epetra_CrsMatrix &A = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    if (!A.StorageOptimized())
      A.OptimizeStorage();
    int    *a_row_ptr = nullptr, *a_cols = nullptr;
    double *values    = nullptr;
    A.ExtractCrsDataPointers(a_row_ptr, a_cols, values);
    // The assembly writes into Trilinos' value array at our positions: the
    // two layouts must be the same, entry by entry (serial: local = global).
    bool same = A.NumMyRows() == n && a_row_ptr != nullptr;
    for (int r = 0; same && r <= n; ++r)
      same = a_row_ptr[r] == int(row_ptr[r]);
    for (std::size_t k = 0; same && k < cols.size(); ++k)
      same = a_cols[k] == int(cols[k]);
    AssertThrow(same, ExcMessage("P1CsrLayout: the Trilinos matrix does not store the expected CSR layout"));
  }

  template bool P1CsrLayout::matches(const DoFHandler<2> &) const;
  template bool P1CsrLayout::matches(const DoFHandler<3> &) const;
  template void P1CsrLayout::build<2>(const DoFHandler<2> &, const std::vector<unsigned int> &,
                                      const std::vector<unsigned int> &, bool);
  template void P1CsrLayout::build<3>(const DoFHandler<3> &, const std::vector<unsigned int> &,
                                      const std::vector<unsigned int> &, bool);
} // namespace pfem_cut
