#pragma once
// Settings and per-remesh report of the PFEM mesh regeneration
// (Sections 3.1, 3.2); included by remesher.h.

#include <deal.II/base/numbers.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/types.h>

#include <string>

namespace pfem_cut
{
  using namespace dealii;

  /// Settings of the PFEM mesh regeneration ("subsection Remeshing"),
  /// Sections 3.1 and 3.2. Lengths in m, TOL in W (W/m in 2D).
  struct RemeshParameters
  {
    enum class InsertionRule
    {
      centroid,
      circumcenter,
      longest_edge
    };

    /// Remesh every `interval` steps (1 = every step, as in the paper).
    unsigned int interval = 1;
    /// Gauss → particle transfer of the material state (Section 3, point 2):
    /// `full` replaces each particle's state by the smoothed Gauss values (the
    /// paper); `increment` keeps the particle's own state and adds the
    /// smoothed change since the last remesh (transfer::
    /// smooth_increment_to_vertices).
    enum class StateTransfer
    {
      full,
      increment
    };
    StateTransfer state_transfer = StateTransfer::full;
    /// α-shape: a simplex is removed if its circumradius R > α h, with h the
    /// local mean nodal spacing (see doc/pfem.md for h).
    double alpha = 1.3;
    enum class AlphaRadius
    {
      smallest_enclosing,
      circumradius
    };
    /// Which radius R the α test uses (see doc/pfem.md).
    AlphaRadius alpha_radius = AlphaRadius::smallest_enclosing;
    /// One node of every edge shorter than this times h is removed.
    double critical_length_factor = 0.2;
    /// Sliver: measure below this times the regular simplex of edge h.
    double sliver_factor = 0.01;
    /// 3D: try edge removal (re-tetrahedralise the tets around an edge of
    /// the sliver, no particle lost) before removing a node of an interior
    /// sliver. 2D always removes a node.
    bool sliver_edge_removal = true;
    /// h-adaptivity by equidistribution of plastic power (Section 3.2).
    bool   adaptive_refinement = false;
    /// TOL: an element whose plastic power ∫_K σ_y ξ̇ exceeds it is refined.
    double refinement_tolerance = 1.0;
    /// Coarsen around a node whose cells all have plastic power < factor·TOL.
    double coarsening_factor = 0.01;
    /// Element size (mean edge length) bounds for refinement / coarsening.
    double min_element_size = 0.0;
    double max_element_size = 1e30;
    /// With a rigid tool: within (1 + 4 f) edge radii r of the centre of the
    /// tool's edge arc the minimum element size is min(min_element_size, f r),
    /// f this factor (0: min_element_size everywhere). An edge smaller than
    /// the elements around it is cut by the chords from the rake face to the
    /// machined surface, and the obstacle test removes their cells with
    /// their area at every remesh (doc/failure_classes.md).
    double tool_edge_size_factor = 2.5;
    InsertionRule insertion_rule = InsertionRule::centroid;
    /// Id of boundary faces whose vertices share no initial-geometry tag.
    types::boundary_id free_surface_id = 100;
    /// The remesh fails if |measure_after/measure_before − 1| exceeds this.
    double max_measure_change = 0.01;
    /// A simplex that fails the α test but whose centroid lies inside the
    /// previous mesh (ParticleCloud::previous_cells) is material that grew,
    /// not a gap between surfaces: it gets a particle at its centroid instead
    /// of being removed (doc/pfem.md, "Material that grew"). Without it the
    /// uniform 0.15 mm 3D slice loses 2.6% of its volume at the curled chip.
    bool preserve_material = true;
    /// A simplex that the α test keeps but whose centroid lies outside the
    /// previous mesh bridges a gap between two surfaces (the notch at the
    /// chip root, a curled chip nearing the workpiece, coarse particles
    /// facing refined ones): it is removed, so that the α-shape never adds
    /// material; surfaces that meet are held apart by contact (doc/pfem.md,
    /// "Gaps stay open"). false = the paper's α-shape, which joins surfaces
    /// closer than about 2αh.
    bool keep_gaps_open = true;
    /// 2D: where two surfaces touch at one particle (the kept cells around
    /// it form two or more fans), the fans other than the one with the most
    /// previous cells go, so that the surfaces meet in self-contact instead
    /// of being welded at that particle (doc/pfem.md, "Pinches").
    bool separate_pinches = true;
    /// A previous cell that reaches into the obstacle is material into
    /// which the tool ploughed between particles: its deep edges get
    /// particles on the tool surface instead of the cell being removed
    /// (doc/pfem.md, "Material at the tool"). Without it the remeshes cut
    /// up to 7% of the area away at the tool over a coarse 2D cut and 5% of
    /// the volume of the uniform 3D slice (doc/failure_classes.md).
    bool keep_material_at_obstacle = true;
    /// Whether the remesher needs the cells the particles come from.
    bool uses_previous_cells() const { return keep_gaps_open || keep_material_at_obstacle || preserve_material; }
    /// Bodies (connected components) with fewer cells are dropped (counted
    /// as measure loss): a lone cell would make the stiffness singular, and
    /// a flake of a few cells hanging at the surface is no body; counted as
    /// one, its loss at a later remesh stops the run (doc/failure_classes.md).
    unsigned int min_cells_per_body = 8;
    /// A simplex that reaches into a rigid obstacle (the tool) deeper than
    /// this times h is not material: removed by the α-shape (doc/pfem.md).
    double obstacle_depth_factor = 0.1;
    /// Keep material at obstacle: a chord whose ends see tool normals
    /// turned by more than this [rad] spans the tool's edge, where the
    /// material separates into chip and machined surface; it gets no
    /// particles, and the obstacle test removes its cell. 45°.
    double max_chord_turn = dealii::numbers::PI / 4;
    /// Upper bound on the quality-control passes (Section 3.1).
    unsigned int max_quality_iterations = 8;

