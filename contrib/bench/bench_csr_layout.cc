// Kernel 2 of doc/performance.md, "Hand-written kernels against the library":
// the matrix structure of the u–p system, rebuilt at every remesh. The
// project's P1CsrLayout (linear_algebra/p1_csr_layout.h: the CSR arrays from
// the vertex adjacency, the CSR position of every cell-matrix entry and the
// gather maps, then the Epetra graph straight from those arrays) against
// deal.II's DynamicSparsityPattern + DoFTools::make_sparsity_pattern +
// TrilinosWrappers::SparseMatrix::reinit, on the DoFHandler of
// MixedMechanics (FESystem(FE_SimplexP(1)^dim, FE_SimplexP(1))).
//
// The layout also serves every Newton iteration: the cell matrices go into
// the CSR values by gather_matrix() (no search); with the library's matrix
// they go in by SparseMatrix::add(dofs, cell_matrix) per cell (a search per
// row in Epetra). Both are timed too. Single thread:
//   DEAL_II_NUM_THREADS=1 taskset -c 1 ./build/contrib/bench/bench_csr_layout
#include <pfem_cut/linear_algebra/p1_csr_layout.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>

#include <Epetra_CrsMatrix.h>

#include "bench_common.h"

using namespace pfem_bench;

namespace
{
  template <int dim>
  void
  run(const std::vector<unsigned int> &n, const std::vector<double> &upper, unsigned int repeats)
  {
    Triangulation<dim> tria;
    make_box(tria, n, upper);
    const FESystem<dim> fe(FE_SimplexP<dim>(1), dim, FE_SimplexP<dim>(1), 1);
    DoFHandler<dim>     dof_handler(tria);
    dof_handler.distribute_dofs(fe);
    const unsigned int        dpc = fe.n_dofs_per_cell();
    std::vector<unsigned int> comp(dpc), node(dpc);
    for (unsigned int i = 0; i < dpc; ++i)
      {
        comp[i] = fe.system_to_component_index(i).first;
        node[i] = fe.system_to_component_index(i).second;
      }

    // Hand-written: layout (with the gather maps, as setup() builds it) and
    // the Epetra matrix from it.
    P1CsrLayout                    layout;
    TrilinosWrappers::SparseMatrix hand_matrix;
    const double t_layout = median_seconds(repeats, [&] {
      layout = P1CsrLayout();
      layout.build(dof_handler, comp, node, /*with_gather=*/true);
    });
    const double t_structure = median_seconds(repeats, [&] {
      layout = P1CsrLayout();
      layout.build(dof_handler, comp, node, /*with_gather=*/false);
    });
    layout.build(dof_handler, comp, node, /*with_gather=*/true);
    const double t_layout_matrix = median_seconds(repeats, [&] { layout.reinit_matrix(hand_matrix); });

    // Library: sparsity pattern and matrix.
    TrilinosWrappers::SparseMatrix lib_matrix;
    DynamicSparsityPattern         dsp;
    const double                   t_dsp = median_seconds(repeats, [&] {
      dsp.reinit(dof_handler.n_dofs(), dof_handler.n_dofs());
      DoFTools::make_sparsity_pattern(dof_handler, dsp);
    });
    const double t_lib_matrix = median_seconds(repeats, [&] { lib_matrix.reinit(dsp); });

    std::printf("%s, %u DoFs, %zu nonzeros (library: %zu)\n", describe(tria).c_str(), dof_handler.n_dofs(),
                layout.n_nonzeros(), std::size_t(lib_matrix.n_nonzero_elements()));
    const double t_hand = t_layout + t_layout_matrix, t_lib = t_dsp + t_lib_matrix;
    std::printf(" per rebuild (ratio to the hand-written total):\n");
    report("hand-written P1CsrLayout::build (with gathers)", t_layout, repeats, t_hand);
    report("  of which without the gathers (CSR + positions)", t_structure, repeats, t_hand);
    report("hand-written P1CsrLayout::reinit_matrix", t_layout_matrix, repeats, t_hand);
    report("hand-written total", t_hand, repeats, t_hand);
    report("deal.II DSP + DoFTools::make_sparsity_pattern", t_dsp, repeats, t_hand);
    report("deal.II TrilinosWrappers::SparseMatrix::reinit(dsp)", t_lib_matrix, repeats, t_hand);
    report("deal.II total", t_lib, repeats, t_hand);

    // Per Newton iteration: cell matrices into the global matrix.
    const unsigned int  n_cells = tria.n_active_cells();
    std::vector<double> cell_matrices(std::size_t(n_cells) * dpc * dpc);
    for (std::size_t k = 0; k < cell_matrices.size(); ++k)
      cell_matrices[k] = 1.0 + double(k % 97) / 97.0;
    int    *row_ptr = nullptr, *cols = nullptr;
    double *values  = nullptr;
    const_cast<Epetra_CrsMatrix &>(hand_matrix.trilinos_matrix()).ExtractCrsDataPointers(row_ptr, cols, values);
    const double t_gather = median_seconds(repeats, [&] { layout.gather_matrix(cell_matrices.data(), values); });

    FullMatrix<double>                   local(dpc, dpc);
    std::vector<types::global_dof_index> dofs(dpc);
    const double                         t_add = median_seconds(repeats, [&] {
      lib_matrix = 0;
      for (const auto &cell : dof_handler.active_cell_iterators())
        {
          const double *m = &cell_matrices[std::size_t(cell->active_cell_index()) * dpc * dpc];
          for (unsigned int i = 0; i < dpc; ++i)
            for (unsigned int j = 0; j < dpc; ++j)
              local(i, j) = m[i * dpc + j];
          cell->get_dof_indices(dofs);
          lib_matrix.add(dofs, local, /*elide_zero_values=*/false);
        }
      lib_matrix.compress(VectorOperation::add);
    });
    // Same sums? (the gather sums in cell order, add() too)
    double diff = 0;
    for (unsigned int r = 0; r < dof_handler.n_dofs(); ++r)
      for (int k = row_ptr[r]; k < row_ptr[r + 1]; ++k)
        diff = std::max(diff, std::abs(values[k] - lib_matrix.el(r, cols[k])));
    std::printf(" per assembly (cell matrices into the matrix; ratio to the gather):\n");
    report("hand-written P1CsrLayout::gather_matrix", t_gather, repeats, t_gather);
    report("deal.II get_dof_indices + SparseMatrix::add", t_add, repeats, t_gather);
    std::printf("  largest difference of the assembled entries: %.1e\n\n", diff);
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::printf("bench_csr_layout: u-p matrix structure per remesh, and the cell-matrix scatter per assembly\n"
              "(threads: %u)\n",
              MultithreadInfo::n_threads());
  run<2>({49, 24}, {3.7e-3, 1.8e-3}, 31);
  run<3>({12, 12, 12}, {1e-3, 1e-3, 1e-3}, 11);
  run<3>({26, 26, 26}, {1e-3, 1e-3, 1e-3}, 5);
}
