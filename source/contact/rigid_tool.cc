#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/base/input_error.h>

#include <deal.II/base/data_out_base.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;
    double deg(double rad) { return rad * 180.0 / pi; }

    std::string
    to_string(double x)
    {
      std::ostringstream s;
      s << std::setprecision(6) << x;
      return s.str();
    }

    std::vector<double>
    read_list(ParameterHandler &prm, const std::string &name)
    {
      return Utilities::string_to_double(Utilities::split_string_list(prm.get(name)));
    }
  } // namespace

  void
  ToolParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Tool");
    prm.declare_entry("Rake angle", "0", Patterns::Double(),
                      "Rake angle γ [degrees]: angle of the rake face from the y axis, positive when the "
                      "face leans back (towards +x) as it rises. The tool cuts moving in -x.");
    prm.declare_entry("Clearance angle", "0", Patterns::Double(),
                      "Clearance angle α [degrees] >= 0: angle of the flank face from the x axis, rising "
                      "behind the edge. The wedge angle 90 - rake - clearance must be positive.");
    prm.declare_entry("Edge radius", "0.4e-3", Patterns::Double(),
                      "Radius [m] > 0 of the circular cutting edge joining rake and flank faces "
                      "tangentially.");
    prm.declare_entry("Flank length", "0", Patterns::Double(),
                      "Length L_f [m] >= 0 of the straight flank face, from the end of the edge arc; 0 = "
                      "unbounded. A finite L_f closes the tool with a back face parallel to the rake face; "
                      "the corner between flank and back face is rounded with the edge radius. With a 0° "
                      "clearance an unbounded flank rubs the whole elastically recovering machined "
                      "surface, and the feed force grows with the travel (doc/cutting.md).");
    prm.declare_entry("Tip position", "4.11e-3, 1.2e-3", Patterns::List(Patterns::Double(), 2, 3),
                      "Initial position [m] (x, y) of the tip = the lowest point of the tool (the point "
                      "of the edge arc with normal -y). Cutting depth = workpiece top - tip y. For rake "
                      ">= 0 the front of the tool is at x = tip x - edge radius. A third value (z) is "
                      "ignored: the profile is extruded along z.");
    prm.declare_entry("Velocity", "-3.3333, 0", Patterns::List(Patterns::Double(), 2, 3),
                      "Constant tool velocity [m/s] (vx, vy); a third value (vz) must be 0. The "
                      "cutting direction is its direction.");
    prm.declare_entry("Outline length", "1.5e-3", Patterns::Double(),
                      "Length [m] of each straight face drawn in tool-*.vtu, from the end of the arc "
                      "(output only; for contact the rake face is unbounded, and so is the flank "
                      "face unless Flank length is set).");
    prm.leave_subsection();
  }

  void
  ToolParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Tool");
    rake_angle      = prm.get_double("Rake angle") * pi / 180.0;
    clearance_angle = prm.get_double("Clearance angle") * pi / 180.0;
    edge_radius     = prm.get_double("Edge radius");
    flank_length    = prm.get_double("Flank length");
    outline_length  = prm.get_double("Outline length");
    const std::vector<double> p = read_list(prm, "Tip position");
    const std::vector<double> u = read_list(prm, "Velocity");
    prm.leave_subsection();

    require_input(p.size() == 2 || p.size() == 3, "Tool/Tip position", "needs 2 values (x, y)");
    require_input(u.size() == 2 || u.size() == 3, "Tool/Velocity", "needs 2 values (vx, vy)");
    require_input(u.size() < 3 || u[2] == 0.0, "Tool/Velocity",
                  "the z component must be 0: the tool profile is extruded along z");
    tip_position = Point<2>(p[0], p[1]);
    velocity[0]  = u[0];
    velocity[1]  = u[1];
    validate();
  }

  void
  ToolParameters::validate() const
  {
    require_input(std::isfinite(edge_radius) && edge_radius > 0, "Tool/Edge radius",
                  "must be positive (got " + to_string(edge_radius) +
                    " m): the cutting edge is a circular arc of this radius");
    require_input(std::isfinite(rake_angle) && std::abs(rake_angle) < 0.5 * pi, "Tool/Rake angle",
                  "must lie strictly between -90 and 90 degrees (got " + to_string(deg(rake_angle)) + ")");
    require_input(std::isfinite(clearance_angle) && clearance_angle >= 0, "Tool/Clearance angle",
                  "must be >= 0 degrees (got " + to_string(deg(clearance_angle)) +
                    "): a negative clearance puts the flank face below the edge, into the machined "
                    "surface");
    const double wedge = 0.5 * pi - rake_angle - clearance_angle;
    require_input(wedge > 0, "Tool/Clearance angle",
                  "rake + clearance = " + to_string(deg(rake_angle + clearance_angle)) +
                    " degrees leaves a wedge angle 90 - rake - clearance = " + to_string(deg(wedge)) +
                    " degrees <= 0: the rake and flank faces would cross and the tool would "
                    "self-intersect");
    require_input(std::isfinite(flank_length) && flank_length >= 0, "Tool/Flank length",
                  "must be >= 0 (got " + to_string(flank_length) + " m); 0 means an unbounded flank face");
    require_input(std::isfinite(tip_position[0]) && std::isfinite(tip_position[1]), "Tool/Tip position",
                  "must be finite");
    require_input(std::isfinite(velocity[0]) && std::isfinite(velocity[1]), "Tool/Velocity", "must be finite");
    require_input(std::isfinite(outline_length) && outline_length > 0, "Tool/Outline length",
                  "must be positive");
  }

  template <int dim>
  RigidTool<dim>::RigidTool(const ToolParameters &parameters)
    : prm(parameters)
  {
    static_assert(dim == 2 || dim == 3, "2D or 3D");
    prm.validate();
    const double g = prm.rake_angle, a = prm.clearance_angle;
    // Rake face: rises from the edge along t_rake, tool on the +x side.
    n_rake  = Tensor<1, 2>({-std::cos(g), std::sin(g)});
    t_rake  = Tensor<1, 2>({std::sin(g), std::cos(g)});
    // Flank face: runs back (+x) from the edge along t_flank, tool above.
    n_flank = Tensor<1, 2>({std::sin(a), -std::cos(a)});
    t_flank = Tensor<1, 2>({std::cos(a), std::sin(a)});
    // The arc's outward normals sweep clockwise from the flank end to the
    // rake end, through −y (so the tip is the lowest point for α ≥ 0).
    theta_flank = -0.5 * pi + a;
    theta_rake  = -pi - g;

    for (unsigned int d = 0; d < 2; ++d)
      v[d] = prm.velocity[d];
    const double speed = prm.velocity.norm();
    // A tool at rest (tests) keeps the nominal cutting direction −x.
    e_cut[0] = -1.0;
    if (speed > 0)
      for (unsigned int d = 0; d < 2; ++d)
        e_cut[d] = prm.velocity[d] / speed;
    e_feed[0] = -e_cut[1];
    e_feed[1] = e_cut[0];
  }

  template <int dim>
  Point<dim>
  RigidTool<dim>::position(double t) const
  {
    Point<dim> p;
    for (unsigned int d = 0; d < 2; ++d)
      p[d] = prm.tip_position[d] + prm.velocity[d] * t;
    return p;
  }

  template <int dim>
  Point<dim>
  RigidTool<dim>::edge_centre(double t) const
  {
    Point<dim> c = position(t);
    c[1] += prm.edge_radius;
    return c;
  }

  template <int dim>
  double
  RigidTool<dim>::wedge_angle() const
  {
    return 0.5 * pi - prm.rake_angle - prm.clearance_angle;
  }

  template <int dim>
  ToolDistance<dim>
  RigidTool<dim>::distance(const Point<dim> &x, double t) const
  {
    ToolDistance<dim> r;
    const Point<dim>  c = edge_centre(t);
    const Tensor<1, 2> q({x[0] - c[0], x[1] - c[1]});
    const double       dr = n_rake * q, df = n_flank * q;
    // Finite flank: the back line, parallel to the rake face at the distance
    // W = L_f·sin β behind it (through b = c + L_f t_flank), outward −n_rake.
    const double       L  = prm.flank_length;
    const bool         bounded = L > 0;
    const double       db = bounded ? -dr - L * std::sin(wedge_angle()) : -1.0;
    Tensor<1, 2>       n;
    double             d_wedge;
    if (dr <= 0 && df <= 0 && db <= 0)
      {
        // Inside the sharp core (penetration beyond the edge radius): the
        // distance of a convex set's interior point is the nearest face line.
        d_wedge = dr, n = n_rake, r.feature = ToolFeature::rake_face;
        if (df > d_wedge)
          d_wedge = df, n = n_flank, r.feature = ToolFeature::flank_face;
        if (bounded && db > d_wedge)
          d_wedge = db, n = -n_rake, r.feature = ToolFeature::back_face;
      }
    else
      {
        // Outside the sharp core: its boundary is the rake ray from c, the
        // flank ray (or segment c–b) and, when bounded, the back ray from b.
        // A ray's or segment's distance is its line's where the projection
        // falls on it, else its end vertex's (where the rounded tool has an
        // arc).
        const double sr = t_rake * q, sf = t_flank * q;
        const double qn = q.norm();
        Tensor<1, 2> vertex_offset = q; // from the nearest vertex
        d_wedge   = qn;
        r.feature = ToolFeature::cutting_edge;
        if (sr > 0 && std::abs(dr) < d_wedge)
          d_wedge = std::abs(dr), r.feature = ToolFeature::rake_face;
        if (sf > 0 && (!bounded || sf < L) && std::abs(df) < d_wedge)
          d_wedge = std::abs(df), r.feature = ToolFeature::flank_face;
        if (bounded)
          {
            const Tensor<1, 2> qb  = q - L * t_flank;
            const double       qbn = qb.norm();
            if (qbn < d_wedge)
              d_wedge = qbn, r.feature = ToolFeature::back_edge, vertex_offset = qb;
            if (t_rake * qb > 0 && std::abs(db) < d_wedge)
              d_wedge = std::abs(db), r.feature = ToolFeature::back_face;
          }
        if (r.feature == ToolFeature::rake_face)
          n = n_rake;
        else if (r.feature == ToolFeature::flank_face)
          n = n_flank;
        else if (r.feature == ToolFeature::back_face)
          n = -n_rake;
        else
          {
            n = vertex_offset / d_wedge;
            // ∂(q/|q|)/∂x = (1 − n⊗n)/|q|: the arc's curvature term.
            for (unsigned int i = 0; i < 2; ++i)
              for (unsigned int j = 0; j < 2; ++j)
                r.normal_gradient[i][j] = ((i == j ? 1.0 : 0.0) - n[i] * n[j]) / d_wedge;
          }
      }
    // Minkowski sum with the disk of the edge radius: exact for convex sets.
    r.distance = d_wedge - prm.edge_radius;
    for (unsigned int d = 0; d < 2; ++d)
      r.normal[d] = n[d];
    return r;
  }

  template <int dim>
  double
  RigidTool<dim>::signed_distance(const Point<dim> &x, double t) const
  {
    return distance(x, t).distance;
  }

  template <int dim>
  double
  RigidTool<dim>::front_x(double y_max, double t) const
  {
    const Point<dim> c   = edge_centre(t);
    const double     rad = prm.edge_radius, g = prm.rake_angle;
    if (y_max <= c[1] - rad)
      return c[0];
    // Left branch of the arc: x = c_x − r cos ψ, y = c_y − r sin ψ with
    // ψ ∈ [−γ, π/2] (ψ = π/2 the tip, ψ = −γ the start of the rake face).
    const double s0     = std::clamp(-(y_max - c[1]) / rad, -1.0, 1.0);
    const double psi_lo = std::max(-g, std::asin(s0));
    double       x_min  = c[0] - rad * (psi_lo <= 0 ? 1.0 : std::cos(psi_lo));
    // The rake face above the arc.
    const double x_r = c[0] + rad * n_rake[0], y_r = c[1] + rad * n_rake[1];
    if (y_max > y_r)
      x_min = std::min(x_min, x_r + (y_max - y_r) / t_rake[1] * t_rake[0]);
    return x_min;
  }

  template <int dim>
  void
  RigidTool<dim>::check_clear_of(const std::vector<Point<dim>> &particles, double min_gap) const
  {
    if (particles.empty())
      return;
    double y_lo = particles[0][1], y_hi = particles[0][1], x_hi = particles[0][0];
    for (const auto &p : particles)
      {
        y_lo = std::min(y_lo, p[1]);
        y_hi = std::max(y_hi, p[1]);
        x_hi = std::max(x_hi, p[0]);
      }
    const double tip_y = prm.tip_position[1];
    require_input(tip_y > y_lo, "Tool/Tip position",
                  "the tip (y = " + to_string(tip_y) + " m) is at or below the bottom of the workpiece (y = " +
                    to_string(y_lo) + " m): the cutting depth " + to_string(y_hi - tip_y) +
                    " m exceeds the block height " + to_string(y_hi - y_lo) + " m");
    require_input(tip_y < y_hi, "Tool/Tip position",
                  "the tip (y = " + to_string(tip_y) + " m) is at or above the top of the workpiece (y = " +
                    to_string(y_hi) + " m): the cutting depth is not positive, the tool cuts nothing");
    // Report the deepest particle: it tells how far the tool must move.
    unsigned int worst     = 0;
    double       worst_phi = std::numeric_limits<double>::max();
    for (unsigned int k = 0; k < particles.size(); ++k)
      {
        const double phi = signed_distance(particles[k], 0.0);
        if (phi < worst_phi)
          worst_phi = phi, worst = k;
      }
    if (worst_phi < min_gap)
      {
        std::ostringstream s;
        s << (worst_phi < 0 ? "the tool starts inside the workpiece: " : "the tool starts too close to the workpiece: ")
          << "the workpiece at (" << particles[worst][0] << ", " << particles[worst][1] << ") m is "
          << (worst_phi < 0 ? "inside the tool by " : "closer than the gap " + to_string(min_gap) + " m, at ")
          << std::abs(worst_phi) << " m at t = 0. The front of the tool is at x = " << front_x(y_hi, 0.0)
          << " m, the workpiece reaches x = " << x_hi << " m; move the tip to larger x";
        throw InputError("Tool/Tip position", s.str());
      }
  }

  template <int dim>
  std::vector<Point<2>>
  RigidTool<dim>::outline(double t, unsigned int n_arc) const
  {
    const Point<dim> c3 = edge_centre(t);
    const Point<2>   c(c3[0], c3[1]);
    const double     rad = prm.edge_radius, len = prm.outline_length;
    std::vector<Point<2>> pts;
    pts.reserve(2 * n_arc + 5);
    n_arc = std::max(1u, n_arc);
    const double L = prm.flank_length;
    if (L > 0)
      {
        // Back face (normal −n_rake, angle −γ) down to the back corner, whose
        // normals sweep clockwise to the flank's.
        const Point<2> b = c + L * t_flank;
        pts.push_back(b - rad * n_rake + len * t_rake);
        const double th_back = -prm.rake_angle;
        for (unsigned int k = 0; k <= n_arc; ++k)
          {
            const double th = th_back + (theta_flank - th_back) * k / n_arc;
            pts.push_back(b + rad * Tensor<1, 2>({std::cos(th), std::sin(th)}));
          }
      }
    else
      pts.push_back(c + rad * n_flank + len * t_flank);
    for (unsigned int k = 0; k <= n_arc; ++k)
      {
        const double th = theta_flank + (theta_rake - theta_flank) * k / n_arc;
        pts.push_back(c + rad * Tensor<1, 2>({std::cos(th), std::sin(th)}));
      }
    pts.push_back(c + rad * n_rake + len * t_rake);
    return pts;
  }

  template <int dim>
  void
  RigidTool<dim>::write_vtu(const std::string &filename, double t, double z0, double z1) const
  {
    const std::vector<Point<2>> pts = outline(t);
    const bool   surface = (dim == 3 && z1 != z0);
    const size_t np      = pts.size();
    std::ofstream f(filename);
    AssertThrow(f, ExcMessage("cannot write " + filename));
    f << std::setprecision(10);
    f << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n";
    const size_t n_points = surface ? 2 * np : np, n_cells = surface ? np - 1 : 1;
    f << "<Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\"" << n_cells << "\">\n";
    f << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (unsigned int layer = 0; layer < (surface ? 2u : 1u); ++layer)
      for (const auto &p : pts)
        f << p[0] << ' ' << p[1] << ' ' << (layer == 0 ? z0 : z1) << '\n';
    f << "</DataArray>\n</Points>\n<Cells>\n";
    f << "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
    if (surface)
      for (size_t k = 0; k + 1 < np; ++k)
        f << k << ' ' << k + 1 << ' ' << np + k + 1 << ' ' << np + k << '\n';
    else
      for (size_t k = 0; k < np; ++k)
        f << k << (k + 1 < np ? ' ' : '\n');
    f << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    for (size_t k = 0; k < n_cells; ++k)
      f << (surface ? 4 * (k + 1) : np) << '\n';
    f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (size_t k = 0; k < n_cells; ++k)
      f << (surface ? 9 : 4) << '\n'; // VTK_QUAD, VTK_POLY_LINE
    f << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    close_written(f, filename);
  }

  template <int dim>
  ToolOutput<dim>::ToolOutput(const RigidTool<dim> &tool, const std::string &directory, double z0, double z1)
    : tool(tool)
    , directory(directory)
    , z0(z0)
    , z1(z1)
  {}

  template <int dim>
  std::string
  ToolOutput<dim>::write(unsigned int step, double t)
  {
    std::ostringstream name;
    name << "tool-" << std::setw(5) << std::setfill('0') << step << ".vtu";
    const std::filesystem::path dir(directory);
    tool.write_vtu((dir / name.str()).string(), t, z0, z1);
    records.emplace_back(t, name.str());
    write_file_checked(dir / "tool.pvd", [&](std::ostream &pvd) { DataOutBase::write_pvd_record(pvd, records); });
    return name.str();
  }

  template struct ToolDistance<2>;
  template struct ToolDistance<3>;
  template class RigidTool<2>;
  template class RigidTool<3>;
  template class ToolOutput<2>;
  template class ToolOutput<3>;
} // namespace pfem_cut
