// Remeshes that ended cuts, replayed on the remesher alone. Each case in
// tests/data is the failed_remesh.txt that a run wrote (the particle cloud
// before the remesh, with its fields and previous cells); the test runs the
// remesher with the run's Remeshing parameters, shows that the failure is
// reproduced with the cause switched back on, and that the code as it is
// keeps the area.
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/core/simulator.h>
#include <pfem_cut/pfem/face_adjacency.h>
#include <pfem_cut/pfem/particle_cloud_io.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/pfem/transfer.h>

#include "test_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  /// The bodies of the previous mesh that have at least `min_cells` cells:
  /// what the remesh that made it reported as bodies.
  unsigned int
  previous_bodies(const ParticleCloud<2> &cloud, unsigned int min_cells)
  {
    std::vector<std::array<unsigned int, 3>> cells(cloud.previous_cells.size() / 3);
    for (unsigned int c = 0; c < cells.size(); ++c)
      for (unsigned int v = 0; v < 3; ++v)
        cells[c][v] = cloud.previous_cells[3 * c + v];
    std::vector<unsigned int> component;
    const auto sizes = remeshing::label_components<2>(remeshing::face_neighbours<2>(cells),
                                                      std::vector<char>(cells.size(), 1), component);
    return std::count_if(sizes.begin(), sizes.end(), [min_cells](unsigned int s) { return s >= min_cells; });
  }

  /// `bodies_before`: the run's count (the file's header) if 0.
  template <int dim = 2>
  RemeshResult<dim>
  replay(const std::string &file, const RemeshParameters &parameters, unsigned int bodies_before = 0,
         const std::function<double(const Point<dim> &)> &obstacle = {})
  {
    std::map<std::string, std::string> context;
    const ParticleCloud<dim>           cloud =
      read_particle_cloud<dim>(std::string(PFEM_CUT_SOURCE_DIR) + "/tests/data/" + file, context);
    if (bodies_before == 0)
      bodies_before = std::stoul(context.at("bodies before"));
    else if constexpr (dim == 2)
      bodies_before = previous_bodies(cloud, parameters.min_cells_per_body);
    Remesher<dim> remesher(parameters);
    if (obstacle)
      remesher.set_obstacle(obstacle);
    const auto result = remesher.remesh(cloud, std::stod(context.at("measure before")), bodies_before,
                                        transfer::plastic_power_field(cloud));
    std::printf("[%s] %s\n", file.c_str(), result.report.summary().c_str());
    return result;
  }

  /// The checks of a case that the gap rule fixes: success, the area kept,
  /// gap cells removed within [lo, hi].
  void
  check_kept_open(const std::string &name, const RemeshResult<2> &open, unsigned int lo, unsigned int hi,
                  double area_tolerance = 1e-9)
  {
    check(open.report.success, name + ", gaps kept open: remesh succeeds", open.report.success, 1, 0);
    check(std::abs(open.report.relative_change) < area_tolerance, name + ", gaps kept open: |area change|",
          std::abs(open.report.relative_change), 0, area_tolerance);
    check(open.report.gap_removed_cells >= lo && open.report.gap_removed_cells <= hi,
          name + ", gaps kept open: gap cells removed (" + std::to_string(lo) + ".." + std::to_string(hi) + ")",
          open.report.gap_removed_cells, lo, hi - lo);
  }

  /// Boundary vertices of `mesh` on more than two boundary edges: pinches,
  /// where two surfaces touch at one particle.
  unsigned int
  pinched_vertices(const SimplexMesh<2> &mesh)
  {
    std::vector<unsigned int> edges(mesh.vertices.size(), 0);
    for (const auto &face : mesh.boundary_faces)
      for (const unsigned int v : face.vertices)
        ++edges[v];
    return std::count_if(edges.begin(), edges.end(), [](unsigned int e) { return e > 2; });
  }

  /// prm/cut2d.prm at h = 0.2 mm with TOL refinement (TOL 20 kW/m, element
  /// sizes 0.1–0.4 mm), before the remesh of step 242: the α-shape filled
  /// the notch between the refined chip's back and the coarse workpiece
  /// surface with simplices whose h_K is the coarse spacing, +1.27% of the
  /// area, and the run stopped. Keep gaps open removes those simplices.
  void
  coarse_fine_notch()
  {
    RemeshParameters p;
    p.adaptive_refinement  = true;
    p.refinement_tolerance = 20000;
    p.min_element_size     = 0.1e-3;
    p.max_element_size     = 0.4e-3;
    p.keep_gaps_open       = false;
    const auto bridged     = replay("coarse_fine_notch_2d.txt", p);
    check(!bridged.report.success && bridged.report.relative_change > 0.01,
          "notch, gaps bridged (the paper's alpha-shape): area gain > 1%", bridged.report.relative_change, 0.0127,
          1e-3);
    p.keep_gaps_open = true;
    const auto open  = replay("coarse_fine_notch_2d.txt", p);
    // 2e-5: with refinement the short-edge test removes two particles of
    // edges below 0.2 times the minimum element size (1e-5 of the area).
    check_kept_open("notch", open, 1, 20, 2e-5);
    check(open.report.bodies == 1, "notch, gaps kept open: one body", open.report.bodies, 1, 0);
  }

  /// The sharp tool's 0.3 mm cut of prm/cut2d_rake6.prm: the curled chip
  /// closes on the workpiece's top surface, and the α-shape bridged the gap
  /// (+2.2% of the area with the tool, 2.26% here without it; the run
  /// stopped at 92% of its travel). Keep gaps
  /// open leaves the gap to the self-contact.
  void
  curled_chip_closing()
  {
    RemeshParameters p;
    p.keep_gaps_open   = false;
    const auto bridged = replay("curled_chip_closing_2d.txt", p);
    check(!bridged.report.success && bridged.report.relative_change > 0.01,
          "curled chip, gaps bridged: area gain > 1%", bridged.report.relative_change, 0.0221, 1e-3);
    p.keep_gaps_open = true;
    const auto open  = replay("curled_chip_closing_2d.txt", p);
    check_kept_open("curled chip", open, 10, 60);
  }

  /// cut2d at 0.05 mm particles (cropped to the chip root, 0.5 × 0.45 mm):
  /// one cell of 4e-12 m², attached to the surface at a vertex next to the
  /// tool, was a body of its own; the α-shape then isolated one of its
  /// particles and the run stopped ("a body was lost"). Counted only from
  /// two cells on (Minimum cells per body = 2), the flake is no body, and
  /// the same remesh succeeds with the area kept to 3e-5 (the flake and the
  /// α-shape's usual trim). The flake hangs on two pinched vertices; with
  /// Separate pinched surfaces (the default) the three cells of the smaller
  /// fans go as well, 2.5e-10 m² (4e-5 of the scene's area).
  void
  one_cell_flake()
  {
    RemeshParameters p;
    p.separate_pinches   = false;
    p.min_cells_per_body = 1;
    const auto counted   = replay("one_cell_flake_2d.txt", p, 1);
    check(!counted.report.success && counted.report.message.find("a body was lost") != std::string::npos,
          "flake counted as a body (Minimum cells per body = 1): a body was lost", counted.report.success, 0, 0);
    p.min_cells_per_body = 2;
    const auto dropped   = replay("one_cell_flake_2d.txt", p, 1);
    check(dropped.report.success && dropped.report.bodies == 1,
          "flake below Minimum cells per body = 2: remesh succeeds, one body", dropped.report.bodies, 1, 0);
    check(std::abs(dropped.report.relative_change) < 1e-4, "flake below the minimum: |area change| < 1e-4",
          dropped.report.relative_change, 0, 1e-4);
    p.separate_pinches  = true;
    const auto separated = replay("one_cell_flake_2d.txt", p, 1);
    check(separated.report.success && separated.report.bodies == 1 && pinched_vertices(separated.mesh) == 0,
          "flake, pinches separated: remesh succeeds, one body, no pinch", separated.report.bodies, 1, 0);
    const double lost = separated.report.measure_before - separated.report.measure_after;
    check(lost > 0 && lost < 4e-10, "flake, pinches separated: area removed < 4e-10 m^2", lost, 2.5e-10, 1.5e-10);
  }
  /// cut2d at 0.075 mm with TOL refinement (20 kW/m, 0.0375–0.15 mm; jitter
  /// seed 1), the remesh of step 442, cropped to 0.25 mm around the tip of
  /// the slit between the curled chip and the workpiece surface: the kept
  /// cells there meet the surface at one particle in two fans, welding the
  /// chip to the surface (±4 GPa of pressure at the pinch and its
  /// neighbour; Newton stalled there at the minimum Δt and the run
  /// stopped). Separate pinched surfaces removes the chip's fan: the
  /// boundary is a manifold again, for 6.3e-10 m² (1e-4 of the scene's
  /// area).
  void
  curled_chip_pinch()
  {
    RemeshParameters p;
    p.adaptive_refinement  = true;
    p.refinement_tolerance = 20000;
    p.min_element_size     = 0.0375e-3;
    p.max_element_size     = 0.15e-3;
    p.separate_pinches     = false;
    const auto pinched     = replay("curled_chip_pinch_2d.txt", p);
    check(pinched.report.success && pinched_vertices(pinched.mesh) == 1,
          "curled chip pinch, rule off: one pinched boundary vertex", pinched_vertices(pinched.mesh), 1, 0);
    p.separate_pinches   = true;
    const auto separated = replay("curled_chip_pinch_2d.txt", p);
    check(separated.report.success, "curled chip pinch, rule on: remesh succeeds", separated.report.success, 1, 0);
    check(pinched_vertices(separated.mesh) == 0, "curled chip pinch, rule on: no pinched vertex",
          pinched_vertices(separated.mesh), 0, 0);
    check(separated.report.pinch_removed_cells >= 1 && separated.report.pinch_removed_cells <= 4,
          "curled chip pinch, rule on: cells removed (1..4)", separated.report.pinch_removed_cells, 1, 3);
    const double lost = separated.report.measure_before - separated.report.measure_after;
    check(lost > 0 && lost < 1e-9, "curled chip pinch, rule on: area removed < 1e-9 m^2", lost, 6.3e-10, 3.7e-10);
    check(separated.report.bodies == 1, "curled chip pinch, rule on: one body", separated.report.bodies, 1, 0);
  }

  /// The refined prm/cut3d.prm (jitter seed 1) before the remesh of step
  /// 222, with the scene's Remeshing parameters and tool. One particle of the block's front x face has come
  /// 0.6 um off the slice's back plane z = 0.3 mm and makes flat slivers
  /// with the plane's particles; it, and only it, goes (node_removal.cc,
  /// flat boundary slivers). The other slivers it belongs to, whose other
  /// three vertices share the front face's tag, lie flat because all four
  /// vertices lie in the plane: their plane vertices must stay (removing
  /// them left coarse cells to the alpha-shape, 1.3% of the volume).
  void
  slice_side_plane()
  {
    ParameterHandler prm;
    declare_all_parameters(prm);
    prm.parse_input(std::string(PFEM_CUT_SOURCE_DIR) + "/prm/cut3d.prm", "", true);
    RemeshParameters p;
    p.parse_parameters(prm);
    ToolParameters tool_parameters;
    tool_parameters.parse_parameters(prm);
    const RigidTool<3> tool(tool_parameters);
    const double       time = 2.9393e-4; // the file's header
    const auto         r    = replay<3>("slice_side_plane_3d.txt", p, 0,
                                        [&](const Point<3> &x) { return tool.signed_distance(x, time); });
    check(r.report.success, "slice side plane: remesh succeeds", r.report.success, 1, 0);
    check(r.report.removed_sliver == 1, "slice side plane: one particle removed for a sliver", r.report.removed_sliver,
          1, 0);
    check(std::abs(r.report.relative_change) < 2e-4, "slice side plane: |volume change|",
          std::abs(r.report.relative_change), 0, 2e-4);
    unsigned int off_plane = 0;
    for (const auto &x : r.cloud.positions)
      off_plane += (x[2] > 0.3e-3 + 1e-9 || x[2] < -1e-9);
    check(off_plane == 0, "slice side plane: particles off the slice", off_plane, 0, 0);
  }
} // namespace

int
main()
{
  coarse_fine_notch();
  curled_chip_closing();
  one_cell_flake();
  curled_chip_pinch();
  slice_side_plane();
  return test_checks::finish();
}
