// Kernel 1 of doc/performance.md, "Hand-written kernels against the library":
// the P1 shape gradients ∇N and JxW of every cell, computed directly as
// MixedMechanics::update_cell_geometry() does (p1_shape_gradients() of
// geometry/simplex_quadrature.h: J_K from the vertices, ∇N from J_K⁻¹,
// JxW = w_q |det J_K|) against deal.II's FEValues with MappingFE on
// FE_SimplexP(1) and QGaussSimplex(2), reinit'ed on every cell, for the
// scalar P1 element and for the mechanics' FESystem (P1^dim × P1). Both
// store ∇N of the dim+1 vertices and the JxW of every quadrature point per
// cell. Prints the median time per sweep over all cells and the largest
// difference between the two results. Single thread:
//   taskset -c 1 ./build/contrib/bench/bench_shape_tables
#include <pfem_cut/geometry/simplex_quadrature.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>

#include "bench_common.h"

using namespace pfem_bench;

namespace
{
  template <int dim>
  struct CellTables
  {
    std::vector<std::array<Tensor<1, dim>, dim + 1>> grad;
    std::vector<double>                              JxW; // cell · n_q + q
  };

  template <int dim>
  void
  hand_written(const std::vector<typename DoFHandler<dim>::active_cell_iterator> &cells,
               const Quadrature<dim> &quadrature, CellTables<dim> &out)
  {
    const unsigned int n_q = quadrature.size();
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        const double abs_det = std::abs(p1_shape_gradients<dim>(cells[c], out.grad[c]));
        for (unsigned int q = 0; q < n_q; ++q)
          out.JxW[c * n_q + q] = quadrature.weight(q) * abs_det;
      }
  }

  /// FEValues on `fe`; ∇N_a is the gradient of the first shape function of
  /// vertex a (component 0), as an assembly would read it.
  template <int dim>
  void
  with_fe_values(FEValues<dim> &fe_values, const std::vector<unsigned int> &shape_of_vertex,
                 const std::vector<typename DoFHandler<dim>::active_cell_iterator> &cells, CellTables<dim> &out)
  {
    const unsigned int n_q = fe_values.n_quadrature_points;
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        fe_values.reinit(cells[c]);
        for (unsigned int a = 0; a <= dim; ++a)
          out.grad[c][a] = fe_values.shape_grad_component(shape_of_vertex[a], 0, 0);
        for (unsigned int q = 0; q < n_q; ++q)
          out.JxW[c * n_q + q] = fe_values.JxW(q);
      }
  }

  template <int dim>
  double
  max_difference(const CellTables<dim> &a, const CellTables<dim> &b)
  {
    double d = 0, scale = 0;
    for (unsigned int c = 0; c < a.grad.size(); ++c)
      for (unsigned int v = 0; v <= dim; ++v)
        {
          d     = std::max(d, (a.grad[c][v] - b.grad[c][v]).norm());
          scale = std::max(scale, a.grad[c][v].norm());
        }
    double dj = 0, sj = 0;
    for (unsigned int k = 0; k < a.JxW.size(); ++k)
      {
        dj = std::max(dj, std::abs(a.JxW[k] - b.JxW[k]));
        sj = std::max(sj, std::abs(a.JxW[k]));
      }
    return std::max(d / scale, dj / sj);
  }

  template <int dim>
  void
  run(const std::vector<unsigned int> &n, const std::vector<double> &upper, unsigned int repeats)
  {
    Triangulation<dim> tria;
    make_box(tria, n, upper);
    const FE_SimplexP<dim>      p1(1);
    const FESystem<dim>         up(FE_SimplexP<dim>(1), dim, FE_SimplexP<dim>(1), 1);
    const MappingFE<dim>        mapping(p1);
    const QGaussSimplex<dim>    quadrature(2);
    DoFHandler<dim>             dof_handler(tria);
    dof_handler.distribute_dofs(up);
    std::vector<typename DoFHandler<dim>::active_cell_iterator> cells;
    for (const auto &cell : dof_handler.active_cell_iterators())
      cells.push_back(cell);
    std::printf("%s, %u quadrature points per cell\n", describe(tria).c_str(), quadrature.size());

    CellTables<dim> direct, library;
    for (auto *t : {&direct, &library})
      {
        t->grad.resize(cells.size());
        t->JxW.resize(cells.size() * quadrature.size());
      }
    const double t_direct = median_seconds(repeats, [&] { hand_written<dim>(cells, quadrature, direct); });
    report("hand-written p1_shape_gradients", t_direct, repeats, t_direct);

    // Scalar P1: shape function a is vertex a.
    std::vector<unsigned int> scalar_shape(dim + 1), system_shape(dim + 1);
    for (unsigned int a = 0; a <= dim; ++a)
      scalar_shape[a] = a;
    for (unsigned int i = 0; i < up.n_dofs_per_cell(); ++i)
      if (up.system_to_component_index(i).first == 0)
        system_shape[up.system_to_component_index(i).second] = i;

    FEValues<dim> scalar_values(mapping, p1, quadrature, update_gradients | update_JxW_values);
    // FEValues binds to a DoFHandler cell of its own element: a scalar one.
    DoFHandler<dim> scalar_dofs(tria);
    scalar_dofs.distribute_dofs(p1);
    std::vector<typename DoFHandler<dim>::active_cell_iterator> scalar_cells;
    for (const auto &cell : scalar_dofs.active_cell_iterators())
      scalar_cells.push_back(cell);
    const double t_scalar = median_seconds(
      repeats, [&] { with_fe_values<dim>(scalar_values, scalar_shape, scalar_cells, library); });
    report("FEValues(MappingFE, FE_SimplexP(1))", t_scalar, repeats, t_direct);
    const double diff_scalar = max_difference(direct, library);

    FEValues<dim> system_values(mapping, up, quadrature, update_gradients | update_JxW_values);
    const double  t_system =
      median_seconds(repeats, [&] { with_fe_values<dim>(system_values, system_shape, cells, library); });
    report("FEValues(MappingFE, FESystem(P1^dim, P1))", t_system, repeats, t_direct);
    std::printf("  largest relative difference to the hand-written tables: %.1e (scalar), %.1e (system)\n\n",
                diff_scalar, max_difference(direct, library));
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::printf("bench_shape_tables: time to compute grad N and JxW of all cells (one sweep)\n");
  run<2>({49, 24}, {3.7e-3, 1.8e-3}, 101);
  run<3>({12, 12, 12}, {1e-3, 1e-3, 1e-3}, 41);
  run<3>({26, 26, 26}, {1e-3, 1e-3, 1e-3}, 11);
}
