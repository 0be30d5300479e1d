// Geometry of one simplex for the mesh regeneration (Section 3.1).
#include <pfem_cut/pfem/simplex_geometry.h>

#include <algorithm>
#include <limits>

namespace pfem_cut::remeshing
{
  template <int dim>
  Tensor<1, dim>
  circumcenter_offset(const Simplex<dim> &x)
  {
    Tensor<1, dim> r;
    double         d;
    if constexpr (dim == 2)
      {
        const Tensor<1, 2> a = x[1] - x[0], b = x[2] - x[0];
        d = 2.0 * (a[0] * b[1] - a[1] * b[0]);
        if (d != 0)
          {
            r[0] = (b[1] * a.norm_square() - a[1] * b.norm_square()) / d;
            r[1] = (a[0] * b.norm_square() - b[0] * a.norm_square()) / d;
          }
      }
    else
      {
        const Tensor<1, 3> a = x[1] - x[0], b = x[2] - x[0], c = x[3] - x[0];
        d = 2.0 * scalar_product(a, cross_product_3d(b, c));
        if (d != 0)
          r = (a.norm_square() * cross_product_3d(b, c) + b.norm_square() * cross_product_3d(c, a) +
               c.norm_square() * cross_product_3d(a, b)) /
              d;
      }
    if (d == 0)
      for (unsigned int k = 0; k < dim; ++k)
        r[k] = std::numeric_limits<double>::infinity();
    return r;
  }

  template <int dim>
  std::array<double, dim + 1>
  barycentric(const Simplex<dim> &x, const Point<dim> &p)
  {
    const double                m = signed_measure<dim>(x);
    std::array<double, dim + 1> l;
    for (unsigned int i = 0; i <= dim; ++i)
      {
        Simplex<dim> y = x;
        y[i]           = p;
        l[i]           = signed_measure<dim>(y) / m;
      }
    return l;
  }

  template <int dim>
  bool
  contains(const Simplex<dim> &x, const Point<dim> &p, double tolerance)
  {
    const auto l = barycentric<dim>(x, p);
    return *std::min_element(l.begin(), l.end()) >= -tolerance;
  }

  template <int dim>
  double
  enclosing_radius(const Simplex<dim> &x)
  {
    const Tensor<1, dim> off = circumcenter_offset<dim>(x);
    const double         R   = off.norm();
    if (std::isfinite(R) && contains<dim>(x, x[0] + off, 0.0))
      return R;
    auto encloses = [&](const Point<dim> &c, double r) {
      for (const auto &v : x)
        if (v.distance(c) > r * (1 + 1e-12))
          return false;
      return true;
    };
    double best = std::numeric_limits<double>::infinity();
    for (const auto &e : edges<dim>())
      {
        const Point<dim> c = 0.5 * (x[e[0]] + x[e[1]]);
        const double     r = 0.5 * x[e[0]].distance(x[e[1]]);
        if (r < best && encloses(c, r))
          best = r;
      }
    if constexpr (dim == 3)
      for (unsigned int skip = 0; skip < 4; ++skip)
        {
          const auto         t  = face_points<3>(x, skip);
          const Tensor<1, 3> ab = t[1] - t[0], ac = t[2] - t[0], n = cross_product_3d(ab, ac);
          if (n.norm_square() == 0)
            continue;
          const Point<3> c =
            t[0] + (ac.norm_square() * cross_product_3d(n, ab) + ab.norm_square() * cross_product_3d(ac, n)) /
                     (2 * n.norm_square());
          const double r = c.distance(t[0]);
          if (r < best && encloses(c, r))
            best = r;
        }
    return std::isfinite(best) ? best : R;
  }

  template <int dim>
  double
  scaled_face_measure(const Simplex<dim> &x, unsigned int skip)
  {
    const auto t = face_points<dim>(x, skip);
    if constexpr (dim == 2)
      return t[0].distance(t[1]);
    else
      return cross_product_3d(t[1] - t[0], t[2] - t[0]).norm();
  }

  double
  tet_quality(const Point<3> &p0, const Point<3> &p1, const Point<3> &p2, const Point<3> &p3)
  {
    const double v = scalar_product(p1 - p0, cross_product_3d(p2 - p0, p3 - p0)) / 6.0;
    const double l = (p0.distance(p1) + p0.distance(p2) + p0.distance(p3) + p1.distance(p2) + p1.distance(p3) +
                      p2.distance(p3)) /
                     6.0;
    return l > 0 ? v / regular_measure<3>(l) : -1.0;
  }

  template Tensor<1, 2> circumcenter_offset<2>(const Simplex<2> &);
  template Tensor<1, 3> circumcenter_offset<3>(const Simplex<3> &);
  template std::array<double, 3> barycentric<2>(const Simplex<2> &, const Point<2> &);
  template std::array<double, 4> barycentric<3>(const Simplex<3> &, const Point<3> &);
  template bool   contains<2>(const Simplex<2> &, const Point<2> &, double);
  template bool   contains<3>(const Simplex<3> &, const Point<3> &, double);
  template double enclosing_radius<2>(const Simplex<2> &);
  template double enclosing_radius<3>(const Simplex<3> &);
  template double scaled_face_measure<2>(const Simplex<2> &, unsigned int);
  template double scaled_face_measure<3>(const Simplex<3> &, unsigned int);
} // namespace pfem_cut::remeshing
