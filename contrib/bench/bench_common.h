// Shared pieces of the kernel benchmarks (bench_*.cc): the meshes (the
// project's own initial geometry: a structured simplex box, the same
// make_initial_mesh() + build_triangulation() as a scene) and the median of
// repeated wall-clock timings.
#pragma once

#include <pfem_cut/geometry/initial_geometry.h>
#include <pfem_cut/geometry/simplex_mesh.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace pfem_bench
{
  using namespace pfem_cut;

  /// A box of `n` cells per axis in 2D (cut2d: 49 × 24 over 3.7 × 1.8 mm,
  /// 1,250 vertices, 2,352 triangles) or 3D (n³ cubes, 6 tetrahedra each).
  template <int dim>
  void
  make_box(Triangulation<dim> &tria, const std::vector<unsigned int> &n, const std::vector<double> &upper)
  {
    const GeometryParameters g    = GeometryParameters::box(std::vector<double>(dim, 0.0), upper, n);
    const SimplexMesh<dim>   mesh = make_initial_mesh<dim>(g);
    build_triangulation(mesh, tria);
  }

  template <int dim>
  std::string
  describe(const Triangulation<dim> &tria)
  {
    return std::to_string(dim) + "D, " + std::to_string(tria.n_vertices()) + " vertices, " +
           std::to_string(tria.n_active_cells()) + " cells";
  }

  /// Median wall time [s] of `repeats` calls of f().
  template <class F>
  double
  median_seconds(unsigned int repeats, F &&f)
  {
    std::vector<double> t(repeats);
    for (auto &ti : t)
      {
        const auto start = std::chrono::steady_clock::now();
        f();
        ti = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      }
    std::sort(t.begin(), t.end());
    return repeats % 2 ? t[repeats / 2] : 0.5 * (t[repeats / 2 - 1] + t[repeats / 2]);
  }

  /// One line "name: median over K repetitions, ratio to the reference".
  inline void
  report(const std::string &name, double seconds, unsigned int repeats, double reference_seconds)
  {
    std::printf("  %-52s %10.3f ms (median of %3u)   ratio %6.2f\n", (name + ":").c_str(), 1e3 * seconds, repeats,
                seconds / reference_seconds);
    std::fflush(stdout);
  }
} // namespace pfem_bench
