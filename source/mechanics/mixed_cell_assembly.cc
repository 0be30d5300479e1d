// The element contributions of the mixed u–p problem (Eqs. 3–4) with PPP
// (Section 2.2) on one P1 simplex: residual rows and the exact tangent
// (doc/theory.md, "Linearization").
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <deal.II/base/parallel.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pfem_cut
{
  /// Everything one cell needs besides the solver's tables; one per thread,
  /// reused cell after cell, so that the cell loop allocates nothing.
  template <int dim>
  struct MixedMechanics<dim>::CellScratch
  {
    static constexpr unsigned int nv = dim + 1;
    /// Index of the cell (active_cell_index()) and its global DoFs.
    unsigned int                                            c = 0;
    std::array<types::global_dof_index, (dim + 1) * (dim + 1)> dofs{};

    /// det f and ∇_{x_{n+1}} N_a (constant on the cell).
    double                              j = 1;
    std::array<Tensor<1, dim>, dim + 1> gx;
    /// Nodal pressure and temperature of the cell's vertices.
    std::array<double, dim + 1> nodal_p{}, nodal_theta{};

    /// Shape values at the current point.
    std::array<double, dim + 1> N{};
    /// Weighted sums over the points: Σ_q w_q τ_q, Σ_q w_q c_q (the dim×dim
    /// block of c = c_dev − 2p𝕀), Σ_q N_a w_q = ∫N_a dV_0, ∫N_a dV_n (for
    /// the body force), ∫N_a N_b dV_0, the volume |e| = ∫dV_0, and the
    /// volume scale ∫N_a (|ln J| + |p|/κ) dV_0.
    Tensor<2, dim>                                   tau_sum;
    std::array<double, dim * dim * dim * dim>        c_sum{};
    std::array<double, dim + 1>                      Nw_sum{}, NJxW_sum{}, vscale{};
    std::array<std::array<double, dim + 1>, dim + 1> mass{};
    double                                           cell_vol = 0;

    StrainIncrement inc;
    StressResponse  resp;

    /// Clears the sums of the last cell.
    void
    reset()
    {
      tau_sum = 0;
      c_sum.fill(0.0);
      for (auto &row : mass)
        row.fill(0.0);
      Nw_sum.fill(0.0);
      NJxW_sum.fill(0.0);
      vscale.fill(0.0);
      cell_vol = 0;
    }
  };

  template <int dim>
  std::string
  MixedMechanics<dim>::assemble_cells(double dt, const Tensor<1, dim> &body_force, bool with_matrix)
  {
    // Cells in parallel (TBB): each writes its own slots of the per-cell
    // results, which assemble() then gathers in cell order
    // (P1CsrLayout::gather_*): bit-identical for any number of threads,
    // and no serial scatter limits the speed-up.
    // This rank's cells (CellPartition; on one rank every cell).
    const auto        &mine    = partition.my_cells();
    const unsigned int n_cells = mine.size();
    parallel::apply_to_subranges(
      0u, n_cells,
      [&](const unsigned int begin, const unsigned int end) {
        CellScratch scratch;
        for (unsigned int i = begin; i < end; ++i)
          assemble_cell(cells[mine[i]], scratch, dt, body_force, with_matrix);
      },
      /*grainsize=*/64);
    for (unsigned int i = 0; i < n_cells; ++i)
      if (const std::string &failure = cell_failures[mine[i]]; !failure.empty())
        return failure;
    return std::string();
  }

  template <int dim>
  void
  MixedMechanics<dim>::assemble_cell(const typename DoFHandler<dim>::active_cell_iterator &cell,
                                     CellScratch                                         &scratch,
                                     double                                               dt,
                                     const Tensor<1, dim>                                &body_force,
                                     bool                                                 with_matrix)
  {
    const unsigned int dpc = fe.n_dofs_per_cell();
    // This cell's slots of the per-cell results (disjoint: no locking).
    const unsigned int c = cell->active_cell_index();
    scratch.c            = c;
    double      *K        = &cell_matrices[std::size_t(c) * dpc * dpc];
    double      *cell_rhs = &cell_residuals[std::size_t(c) * dpc];
    std::string &failure  = cell_failures[c];
    failure.clear();
    const CellGeometry &geometry = cell_geometry[c];
    for (unsigned int i = 0; i < dpc; ++i)
      scratch.dofs[i] = vertex_to_dof[geometry.vertices[node[i]]][comp[i]];
    if (with_matrix)
      std::fill(K, K + dpc * dpc, 0.0);
    std::fill(cell_rhs, cell_rhs + dpc, 0.0);
    scratch.inc.dt = dt;

    if (!cell_kinematics(cell, scratch, with_matrix, failure))
      return;
    for (unsigned int a = 0; a < CellScratch::nv; ++a)
      {
        const unsigned int v   = geometry.vertices[a];
        scratch.nodal_p[a]     = solution(vertex_to_dof[v][dim]);
        scratch.nodal_theta[a] = temperature ? (*temperature)[v] : uniform_temperature;
      }
    if (!integrate_material_points(cell, scratch, with_matrix, cell_rhs, failure))
      return;
    cell_volumes[c] = scratch.cell_vol;

    add_displacement_rows(scratch, body_force, cell_rhs);
    if (with_matrix)
      add_displacement_tangent(scratch, body_force, K);
    add_pressure_block(scratch, with_matrix, K, cell_rhs);

    // Constrained DoFs: their rows and columns hold only the diagonal 1 that
    // assemble() sets (the Δu there is prescribed).
    if (with_matrix)
      for (unsigned int i = 0; i < dpc; ++i)
        if (constrained[scratch.dofs[i]])
          for (unsigned int jj = 0; jj < dpc; ++jj)
            K[i * dpc + jj] = K[jj * dpc + i] = 0.0;
    for (unsigned int i = 0; i < dpc; ++i)
      cell_volume_scales[std::size_t(c) * dpc + i] = comp[i] == dim ? scratch.vscale[node[i]] : 0.0;
  }

  template <int dim>
  Tensor<2, dim>
  MixedMechanics<dim>::deformation_increment(const CellGeometry &geometry) const
  {
    // Linear simplex: ∇Δu and hence f = 1 + ∇Δu are constant on the cell.
    Tensor<2, dim> grad_du;
    for (unsigned int a = 0; a <= dim; ++a)
      {
        const auto &vd = vertex_to_dof[geometry.vertices[a]];
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int e = 0; e < dim; ++e)
            grad_du[d][e] += solution(vd[d]) * geometry.grad_X[a][e];
      }
    return unit_symmetric_tensor<dim>() + grad_du;
  }

  template <int dim>
  int
  MixedMechanics<dim>::first_inverted_cell()
  {
    if (!cell_geometry_current)
      update_cell_geometry();
    // Every cell on every rank (some tens of flops a cell): the iterate is
    // the same on all ranks, so is the answer, without communication; and
    // it is the assembly's own test (det f > 0, false for NaN too).
    for (unsigned int c = 0; c < cell_geometry.size(); ++c)
      if (!(determinant(deformation_increment(cell_geometry[c])) > 0))
        return int(c);
    return -1;
  }

  template <int dim>
  bool
  MixedMechanics<dim>::cell_kinematics(const typename DoFHandler<dim>::active_cell_iterator &cell,
                                       CellScratch &scratch, bool with_matrix, std::string &failure) const
  {
    const CellGeometry  &geometry = cell_geometry[scratch.c];
    const auto          &gX       = geometry.grad_X;
    const Tensor<2, dim> f_d      = deformation_increment(geometry);
    const double         j        = determinant(f_d);
    if (!(j > 0))
      {
        std::ostringstream s;
        s << "element inverted (det f = " << j << ") in cell " << scratch.c << " near x = " << cell->center();
        failure = s.str();
        return false;
      }
    scratch.j                  = j;
    const Tensor<2, dim> f_inv = invert(f_d);
    for (unsigned int a = 0; a < CellScratch::nv; ++a)
      scratch.gx[a] = gX[a] * f_inv; // (∇_x N)_j = (∇_X N)_k f⁻¹_kj
    StrainIncrement &inc = scratch.inc;
    inc.f                = unit_symmetric_tensor<3>();
    for (unsigned int d = 0; d < dim; ++d)
      for (unsigned int e = 0; e < dim; ++e)
        inc.f[d][e] = f_d[d][e];
    // det f (f_33 = 1 in plane strain) and its −⅔ power, once per cell.
    inc.det_f         = j;
    inc.det_f_m23     = 1.0 / std::cbrt(j * j);
    inc.need_tangent  = with_matrix;
    inc.plane_tangent = dim == 2; // c_sum reads the in-plane block only
    return true;
  }

  template <int dim>
  bool
  MixedMechanics<dim>::integrate_material_points(const typename DoFHandler<dim>::active_cell_iterator &cell,
                                                 CellScratch &scratch, bool with_matrix, double *cell_rhs,
                                                 std::string &failure)
  {
    // ∇N and f are constant on the cell, so the displacement rows and the
    // u–u and u–p blocks need only the weighted sums Σ_q w_q c_q,
    // Σ_q w_q τ_q and Σ_q w_q N_b(q) (w_q = dV_0): the local matrix is
    // formed once per cell, not once per point. The p–p terms need
    // ∫N_a N_b dV_0.
    const unsigned int nq          = quadrature.size();
    const unsigned int dpc         = fe.n_dofs_per_cell();
    const unsigned int first_state = scratch.c * nq;
    const double       kappa       = model.bulk_modulus();
    const double       abs_det     = std::abs(cell_geometry[scratch.c].det_jacobian);
    auto              &N           = scratch.N;
    scratch.reset();
    for (unsigned int q = 0; q < nq; ++q)
      {
        for (unsigned int a = 0; a < CellScratch::nv; ++a)
          N[a] = N_ref[q][a];
        const double JxW = quadrature.weight(q) * abs_det;
        double       p = 0, theta = 0;
        for (unsigned int a = 0; a < CellScratch::nv; ++a)
          {
            p += scratch.nodal_p[a] * N[a];
            theta += scratch.nodal_theta[a] * N[a];
          }
        scratch.inc.temperature = theta;
        const unsigned int k    = first_state + q;
        scratch.inc.memo        = &yield_memo[k];
        try
          {
            model.update(scratch.inc, committed[k], trial[k], scratch.resp);
          }
        catch (const std::exception &e)
          {
            std::ostringstream s;
            s << "constitutive update failed in cell " << scratch.c << " near x = " << cell->center() << ": "
              << e.what();
            failure = s.str();
            return false;
          }

        const double lnJ = std::log(trial[k].J);
        const double w   = JxW / committed[k].J; // dV_0

        // τ = p 1 + s (Table 1 (iii)), restricted to the dim×dim block.
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int e = 0; e < dim; ++e)
            scratch.tau_sum[d][e] += w * (scratch.resp.tau_dev[d][e] + (d == e ? p : 0.0));
        scratch.cell_vol += w;
        for (unsigned int a = 0; a < CellScratch::nv; ++a)
          {
            scratch.Nw_sum[a] += N[a] * w;
            scratch.NJxW_sum[a] += N[a] * JxW;
            // Pressure rows: ∫N_a (ln J − p/κ) dV_0; the p/κ part with the
            // mass matrix (add_pressure_block()).
            scratch.vscale[a] += N[a] * (std::abs(lnJ) + std::abs(p) / kappa) * w;
            for (unsigned int b = 0; b < CellScratch::nv; ++b)
              scratch.mass[a][b] += N[a] * N[b] * w;
          }
        for (unsigned int i = 0; i < dpc; ++i)
          if (comp[i] == dim)
            cell_rhs[i] += N[node[i]] * lnJ * w;

        if (!with_matrix)
          continue;
        // c = c_dev − 2p𝕀 on the dim×dim block, through the raw entries of
        // the symmetric rank-4 tensor (tables of the constructor).
        for (unsigned int e = 0; e < scratch.c_sum.size(); ++e)
          scratch.c_sum[e] +=
            w * (scratch.resp.c_dev.access_raw_entry(c_dev_raw_entry[e]) - p * two_identity[e]);
      }
    return true;
  }

  template <int dim>
  void
  MixedMechanics<dim>::add_displacement_rows(const CellScratch &scratch, const Tensor<1, dim> &body_force,
                                             double *cell_rhs) const
  {
    // ∫τ:∇N_a dV_0 − ∫N_a ρb dV_{n+1}, dV_{n+1} = det f dV_n.
    for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
      if (const unsigned int ci = comp[i]; ci < dim)
        {
          const unsigned int a = node[i];
          double             r = 0;
          for (unsigned int e = 0; e < dim; ++e)
            r += scratch.tau_sum[ci][e] * scratch.gx[a][e];
          cell_rhs[i] += r - body_force[ci] * scratch.NJxW_sum[a] * scratch.j;
        }
  }

  template <int dim>
  void
  MixedMechanics<dim>::add_displacement_tangent(const CellScratch &scratch, const Tensor<1, dim> &body_force,
                                                double *K) const
  {
    const unsigned int dpc            = fe.n_dofs_per_cell();
    const auto        &gx             = scratch.gx;
    const bool         has_body_force = body_force.norm_square() > 0;
    for (unsigned int i = 0; i < dpc; ++i)
      {
        const unsigned int ci = comp[i], a = node[i];
        for (unsigned int jj = 0; jj < dpc; ++jj)
          {
            const unsigned int cj = comp[jj], b = node[jj];
            double             kij = 0;
            if (ci < dim && cj < dim)
              {
                // Material part ∇N_a c ∇N_b, c = c_dev − 2p𝕀; geometric
                // part δ_ij ∇N_a·τ·∇N_b.
                for (unsigned int l = 0; l < dim; ++l)
                  for (unsigned int n = 0; n < dim; ++n)
                    kij += gx[a][l] * scratch.c_sum[((ci * dim + l) * dim + cj) * dim + n] * gx[b][n];
                if (ci == cj)
                  kij += gx[a] * (scratch.tau_sum * gx[b]);
                // Body force on dV_{n+1} = det f dV_n: ∂ det f/∂Δu_{b,j} =
                // det f (∇_{x_{n+1}} N_b)_j. Not symmetric.
                if (has_body_force)
                  kij -= body_force[ci] * scratch.NJxW_sum[a] * scratch.j * gx[b][cj];
              }
            else if (ci < dim && cj == dim)
              kij = gx[a][ci] * scratch.Nw_sum[b];
            else if (ci == dim && cj < dim)
              kij = scratch.Nw_sum[a] * gx[b][cj];
            else
              continue; // p–p: add_pressure_block()
            K[i * dpc + jj] = kij;
          }
      }
  }

  template <int dim>
  void
  MixedMechanics<dim>::add_pressure_block(const CellScratch &scratch, bool with_matrix, double *K,
                                          double *cell_rhs) const
  {
    // −∫N_a N_b/κ dV_0, and PPP (Section 2.2): −(α/μ) ∫_e (N−Ñ)(p−p̃), Ñ
    // the element mean, via ∫(N_a−Ñ_a)(p−p̃) = ∫N_a p − (∫N_a)(∫p)/|e|
    // with P1 p = Σ p_b N_b.
    const unsigned int dpc       = fe.n_dofs_per_cell();
    const double       kappa     = model.bulk_modulus();
    const double       ppp_scale = parameters.ppp_alpha / model.shear_modulus();
    const auto        &mass      = scratch.mass;
    for (unsigned int i = 0; i < dpc; ++i)
      if (comp[i] == dim)
        for (unsigned int jj = 0; jj < dpc; ++jj)
          if (comp[jj] == dim)
            {
              const unsigned int a = node[i], b = node[jj];
              const double       k_ab =
                -mass[a][b] / kappa -
                ppp_scale * (mass[a][b] - scratch.Nw_sum[a] * scratch.Nw_sum[b] / scratch.cell_vol);
              cell_rhs[i] += k_ab * scratch.nodal_p[b];
              if (with_matrix)
                K[i * dpc + jj] += k_ab;
            }
  }

  template std::string MixedMechanics<2>::assemble_cells(double, const Tensor<1, 2> &, bool);
  template std::string MixedMechanics<3>::assemble_cells(double, const Tensor<1, 3> &, bool);
  template int         MixedMechanics<2>::first_inverted_cell();
  template int         MixedMechanics<3>::first_inverted_cell();
  template Tensor<2, 2> MixedMechanics<2>::deformation_increment(const CellGeometry &) const;
  template Tensor<2, 3> MixedMechanics<3>::deformation_increment(const CellGeometry &) const;
} // namespace pfem_cut
