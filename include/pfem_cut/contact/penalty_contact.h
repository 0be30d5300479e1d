#pragma once

#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>

#include <vector>

namespace pfem_cut
{
  /// The contact force law ("subsection Contact").
  struct ContactParameters
  {
    /// ε_N [Pa/m]: contact pressure = ε_N × penetration.
    double penalty = 1e17;
    /// δ [m]: the normal pressure ε_N g²/(2δ) for a penetration g < δ and
    /// ε_N (g − δ/2) beyond, so that it and its slope are continuous at
    /// first touch (0: the plain penalty ε_N g).
    double penalty_smoothing = 1e-7;
    /// Coulomb coefficient μ (0 = frictionless, as in the paper).
    double friction_coefficient = 0.0;
    /// v_ε [m/s] of the regularized Coulomb law
    /// f_T = −μ f_N w/√(|w|² + v_ε²), w the tangential slip velocity.
    double regularization_velocity = 1e-2;
    /// Particles that the α-shape made interior but that lie inside the tool
    /// get the penalty force too, with the contact measure h^(dim−1) (h the
    /// mean cell size) instead of a boundary measure.
    bool   interior_particles = true;
    /// 2D: penalty contact of the workpiece's surfaces with each other
    /// (SelfContact), with the same ε_N.
    bool   self_contact = true;
    /// Self-contact acts from a gap of this times the local boundary spacing
    /// on (the surfaces are held that far apart): a vertex much closer to a
    /// surface lies in the circumcircles of its cells, and the Delaunay
    /// triangulation joins it to them (doc/contact.md).
    double self_contact_distance = 0.25;

    /// The normal pressure of a penetration g > 0 is slope × g_eff, slope
    /// its derivative d/dg: (ε_N g/δ, g/2) below δ, (ε_N, g − δ/2) beyond.
    double effective_penetration(double g, double &slope) const
    {
      if (g < penalty_smoothing)
        {
          slope = penalty * g / penalty_smoothing;
          return 0.5 * g;
        }
      slope = penalty;
      return g - 0.5 * penalty_smoothing;
    }

    static void declare_parameters(ParameterHandler &prm);
    /// Reads and validates (throws InputError naming "Contact/...").
    void parse_parameters(ParameterHandler &prm);
    void validate() const;
  };

  /**
   * One workpiece boundary vertex near the tool: the geometry of contact,
   * independent of any force law, so that the heat exchange with the tool
   * can use the same surface (gap, normal, measure).
   */
  template <int dim>
  struct ContactPoint
  {
    unsigned int   vertex = 0;
    Point<dim>     x;       ///< current position x_n + Δu
    double         gap = 0; ///< signed distance φ (< 0: penetration)
    Tensor<1, dim> normal;  ///< tool's outward normal = ∇φ
    Tensor<2, dim> normal_gradient; ///< ∂n/∂x (non-zero on the edge arc)
    double         measure = 0;     ///< boundary length/area of the vertex
    ToolFeature    feature = ToolFeature::rake_face;
  };

  /**
   * The contact geometry: which boundary vertices (boundary measure > 0) are
   * within `band` of the tool surface (φ < band). Re-evaluated from the
   * positions at every call, so a boundary changed by the α-shape (chip curl,
   * new free surface) is picked up without any bookkeeping.
   */
  template <int dim>
  class ToolContactSurface
  {
  public:
    explicit ToolContactSurface(const RigidTool<dim> &tool) : tool_(tool) {}
    const RigidTool<dim> &tool() const { return tool_; }

    /// Points of x = x_n (+ du if non-null) with φ(x, t) < band. `out` is
    /// cleared and refilled (its capacity is kept: no allocation per call
    /// once warm).
    void detect(const std::vector<Point<dim>>     &x_n,
                const std::vector<Tensor<1, dim>> *du,
                const std::vector<double>         &boundary_measure,
                double                             t,
                double                             band,
                std::vector<ContactPoint<dim>>    &out) const;

  private:
    const RigidTool<dim> &tool_;
  };

