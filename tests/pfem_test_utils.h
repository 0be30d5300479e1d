// Shared helpers of the PFEM tests (tests/pfem_*.cc).
#pragma once

#include <pfem_cut/geometry/simplex_mesh.h>
#include <pfem_cut/mechanics/boundary_conditions.h>

#include <array>
#include <cmath>
#include <vector>

namespace pfem_test
{
  using namespace dealii;
  using pfem_cut::SimplexMesh;

  /// Structured simplex block [0,upper] with n cells per axis (2D: squares
  /// split along alternating diagonals, 3D: Kuhn split into 6 tetrahedra),
  /// boundary ids 2d (lower side of axis d) and 2d+1 (upper side), as in
  /// the initial geometry. Kept here so that the test does not depend on
  /// the geometry module.
  template <int dim>
  SimplexMesh<dim>
  block(const std::vector<unsigned int> &n, const std::vector<double> &upper)
  {
    SimplexMesh<dim>   mesh;
    const unsigned int nx = n[0], ny = n[1], nz = dim == 3 ? n[2] : 0;
    auto index = [&](unsigned int i, unsigned int j, unsigned int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
    for (unsigned int k = 0; k <= nz; ++k)
      for (unsigned int j = 0; j <= ny; ++j)
        for (unsigned int i = 0; i <= nx; ++i)
          {
            Point<dim> x;
            x[0] = upper[0] * i / nx;
            x[1] = upper[1] * j / ny;
            if constexpr (dim == 3)
              x[2] = upper[2] * k / nz;
            mesh.vertices.push_back(x);
          }
    if constexpr (dim == 2)
      for (unsigned int j = 0; j < ny; ++j)
        for (unsigned int i = 0; i < nx; ++i)
          {
            const unsigned int a = index(i, j, 0), b = index(i + 1, j, 0), c = index(i, j + 1, 0),
                               d = index(i + 1, j + 1, 0);
            if ((i + j) % 2 == 0)
              {
                mesh.cells.push_back({{a, b, d}});
                mesh.cells.push_back({{a, d, c}});
              }
            else
              {
                mesh.cells.push_back({{a, b, c}});
                mesh.cells.push_back({{b, d, c}});
              }
          }
    else
      {
        static const unsigned int paths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (unsigned int k = 0; k < nz; ++k)
          for (unsigned int j = 0; j < ny; ++j)
            for (unsigned int i = 0; i < nx; ++i)
              for (const auto &path : paths)
                {
                  std::array<unsigned int, 3>       ijk = {{i, j, k}};
                  std::array<unsigned int, dim + 1> tet;
                  tet[0] = index(ijk[0], ijk[1], ijk[2]);
                  for (unsigned int s = 0; s < 3; ++s)
                    {
                      ++ijk[path[s]];
                      tet[s + 1] = index(ijk[0], ijk[1], ijk[2]);
                    }
                  mesh.cells.push_back(tet);
                }
      }
    mesh.orient_positively();
    mesh.boundary_faces = boundary_faces_of(mesh);
    for (auto &f : mesh.boundary_faces)
      {
        Point<dim> c;
        for (const unsigned int v : f.vertices)
          c += mesh.vertices[v] / double(dim);
        for (unsigned int d = 0; d < dim; ++d)
          if (std::abs(c[d]) < 1e-12)
            f.id = 2 * d;
          else if (std::abs(c[d] - upper[d]) < 1e-12)
            f.id = 2 * d + 1;
      }
    return mesh;
  }

  /// Compression of a block of `block()`: the base (id 2) clamped in every
  /// direction (not frictionless: an inhomogeneous field), the top (id 3)
  /// moved down at `speed` in y, free in the other directions.
  template <int dim>
  pfem_cut::MechanicalBoundaryConditions<dim>
  clamped_compression(double speed)
  {
    pfem_cut::MechanicalBoundaryConditions<dim> bc;
    std::array<bool, dim>                       all, y_only{};
    all.fill(true);
    y_only[1]   = true;
    bc.fixed[2] = all;
    Tensor<1, dim> v;
    v[1]           = -speed;
    bc.velocity[3] = {y_only, v};
    return bc;
  }
} // namespace pfem_test
