#include <deal.II/base/exceptions.h>

#include <pfem_cut/pfem/previous_mesh.h>
#include <pfem_cut/pfem/simplex_geometry.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace pfem_cut::remeshing
{
  template <int dim>
  PreviousMesh<dim>::PreviousMesh(const ParticleCloud<dim> &input)
    : x(input.positions)
    , cells(input.previous_cells)
    , n_cells(cells.size() / (dim + 1))
  {
    AssertThrow(cells.size() % (dim + 1) == 0,
                ExcMessage("Remesher: previous_cells holds " + std::to_string(cells.size()) +
                           " indices, not a multiple of dim+1"));
    if (n_cells > 0)
      make_buckets();
  }

  template <int dim>
  void
  PreviousMesh<dim>::make_buckets()
  {
    Point<dim> upper = x[cells[0]];
    lower            = upper;
    for (const unsigned int v : cells)
      for (unsigned int d = 0; d < dim; ++d)
        lower[d] = std::min(lower[d], x[v][d]), upper[d] = std::max(upper[d], x[v][d]);
    // About one cell per bucket.
    double volume = 1;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= std::max(upper[d] - lower[d], 1e-300);
    bucket_size        = std::pow(volume / n_cells, 1.0 / dim) * (1 + 1e-9);
    std::size_t n_total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        n_buckets[d] = std::max(1u, (unsigned int)std::ceil((upper[d] - lower[d]) / bucket_size));
        n_total *= n_buckets[d];
      }
    // Two passes: count, then fill (compressed rows).
    std::vector<std::array<std::array<unsigned int, dim>, 2>> range(n_cells);
    bucket_start.assign(n_total + 1, 0);
    for (int pass = 0; pass < 2; ++pass)
      {
        if (pass == 1)
          {
            for (std::size_t b = 0; b < n_total; ++b)
              bucket_start[b + 1] += bucket_start[b];
            bucket_cells.resize(bucket_start.back());
          }
        std::vector<unsigned int> fill(bucket_start.begin(), bucket_start.end() - 1);
        for (unsigned int k = 0; k < n_cells; ++k)
          {
            if (pass == 0)
              for (unsigned int d = 0; d < dim; ++d)
                {
                  double lo = x[cells[k * (dim + 1)]][d], hi = lo;
                  for (unsigned int v = 1; v <= dim; ++v)
                    lo = std::min(lo, x[cells[k * (dim + 1) + v]][d]), hi = std::max(hi, x[cells[k * (dim + 1) + v]][d]);
                  range[k][0][d] = std::min(n_buckets[d] - 1, (unsigned int)((lo - lower[d]) / bucket_size));
                  range[k][1][d] = std::min(n_buckets[d] - 1, (unsigned int)((hi - lower[d]) / bucket_size));
                }
            std::array<unsigned int, dim> i = range[k][0];
            while (true)
              {
                std::size_t b = 0;
                for (int d = dim - 1; d >= 0; --d)
                  b = b * n_buckets[d] + i[d];
                if (pass == 0)
                  ++bucket_start[b + 1];
                else
                  bucket_cells[fill[b]++] = k;
                unsigned int d = 0;
                for (; d < dim && ++i[d] > range[k][1][d]; ++d)
                  i[d] = range[k][0][d];
                if (d == dim)
                  break;
              }
          }
      }
    sorted_cells.resize(n_cells);
    for (unsigned int k = 0; k < n_cells; ++k)
      {
        std::copy(cells.begin() + k * (dim + 1), cells.begin() + (k + 1) * (dim + 1), sorted_cells[k].begin());
        std::sort(sorted_cells[k].begin(), sorted_cells[k].end());
      }
    std::sort(sorted_cells.begin(), sorted_cells.end());
  }

  template <int dim>
  unsigned int
  PreviousMesh<dim>::bucket_of(const Point<dim> &p) const
  {
    std::size_t b = 0;
    for (int d = dim - 1; d >= 0; --d)
      {
        const double t = (p[d] - lower[d]) / bucket_size;
        if (!(t >= 0) || t >= n_buckets[d])
          return numbers::invalid_unsigned_int;
        b = b * n_buckets[d] + (unsigned int)t;
      }
    return b;
  }

  template <int dim>
  bool
  PreviousMesh<dim>::contains(const Point<dim> &p) const
  {
    const unsigned int b = n_cells == 0 ? numbers::invalid_unsigned_int : bucket_of(p);
    if (b == numbers::invalid_unsigned_int)
      return false;
    Simplex<dim> s;
    for (unsigned int j = bucket_start[b]; j < bucket_start[b + 1]; ++j)
      {
        const unsigned int k = bucket_cells[j];
        for (unsigned int v = 0; v <= dim; ++v)
          s[v] = x[cells[k * (dim + 1) + v]];
        if (remeshing::contains<dim>(s, p, 1e-12))
          return true;
      }
    return false;
  }

  template <int dim>
  bool
  PreviousMesh<dim>::has_cell(std::array<unsigned int, dim + 1> vertices) const
  {
    std::sort(vertices.begin(), vertices.end());
    return std::binary_search(sorted_cells.begin(), sorted_cells.end(), vertices);
  }

  template class PreviousMesh<2>;
  template class PreviousMesh<3>;
} // namespace pfem_cut::remeshing
