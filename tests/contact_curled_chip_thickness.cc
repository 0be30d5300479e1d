// Chip thickness of a curled chip (summary.json "chip_thickness"), on the
// stored snapshot tests/data/curled_chip_2d.csv: prm/cut2d_rake6.prm with a
// 0.3 mm cut, 0.05 mm particles, after 1.92 mm of tool travel; the chip has
// curled by about 180° away from the rake face, and its free end (the chip
// of the tool's entry) thins to nothing. The normal to the rake face one
// uncut thickness above the surface enters the chip's root and runs inside
// the curl, just above its inner side, to the free end: measured along it,
// the chip is 1.11 mm thick.
//
// Independent measurement, by hand from the boundary vertices of the
// snapshot (x, y in mm), five cross-sections from the root towards the
// free end, each from a point of the rake side (outer) to the point of the
// back side (inner) across from it:
//   (1.799, 2.183)-(1.381, 1.991) 0.460   (1.501, 2.496)-(1.329, 2.107) 0.425
//   (1.207, 2.547)-(1.184, 2.129) 0.419   (0.973, 2.490)-(1.054, 2.100) 0.398
//   (0.860, 2.406)-(1.002, 2.079) 0.357
// The chip is 0.40–0.46 mm thick along its curl and thins below 0.36 mm
// only in its last 0.35 mm (the chip of the tool's entry). The first three
// sections lie in the root half of the chip, which chip_thickness measures
// (the rake side is 1.68 mm long, its root half ends near (1.28, 2.55)):
// mean 0.435 mm. Asserted: 0.43 ± 0.03 mm, and the compression ratio
// t_c / 0.3 mm accordingly.
#include <pfem_cut/contact/chip_thickness.h>
#include <pfem_cut/geometry/simplex_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  const double pi = 3.14159265358979323846;

  /// The x,y and v0,v1,v2 lines of the snapshot.
  SimplexMesh<2>
  read_snapshot(const std::string &path)
  {
    std::ifstream in(path);
    AssertThrow(in, ExcMessage("cannot read " + path));
    SimplexMesh<2> mesh;
    std::string    line;
    bool           cells = false;
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#' || line[0] == 'x' || line[0] == 'v')
          {
            cells = cells || (!line.empty() && line[0] == 'v');
            continue;
          }
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream row(line);
        if (cells)
          {
            std::array<unsigned int, 3> c;
            row >> c[0] >> c[1] >> c[2];
            mesh.cells.push_back(c);
          }
        else
          {
            double x, y;
            row >> x >> y;
            mesh.vertices.emplace_back(x, y);
          }
      }
    mesh.orient_positively();
    mesh.boundary_faces = boundary_faces_of(mesh);
    return mesh;
  }
} // namespace

int
main()
{
  Triangulation<2> tria;
  build_triangulation(read_snapshot(std::string(PFEM_CUT_SOURCE_DIR) + "/tests/data/curled_chip_2d.csv"), tria);

  // The tool of the snapshot, at t = 0 where it stands then.
  ToolParameters p;
  p.rake_angle      = 6 * pi / 180;
  p.clearance_angle = 0;
  p.edge_radius     = 0.02e-3;
  p.tip_position    = Point<2>(1.8198317e-3, 1.5e-3);
  p.velocity        = Tensor<1, 2>({-3.3333, 0.0});
  const RigidTool<2> tool(p);
  const double       surface_y = 1.8e-3, uncut = 0.3e-3;

  const double t_c = chip_thickness(tria, tool, 0.0, surface_y);
  test_checks::check(std::abs(t_c - 0.43e-3) <= 0.03e-3, "curled chip: thickness (m), hand-measured 0.43 mm",
                     t_c, 0.43e-3, 0.03e-3);
  test_checks::check(std::abs(t_c / uncut - 0.43 / 0.3) <= 0.03 / 0.3, "curled chip: compression ratio",
                     t_c / uncut, 0.43 / 0.3, 0.03 / 0.3);
  return test_checks::finish();
}
