#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/base/input_error.h>

#include <deal.II/base/symmetric_tensor.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    std::string
    to_string(double x)
    {
      std::ostringstream s;
      s << std::setprecision(6) << x;
      return s.str();
    }
  } // namespace

  void
  ContactParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    prm.declare_entry("Penalty", "1e17", Patterns::Double(),
                      "Normal penalty ε_N [Pa/m] > 0: contact pressure = ε_N × penetration. Choose "
                      "ε_N ≈ (10..1000) E / h (h the boundary particle spacing); the penetration is "
                      "then ≈ p/ε_N. See doc/contact.md for the measured penetration table.");
    prm.declare_entry("Penalty smoothing", "1e-7", Patterns::Double(),
                      "δ [m] >= 0: the contact pressure rises as ε_N g²/(2δ) over the first δ of "
                      "penetration g and as ε_N (g − δ/2) beyond, so that the force and its slope are "
                      "continuous at first touch and Newton does not cycle on a vertex that touches "
                      "the tool (0: the plain penalty ε_N g; doc/contact.md).");
    prm.declare_entry("Friction coefficient", "0", Patterns::Double(),
                      "Coulomb coefficient μ >= 0 of tool–workpiece friction (0: frictionless, as in "
                      "the paper).");
    prm.declare_entry("Regularization velocity", "1e-2", Patterns::Double(),
                      "v_ε [m/s] > 0 of the regularized Coulomb law f_T = -μ f_N w/sqrt(|w|^2+v_ε^2), w "
                      "the tangential slip velocity. Small against the cutting speed.");
    prm.declare_entry("Interior particles", "true", Patterns::Bool(),
                      "Also push out of the tool the particles that the α-shape classified as interior "
                      "while they lie inside the tool, with the contact measure h^(dim-1) (h the mean cell "
                      "size) in place of a boundary measure. Such a particle is an α-shape artefact at the "
                      "edge (the boundary passes between it and the tool surface); without a force it is "
                      "dragged along inside the tool and Newton stalls at any Δt (doc/contact.md).");
    prm.declare_entry("Self contact", "true", Patterns::Bool(),
                      "2D: penalty contact of the workpiece with itself, node to segment with the same "
                      "Penalty, so that a curled chip closing on the workpiece surface slides on it instead "
                      "of passing through (the alpha-shape keeps the gap open: Remeshing/Keep gaps open). "
                      "2D only: in 3D the parameter has no effect (doc/contact.md).");
    prm.declare_entry("Self contact distance", "0.25", Patterns::Double(0),
                      "2D: self-contact acts where a boundary vertex comes closer to a boundary segment "
                      "than this times the local boundary spacing (interpolated along the segment from "
                      "the boundary lengths of its ends), and holds it that far from it. A vertex of "
                      "one surface that comes much closer to another lies inside the circumcircles of "
                      "that surface's cells (they reach 0.21-0.29 of the spacing beyond it), and the "
                      "Delaunay triangulation joins it to them: the surfaces weld (doc/contact.md). "
                      "Below 0.5: the matrix couples a vertex with the segments within half their "
                      "length.");
    prm.leave_subsection();
  }

  void
  ContactParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    penalty                 = prm.get_double("Penalty");
    penalty_smoothing       = prm.get_double("Penalty smoothing");
    friction_coefficient    = prm.get_double("Friction coefficient");
    regularization_velocity = prm.get_double("Regularization velocity");
    interior_particles      = prm.get_bool("Interior particles");
    self_contact            = prm.get_bool("Self contact");
    self_contact_distance   = prm.get_double("Self contact distance");
    prm.leave_subsection();
    validate();
  }

  void
  ContactParameters::validate() const
  {
    require_input(std::isfinite(penalty) && penalty > 0, "Contact/Penalty",
                  "must be positive (got " + to_string(penalty) +
                    " Pa/m): the contact pressure is penalty × penetration");
    require_input(std::isfinite(penalty_smoothing) && penalty_smoothing >= 0, "Contact/Penalty smoothing",
                  "must be >= 0 (got " + to_string(penalty_smoothing) + " m)");
    require_input(std::isfinite(friction_coefficient) && friction_coefficient >= 0, "Contact/Friction coefficient",
                  "must be >= 0 (got " + to_string(friction_coefficient) + ")");
    require_input(std::isfinite(regularization_velocity) && regularization_velocity > 0,
                  "Contact/Regularization velocity",
                  "must be positive (got " + to_string(regularization_velocity) + " m/s)");
    require_input(std::isfinite(self_contact_distance) && self_contact_distance >= 0 && self_contact_distance < 0.5,
                  "Contact/Self contact distance",
                  "must be in [0, 0.5) (got " + to_string(self_contact_distance) + ")");
  }

  template <int dim>
  void
  ToolContactSurface<dim>::detect(const std::vector<Point<dim>>     &x_n,
                                  const std::vector<Tensor<1, dim>> *du,
                                  const std::vector<double>         &boundary_measure,
                                  double                             t,
                                  double                             band,
                                  std::vector<ContactPoint<dim>>    &out) const
  {
    out.clear();
    const unsigned int n = std::min<std::size_t>(x_n.size(), boundary_measure.size());
    // The exact distance costs a few flops per vertex: no spatial search is
    // worth its upkeep for the 10^3–10^5 vertices of a cutting scene.
    for (unsigned int v = 0; v < n; ++v)
      {
        if (!(boundary_measure[v] > 0))
          continue; // interior vertex: not on the current (α-shape) boundary
        Point<dim> x = x_n[v];
        if (du)
          x += (*du)[v];
        const ToolDistance<dim> d = tool_.distance(x, t);
        if (!(d.distance < band))
          continue;
        ContactPoint<dim> p;
        p.vertex          = v;
        p.x               = x;
        p.gap             = d.distance;
        p.normal          = d.normal;
        p.normal_gradient = d.normal_gradient;
        p.measure         = boundary_measure[v];
        p.feature         = d.feature;
        out.push_back(p);
      }
  }

  template <int dim>
  PenaltyContact<dim>::PenaltyContact(const RigidTool<dim> &tool, const ContactParameters &parameters)
    : geometry(tool)
    , prm(parameters)
  {
    prm.validate();
  }

  template <int dim>
  void
  PenaltyContact<dim>::point_force(const ContactPoint<dim> &p,
                                   const Tensor<1, dim>    &vel,
                                   double                   dt,
                                   Tensor<1, dim>          &f,
                                   Tensor<2, dim>          *k) const
  {
    f = 0;
    if (k)
      *k = 0;
    const double g = -p.gap;
    if (!(g > 0))
      return;
    double                slope;
    const double          g_eff = prm.effective_penetration(g, slope);
    const double          eA    = slope * p.measure; // ∂fn/∂g
    const double          fn    = eA * g_eff;
    const Tensor<1, dim> &n     = p.normal;
    const Tensor<2, dim> &H     = p.normal_gradient;
    f = fn * n;
    if (k)
      // −∂(fn n)/∂x with ∂g/∂x = −n and ∂n/∂x = H.
      *k = eA * (outer_product(n, n) - g_eff * H);

    const double mu = prm.friction_coefficient;
    if (mu > 0 && dt > 0)
      {
        const double         vn = n * vel;
        const Tensor<1, dim> w  = vel - vn * n; // tangential slip velocity
        const double         ve = prm.regularization_velocity;
        const double         s  = std::sqrt(w * w + ve * ve);
        const Tensor<1, dim> th = w / s;
        f -= mu * fn * th;
        if (k)
          {
            // K_T = −∂f_T/∂x = μ(th ⊗ ∂fn/∂x + fn G W), ∂fn/∂x = −ε A n.
            const Tensor<2, dim> I = unit_symmetric_tensor<dim>();
            const Tensor<2, dim> P = I - outer_product(n, n);
            const Tensor<2, dim> G = (I - outer_product(w, w) / (s * s)) / s;
            const Tensor<2, dim> W = P / dt - vn * H - outer_product(n, H * vel);
            *k += mu * (-eA * outer_product(th, n) + fn * (G * W));
          }
      }
  }

  template <int dim>
  void
  PenaltyContact<dim>::assemble(const std::vector<Point<dim>>     &x_n,
                                const std::vector<Tensor<1, dim>> &du,
                                const std::vector<double>         &boundary_measure,
                                double                             t_n,
                                double                             dt,
                                NodalSystem<dim>                  &system) const
  {
    // Backward Euler: the trial positions x_n + Δu meet the tool at t_{n+1}.
    const double t = t_n + dt;
    geometry.detect(x_n, &du, boundary_measure, t, 0.0, points);

    last                          = ContactRecord<dim>();
    last.time                     = t;
    const Tensor<1, dim> v_tool   = tool().velocity();
    const bool           friction = prm.friction_coefficient > 0 && dt > 0;
    Tensor<1, dim>       f, fn_sum, ft_sum;
    Tensor<2, dim>       k;
    for (const ContactPoint<dim> &p : points)
      {
        const Tensor<1, dim> vel = friction ? Tensor<1, dim>(du[p.vertex] / dt - v_tool) : Tensor<1, dim>();
        point_force(p, vel, dt, f, &k);
        system.add_force(p.vertex, f);
        if (system.add_stiffness)
          system.add_stiffness(p.vertex, p.vertex, k);
        double               slope;
        const double         g_eff = prm.effective_penetration(-p.gap, slope);
        const Tensor<1, dim> f_n   = (g_eff * slope * p.measure) * p.normal;
        fn_sum += f_n;
        ft_sum += f - f_n;
        last.max_penetration = std::max(last.max_penetration, -p.gap);
      }
    last.n_active                 = points.size();
    last.normal_force_on_body     = fn_sum;
    last.tangential_force_on_body = ft_sum;
    last.force_on_tool            = -(fn_sum + ft_sum);
  }

  template <int dim>
  double
  PenaltyContact<dim>::cutting_force(double scale) const
  {
    return -scale * (last.force_on_tool * tool().cutting_direction());
  }

  template <int dim>
  double
  PenaltyContact<dim>::feed_force(double scale) const
  {
    return -scale * (last.force_on_tool * tool().feed_direction());
  }

  template struct ContactPoint<2>;
  template struct ContactPoint<3>;
  template class ToolContactSurface<2>;
  template class ToolContactSurface<3>;
  template class PenaltyContact<2>;
  template class PenaltyContact<3>;
} // namespace pfem_cut
