// Bad tool and contact input gives an InputError naming the parameter,
// before any step runs: non-positive edge radius, a self-intersecting tool
// (rake + clearance ≥ 90°), negative clearance, non-positive penalty,
// negative friction, a tool that starts inside the workpiece, a cutting depth
// larger than the block. Good input parses to the expected values.
#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/geometry/initial_geometry.h>

#include <cmath>
#include <cstdio>
#include <functional>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  report(bool ok, const std::string &what, const std::string &detail)
  {
    std::printf("%-60s %s %s\n", what.c_str(), ok ? "ok  " : "FAIL", detail.c_str());
    if (!ok)
      ++failures;
  }

  /// Expects `f` to throw an InputError for `parameter` whose text contains
  /// `needle`.
  void
  expect_error(const std::string &what, const std::string &parameter, const std::string &needle,
               const std::function<void()> &f)
  {
    try
      {
        f();
        report(false, what, "no error raised");
      }
    catch (const InputError &e)
      {
        const bool ok = e.parameter == parameter && std::string(e.what()).find(needle) != std::string::npos;
        report(ok, what, std::string("-> ") + e.what());
      }
    catch (const std::exception &e)
      {
        report(false, what, std::string("wrong exception: ") + e.what());
      }
  }

  /// Parses a "subsection Tool"/"subsection Contact" snippet.
  void
  parse(const std::string &input)
  {
    ParameterHandler prm;
    ToolParameters::declare_parameters(prm);
    ContactParameters::declare_parameters(prm);
    prm.parse_input_from_string(input);
    ToolParameters tp;
    tp.parse_parameters(prm);
    ContactParameters cp;
    cp.parse_parameters(prm);
  }

  std::string
  tool(const std::string &body)
  {
    return "subsection Tool\n" + body + "\nend\n";
  }
  std::string
  contact(const std::string &body)
  {
    return "subsection Contact\n" + body + "\nend\n";
  }
} // namespace

int
main()
{
  // --- Tool geometry.
  expect_error("edge radius 0", "Tool/Edge radius", "must be positive", [] { parse(tool("set Edge radius = 0")); });
  expect_error("edge radius < 0", "Tool/Edge radius", "must be positive",
               [] { parse(tool("set Edge radius = -1e-4")); });
  expect_error("rake 40 + clearance 50: faces cross", "Tool/Clearance angle", "self-intersect",
               [] { parse(tool("set Rake angle = 40\nset Clearance angle = 50")); });
  expect_error("rake 0 + clearance 95: faces cross", "Tool/Clearance angle", "self-intersect",
               [] { parse(tool("set Clearance angle = 95")); });
  expect_error("negative clearance", "Tool/Clearance angle", ">= 0", [] { parse(tool("set Clearance angle = -3")); });
  expect_error("rake 90", "Tool/Rake angle", "between -90 and 90", [] { parse(tool("set Rake angle = 90")); });
  expect_error("velocity with z component", "Tool/Velocity", "z component",
               [] { parse(tool("set Velocity = -3, 0, 1")); });
  expect_error("RigidTool from unvalidated parameters", "Tool/Edge radius", "must be positive", [] {
    ToolParameters p;
    p.edge_radius = 0;
    RigidTool<3> t(p);
  });

  // --- Contact law.
  expect_error("penalty 0", "Contact/Penalty", "must be positive", [] { parse(contact("set Penalty = 0")); });
  expect_error("penalty < 0", "Contact/Penalty", "must be positive", [] { parse(contact("set Penalty = -1e16")); });
  expect_error("negative friction", "Contact/Friction coefficient", ">= 0",
               [] { parse(contact("set Friction coefficient = -0.1")); });
  expect_error("zero regularization velocity", "Contact/Regularization velocity", "must be positive",
               [] { parse(contact("set Regularization velocity = 0")); });
  expect_error("PenaltyContact from unvalidated parameters", "Contact/Penalty", "must be positive", [] {
    ContactParameters c;
    c.penalty = 0;
    RigidTool<2>      t((ToolParameters()));
    PenaltyContact<2> pc(t, c);
  });

  // --- Good input parses to the expected values.
  {
    ParameterHandler prm;
    ToolParameters::declare_parameters(prm);
    ContactParameters::declare_parameters(prm);
    prm.parse_input_from_string(tool("set Rake angle = 6\nset Clearance angle = 5\nset Edge radius = 0.02e-3\n"
                                     "set Tip position = 3.73e-3, 1.2e-3\nset Velocity = -3.3333, 0") +
                                contact("set Penalty = 2e16\nset Friction coefficient = 0.2"));
    ToolParameters tp;
    tp.parse_parameters(prm);
    ContactParameters cp;
    cp.parse_parameters(prm);
    const double pi = 3.14159265358979323846;
    const bool   ok = std::abs(tp.rake_angle - 6 * pi / 180) < 1e-15 && std::abs(tp.clearance_angle - 5 * pi / 180) < 1e-15 &&
                    tp.edge_radius == 0.02e-3 && tp.tip_position[0] == 3.73e-3 && tp.velocity[0] == -3.3333 &&
                    cp.penalty == 2e16 && cp.friction_coefficient == 0.2;
    report(ok, "valid input parses (rake 6, clearance 5, r 0.02 mm, ...)", "");
  }

  // --- The tool against the workpiece particles (the cut2d block).
  const GeometryParameters geo = GeometryParameters::box({0, 0}, {3.7e-3, 1.8e-3}, {37, 18});
  const std::vector<Point<2>> particles = make_initial_mesh<2>(geo).vertices;
  {
    RigidTool<2> t((ToolParameters())); // the defaults: front at 3.71 mm
    bool         ok = true;
    try
      {
        t.check_clear_of(particles);
      }
    catch (const std::exception &e)
      {
        ok = false;
        std::printf("%s\n", e.what());
      }
    report(ok, "default tool (front x = 3.71 mm) is clear of the block", "");
  }
  expect_error("tool starts inside the workpiece", "Tool/Tip position", "starts inside the workpiece", [&] {
    ToolParameters p;
    p.tip_position = Point<2>(3.9e-3, 1.2e-3); // front at 3.5 mm < 3.7 mm
    RigidTool<2>(p).check_clear_of(particles);
  });
  expect_error("tool closer than the required gap", "Tool/Tip position", "too close to the workpiece", [&] {
    RigidTool<2>(ToolParameters()).check_clear_of(particles, 2e-5); // 10 µm clear, 20 µm asked
  });
  expect_error("cutting depth larger than the block", "Tool/Tip position", "exceeds the block height", [&] {
    ToolParameters p;
    p.tip_position = Point<2>(4.11e-3, -0.1e-3);
    RigidTool<2>(p).check_clear_of(particles);
  });
  expect_error("tool above the block (depth <= 0)", "Tool/Tip position", "cuts nothing", [&] {
    ToolParameters p;
    p.tip_position = Point<2>(4.11e-3, 1.9e-3);
    RigidTool<2>(p).check_clear_of(particles);
  });
  {
    // 3D: the same check on an extruded block.
    const GeometryParameters g3 = GeometryParameters::box({0, 0, 0}, {3.7e-3, 1.8e-3, 1e-3}, {8, 4, 2});
    const std::vector<Point<3>> p3 = make_initial_mesh<3>(g3).vertices;
    expect_error("3D: tool starts inside the workpiece", "Tool/Tip position", "starts inside the workpiece", [&] {
      ToolParameters p;
      p.tip_position = Point<2>(3.9e-3, 1.2e-3);
      RigidTool<3>(p).check_clear_of(p3);
    });
  }

  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
