#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <string>
#include <utility>
#include <vector>

namespace pfem_cut
{
  using namespace dealii;

  /**
   * Geometry and motion of the rigid cutting tool ("subsection Tool").
   *
   * Conventions (doc/contact.md has a figure):
   *  - The profile lives in the x–y plane; in 3D it is extruded along z
   *    (the tool is infinitely long in z, plane-strain cutting).
   *  - The workpiece lies at smaller x, the tool behind it at larger x; the
   *    tool cuts by moving in −x. The tool occupies the region above the
   *    flank (clearance) face and behind the rake face: a convex wedge whose
   *    corner is rounded by the cutting edge (a circular arc, tangent to
   *    both faces).
   *  - Rake angle γ: angle of the rake face from the y axis, positive when
   *    the face leans back (towards +x) as it rises, the usual sign.
   *  - Clearance angle α: angle of the flank face from the x axis, rising
   *    towards +x (behind the edge); α ≥ 0.
   *  - Wedge angle β = 90° − γ − α must be positive, or the two faces would
   *    cross and the tool would self-intersect.
   *  - Tip position: the lowest point of the tool, i.e. the point of the edge
   *    arc whose outward normal is −y. It sets the cutting depth
   *    (depth = workpiece top − tip y). For γ ≥ 0 the front of the tool is
   *    at x = tip x − edge radius (the point of the arc with normal −x).
   *  - Flank length L_f: length of the straight flank face from the end of
   *    the edge arc. 0 = unbounded (a half-infinite wedge). A finite L_f makes
   *    the tool a blade: a back face parallel to the rake face closes it, and
   *    the corner between flank and back face is rounded with the edge radius
   *    (the tool is then the Minkowski sum of a strip of width
   *    L_f·sin β above the flank line with the edge disk).
   *  - The tool translates with a constant velocity: tip(t) = tip(0) + v t.
   * Angles are read in degrees and stored in radians; lengths in m.
   */
  struct ToolParameters
  {
    double              rake_angle      = 0.0; ///< γ [rad]
    double              clearance_angle = 0.0; ///< α [rad]
    double              edge_radius     = 0.4e-3;
    double              flank_length    = 0.0; ///< L_f [m]; 0 = unbounded
    Point<2>            tip_position    = Point<2>(4.11e-3, 1.2e-3);
    Tensor<1, 2>        velocity; ///< [m/s]; default (−3.3333, 0), the paper's 3333.3 mm/s
    /// Length of each face drawn in the output, from the end of the arc.
    double              outline_length  = 1.5e-3;

    ToolParameters() { velocity[0] = -3.3333; }

    static void declare_parameters(ParameterHandler &prm);
    /// Reads and validates (throws InputError naming "Tool/...").
    void parse_parameters(ParameterHandler &prm);
    /// Throws InputError for a degenerate or self-intersecting tool.
    void validate() const;
  };

  /// Which part of the tool surface is nearest to a point.
  enum class ToolFeature
  {
    rake_face,
    cutting_edge,
    flank_face,
    back_edge, ///< the rounded corner between flank and back face (finite L_f)
    back_face  ///< parallel to the rake face, behind it (finite L_f)
  };

  /**
   * The exact signed distance φ to the tool surface at one point (negative
   * inside the tool), the outward unit normal n = ∇φ, and its gradient
   * H = ∂n/∂x = ∇∇φ, which is zero on the faces and (1 − n⊗n)/ρ on the
   * edge arc (ρ the distance to the arc centre): the curvature term of the
   * consistent contact tangent.
   */
  template <int dim>
  struct ToolDistance
  {
    double         distance = 0;
    Tensor<1, dim> normal;
    Tensor<2, dim> normal_gradient;
    ToolFeature    feature = ToolFeature::rake_face;
  };

  /**
   * The rigid tool of Section 5.1: two straight lines joined tangentially by a
   * circular arc. The rounded wedge is the Minkowski sum of a sharp wedge
   * (vertex at the arc centre c) with a disk of the edge radius r, so
   * φ = d_W(x) − r with d_W the exact signed distance to the sharp convex
   * wedge: exact everywhere, not only near the surface. With a finite flank
   * length the sharp core is the wedge cut by the back line (still convex),
   * and the same construction holds.
   */
  template <int dim>
  class RigidTool
  {
  public:
    /// Validates the parameters (InputError).
    explicit RigidTool(const ToolParameters &parameters);

