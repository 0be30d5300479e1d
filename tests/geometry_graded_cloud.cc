// The graded particle cloud (geometry/graded_cloud.h) on the SPH peer's
// block (2.0 × 0.3 mm, 10 µm lattice, prm/ti64_peer.prm): fine where the
// tool cuts 0.15 mm, coarser away from it. Checks:
//  * the fine region keeps every lattice node (its spacing is the lattice's);
//  * the Delaunay mesh fills the box exactly (area, boundary length) and its
//    boundary faces lie on the box faces;
//  * the spacing stays below Maximum spacing: no cell has an edge longer
//    than the maximum spacing's diagonal;
//  * the smallest angle is that of one 1:4 transition cell, atan(1/4), and
//    99% of the cells have angles ≥ 26.5° (the lattice's own 45°/26.6°);
//  * fewer particles: 1,165 against the lattice's 6,231;
//  * through make_initial_mesh (Geometry/Fine region), the same mesh.
#include <pfem_cut/geometry/graded_cloud.h>
#include <pfem_cut/geometry/initial_geometry.h>

#include "test_checks.h"

#include <algorithm>
#include <cmath>
#include <vector>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  double
  smallest_angle(const SimplexMesh<2> &mesh, unsigned int c)
  {
    double a = 180;
    for (unsigned int k = 0; k < 3; ++k)
      {
        const Point<2> &p = mesh.vertices[mesh.cells[c][k]], &q = mesh.vertices[mesh.cells[c][(k + 1) % 3]],
                       &r = mesh.vertices[mesh.cells[c][(k + 2) % 3]];
        const Tensor<1, 2> u = q - p, v = r - p;
        a = std::min(a, std::acos(u * v / (u.norm() * v.norm())) * 180 / M_PI);
      }
    return a;
  }
} // namespace

int
main()
{
  const GradedBox box{{0, 0}, {2.0e-3, 0.3e-3}, {200, 30}, {1.6e-3, 0.15e-3}, {2.0e-3, 0.3e-3}, 0.5, 40e-6};
  const SimplexMesh<2> mesh = graded_box_mesh(box);

  unsigned int in_fine = 0;
  for (const Point<2> &x : mesh.vertices)
    in_fine += x[0] >= 1.6e-3 - 1e-12 && x[1] >= 0.15e-3 - 1e-12;
  check(in_fine == 41 * 16, "every lattice node of the fine region is kept", in_fine, 41 * 16, 0);
  check(mesh.vertices.size() == 1165, "particles (lattice: 6231)", mesh.vertices.size(), 1165, 0);
  check(std::abs(mesh.total_measure() - 0.6e-6) < 1e-12 * 0.6e-6, "area = box area", mesh.total_measure(), 0.6e-6,
        1e-12 * 0.6e-6);

  const auto faces = boundary_faces_of(mesh);
  double     length = 0, off_box = 0;
  for (const auto &f : faces)
    {
      const Point<2> &a = mesh.vertices[f.vertices[0]], &b = mesh.vertices[f.vertices[1]];
      length += a.distance(b);
      for (const Point<2> *p : {&a, &b})
        off_box = std::max(off_box, std::min({std::abs((*p)[0]), std::abs((*p)[0] - 2.0e-3), std::abs((*p)[1]),
                                              std::abs((*p)[1] - 0.3e-3)}));
    }
  check(std::abs(length - 4.6e-3) < 1e-12, "boundary length = box perimeter", length, 4.6e-3, 1e-12);
  check(off_box < 1e-15, "boundary faces on the box faces", off_box, 0, 1e-15);

  double longest = 0, min_angle = 180;
  std::vector<double> angles;
  for (unsigned int c = 0; c < mesh.cells.size(); ++c)
    {
      for (unsigned int k = 0; k < 3; ++k)
        longest = std::max(longest, mesh.vertices[mesh.cells[c][k]].distance(mesh.vertices[mesh.cells[c][(k + 1) % 3]]));
      angles.push_back(smallest_angle(mesh, c));
      min_angle = std::min(min_angle, angles.back());
    }
  std::sort(angles.begin(), angles.end());
  check(longest <= std::sqrt(2.0) * 40e-6 * (1 + 1e-12), "longest edge <= diagonal of Maximum spacing", longest,
        std::sqrt(2.0) * 40e-6, 0);
  check(std::abs(min_angle - std::atan(0.25) * 180 / M_PI) < 1e-9, "smallest angle = atan(1/4)", min_angle,
        std::atan(0.25) * 180 / M_PI, 1e-9);
  const double p1 = angles[angles.size() / 100];
  check(p1 >= 26.5, "1st percentile of the smallest angles >= 26.5 deg", p1, 26.5, 0);

  GeometryParameters p = GeometryParameters::box({0, 0}, {2.0e-3, 0.3e-3}, {200, 30});
  p.fine_region     = {1.6e-3, 0.15e-3, 2.0e-3, 0.3e-3};
  p.coarsening_rate = 0.5;
  p.maximum_spacing = 40e-6;
  const SimplexMesh<2> initial = make_initial_mesh<2>(p);
  check(initial.vertices == mesh.vertices && initial.cells.size() == mesh.cells.size(),
        "make_initial_mesh with a Fine region gives the graded mesh", initial.cells.size(), mesh.cells.size(), 0);
  return test_checks::failures == 0 ? 0 : 1;
}