  /// What the last contact evaluation found.
  template <int dim>
  struct ContactRecord
  {
    double         time = 0;          ///< t_{n+1}, the tool time of the evaluation
    Tensor<1, dim> force_on_tool;     ///< −Σ f: the workpiece's force on the tool
    Tensor<1, dim> normal_force_on_body;     ///< Σ f_N
    Tensor<1, dim> tangential_force_on_body; ///< Σ f_T (friction)
    double         max_penetration = 0;      ///< max(−φ) over active vertices [m]
    unsigned int   n_active = 0;             ///< vertices with φ < 0
  };

  /**
   * Penalty contact of the workpiece boundary vertices against the rigid
   * tool, the NodalContribution plugged into MixedMechanics::solve_step.
   *
   * At a boundary vertex with penetration g = −φ(x_{n+1}, t_{n+1}) > 0 and
   * boundary measure A, the force on the body is
   *   f = f_N + f_T,  f_N = ε_N A g n,
   *   f_T = −μ |f_N| w / √(w·w + v_ε²),  w = (1 − n⊗n)(Δu/Δt − v_tool),
   * and the exact tangent −∂f/∂x is added to the vertex's diagonal block:
   *   K_N = ε_N A (n⊗n − g H),  H = ∂n/∂x (the arc curvature term),
   *   K_T = μ(−ε_N A t̂⊗n + |f_N| G W), t̂ = w/s, s = √(w·w + v_ε²),
   *   G = (1 − w⊗w/s²)/s,  W = ∂w/∂x = (1 − n⊗n)/Δt − (n·v)H − n⊗(H v).
   * In 2D, A is a length and forces are per unit thickness.
   *
   * assemble() records the force on the tool, the maximum penetration and
   * the active vertices of its last call. MixedMechanics calls it once per
   * Newton iteration and last on the converged state, so after a converged
   * solve_step the record is that of the converged step.
   *
   * Stateless between calls apart from that record (mutable): not
   * thread-safe, one object per solver.
   */
  template <int dim>
  class PenaltyContact : public NodalContribution<dim>
  {
  public:
    PenaltyContact(const RigidTool<dim> &tool, const ContactParameters &parameters);

    void assemble(const std::vector<Point<dim>>     &x_n,
                  const std::vector<Tensor<1, dim>> &du,
                  const std::vector<double>         &boundary_measure,
                  double                             t_n,
                  double                             dt,
                  NodalSystem<dim>                  &system) const override;

    /**
     * The force law at one point: force on the body f and (if k) the
     * tangent k = −∂f/∂x. `relative_velocity` = Δu/Δt − v_tool; dt is only
     * used for the friction tangent (dt ≤ 0: no friction).
     */
    void point_force(const ContactPoint<dim> &p,
                     const Tensor<1, dim>    &relative_velocity,
                     double                   dt,
                     Tensor<1, dim>          &f,
                     Tensor<2, dim>          *k) const;

    const ContactRecord<dim> &record() const { return last; }
    /// Vertices with φ < 0 at the last call (the active set).
    const std::vector<ContactPoint<dim>> &active_points() const { return points; }
    const ToolContactSurface<dim>        &surface() const { return geometry; }
    const RigidTool<dim>                 &tool() const { return geometry.tool(); }
    const ContactParameters              &parameters() const { return prm; }

    /// Cutting force: the force of the tool on the workpiece along the
    /// cutting velocity (positive when the tool does work on the body),
    /// times `scale` (the thickness in 2D to get N).
    double cutting_force(double scale = 1.0) const;
    /// Feed (thrust) force: the force of the tool on the workpiece along
    /// RigidTool::feed_direction() (ẑ × v̂, −y for v = −x), times `scale`.
    double feed_force(double scale = 1.0) const;

  private:
    ToolContactSurface<dim>                geometry;
    ContactParameters                      prm;
    mutable ContactRecord<dim>             last;
    mutable std::vector<ContactPoint<dim>> points;
  };
} // namespace pfem_cut
