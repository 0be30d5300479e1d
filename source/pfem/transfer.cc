#include <pfem_cut/geometry/simplex_quadrature.h>
#include <pfem_cut/pfem/small_dense_solve.h>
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
    SymmetricTensor<2, 3>
    unimodular(const SymmetricTensor<2, 3> &b)
    {
      const double d = determinant(b);
      AssertThrow(d > 0, ExcMessage("unimodular: det b = " + std::to_string(d) + " is not positive"));
      return b / std::cbrt(d);
    }

    namespace
    {
      /// Six values xx yy zz xy xz yz (StateFieldKind::unimodular_spd_tensor).
      SymmetricTensor<2, 3>
      values_to_tensor(const double *v)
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

      void
      tensor_to_values(const SymmetricTensor<2, 3> &b, double *v)
      {
        v[0] = b[0][0];
        v[1] = b[1][1];
        v[2] = b[2][2];
        v[3] = b[0][1];
        v[4] = b[0][2];
        v[5] = b[1][2];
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


      /// Restores the bounds of every field of `layout` at one vertex; `avg`
      /// holds the (bounded) volume-weighted means used as fallback.
      void
      enforce_vertex_bounds(const StateLayout &layout, double *v, const double *avg)
      {
        for (unsigned int i = 0; i < layout.fields().size(); ++i)
          {
            const unsigned int o = layout.offset(i);
            switch (layout.fields()[i].kind)
              {
                case StateFieldKind::unimodular_spd_tensor:
                  {
                    SymmetricTensor<2, 3> b = values_to_tensor(v + o);
                    if (!is_spd(b))
                      b = values_to_tensor(avg + o); // a convex combination of SPD tensors is SPD
                    tensor_to_values(unimodular(b), v + o);
                    break;
                  }
                case StateFieldKind::positive_scalar:
                  if (!(v[o] > 0))
                    v[o] = avg[o];
                  break;
                case StateFieldKind::non_negative_scalar:
                  v[o] = std::max(v[o], 0.0);
                  break;
                case StateFieldKind::free_scalar:
                  break;
              }
          }
      }

      /// The bounds of a particle's value plus its increment: where the sum
      /// leaves them (a tensor that is not SPD, a positive scalar ≤ 0), the
      /// field takes the plain fit `now` instead; then as enforce_vertex_bounds.
      void
      enforce_increment_bounds(const StateLayout &layout, double *v, const double *now)
      {
        for (unsigned int i = 0; i < layout.fields().size(); ++i)
          {
            const StateField  &field = layout.fields()[i];
            const unsigned int o     = layout.offset(i);
            const bool         out_of_bounds =
              (field.kind == StateFieldKind::unimodular_spd_tensor && !is_spd(values_to_tensor(v + o))) ||
              (field.kind == StateFieldKind::positive_scalar && !(v[o] > 0));
            if (out_of_bounds)
              std::copy(now + o, now + o + field.n_values(), v + o);
          }
        enforce_vertex_bounds(layout, v, now);
      }

      /// The bounds after the P1 interpolation: its weights are in [0, 1]
      /// and sum to 1, a convex combination, so SPD tensors stay SPD and
      /// positive scalars positive; only det = 1 is lost, and a non-negative
      /// scalar may come out as -0 or a round-off below 0.
      void
      enforce_interpolated_bounds(const StateLayout &layout, double *v)
      {
        for (unsigned int i = 0; i < layout.fields().size(); ++i)
          {
            const unsigned int o = layout.offset(i);
            if (layout.fields()[i].kind == StateFieldKind::unimodular_spd_tensor)
              tensor_to_values(unimodular(values_to_tensor(v + o)), v + o);
            else if (layout.fields()[i].kind == StateFieldKind::non_negative_scalar)
              v[o] = std::max(v[o], 0.0);
          }
      }

      /// Cell data of the smoothing computed once per call: vertex ids,
      /// physical Gauss points, JxW, and the vertex → cells patches (CSR,
      /// counting sort: no per-vertex allocation).
      template <int dim>
      struct VertexPatches
      {
        std::vector<std::array<unsigned int, dim + 1>> cell_vertices;
        std::vector<Point<dim>>                       xq;
        std::vector<double>                           jxw;
        std::vector<unsigned int>                     start, patch;

        VertexPatches(const Triangulation<dim> &tria, const Quadrature<dim> &quadrature);
      };

      template <int dim>
      VertexPatches<dim>::VertexPatches(const Triangulation<dim> &tria, const Quadrature<dim> &quadrature)
      {
        const unsigned int nq = quadrature.size(), nv = tria.n_vertices(), nc = tria.n_active_cells();
        const auto         N  = p1_shape_table(quadrature);
        double             ref_measure = 0;
        for (unsigned int q = 0; q < nq; ++q)
          ref_measure += quadrature.weight(q);
        cell_vertices.resize(nc);
        xq.resize(std::size_t(nc) * nq);
        jxw.resize(std::size_t(nc) * nq);
        for (const auto &cell : tria.active_cell_iterators())
          {
            const unsigned int              c = cell->active_cell_index();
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
        start.assign(nv + 1, 0);
        patch.resize(std::size_t(nc) * (dim + 1));
        for (const auto &cv : cell_vertices)
          for (const unsigned int v : cv)
            ++start[v + 1];
        for (unsigned int v = 0; v < nv; ++v)
          start[v + 1] += start[v];
        std::vector<unsigned int> fill(start.begin(), start.end() - 1);
        for (unsigned int c = 0; c < nc; ++c)
          for (const unsigned int v : cell_vertices[c])
            patch[fill[v]++] = c;
      }

      /// Work arrays of the per-vertex fit, sized once per call for nf values.
      template <int dim>
      struct FitBuffers
      {
        static constexpr int n = dim + 1;
        std::vector<double>  s, avg, val, B;
        explicit FitBuffers(unsigned int nf) : s(nf), avg(nf), val(nf), B(std::size_t(nf) * n) {}
      };

      /// The smoothed, bounded values at vertex v (patch non-empty) into `out`.
      template <int dim>
      void
      fit_vertex(const VertexPatches<dim> &p, unsigned int v, const Point<dim> &xv, unsigned int nq,
                 const std::vector<MaterialState> &states, const ConstitutiveModel &model, Smoothing method,
                 FitBuffers<dim> &buf, double *out)
      {
        constexpr int      n  = dim + 1;
        const StateLayout &layout = model.state_layout();
        const unsigned int nf     = layout.n_values();
        // Length scale for conditioning only (the result does not depend on it).
        const double ell = std::max(p.xq[p.patch[p.start[v]] * nq].distance(xv), 1e-300);
        std::array<std::array<double, n>, n> A{};
        std::fill(buf.B.begin(), buf.B.end(), 0.0);
        std::fill(buf.avg.begin(), buf.avg.end(), 0.0);
        double *const s = buf.s.data(), *const avg = buf.avg.data(), *const val = buf.val.data(),
                      *const B = buf.B.data();
        double wsum = 0;
        for (unsigned int k = p.start[v]; k < p.start[v + 1]; ++k)
          for (unsigned int q = 0; q < nq; ++q)
            {
              const std::size_t i = std::size_t(p.patch[k]) * nq + q;
              const double      w = p.jxw[i];
              model.pack_state(states[i], s);
              std::array<double, n> phi;
              phi[0] = 1.0;
              for (unsigned int d = 0; d < dim; ++d)
                phi[d + 1] = (p.xq[i][d] - xv[d]) / ell;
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
        enforce_vertex_bounds(layout, val, avg);
        std::copy(val, val + nf, out);
      }

      /// Adds the layout's value fields to `cloud`; returns the first index.
      template <int dim>
      unsigned int
      add_state_fields(const StateLayout &layout, ParticleCloud<dim> &cloud)
      {
        const std::vector<std::string> &names = layout.value_names();
        const unsigned int              first = cloud.add_field(names[0]);
        for (unsigned int f = 1; f < names.size(); ++f)
          AssertThrow(cloud.add_field(names[f]) == first + f,
                      ExcMessage("smooth_to_vertices: the state fields must be contiguous in the cloud"));
        return first;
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

    namespace
    {
      /// Whether this rank computes vertex v (all of them without a partition).
      bool
      owned_here(const CellPartition *partition, unsigned int v)
      {
        return partition == nullptr || partition->owns_vertex(v);
      }

      /// Fields [first, first + n) of every particle from the rank that owns
      /// its vertex (nothing to do without a partition).
      template <int dim>
      void
      share_fields(const CellPartition *partition, ParticleCloud<dim> &cloud, unsigned int first, unsigned int n)
      {
        if (partition != nullptr)
          partition->share_vertex_values(cloud.values.data(), cloud.n_fields(), first, n);
      }

      /// The fit of `states` at every vertex this rank owns, written to
      /// out(v) (nf values).
      template <int dim, typename Output>
      void
      fit_all_vertices(const Triangulation<dim>         &tria,
                       const VertexPatches<dim>         &patches,
                       unsigned int                      nq,
                       const std::vector<MaterialState> &states,
                       const ConstitutiveModel          &model,
                       Smoothing                         method,
                       const CellPartition              *partition,
                       const Output                     &out)
      {
        const unsigned int nv = tria.n_vertices(), nc = tria.n_active_cells();
        AssertThrow(states.size() == std::size_t(nc) * nq,
                    ExcMessage("smooth_to_vertices: expected " + std::to_string(nc * nq) + " states, got " +
                               std::to_string(states.size())));
        FitBuffers<dim> buffers(model.state_layout().n_values());
        for (unsigned int v = 0; v < nv; ++v)
          {
            if (!owned_here(partition, v))
              continue;
            if (patches.start[v] == patches.start[v + 1])
              model.pack_state(MaterialState(), out(v)); // unused vertex: virgin state
            else
              fit_vertex(patches, v, tria.get_vertices()[v], nq, states, model, method, buffers, out(v));
          }
      }

      /// P1 interpolation of the nf values starting at field `first` of
      /// `cloud` to the quadrature points, unpacked by `model`.
      template <int dim>
      void
      interpolate_values(const Triangulation<dim>   &tria,
                         const Quadrature<dim>      &quadrature,
                         const ParticleCloud<dim>   &cloud,
                         unsigned int                first,
                         const ConstitutiveModel    &model,
                         std::vector<MaterialState> &states)
      {
        const StateLayout &layout = model.state_layout();
        const unsigned int nf     = layout.n_values();
        const auto         N      = p1_shape_table(quadrature);
        const unsigned int nq     = quadrature.size();
        states.assign(tria.n_active_cells() * nq, MaterialState());
        std::vector<double> v(nf);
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
                enforce_interpolated_bounds(layout, v.data());
                model.unpack_state(v.data(), states[cell->active_cell_index() * nq + q]);
              }
          }
      }

      /// The first of the nf contiguous fields named `names` in `cloud`.
      template <int dim>
      unsigned int
      contiguous_fields(const ParticleCloud<dim> &cloud, const std::vector<std::string> &names, const char *caller)
      {
        const unsigned int first = cloud.field_index(names[0]);
        for (unsigned int f = 1; f < names.size(); ++f)
          AssertThrow(cloud.find_field(names[f]) == first + f,
                      ExcMessage(std::string(caller) + ": state fields missing or not contiguous"));
        return first;
      }
    } // namespace

    template <int dim>
    unsigned int
    smooth_to_vertices(const Triangulation<dim>         &tria,
                       const Quadrature<dim>            &quadrature,
                       const std::vector<MaterialState> &states,
                       const ConstitutiveModel          &model,
                       ParticleCloud<dim>               &cloud,
                       Smoothing                         method,
                       const CellPartition              *partition)
    {
      AssertThrow(cloud.size() == tria.n_vertices(), ExcMessage("smooth_to_vertices: cloud has " +
                                                                std::to_string(cloud.size()) +
                                                                " particles, the triangulation " +
                                                                std::to_string(tria.n_vertices()) + " vertices"));
      const unsigned int       first = add_state_fields(model.state_layout(), cloud);
      const VertexPatches<dim> patches(tria, quadrature);
      fit_all_vertices(tria, patches, quadrature.size(), states, model, method, partition,
                       [&](unsigned int v) { return cloud.fields_of(v) + first; });
      share_fields(partition, cloud, first, model.state_layout().n_values());
      return first;
    }

    std::vector<std::string>
    history_field_names(const StateLayout &layout)
    {
      std::vector<std::string> names;
      for (const std::string &name : layout.value_names())
        names.push_back(history_prefix + name);
      return names;
    }

    template <int dim>
    unsigned int
    smooth_increment_to_vertices(const Triangulation<dim>         &tria,
                                 const Quadrature<dim>            &quadrature,
                                 const std::vector<MaterialState> &states,
                                 const ConstitutiveModel          &model,
                                 ParticleCloud<dim>               &cloud,
                                 Smoothing                         method,
                                 const CellPartition              *partition)
    {
      const StateLayout &layout = model.state_layout();
      const unsigned int nf     = layout.n_values();
      AssertThrow(cloud.size() == tria.n_vertices(),
                  ExcMessage("smooth_increment_to_vertices: cloud has " + std::to_string(cloud.size()) +
                             " particles, the triangulation " + std::to_string(tria.n_vertices()) + " vertices"));
      const unsigned int first = add_state_fields(layout, cloud);
      const unsigned int kept  = contiguous_fields(cloud, history_field_names(layout), "smooth_increment_to_vertices");
      const VertexPatches<dim> patches(tria, quadrature);
      // The fit of the states now, as smooth_to_vertices leaves it: the
      // fallback where the particle's value plus the increment leaves the
      // bounds.
      fit_all_vertices(tria, patches, quadrature.size(), states, model, method, partition,
                       [&](unsigned int v) { return cloud.fields_of(v) + first; });
      // The states at the start of the increment: the P1 interpolation of
      // the particles' values on this same mesh, as the last remesh made them.
      std::vector<MaterialState> start;
      interpolate_values(tria, quadrature, cloud, kept, model, start);
      std::vector<double> fitted_start(std::size_t(tria.n_vertices()) * nf);
      fit_all_vertices(tria, patches, quadrature.size(), start, model, method, partition,
                       [&](unsigned int v) { return fitted_start.data() + std::size_t(v) * nf; });
      std::vector<double> value(nf);
      for (unsigned int v = 0; v < cloud.size(); ++v)
        {
          if (!owned_here(partition, v))
            continue;
          double       *now     = cloud.fields_of(v) + first;
          double       *history = cloud.fields_of(v) + kept;
          const double *before  = fitted_start.data() + std::size_t(v) * nf;
          for (unsigned int f = 0; f < nf; ++f)
            value[f] = history[f] + (now[f] - before[f]);
          enforce_increment_bounds(layout, value.data(), now);
          std::copy(value.begin(), value.end(), now);
          std::copy(value.begin(), value.end(), history);
        }
      share_fields(partition, cloud, first, nf);
      share_fields(partition, cloud, kept, nf);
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
                              const ConstitutiveModel    &model,
                              std::vector<MaterialState> &states)
    {
      AssertThrow(cloud.size() == tria.n_vertices(),
                  ExcMessage("interpolate_to_quadrature: cloud has " + std::to_string(cloud.size()) +
                             " particles, the triangulation " + std::to_string(tria.n_vertices()) + " vertices"));
      const unsigned int first =
        contiguous_fields(cloud, model.state_layout().value_names(), "interpolate_to_quadrature");
      interpolate_values(tria, quadrature, cloud, first, model, states);
    }

    template unsigned int smooth_to_vertices(const Triangulation<2> &, const Quadrature<2> &,
                                             const std::vector<MaterialState> &, const ConstitutiveModel &,
                                             ParticleCloud<2> &, Smoothing,
                                             const CellPartition *);
    template unsigned int smooth_to_vertices(const Triangulation<3> &, const Quadrature<3> &,
                                             const std::vector<MaterialState> &, const ConstitutiveModel &,
                                             ParticleCloud<3> &, Smoothing,
                                             const CellPartition *);
    template unsigned int smooth_increment_to_vertices(const Triangulation<2> &, const Quadrature<2> &,
                                                       const std::vector<MaterialState> &,
                                                       const ConstitutiveModel &, ParticleCloud<2> &, Smoothing,
                                                       const CellPartition *);
    template unsigned int smooth_increment_to_vertices(const Triangulation<3> &, const Quadrature<3> &,
                                                       const std::vector<MaterialState> &,
                                                       const ConstitutiveModel &, ParticleCloud<3> &, Smoothing,
                                                       const CellPartition *);
    template void interpolate_to_quadrature(const Triangulation<2> &, const Quadrature<2> &,
                                            const ParticleCloud<2> &, const ConstitutiveModel &,
                                            std::vector<MaterialState> &);
    template void interpolate_to_quadrature(const Triangulation<3> &, const Quadrature<3> &,
                                            const ParticleCloud<3> &, const ConstitutiveModel &,
                                            std::vector<MaterialState> &);
    template std::vector<double> interpolate_field(const Triangulation<2> &, const Quadrature<2> &,
                                                   const ParticleCloud<2> &, unsigned int);
    template std::vector<double> interpolate_field(const Triangulation<3> &, const Quadrature<3> &,
                                                   const ParticleCloud<3> &, unsigned int);
    template std::vector<Point<2>> quadrature_points(const Triangulation<2> &, const Quadrature<2> &);
    template std::vector<Point<3>> quadrature_points(const Triangulation<3> &, const Quadrature<3> &);
  } // namespace transfer
} // namespace pfem_cut
