#pragma once

#include <deal.II/base/types.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>

#include <array>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * The CSR layout of a P1 system on a simplex mesh, built from the vertex
   * adjacency in O(cells) without any search per matrix entry, and the CSR
   * position of every entry of every cell matrix.
   *
   * Why: the mesh is rebuilt every step (Section 3), so the sparsity pattern
   * is too. DoFTools::make_sparsity_pattern plus a binary search per local
   * entry cost half of the remeshing (doc/performance.md). Here each vertex
   * lists its neighbour vertices once; a row's columns are the neighbours'
   * DoFs, and a cell entry (a, b) sits at row_ptr[row] + k·n_c + c, with k
   * the place of b among a's neighbours.
   *
   * Requires the DoFs of a vertex to be consecutive (vertex_dof_index(v, c)
   * = first + c), which deal.II's distribute_dofs does for P1 systems and
   * which build() checks.
   */
  class P1CsrLayout
  {
  public:
    /**
     * `component[i]`, `node[i]`: component and cell vertex of local DoF i
     * (FiniteElement::system_to_component_index). Cells are taken in
     * active_cell_index() order. `with_gather` also builds the inverse maps
     * that gather_matrix() and gather_vector() need.
     */
    template <int dim>
    void build(const DoFHandler<dim>            &dof_handler,
               const std::vector<unsigned int> &component,
               const std::vector<unsigned int> &node,
               bool                             with_gather);

    /**
     * The same layout built before the triangulation exists, from the cells'
     * vertex lists in active-cell order (triangulation_cell_vertices()) and
     * the DoF numbering deal.II's distribute_dofs gives a P1 system: vertices
     * numbered in order of first appearance, n_components consecutive DoFs
     * each. Lets the layout (and reinit_matrix()) run on another core while
     * deal.II builds the triangulation; matches() must confirm it.
     */
    void predict(unsigned int                     n_vertices,
                 const std::vector<unsigned int> &cell_vertices,
                 unsigned int                     n_components,
                 const std::vector<unsigned int> &component,
                 const std::vector<unsigned int> &node,
                 bool                             with_gather);
    /// Vertex pairs whose DoFs get entries although they share no cell (the
    /// two sides of a self-contact), for the next build() or predict().
    void set_vertex_couplings(const std::vector<std::array<unsigned int, 2>> &pairs) { couplings = pairs; }

    /// Position in the CSR value array of entry (row, col), or
    /// numbers::invalid_unsigned_int if the layout has none.
    unsigned int position(unsigned int row, types::global_dof_index col) const;

    /// Whether this layout is the one of `dof_handler`: same cell vertices
    /// in the same order, same first DoF at every vertex.
    template <int dim>
    bool matches(const DoFHandler<dim> &dof_handler) const;

    /// Gives `matrix` this layout, and checks that Trilinos stores exactly
    /// these CSR arrays (so that the positions below address its values).
    void reinit_matrix(TrilinosWrappers::SparseMatrix &matrix) const;

    /// Position in the CSR value array of local entry (i, j) of cell c.
    const unsigned int *cell_positions(unsigned int c) const
    {
      return &positions[std::size_t(c) * dofs_per_cell * dofs_per_cell];
    }
    /// Position of the diagonal entry of row r.
    unsigned int diagonal(unsigned int r) const { return diagonal_position[r]; }

    /**
     * values[k] = Σ of the cell-matrix entries that belong to CSR entry k,
     * for every k; `cell_matrices` holds the cells' local matrices
     * (row-major, dofs_per_cell² each) in active_cell_index() order. The
     * sums run in cell order, in parallel over the entries: the result does
     * not depend on the number of threads.
     */
    void gather_matrix(const double *cell_matrices, double *values) const;
    /// out[r] = Σ of the cell-vector entries of DoF r (dofs_per_cell per
    /// cell, in cell order), in parallel over the rows.
    void gather_vector(const double *cell_vectors, double *out) const;

    /**
     * On several ranks (CellPartition): the gathers sum the cells with
     * `mine[c]` only, the other cells' slots are not read. Each rank then
     * holds the part of the sums of its own cells, which the ranks add up.
     */
    void restrict_gathers_to_cells(const std::vector<char> &mine);

    unsigned int n_rows() const { return row_ptr.empty() ? 0 : row_ptr.size() - 1; }
    std::size_t  n_nonzeros() const { return cols.size(); }

  private:
    /// The construction shared by build() and predict().
    void build_from(unsigned int                     n_vertices,
                    unsigned int                     n_components,
                    const std::vector<unsigned int> &component,
                    const std::vector<unsigned int> &node,
                    bool                             with_gather);
    /// Per vertex v: the first DoFs of its neighbour vertices (v included),
    /// sorted and unique, first_dofs[begin[v] .. begin[v] + size[v]).
    struct Adjacency
    {
      std::vector<unsigned int> first_dofs, begin, size;
    };
    Adjacency vertex_adjacency(unsigned int n_vertices) const;
    /// row_ptr, cols and diagonal_position; returns the number of rows.
    unsigned int build_rows(unsigned int n_vertices, unsigned int n_components, const Adjacency &adjacency);
    /// The CSR position of every local entry of every cell.
    void build_positions(unsigned int                     n_components,
                         const std::vector<unsigned int> &component,
                         const std::vector<unsigned int> &node,
                         const Adjacency                 &adjacency);
    /// The inverse maps of gather_matrix() and gather_vector().
    void build_gathers(unsigned int n_dofs, const std::vector<unsigned int> &component,
                       const std::vector<unsigned int> &node);

    unsigned int                         dofs_per_cell = 0, vertices_per_cell = 0;
    /// Vertices of the cells (flattened, active-cell order) and first DoF
    /// of every vertex (numbers::invalid_dof_index where unused).
    std::vector<unsigned int>            cell_vertices;
    std::vector<std::array<unsigned int, 2>> couplings;
    std::vector<types::global_dof_index> first;
    std::vector<unsigned int>            row_ptr;
    std::vector<types::global_dof_index> cols;
    std::vector<unsigned int> positions, diagonal_position;
    /// For CSR entry k: the local entries (cell·dpc² + i·dpc + j) that add
    /// to it, entry_source[entry_start[k] .. entry_start[k+1]), in cell
    /// order; for row r: the local DoFs (cell·dpc + i), likewise.
    std::vector<unsigned int> entry_start, entry_source, row_start, row_source;
  };
} // namespace pfem_cut
