// The rigid tool's geometry: exact signed distance, normal and normal
// gradient on the rake face, the edge arc and the flank face (analytical
// points), against a densely sampled outline (random points), ∇φ and ∇n by
// finite differences, the 3D extrusion, position(t), front_x and the VTU/PVD
// outline output.
#include <pfem_cut/contact/rigid_tool.h>

#include <deal.II/base/symmetric_tensor.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "test_checks.h"

using namespace pfem_cut;

namespace
{
  const double pi = 3.14159265358979323846;
  using test_checks::check;

  void
  check_close(const std::string &what, double value, double reference, double tol)
  {
    check(std::abs(value - reference) <= tol, what, value, reference, tol);
  }

  ToolParameters
  make_parameters(double rake_deg, double clearance_deg, double radius)
  {
    ToolParameters p;
    p.rake_angle      = rake_deg * pi / 180;
    p.clearance_angle = clearance_deg * pi / 180;
    p.edge_radius     = radius;
    p.tip_position    = Point<2>(1e-3, 1e-3);
    p.velocity        = Tensor<1, 2>({-2.0, 0.5});
    p.outline_length  = 10 * radius;
    return p;
  }

  double
  distance_to_polyline(const std::vector<Point<2>> &pl, const Point<2> &x)
  {
    double best = 1e300;
    for (unsigned int k = 0; k + 1 < pl.size(); ++k)
      {
        const Tensor<1, 2> e = pl[k + 1] - pl[k];
        const double       s = std::clamp(((x - pl[k]) * e) / (e * e), 0.0, 1.0);
        best                 = std::min(best, (x - (pl[k] + s * e)).norm());
      }
    return best;
  }
  /// |φ| against the distance to a dense outline polyline at random points
  /// in a box of half-width `half` around `centre`, and ∇φ = n, ∇n = H by
  /// central differences.
  void
  check_against_outline(const RigidTool<2> &tool, double t, const Point<2> &centre, double half, const std::string &tag)
  {
    const double                           r = tool.parameters().edge_radius;
    std::mt19937                           rng(42);
    std::uniform_real_distribution<double> u(-half, half);
    const std::vector<Point<2>>            pl = tool.outline(t, 20000);
    double                                 max_err = 0, max_grad_err = 0, max_h_err = 0;
    unsigned int                           n_checked = 0;
    for (unsigned int k = 0; k < 400; ++k)
      {
        const Point<2> x = centre + Tensor<1, 2>({u(rng), u(rng)});
        const auto     d = tool.distance(x, t);
        if (d.distance < -0.8 * r)
          continue; // near the medial axis / arc centre: the gradient jumps there
        max_err = std::max(max_err, std::abs(std::abs(d.distance) - distance_to_polyline(pl, x)));
        // ∇φ and ∇n by central differences.
        const double h = 1e-9;
        for (unsigned int j = 0; j < 2; ++j)
          {
            Point<2> xp = x, xm = x;
            xp[j] += h;
            xm[j] -= h;
            const auto dp = tool.distance(xp, t), dm = tool.distance(xm, t);
            if (dp.feature != d.feature || dm.feature != d.feature)
              continue; // straddles a feature change: H is discontinuous there
            max_grad_err = std::max(max_grad_err, std::abs((dp.distance - dm.distance) / (2 * h) - d.normal[j]));
            for (unsigned int i = 0; i < 2; ++i)
              max_h_err = std::max(max_h_err, std::abs((dp.normal[i] - dm.normal[i]) / (2 * h) -
                                                       d.normal_gradient[i][j]) * r);
          }
        ++n_checked;
      }
    std::printf("random points checked (%s): %u\n", tag.c_str(), n_checked);
    check(max_err < 1e-12, "random points, " + tag + ": | |phi| - dist(outline) | max [m]", max_err, 0, 1e-12);
    check(max_grad_err < 1e-6, "random points, " + tag + ": |grad phi (FD) - n| max", max_grad_err, 0, 1e-6);
    check(max_h_err < 1e-5, "random points, " + tag + ": |grad n (FD) - H| * r max", max_h_err, 0, 1e-5);
    check(n_checked > 250, "random points, " + tag + ": enough checked", n_checked, 250, 0);
  }
} // namespace

