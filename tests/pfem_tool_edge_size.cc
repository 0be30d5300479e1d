// The minimum element size at the tool's cutting edge (Remeshing/Tool edge
// element size, tool_edge_element_size, Remesher::set_minimum_element_size):
//  (a) the size field of a tool with a 0.02 mm edge and a 0.1 mm minimum
//      size: 2.5 × 0.02 mm within (1 + 4 · 2.5) edge radii of the arc's
//      centre, 0.1 mm beyond; in 3D the same along the whole edge (z plays
//      no part); no field where the global minimum already resolves the edge,
//      with the factor 0, or without refinement;
//  (b) refinement with a local minimum: a block in which every element
//      carries plastic power above TOL and is smaller than the global
//      minimum gets exactly one particle in each element whose centroid lies
//      in the fine zone, and none elsewhere;
//  (c) the short-edge floor follows the local minimum: a cluster of four
//      particles 3 µm apart goes under a 25 µm floor and stays where the
//      local minimum is 5 µm.
#include <pfem_cut/contact/tool_edge_size.h>
#include <pfem_cut/pfem/remesher.h>

#include "pfem_test_utils.h"
#include "test_checks.h"

#include <cmath>
#include <cstdio>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  ToolParameters
  sharp_tool()
  {
    ToolParameters tp;
    tp.rake_angle      = 6 * 3.14159265358979323846 / 180;
    tp.clearance_angle = 7 * 3.14159265358979323846 / 180;
    tp.edge_radius     = 0.02e-3;
    tp.tip_position    = Point<2>(4.11e-3, 1.2e-3);
    return tp;
  }

  RemeshParameters
  refined(double min_size)
  {
    RemeshParameters p;
    p.adaptive_refinement = true;
    p.min_element_size    = min_size;
    p.max_element_size    = 10 * min_size;
    return p;
  }

  // ------------------------------------------------------------ (a)
  template <int dim>
  void
  test_size_field()
  {
    const std::string      D = std::to_string(dim) + "D ";
    const RigidTool<dim>   tool(sharp_tool());
    const RemeshParameters prm  = refined(0.1e-3);
    double                 time = 0;
    const auto             size = tool_edge_element_size(tool, time, prm);
    check(bool(size), D + "field set for a 0.02 mm edge under a 0.1 mm minimum", bool(size), 1, 0);
    if (!size)
      return;
    const double zone = 0.02e-3 * (1 + 4 * 2.5); // 0.22 mm
    // Points at 0.999 and 1.001 zone radii from the arc's centre, in four
    // directions; in 3D at z = 0.7 mm (the edge runs along z).
    const double pi = 3.14159265358979323846;
    for (const double angle : {0.0, 0.5 * pi, pi, 1.25 * pi})
      for (const double f : {0.999, 1.001})
        {
          Point<dim> x = tool.edge_centre(time);
          x[0] += f * zone * std::cos(angle);
          x[1] += f * zone * std::sin(angle);
          if constexpr (dim == 3)
            x[2] = 0.7e-3;
          const double expected = f < 1 ? 0.05e-3 : 0.1e-3;
          check(size(x) == expected,
                D + "size at " + std::to_string(f) + " zone radii, angle " + std::to_string(angle), size(x),
                expected, 0);
        }
    // The zone moves with the tool.
    time               = 1e-4; // 0.33 mm of travel at 3.3333 m/s
    const Point<dim> c = tool.edge_centre(time);
    check(size(c) == 0.05e-3, D + "size at the arc's centre after 0.33 mm of travel", size(c), 0.05e-3, 0);
    Point<dim> old = tool.edge_centre(0);
    check(size(old) == 0.1e-3, D + "size where the arc's centre was at t = 0", size(old), 0.1e-3, 0);

    ToolParameters blunt = sharp_tool();
    blunt.edge_radius    = 0.4e-3;
    const RigidTool<dim> blunt_tool(blunt);
    check(!tool_edge_element_size(blunt_tool, time, prm), D + "no field for a 0.4 mm edge (2.5 r > 0.1 mm)", 0, 0, 0);
    RemeshParameters off = prm;
    off.tool_edge_size_factor = 0;
    check(!tool_edge_element_size(tool, time, off), D + "no field with the factor 0", 0, 0, 0);
    RemeshParameters uniform = prm;
    uniform.adaptive_refinement = false;
    check(!tool_edge_element_size(tool, time, uniform), D + "no field without refinement", 0, 0, 0);
  }

  // ------------------------------------------------------------ (b)
  void
  test_local_refinement()
  {
    const double d    = 1.0 / 16;
    const auto   mesh = pfem_test::block<2>({16, 16}, {1.0, 1.0});
    auto         cloud = make_particle_cloud(mesh, {"pp"});
    for (unsigned int p = 0; p < cloud.size(); ++p)
      cloud.field(p, 0) = 1.0;
    // Every element carries P_K = |K| > TOL; the global minimum (2 d) is
    // above every mean edge, so only the fine zone refines.
    RemeshParameters prm     = refined(2 * d);
    prm.refinement_tolerance = 1e-6;
    prm.coarsening_factor    = 0;
    const Point<2> centre(0.4, 0.55);
    const double   radius = 3 * d;
    const auto     fine   = [&](const Point<2> &x) { return x.distance(centre) <= radius ? 0.5 * d : 2 * d; };

    const auto plain = Remesher<2>(RemeshParameters()).remesh(cloud, 1.0);
    unsigned int in_zone = 0;
    for (const auto &c : plain.mesh.cells)
      {
        Point<2> g;
        for (const unsigned int v : c)
          g += plain.mesh.vertices[v] / 3.0;
        in_zone += g.distance(centre) <= radius;
      }
    const auto global_only = Remesher<2>(prm).remesh(cloud, 1.0, 1, 0);
    check(global_only.report.inserted == 0, "local refinement: none without the field (all below the minimum)",
          global_only.report.inserted, 0, 0);

    Remesher<2> remesher(prm);
    remesher.set_minimum_element_size(fine);
    const auto r = remesher.remesh(cloud, 1.0, 1, 0);
    std::printf("[local refinement] %s\n", r.report.summary().c_str());
    check(r.report.inserted == in_zone && in_zone > 20,
          "local refinement: inserted = elements with their centroid in the zone", r.report.inserted, in_zone, 0);
    double farthest = 0;
    for (unsigned int p = 0; p < r.cloud.size(); ++p)
      if (r.source[p] == numbers::invalid_unsigned_int)
        farthest = std::max(farthest, r.cloud.positions[p].distance(centre));
    check(farthest <= radius, "local refinement: every new particle in the zone", farthest, radius, 0);
    check(std::abs(r.report.relative_change) < 1e-12, "local refinement: area kept", std::abs(r.report.relative_change),
          1e-12, 0);
  }

  // ------------------------------------------------------------ (c)
  void
  test_local_short_edge_floor()
  {
    const double     d = 0.05e-3;
    ParticleCloud<2> cloud;
    for (int j = 0; j <= 10; ++j)
      for (int i = 0; i <= 20; ++i)
        cloud.add_particle(Point<2>(i * d, j * d), 0);
    const double   side = 3e-6;
    const Point<2> cluster(10.3 * d, 5.4 * d);
    for (const auto &o : {Point<2>(0, 0), Point<2>(side, 0), Point<2>(0, side), Point<2>(side, side)})
      cloud.add_particle(cluster + o, 0);
    const double     area = 20 * d * 10 * d;
    RemeshParameters prm  = refined(0.5 * d);

    const auto floored = Remesher<2>(prm).remesh(cloud, area, 0);
    check(floored.report.removed_short_edge == 3, "short-edge floor 25 um: 3 particles of the cluster removed",
          floored.report.removed_short_edge, 3, 0);
    Remesher<2> local(prm);
    local.set_minimum_element_size(
      [&](const Point<2> &x) { return x.distance(cluster) < 2 * d ? 0.1 * d : 0.5 * d; });
    const auto kept = local.remesh(cloud, area, 0);
    check(kept.report.removed_short_edge == 0, "short-edge floor 5 um at the cluster: none removed",
          kept.report.removed_short_edge, 0, 0);
    check(std::abs(kept.report.measure_after - area) < 1e-12 * area, "short-edge floor 5 um: area kept",
          std::abs(kept.report.measure_after - area), 1e-12 * area, 0);
  }
} // namespace

int
main()
{
  test_size_field<2>();
  test_size_field<3>();
  test_local_refinement();
  test_local_short_edge_floor();
  return test_checks::finish();
}
