#pragma once
// Geometry of one simplex (triangle, tetrahedron) for the mesh regeneration:
// measure, circumcentre, barycentric coordinates, the α-shape's radius, the
// sliver reference (Section 3.1). Internal to the remesher.

#include <deal.II/base/point.h>

#include <array>
#include <cmath>

namespace pfem_cut::remeshing
{
  using namespace dealii;

  template <int dim>
  using Simplex = std::array<Point<dim>, dim + 1>;

  template <int dim>
  inline double
  signed_measure(const Simplex<dim> &x)
  {
    if constexpr (dim == 2)
      return 0.5 * ((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
    else
      return scalar_product(x[1] - x[0], cross_product_3d(x[2] - x[0], x[3] - x[0])) / 6.0;
  }

  /// Measure of the regular simplex with edge h: the reference of the
  /// sliver test (Section 3.1, "a fraction of the mean").
  template <int dim>
  inline double
  regular_measure(double h)
  {
    return dim == 2 ? std::sqrt(3.0) / 4.0 * h * h : h * h * h / (6.0 * std::sqrt(2.0));
  }

  /// The edges of a simplex as pairs of local vertex indices.
  template <int dim>
  constexpr std::array<std::array<unsigned int, 2>, dim *(dim + 1) / 2>
  edges()
  {
    if constexpr (dim == 2)
      return {{{{0, 1}}, {{1, 2}}, {{0, 2}}}};
    else
      return {{{{0, 1}}, {{0, 2}}, {{0, 3}}, {{1, 2}}, {{1, 3}}, {{2, 3}}}};
  }

  /// Circumcentre relative to x[0]; infinite for a flat simplex.
  template <int dim>
  Tensor<1, dim>
  circumcenter_offset(const Simplex<dim> &x);

  /// Barycentric coordinates of p in x.
  template <int dim>
  std::array<double, dim + 1>
  barycentric(const Simplex<dim> &x, const Point<dim> &p);

  /// Whether p lies in x up to a barycentric tolerance (−tolerance ≤ λ_i).
  template <int dim>
  bool
  contains(const Simplex<dim> &x, const Point<dim> &p, double tolerance);

  /// Radius of the smallest ball containing the simplex: the circumradius
  /// if the circumcentre lies inside (every well-shaped simplex), else the
  /// smallest ball of a face or an edge that contains all vertices. It
  /// measures the *extent* of a simplex, unlike the circumradius, which
  /// also blows up for flat "caps" that are perfectly good material.
  template <int dim>
  double
  enclosing_radius(const Simplex<dim> &x);

  /// Area (2D: length) of the face opposite local vertex `skip`, up to a
  /// constant factor per dimension (for comparing the faces of one simplex).
  template <int dim>
  double
  scaled_face_measure(const Simplex<dim> &x, unsigned int skip);

  /// The dim vertices of x other than `skip`, in order.
  template <int dim>
  inline std::array<Point<dim>, dim>
  face_points(const Simplex<dim> &x, unsigned int skip)
  {
    std::array<Point<dim>, dim> t;
    unsigned int                k = 0;
    for (unsigned int v = 0; v <= dim; ++v)
      if (v != skip)
        t[k++] = x[v];
    return t;
  }

  /// Quality of a tetrahedron for the sliver test: signed volume over the
  /// volume of the regular tetrahedron with the same mean edge length
  /// (1 = regular, < Sliver factor = sliver, ≤ 0 = inverted).
  double
  tet_quality(const Point<3> &p0, const Point<3> &p1, const Point<3> &p2, const Point<3> &p3);
} // namespace pfem_cut::remeshing
