#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/pfem/transfer.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/symmetric_tensor.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace pfem_cut
{
  namespace transfer
  {
    const std::vector<std::string> &
    material_field_names()
    {
      static const std::vector<std::string> names = {"be_xx", "be_yy",   "be_zz",        "be_xy",
                                                     "be_xz", "be_yz",   "J",            "xi",
                                                     "xi_rate", "yield_stress", "plastic_power"};
      return names;
    }

    SymmetricTensor<2, 3>
    unimodular(const SymmetricTensor<2, 3> &b)
    {
      const double d = determinant(b);
      AssertThrow(d > 0, ExcMessage("unimodular: det b = " + std::to_string(d) + " is not positive"));
      return b / std::cbrt(d);
    }

    namespace
    {
      constexpr unsigned int nf = n_material_fields;

      void
      state_to_values(const MaterialState &s, double *v)
      {
        v[0]  = s.be_bar[0][0];
        v[1]  = s.be_bar[1][1];
        v[2]  = s.be_bar[2][2];
        v[3]  = s.be_bar[0][1];
        v[4]  = s.be_bar[0][2];
        v[5]  = s.be_bar[1][2];
        v[6]  = s.J;
        v[7]  = s.xi;
        v[8]  = s.xi_rate;
        v[9]  = s.yield_stress;
        v[10] = s.plastic_power();
      }

      SymmetricTensor<2, 3>
      values_to_be(const double *v)
      {
        SymmetricTensor<2, 3> b;
        b[0][0] = v[0];
        b[1][1] = v[1];
        b[2][2] = v[2];
        b[0][1] = v[3];
        b[0][2] = v[4];
        b[1][2] = v[5];
        return b;
      }

      bool
      is_spd(const SymmetricTensor<2, 3> &b)
      {
        // Sylvester's criterion: cheaper than eigenvalues and exact enough.
        const double m1 = b[0][0], m2 = b[0][0] * b[1][1] - b[0][1] * b[0][1];
        return m1 > 0 && m2 > 0 && determinant(b) > 0;
      }

      template <int dim>
      double
      simplex_measure(const std::array<Point<dim>, dim + 1> &x)
      {
        if constexpr (dim == 2)
          return 0.5 * std::abs((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) -
                                (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
        else
          return std::abs(scalar_product(x[1] - x[0], cross_product_3d(x[2] - x[0], x[3] - x[0]))) / 6.0;
      }

      /// Solves A y = e_0 for a small SPD-ish matrix by Gaussian elimination
      /// with partial pivoting; false if (numerically) singular.
      template <int n>
      bool
      solve_e0(std::array<std::array<double, n>, n> A, std::array<double, n> &y)
      {
        std::array<double, n> b{};
        b[0]             = 1.0;
        double max_diag = 0;
        for (int i = 0; i < n; ++i)
          max_diag = std::max(max_diag, std::abs(A[i][i]));
        for (int k = 0; k < n; ++k)
          {
            int p = k;
            for (int i = k + 1; i < n; ++i)
              if (std::abs(A[i][k]) > std::abs(A[p][k]))
                p = i;
            if (std::abs(A[p][k]) <= 1e-12 * max_diag)
              return false;
            std::swap(A[p], A[k]);
            std::swap(b[p], b[k]);
            for (int i = k + 1; i < n; ++i)
              {
                const double m = A[i][k] / A[k][k];
                for (int j = k; j < n; ++j)
                  A[i][j] -= m * A[k][j];
                b[i] -= m * b[k];
              }
          }
        for (int i = n - 1; i >= 0; --i)
          {
            double s = b[i];
            for (int j = i + 1; j < n; ++j)
              s -= A[i][j] * y[j];
            y[i] = s / A[i][i];
          }
        return true;
      }

      /// Restores the bounds of the internal variables at one vertex; `avg`
      /// holds the (bounded) volume-weighted means used as fallback.
      void
      enforce_bounds(double *v, const double *avg)
      {
        SymmetricTensor<2, 3> b = values_to_be(v);
        if (!is_spd(b))
          b = values_to_be(avg); // a convex combination of SPD tensors is SPD
        b    = unimodular(b);
        v[0] = b[0][0];
        v[1] = b[1][1];
        v[2] = b[2][2];
        v[3] = b[0][1];
        v[4] = b[0][2];
        v[5] = b[1][2];
        if (!(v[6] > 0))
          v[6] = avg[6];
        for (unsigned int f = 7; f < nf; ++f)
          v[f] = std::max(v[f], 0.0);
      }
    } // namespace

    template <int dim>
    std::vector<Point<dim>>
    quadrature_points(const Triangulation<dim> &tria, const Quadrature<dim> &quadrature)
    {
      const auto              N  = p1_shape_table(quadrature);
      const unsigned int      nq = quadrature.size();
      std::vector<Point<dim>> x(tria.n_active_cells() * nq);
      for (const auto &cell : tria.active_cell_iterators())
        for (unsigned int q = 0; q < nq; ++q)
          {
            Point<dim> p;
            for (unsigned int v = 0; v <= dim; ++v)
              p += N[q][v] * cell->vertex(v);
            x[cell->active_cell_index() * nq + q] = p;
          }
      return x;
    }

    template <int dim>
    unsigned int
    smooth_to_vertices(const Triangulation<dim>         &tria,
                       const Quadrature<dim>            &quadrature,
                       const std::vector<MaterialState> &states,
                       ParticleCloud<dim>               &cloud,
                       Smoothing                         method)
    {
      const unsigned int nq = quadrature.size(), nv = tria.n_vertices(), nc = tria.n_active_cells();
      AssertThrow(cloud.size() == nv, ExcMessage("smooth_to_vertices: cloud has " + std::to_string(cloud.size()) +
                                                 " particles, the triangulation " + std::to_string(nv) +
                                                 " vertices"));
      AssertThrow(states.size() == std::size_t(nc) * nq,
                  ExcMessage("smooth_to_vertices: expected " + std::to_string(nc * nq) + " states, got " +
                             std::to_string(states.size())));
      const unsigned int first = cloud.add_field(material_field_names()[0]);
      for (unsigned int f = 1; f < nf; ++f)
        AssertThrow(cloud.add_field(material_field_names()[f]) == first + f,
                    ExcMessage("smooth_to_vertices: the material fields must be contiguous in the cloud"));

      // Per-cell data computed once: vertex ids, physical Gauss points, JxW.
      const auto N = p1_shape_table(quadrature);
      double     ref_measure = 0;
      for (unsigned int q = 0; q < nq; ++q)
        ref_measure += quadrature.weight(q);
      std::vector<std::array<unsigned int, dim + 1>> cell_vertices(nc);
      std::vector<Point<dim>>                       xq(std::size_t(nc) * nq);
      std::vector<double>                           jxw(std::size_t(nc) * nq);
      for (const auto &cell : tria.active_cell_iterators())
        {
          const unsigned int            c = cell->active_cell_index();
          std::array<Point<dim>, dim + 1> x;
          for (unsigned int v = 0; v <= dim; ++v)
            {
              cell_vertices[c][v] = cell->vertex_index(v);
              x[v]                = cell->vertex(v);
            }
          const double m = simplex_measure<dim>(x);
          for (unsigned int q = 0; q < nq; ++q)
            {
              Point<dim> p;
              for (unsigned int v = 0; v <= dim; ++v)
                p += N[q][v] * x[v];
              xq[c * nq + q]  = p;
              jxw[c * nq + q] = quadrature.weight(q) * m / ref_measure;
            }
        }

      // Vertex → cells (CSR, counting sort: no per-vertex allocation).
      std::vector<unsigned int> start(nv + 1, 0), patch(std::size_t(nc) * (dim + 1));
      for (const auto &cv : cell_vertices)
        for (const unsigned int v : cv)
          ++start[v + 1];
      for (unsigned int v = 0; v < nv; ++v)
        start[v + 1] += start[v];
      {
        std::vector<unsigned int> fill(start.begin(), start.end() - 1);
        for (unsigned int c = 0; c < nc; ++c)
          for (const unsigned int v : cell_vertices[c])
            patch[fill[v]++] = c;
      }

      constexpr int n = dim + 1;
      double        s[nf], avg[nf], val[nf];
      std::array<double, nf * n> B;
      for (unsigned int v = 0; v < nv; ++v)
        {
          double *out = cloud.fields_of(v) + first;
          if (start[v] == start[v + 1])
            {
              // Unused vertex: virgin state.
              state_to_values(MaterialState(), out);
              continue;
            }
          const Point<dim> &xv = tria.get_vertices()[v];
          // Length scale for conditioning only (the result does not depend on it).
          const double ell = std::max(xq[patch[start[v]] * nq].distance(xv), 1e-300);
          std::array<std::array<double, n>, n> A{};
          B.fill(0.0);
          double wsum = 0;
          std::fill(avg, avg + nf, 0.0);
          for (unsigned int k = start[v]; k < start[v + 1]; ++k)
            {
              const unsigned int c = patch[k];
              for (unsigned int q = 0; q < nq; ++q)
                {
                  const std::size_t i = std::size_t(c) * nq + q;
                  const double      w = jxw[i];
                  state_to_values(states[i], s);
                  std::array<double, n> phi;
                  phi[0] = 1.0;
                  for (unsigned int d = 0; d < dim; ++d)
                    phi[d + 1] = (xq[i][d] - xv[d]) / ell;
                  for (int a = 0; a < n; ++a)
                    for (int b = 0; b < n; ++b)
                      A[a][b] += w * phi[a] * phi[b];
                  for (unsigned int f = 0; f < nf; ++f)
                    {
                      avg[f] += w * s[f];
                      for (int a = 0; a < n; ++a)
                        B[f * n + a] += w * phi[a] * s[f];
                    }
                  wsum += w;
                }
            }
          for (unsigned int f = 0; f < nf; ++f)
            avg[f] /= wsum;

          std::array<double, n> y;
          if (method == Smoothing::volume_weighted_linear_fit && solve_e0<n>(A, y))
            for (unsigned int f = 0; f < nf; ++f)
              {
                val[f] = 0;
                for (int a = 0; a < n; ++a)
                  val[f] += y[a] * B[f * n + a];
              }
          else
            std::copy(avg, avg + nf, val);
          enforce_bounds(val, avg);
          std::copy(val, val + nf, out);
        }
      return first;
    }

    template <int dim>
    std::vector<double>
    interpolate_field(const Triangulation<dim> &tria,
                      const Quadrature<dim>    &quadrature,
                      const ParticleCloud<dim> &cloud,
                      unsigned int              f)
    {
      AssertThrow(cloud.size() == tria.n_vertices() && f < cloud.n_fields(),
                  ExcMessage("interpolate_field: cloud does not match the triangulation"));
      const auto          N  = p1_shape_table(quadrature);
      const unsigned int  nq = quadrature.size();
      std::vector<double> out(tria.n_active_cells() * nq);
      for (const auto &cell : tria.active_cell_iterators())
        for (unsigned int q = 0; q < nq; ++q)
          {
            double s = 0;
            for (unsigned int v = 0; v <= dim; ++v)
              s += N[q][v] * cloud.field(cell->vertex_index(v), f);
            out[cell->active_cell_index() * nq + q] = s;
          }
      return out;
    }

    template <int dim>
    void
    interpolate_to_quadrature(const Triangulation<dim>   &tria,
                              const Quadrature<dim>      &quadrature,
                              const ParticleCloud<dim>   &cloud,
                              std::vector<MaterialState> &states)
    {
      AssertThrow(cloud.size() == tria.n_vertices(),
                  ExcMessage("interpolate_to_quadrature: cloud has " + std::to_string(cloud.size()) +
                             " particles, the triangulation " + std::to_string(tria.n_vertices()) + " vertices"));
      const unsigned int first = cloud.field_index(material_field_names()[0]);
      for (unsigned int f = 1; f < nf; ++f)
        AssertThrow(cloud.find_field(material_field_names()[f]) == first + f,
                    ExcMessage("interpolate_to_quadrature: material fields missing or not contiguous"));
      const auto         N  = p1_shape_table(quadrature);
      const unsigned int nq = quadrature.size();
      states.assign(tria.n_active_cells() * nq, MaterialState());
      double v[nf];
      for (const auto &cell : tria.active_cell_iterators())
        {
          std::array<const double *, dim + 1> node;
          for (unsigned int k = 0; k <= dim; ++k)
            node[k] = cloud.fields_of(cell->vertex_index(k)) + first;
          for (unsigned int q = 0; q < nq; ++q)
            {
              for (unsigned int f = 0; f < nf; ++f)
                {
                  v[f] = 0;
                  for (unsigned int k = 0; k <= dim; ++k)
                    v[f] += N[q][k] * node[k][f];
                }
              // P1 weights are in [0,1] and sum to 1: a convex combination, so
              // b̄ᵉ stays SPD, J > 0 and ξ ≥ 0; only det b̄ᵉ = 1 is lost.
              MaterialState &s = states[cell->active_cell_index() * nq + q];
              s.be_bar         = unimodular(values_to_be(v));
              s.J              = v[6];
              s.xi             = std::max(v[7], 0.0);
              s.xi_rate        = std::max(v[8], 0.0);
              s.yield_stress   = std::max(v[9], 0.0);
            }
        }
    }

    template unsigned int smooth_to_vertices(const Triangulation<2> &, const Quadrature<2> &,
                                             const std::vector<MaterialState> &, ParticleCloud<2> &, Smoothing);
    template unsigned int smooth_to_vertices(const Triangulation<3> &, const Quadrature<3> &,
                                             const std::vector<MaterialState> &, ParticleCloud<3> &, Smoothing);
    template void interpolate_to_quadrature(const Triangulation<2> &, const Quadrature<2> &,
                                            const ParticleCloud<2> &, std::vector<MaterialState> &);
    template void interpolate_to_quadrature(const Triangulation<3> &, const Quadrature<3> &,
                                            const ParticleCloud<3> &, std::vector<MaterialState> &);
    template std::vector<double> interpolate_field(const Triangulation<2> &, const Quadrature<2> &,
                                                   const ParticleCloud<2> &, unsigned int);
    template std::vector<double> interpolate_field(const Triangulation<3> &, const Quadrature<3> &,
                                                   const ParticleCloud<3> &, unsigned int);
    template std::vector<Point<2>> quadrature_points(const Triangulation<2> &, const Quadrature<2> &);
    template std::vector<Point<3>> quadrature_points(const Triangulation<3> &, const Quadrature<3> &);
  } // namespace transfer
} // namespace pfem_cut
