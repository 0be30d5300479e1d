// Remeshing parameters (Sections 3.1, 3.2) and the one-line remesh report.
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/pfem/remesh_parameters.h>

#include <cmath>
#include <sstream>

namespace pfem_cut
{
  void
  RemeshParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Remeshing");
    prm.declare_entry("Interval", "1", Patterns::Integer(0),
                      "Remesh every this many steps (Section 3: every step). 0 = never.");
    prm.declare_entry("Alpha", "1.3", Patterns::Double(),
                      "α-shape factor: a simplex whose circumradius exceeds α·h (h = local mean "
                      "nodal spacing) and that is connected to the outside is removed (Section 3.1). "
                      "Regular simplices have R/h ≈ 0.6–0.7, so α must be ≥ 0.8.");
    prm.declare_entry("Alpha radius", "smallest enclosing", Patterns::Selection("smallest enclosing|circumradius"),
                      "Size of a simplex in the α test: the radius of its smallest enclosing ball "
                      "(= circumradius unless the circumcentre lies outside), or the plain "
                      "circumradius, which also removes flat boundary caps (see doc/pfem.md).");
    prm.declare_entry("Critical length factor", "0.2", Patterns::Double(),
                      "One node of every edge shorter than this times h is removed (Section 3.1).");
    prm.declare_entry("Sliver factor", "0.01", Patterns::Double(),
                      "A simplex whose measure is below this times the regular simplex of edge h is a "
                      "sliver: removed at the boundary, a node removed inside (Section 3.1).");
    prm.declare_entry("Sliver edge removal", "true", Patterns::Bool(),
                      "3D only: a sliver among the simplices that pass the radius test is first "
                      "removed by edge removal (the tetrahedra around one of its edges are "
                      "re-tetrahedralised, same volume, no particle lost); only slivers this cannot "
                      "fix lose a node (doc/pfem.md). false = node removal only (the paper).");
    prm.declare_entry("Obstacle depth factor", "0.1", Patterns::Double(),
                      "With a rigid tool: a Delaunay simplex whose centroid or an edge midpoint lies "
                      "deeper than this times h inside the tool is removed by the α-shape whatever its "
                      "size, so that the particles along a curved tool edge stay on the boundary and in "
                      "contact (doc/pfem.md).");
    prm.declare_entry("Adaptive refinement", "false", Patterns::Bool(),
                      "Insert/remove particles by equidistribution of plastic power (Section 3.2).");
    prm.declare_entry("Refinement tolerance", "1", Patterns::Double(),
                      "TOL: elements whose plastic power ∫σ_y ξ̇ dV exceeds it get a new particle "
                      "[W; W/m in plane strain].");
    prm.declare_entry("Coarsening factor", "0.01", Patterns::Double(),
                      "An interior particle whose cells all have plastic power below this times TOL "
                      "is removed (respecting Maximum element size).");
    prm.declare_entry("Minimum element size", "0", Patterns::Double(),
                      "No refinement of elements whose mean edge length is below this [m]. With "
                      "Adaptive refinement also the floor of h in the short-edge test: one node of an "
                      "edge shorter than Critical length factor times this is removed. Near a sharp "
                      "tool edge the smaller Tool edge element size applies.");
    prm.declare_entry("Tool edge element size", "2.5", Patterns::Double(0),
                      "With Adaptive refinement and a rigid tool: within (1 + 4 f) edge radii of the "
                      "centre of the tool's edge arc, f this value, the minimum element size is the "
                      "smaller of Minimum element size and f times Tool/Edge radius, so that the "
                      "refinement resolves an edge smaller than the elements around it; the cells that "
                      "span an unresolved edge are removed with their area at every remesh "
                      "(doc/failure_classes.md). In edge radii; 0 = Minimum element size everywhere.");
    prm.declare_entry("Maximum element size", "1e30", Patterns::Double(),
                      "No coarsening that would make elements larger than this (mean edge) [m].");
    prm.declare_entry("Insertion rule", "centroid", Patterns::Selection("centroid|circumcenter|longest edge"),
                      "Where a refined element gets its particle. 'circumcenter' falls back to the "
                      "centroid if the circumcentre lies outside the element; 'longest edge' inserts at "
                      "the midpoint (on the surface for boundary edges, with the common tags).");
    prm.declare_entry("Free surface id", "100", Patterns::Integer(0, 255),
                      "Boundary id of new boundary faces whose vertices share no initial boundary id.");
    prm.declare_entry("Maximum volume loss fraction", "0.01", Patterns::Double(),
                      "The remesh (and the step) fails if the area/volume changes by more than this.");
    prm.declare_entry("Preserve material", "true", Patterns::Bool(),
                      "A simplex that fails the alpha test but whose centroid lies inside the previous "
                      "mesh is material that grew (e.g. the stretched back of the chip), not a gap: it "
                      "gets a particle at its centroid instead of being removed. false = the plain "
                      "alpha-shape, which carves such simplices out of the surface (doc/pfem.md).");
    prm.declare_entry("Keep gaps open", "true", Patterns::Bool(),
                      "A simplex that the alpha test keeps but whose centroid lies outside the previous "
                      "mesh bridges a gap between two surfaces (the notch at the chip root, a curled chip "
                      "nearing the workpiece): it is removed, so that the alpha-shape never adds "
                      "material, and surfaces that meet are held apart by contact (doc/pfem.md). false = "
                      "the paper's alpha-shape, which joins surfaces closer than about 2*Alpha*h.");
    prm.declare_entry("Separate pinched surfaces", "true", Patterns::Bool(),
                      "2D: where two surfaces touch at one particle (a curled chip that met the workpiece "
                      "surface), the kept cells around it form two fans and the boundary is not a manifold. "
                      "The fans other than the one with the most previous cells are removed, so that the "
                      "surfaces separate and meet in self-contact instead of being welded at that particle "
                      "(doc/pfem.md). No effect in 3D. false = keep the pinch.");
    prm.declare_entry("Keep material at obstacle", "true", Patterns::Bool(),
                      "With a rigid tool: a previous cell that the Obstacle depth factor test removes is "
                      "material into which the tool ploughed between two particles (the penalty holds "
                      "particles, not edges, out of the tool). Its edges that reach deeper get particles "
                      "on the tool surface, and only the pieces inside the tool go (doc/pfem.md). false = "
                      "the cell is removed with its area (up to 7% of the area over a 2D cut at 0.2 mm and "
                      "5% of the volume of a 3D slice, doc/failure_classes.md).");
    prm.declare_entry("Maximum chord turn", "45", Patterns::Double(0, 180),
                      "Keep material at obstacle: a chord whose two ends see tool surface normals turned "
                      "by more than this [degrees] spans the tool's edge, where the material separates "
                      "into chip and machined surface: it is left to the obstacle test. Along an edge arc "
                      "of radius R a chord of length l turns by l/R (doc/pfem.md, step 7).");
    prm.declare_entry("State transfer", "full", Patterns::Selection("full|increment"),
                      "How the material state (b_e, J, plastic strain, its rate, yield stress, plastic "
                      "power) goes from the Gauss points to the particles at a remesh (Section 3, point "
                      "2). full: the particle takes the smoothed Gauss values (the paper); the smoothing "
                      "diffuses the history a little at every remesh, and over a cut the plastic strain "
                      "spreads into the bulk by many cell sizes, most where cells are coarse. increment: "
                      "the particle keeps its own state and adds the smoothed change since the last "
                      "remesh (as FLIP does in particle-in-cell codes), so that only the step's change is "
                      "smoothed (doc/pfem.md, Transfer).");
    prm.declare_entry("Minimum cells per body", "8", Patterns::Integer(1),
                      "Bodies with fewer cells are flakes: dropped as they form or when a body shrinks "
                      "below this, their area counted in the per-remesh change (a lost body is only one "
                      "whose particles the alpha-shape isolated). A flake of one cell hangs at a vertex of the surface next "
                      "to the tool (4e-12 m² at 0.05 mm particles); counted as a body, a flake that lost "
                      "its last cells at a later remesh stopped the run as a lost body (with 1: the "
                      "0.05 mm cut2d; with 2: three refined runs of the robustness ensemble; "
                      "doc/failure_classes.md).");
    prm.leave_subsection();
  }

  void
  RemeshParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Remeshing");
    interval               = prm.get_integer("Interval");
    alpha                  = prm.get_double("Alpha");
    alpha_radius           = prm.get("Alpha radius") == "circumradius" ? AlphaRadius::circumradius :
                                                                          AlphaRadius::smallest_enclosing;
    critical_length_factor = prm.get_double("Critical length factor");
    sliver_factor          = prm.get_double("Sliver factor");
    sliver_edge_removal    = prm.get_bool("Sliver edge removal");
    obstacle_depth_factor  = prm.get_double("Obstacle depth factor");
    max_chord_turn         = prm.get_double("Maximum chord turn") * numbers::PI / 180.0;
    adaptive_refinement    = prm.get_bool("Adaptive refinement");
    refinement_tolerance   = prm.get_double("Refinement tolerance");
    coarsening_factor      = prm.get_double("Coarsening factor");
    min_element_size       = prm.get_double("Minimum element size");
    max_element_size       = prm.get_double("Maximum element size");
    tool_edge_size_factor  = prm.get_double("Tool edge element size");
    const std::string rule = prm.get("Insertion rule");
    insertion_rule         = rule == "circumcenter" ? InsertionRule::circumcenter :
                             rule == "longest edge" ? InsertionRule::longest_edge :
                                                      InsertionRule::centroid;
    free_surface_id        = prm.get_integer("Free surface id");
    max_measure_change     = prm.get_double("Maximum volume loss fraction");
    keep_gaps_open            = prm.get_bool("Keep gaps open");
    separate_pinches          = prm.get_bool("Separate pinched surfaces");
    keep_material_at_obstacle = prm.get_bool("Keep material at obstacle");
    preserve_material         = prm.get_bool("Preserve material");
    min_cells_per_body     = prm.get_integer("Minimum cells per body");
    state_transfer         = prm.get("State transfer") == "increment" ? StateTransfer::increment : StateTransfer::full;
    prm.leave_subsection();
    check();
  }

  void
  RemeshParameters::check() const
  {
    const std::string s = "Remeshing/";
    require_input(std::isfinite(alpha) && alpha >= 0.8, s + "Alpha",
                  "= " + std::to_string(alpha) +
                    " is too small to keep the block in one piece: even regular simplices have "
                    "circumradius/h ≈ 0.6–0.7; use ≥ 0.8 (default 1.3)");
    require_input(alpha <= 100, s + "Alpha", "= " + std::to_string(alpha) + " is too large to detect any boundary");
    require_input(critical_length_factor >= 0 && critical_length_factor < 0.9, s + "Critical length factor",
                  "must be in [0, 0.9)");
    require_input(sliver_factor >= 0 && sliver_factor < 0.5, s + "Sliver factor", "must be in [0, 0.5)");
    require_input(std::isfinite(obstacle_depth_factor) && obstacle_depth_factor > 0, s + "Obstacle depth factor",
                  "must be > 0 (got " + std::to_string(obstacle_depth_factor) + ")");
    require_input(refinement_tolerance > 0, s + "Refinement tolerance", "TOL must be > 0");
    require_input(coarsening_factor >= 0 && coarsening_factor < 1, s + "Coarsening factor", "must be in [0, 1)");
    require_input(min_element_size >= 0, s + "Minimum element size", "must be ≥ 0");
    require_input(std::isfinite(tool_edge_size_factor) && tool_edge_size_factor >= 0, s + "Tool edge element size",
                  "must be a finite number ≥ 0");
    require_input(max_element_size > min_element_size, s + "Maximum element size",
                  "must exceed Minimum element size (" + std::to_string(min_element_size) + ")");
    require_input(max_measure_change > 0 && max_measure_change < 1, s + "Maximum volume loss fraction",
                  "must be in (0, 1)");
  }

  std::string
  RemeshReport::summary() const
  {
    std::ostringstream o;
    o << (success ? "remesh ok" : "remesh FAILED") << ": particles " << particles_in << " -> " << particles_out
      << " (removed: short edge " << removed_short_edge << ", sliver " << removed_sliver << ", duplicate "
      << removed_duplicate << ", isolated " << removed_isolated << ", coarsening " << removed_coarsening
      << ", small body " << removed_small_body << "; inserted " << inserted
      << (inserted_preserving ? " (" + std::to_string(inserted_preserving) + " preserving material)" : std::string())
      << "), cells " << cells
      << " (alpha removed " << alpha_removed_cells
      << (gap_removed_cells ? ", gap " + std::to_string(gap_removed_cells) : std::string())
      << (pinch_removed_cells ? ", pinch " + std::to_string(pinch_removed_cells) : std::string())
      << (flipped_sliver ? ", slivers flipped " + std::to_string(flipped_sliver) : std::string()) << "), bodies "
      << bodies << (bodies_merged ? " (" + std::to_string(bodies_merged) + " merged)" : std::string())
      << ", measure " << measure_before
      << " -> " << measure_after << " (rel. change " << relative_change << "), " << seconds_total << " s";
    if (!success)
      o << ": " << message;
    return o.str();
  }
} // namespace pfem_cut