int
main()
{
  const double r = 1e-4, g = 10 * pi / 180, a = 7 * pi / 180;
  RigidTool<2> tool(make_parameters(10, 7, r));
  const double t = 3e-5; // the tool has moved: positions are relative to tip(t)
  const Point<2> tip = tool.position(t);
  check_close("position(t) x = tip x + vx t", tip[0], 1e-3 - 2.0 * t, 1e-15);
  check_close("position(t) y = tip y + vy t", tip[1], 1e-3 + 0.5 * t, 1e-15);
  const Point<2> c = tip + Tensor<1, 2>({0.0, r});
  const Tensor<1, 2> n_r({-std::cos(g), std::sin(g)}), t_r({std::sin(g), std::cos(g)});
  const Tensor<1, 2> n_f({std::sin(a), -std::cos(a)}), t_f({std::cos(a), std::sin(a)});
  const double tol = 1e-15; // m, on lengths of order 1e-4

  // --- Analytical points on each feature, outside (d > 0) and inside (d < 0).
  for (const double d : {3e-5, 1e-6, -2e-5})
    {
      const Point<2> xr = c + (r + d) * n_r + 2e-4 * t_r;
      const auto     dr = tool.distance(xr, t);
      check_close("rake face: phi = d (d=" + std::to_string(d) + ")", dr.distance, d, tol);
      check_close("rake face: n = n_rake", (dr.normal - n_r).norm(), 0, 1e-15);
      check(dr.feature == ToolFeature::rake_face && dr.normal_gradient.norm() == 0, "rake face: feature, H = 0",
            dr.normal_gradient.norm(), 0, 0);

      const Point<2> xf = c + (r + d) * n_f + 3e-4 * t_f;
      const auto     df = tool.distance(xf, t);
      check_close("flank face: phi = d (d=" + std::to_string(d) + ")", df.distance, d, tol);
      check_close("flank face: n = n_flank", (df.normal - n_f).norm(), 0, 1e-15);
      check(df.feature == ToolFeature::flank_face, "flank face: feature", 0, 0, 0);

      for (const double th_deg : {-90.0, -150.0, -185.0, -85.0})
        {
          const double       th = th_deg * pi / 180;
          const Tensor<1, 2> e({std::cos(th), std::sin(th)});
          const auto         da = tool.distance(c + (r + d) * e, t);
          const std::string  at = " (theta=" + std::to_string(int(th_deg)) + ", d=" + std::to_string(d) + ")";
          check_close("edge arc: phi = d" + at, da.distance, d, tol);
          check_close("edge arc: n = radial" + at, (da.normal - e).norm(), 0, 1e-14);
          Tensor<2, 2> H = unit_symmetric_tensor<2>() - outer_product(e, e);
          H /= (r + d);
          check_close("edge arc: H = (1 - n n)/rho, rel" + at, (da.normal_gradient - H).norm() / H.norm(), 0,
                      1e-12);
          check(da.feature == ToolFeature::cutting_edge, "edge arc: feature" + at, 0, 0, 0);
        }
    }
  // The tip is the lowest point: φ(tip) = 0, φ(tip − s ŷ) = s, n = −ŷ.
  check_close("tip: phi = 0", tool.signed_distance(tip, t), 0, tol);
  {
    const auto d = tool.distance(tip - Tensor<1, 2>({0.0, 5e-6}), t);
    check_close("below tip: phi = 5e-6", d.distance, 5e-6, tol);
    check_close("below tip: n_y = -1", d.normal[1], -1, 1e-15);
  }
  // Deep inside the sharp wedge (penetration > r): nearest face line.
  {
    const Point<2> x = c + 1e-4 * t_r + 0.2e-4 * t_f;
    check_close("inside sharp wedge: phi = n_r.q - r", tool.signed_distance(x, t),
                -0.2e-4 * std::cos(g + a) - r, tol);
  }

  // --- Random points against a dense outline polyline (unsigned distance).
  check_against_outline(tool, t, c, 3 * r, "unbounded flank");

  // --- Finite flank (L_f = 1.5 r): the back face, parallel to the rake face,
  // and the back corner rounded with the edge radius.
  for (const auto &[rake, clearance] : std::vector<std::pair<double, double>>{{10, 7}, {0, 0}, {-15, 5}})
    {
      ToolParameters p = make_parameters(rake, clearance, r);
      p.flank_length   = 1.5 * r;
      RigidTool<2>       tb(p);
      const std::string  tag = " (rake " + std::to_string(int(rake)) + ", clearance " + std::to_string(int(clearance)) + ")";
      const double       gb = rake * pi / 180, ab = clearance * pi / 180;
      const Tensor<1, 2> nr({-std::cos(gb), std::sin(gb)}), tr({std::sin(gb), std::cos(gb)});
      const Tensor<1, 2> nf({std::sin(ab), -std::cos(ab)}), tf({std::cos(ab), std::sin(ab)});
      const Point<2>     cb = tb.edge_centre(t), b = cb + 1.5 * r * tf;
      for (const double d : {3e-5, 1e-6, -2e-5})
        {
          const std::string at = tag + " d=" + std::to_string(d);
          const auto        df = tb.distance(cb + (r + d) * nf + 0.75 * r * tf, t);
          check_close("finite flank: mid-flank phi = d" + at, df.distance, d, tol);
          check(df.feature == ToolFeature::flank_face, "finite flank: mid-flank feature" + at, 0, 0, 0);
          const auto dbf = tb.distance(b + (r + d) * (-nr) + 2 * r * tr, t);
          check_close("finite flank: back face phi = d" + at, dbf.distance, d, tol);
          check_close("finite flank: back face n = -n_rake" + at, (dbf.normal + nr).norm(), 0, 1e-15);
          check(dbf.feature == ToolFeature::back_face && dbf.normal_gradient.norm() == 0,
                "finite flank: back face feature, H = 0" + at, 0, 0, 0);
          // The back corner: normals between the back face's and the flank's.
          const double       th = 0.5 * (-gb + (-0.5 * pi + ab));
          const Tensor<1, 2> e({std::cos(th), std::sin(th)});
          const auto         dc = tb.distance(b + (r + d) * e, t);
          check_close("finite flank: back corner phi = d" + at, dc.distance, d, tol);
          check_close("finite flank: back corner n = radial" + at, (dc.normal - e).norm(), 0, 1e-14);
          check(dc.feature == ToolFeature::back_edge, "finite flank: back corner feature" + at, 0, 0, 0);
        }
      // Beyond the flank's end, below the flank line: the unbounded tool
      // would reach this point; the blade's corner is farther away.
      const Point<2> x_behind = b + 2.5 * r * tf + 0.5 * r * (-nf);
      check(tb.signed_distance(x_behind, t) > 0 && tool.signed_distance(x_behind, t) != tb.signed_distance(x_behind, t),
            "finite flank: outside behind the back face" + tag, tb.signed_distance(x_behind, t), 0, 0);
      check_against_outline(tb, t, cb + 0.75 * r * tf, 4 * r, "finite flank" + tag);
    }

  // --- 3D: the same profile extruded along z.
  {
    RigidTool<3>                           tool3(make_parameters(10, 7, r));
    std::mt19937                           rng(7);
    std::uniform_real_distribution<double> u(-3 * r, 3 * r);
    double                                 err = 0;
    for (unsigned int k = 0; k < 50; ++k)
      {
        const Point<2> x2 = c + Tensor<1, 2>({u(rng), u(rng)});
        const auto     d2 = tool.distance(x2, t);
        const auto     d3 = tool3.distance(Point<3>(x2[0], x2[1], 1e-3 * u(rng)), t);
        err = std::max(err, std::abs(d2.distance - d3.distance));
        for (unsigned int i = 0; i < 2; ++i)
          {
            err = std::max(err, std::abs(d2.normal[i] - d3.normal[i]) * r);
            for (unsigned int j = 0; j < 2; ++j)
              err = std::max(err, std::abs(d2.normal_gradient[i][j] - d3.normal_gradient[i][j]) * r * r);
          }
        err = std::max(err, std::abs(d3.normal[2]) * r);
        for (unsigned int i = 0; i < 3; ++i)
          err = std::max(err, (std::abs(d3.normal_gradient[i][2]) + std::abs(d3.normal_gradient[2][i])) * r * r);
      }
    check(err < 1e-18, "3D = 2D profile, z-invariant, n_z = 0 (scaled max diff)", err, 0, 1e-18);
  }

  // --- front_x against the sampled outline for several rake angles.
  for (const double rake : {0.0, 10.0, -15.0})
    {
      RigidTool<2> tr(make_parameters(rake, 5, r));
      const auto   pts = tr.outline(0.0, 20000);
      for (const double band : {0.3 * r, 1.0 * r, 4.0 * r})
        {
          const double y_max = 1e-3 + band;
          double       ref   = 1e300;
          for (unsigned int k = 0; k + 1 < pts.size(); ++k)
            {
              // Clip each segment to y ≤ y_max and take its smallest x.
              const Point<2> p = pts[k], q = pts[k + 1];
              for (const Point<2> &e : {p, q})
                if (e[1] <= y_max)
                  ref = std::min(ref, e[0]);
              if ((p[1] - y_max) * (q[1] - y_max) < 0)
                ref = std::min(ref, p[0] + (q[0] - p[0]) * (y_max - p[1]) / (q[1] - p[1]));
            }
          check_close("front_x(rake=" + std::to_string(int(rake)) + ", band=" + std::to_string(band / r) + " r)",
                      tr.front_x(y_max, 0.0), ref, 1e-12);
        }
    }
  {
    // The cut2d defaults: rake 0, radius 0.4 mm, tip (4.11, 1.2) mm: the front
    // is at 3.71 mm, 10 µm clear of the block face x = 3.7 mm.
    RigidTool<2> d((ToolParameters()));
    check_close("default tool: front_x(1.8 mm) = 3.71 mm", d.front_x(1.8e-3, 0), 3.71e-3, 1e-15);
  }

  // --- Output: tool-00000.vtu, tool-00010.vtu and tool.pvd.
  {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "pfem_cut_contact_tool_output";
    std::filesystem::create_directories(dir);
    ToolOutput<2> out2(tool, dir.string());
    out2.write(0, 0.0);
    out2.write(10, 1e-5);
    RigidTool<3>  tool3(make_parameters(10, 7, r));
    ToolOutput<3> out3(tool3, (dir / "3d").string(), 0.0, 1e-3);
    std::filesystem::create_directories(dir / "3d");
    out3.write(10, 1e-5);
    std::ifstream      pvd(dir / "tool.pvd");
    std::ostringstream s;
    s << pvd.rdbuf();
    const bool ok = std::filesystem::exists(dir / "tool-00010.vtu") &&
                    s.str().find("tool-00010.vtu") != std::string::npos &&
                    std::filesystem::exists(dir / "3d" / "tool-00010.vtu");
    check(ok, "outline written: tool-00010.vtu listed in tool.pvd", ok, 1, 0);
  }

  return test_checks::finish();
}