    static void declare_parameters(ParameterHandler &prm);
    /// Reads and validates; throws InputError naming the parameter.
    void parse_parameters(ParameterHandler &prm);
    /// Validation alone (for parameters set in code).
    void check() const;
  };

  /// What one remesh did: the numbers behind Section 3's steps 3–4 and the
  /// quality control; printed by the time loop and stored in statistics.
  struct RemeshReport
  {
    /// False if the measure changed by more than allowed, a body was lost, or
    /// no mesh could be made; `message` says why. Never ignore it.
    bool        success = true;
    std::string message;

    /// The particle counters are totals over the whole remesh (every
    /// quality-control pass, every insertion): particles_out = particles_in
    /// + inserted − the removed_* counters.
    unsigned int particles_in = 0, particles_out = 0;
    unsigned int removed_duplicate = 0;   ///< coincident with another particle
    unsigned int removed_short_edge = 0;  ///< Section 3.1, critical length
    unsigned int removed_sliver = 0;      ///< Section 3.1, interior slivers
    unsigned int removed_isolated = 0;    ///< in no simplex after the α-shape
    unsigned int removed_coarsening = 0;  ///< Section 3.2
    unsigned int removed_small_body = 0;  ///< particles of dropped bodies
    unsigned int inserted = 0;            ///< Section 3.2, and preserving insertions
    /// Of `inserted`: particles put into grown material simplices that the
    /// α test would have removed (RemeshParameters::preserve_material).
    unsigned int inserted_preserving = 0;
    /// The cell counters describe the final triangulation (the one the mesh
    /// is made of): each quality-control pass triangulates the survivors
    /// again, so a sum over the passes would count the same simplex twice.
    unsigned int delaunay_cells = 0;      ///< finite simplices of the final Delaunay
    /// 3D: interior slivers of the final Delaunay removed by edge removal
    /// (re-tetrahedralising the tets around one of their edges), no particle
    /// lost (doc/pfem.md).
    unsigned int flipped_sliver = 0;
    unsigned int alpha_removed_cells = 0; ///< removed by the α-shape (incl. boundary slivers)
    unsigned int obstacle_removed_cells = 0; ///< of those, reaching into the obstacle
    /// Kept by the α test but in a gap outside the previous mesh
    /// (RemeshParameters::keep_gaps_open).
    unsigned int gap_removed_cells = 0;
    /// Removed where two surfaces touched at one particle (2D,
    /// RemeshParameters::separate_pinches).
    unsigned int pinch_removed_cells = 0;
    unsigned int cells = 0, boundary_faces = 0, bodies = 0;
    /// Bodies that joined another one (fewer bodies than before, with no
    /// particle dropped: a separated fragment that touched the body again).
    unsigned int bodies_merged = 0;
    unsigned int quality_iterations = 0;
    double       measure_before = 0, measure_after = 0, relative_change = 0;
    double       min_cell_measure = 0;  ///< smallest cell measure emitted
    double       seconds_delaunay = 0, seconds_alpha = 0, seconds_total = 0;

    /// One line for the log.
    std::string summary() const;
  };
} // namespace pfem_cut