    const ToolParameters &parameters() const { return prm; }

    /// Tip (lowest point of the tool) at time t; z = 0 in 3D.
    Point<dim> position(double t) const;
    /// Constant translation velocity (z component 0 in 3D).
    Tensor<1, dim> velocity() const { return v; }
    /// Unit vector along the cutting velocity.
    Tensor<1, dim> cutting_direction() const { return e_cut; }
    /// In-plane unit normal to the velocity, ẑ × v̂: for v = −x it is −y,
    /// pointing into the workpiece (a positive feed force pushes the body
    /// down, i.e. the tool is pushed up).
    Tensor<1, dim> feed_direction() const { return e_feed; }
    /// Centre of the edge arc at time t.
    Point<dim> edge_centre(double t) const;
    /// Wedge angle β = 90° − γ − α [rad].
    double wedge_angle() const;
    /// In-plane outward unit normal of the rake face, and its direction away
    /// from the edge (rising).
    Tensor<1, 2> rake_normal() const { return n_rake; }
    Tensor<1, 2> rake_direction() const { return t_rake; }

    /// Signed distance, normal and normal gradient at x, tool at time t.
    ToolDistance<dim> distance(const Point<dim> &x, double t) const;
    /// Signed distance only (cheaper: no normal gradient).
    double signed_distance(const Point<dim> &x, double t) const;

    /// Smallest x of the tool among its points with y ≤ y_max, at time t:
    /// where the front of the tool is in a band (to place it clear of a face).
    double front_x(double y_max, double t) const;

    /**
     * Throws InputError("Tool/Tip position", ...) if the tool at t = 0
     * overlaps the workpiece: a point of `workpiece` (its particles, and
     * points on its surface: surface_sample) with φ < min_gap, or a tip
     * below the lowest point (cutting depth larger than the block), or a tip
     * above the highest point (the tool would cut nothing).
     */
    void check_clear_of(const std::vector<Point<dim>> &workpiece, double min_gap = 0.0) const;

    /// The in-plane outline at time t as a polyline: flank face end → flank
    /// face → edge arc (n_arc segments) → rake face → rake face end; with a
    /// finite flank it starts at the back face's top and runs down it and
    /// round the back corner (n_arc segments) to the flank face.
    std::vector<Point<2>> outline(double t, unsigned int n_arc = 32) const;

    /**
     * Writes the outline at time t as a VTU file: a polyline in 2D; in 3D the
     * outline extruded between z0 and z1 as quadrilaterals (a polyline at z0
     * if z1 == z0).
     */
    void write_vtu(const std::string &filename, double t, double z0 = 0, double z1 = 0) const;

  private:
    ToolParameters prm;
    // Unit vectors of the profile (in-plane): outward normals and the
    // directions of the faces away from the edge.
    Tensor<1, 2>   n_rake, t_rake, n_flank, t_flank;
    Tensor<1, dim> v, e_cut, e_feed;
    double         theta_flank = 0, theta_rake = 0; // normal angles at the arc ends
  };

  /**
   * A time series of tool outlines for ParaView: `write(step, t)` writes
   * `<directory>/tool-<step, 5 digits>.vtu` and rewrites `<directory>/tool.pvd`.
   */
  template <int dim>
  class ToolOutput
  {
  public:
    ToolOutput(const RigidTool<dim> &tool, const std::string &directory, double z0 = 0, double z1 = 0);
    /// Returns the file name written (relative to the directory).
    std::string write(unsigned int step, double t);
    /// The (time, file) records of tool.pvd so far, and their continuation
    /// after a restart (a checkpoint stores them).
    const std::vector<std::pair<double, std::string>> &series() const { return records; }
    void restore_series(std::vector<std::pair<double, std::string>> r) { records = std::move(r); }

  private:
    const RigidTool<dim>                      &tool;
    std::string                                directory;
    double                                     z0, z1;
    std::vector<std::pair<double, std::string>> records;
  };
} // namespace pfem_cut
