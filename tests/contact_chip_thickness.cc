// Chip thickness measurement (summary.json "chip_thickness"): a straight
// "chip" of known thickness t lying on the rake face (rake 0° and 10°), meshed
// with triangles, must measure t to round-off; a chip with a gap of air
// between it and the rake face measures its own thickness; with no material
// on the ray the result is NaN (reported as null), and in 3D it is NaN.
#include <pfem_cut/contact/chip_thickness.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

#include <cmath>
#include <cstdio>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  const double pi = 3.14159265358979323846;
  using test_checks::check;

  ToolParameters
  tool_parameters(double rake_deg)
  {
    ToolParameters p;
    p.rake_angle      = rake_deg * pi / 180;
    p.clearance_angle = 5 * pi / 180;
    p.edge_radius     = 0.05e-3;
    p.tip_position    = Point<2>(1e-3, 1.0e-3); // depth 0.4 mm below surface_y = 1.4 mm
    p.velocity        = Tensor<1, 2>({-3.0, 0.0});
    p.outline_length  = 2e-3;
    return p;
  }

  /// A band of thickness `t` on the tool's outer side of the rake face,
  /// at distance `gap` from it, from y = 1.1 mm to 2.6 mm, as triangles.
  void
  make_chip(const RigidTool<2> &tool, double t, double gap, Triangulation<2> &tria)
  {
    Triangulation<2> quads;
    GridGenerator::subdivided_hyper_rectangle(quads, {7, 40}, Point<2>(0, 0), Point<2>(t, 1.5e-3));
    GridGenerator::convert_hypercube_to_simplex_mesh(quads, tria);
    const Tensor<1, 2> n = tool.rake_normal(), a = tool.rake_direction();
    const Point<2>     arc_end = tool.edge_centre(0) + tool.parameters().edge_radius * n;
    // (ξ, η) → rake face point at arc height + η along the face, ξ + gap out.
    const double s0 = (1.1e-3 - arc_end[1]) / a[1];
    GridTools::transform(
      [&](const Point<2> &p) { return Point<2>(arc_end + (s0 + p[1] / a[1]) * a + (gap + p[0]) * n); }, tria);
  }
} // namespace

int
main()
{
  for (const double rake : {0.0, 10.0})
    {
      const RigidTool<2> tool(tool_parameters(rake));
      const std::string  tag = "rake " + std::to_string(int(rake)) + " deg: ";
      for (const double t : {0.3e-3, 0.55e-3})
        {
          Triangulation<2> chip;
          make_chip(tool, t, 0.0, chip);
          const double m = chip_thickness(chip, tool, 0.0, 1.4e-3);
          check(std::abs(m - t) <= 1e-12, tag + "chip on the rake face, t = " + std::to_string(t * 1e3) + " mm", m, t,
                1e-12);
        }
      Triangulation<2> lifted;
      make_chip(tool, 0.4e-3, 0.1e-3, lifted);
      const double m = chip_thickness(lifted, tool, 0.0, 1.4e-3);
      check(std::abs(m - 0.4e-3) <= 1e-12, tag + "chip 0.1 mm off the rake face, t = 0.4 mm", m, 0.4e-3, 1e-12);
    }
  {
    // Material below the free surface only: the ray meets nothing.
    const RigidTool<2> tool(tool_parameters(0));
    Triangulation<2>   block, tri;
    GridGenerator::subdivided_hyper_rectangle(block, {10, 5}, Point<2>(0, 0), Point<2>(0.9e-3, 1.4e-3));
    GridGenerator::convert_hypercube_to_simplex_mesh(block, tri);
    const double m = chip_thickness(tri, tool, 0.0, 1.4e-3);
    check(std::isnan(m), "no chip: NaN", m, std::nan(""), 0);
  }
  return test_checks::finish();
}
