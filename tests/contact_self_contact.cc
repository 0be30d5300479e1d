// SelfContact (2D): two unit squares of one triangulation, the upper one
// [0,1]×[1.1,2.1] pushed by Δu into the lower one [0,1]×[0,1]:
//  1. the vertex (0.5, 1.1) of the upper square's bottom (split in two
//     segments) moved to y = 0.99 lies 0.01 behind the lower square's top
//     segment: f = p(g) A n with A = 0.5 (its boundary length), n = +y and
//     the tool contact's smoothed pressure p(g) = ε_N g²/(2δ) (δ = 0.02 > g),
//     and the segment's two vertices carry −f in the projection's weights;
//     the forces sum to zero; with δ = 0.004 < g, p = ε_N (g − δ/2);
//  2. the tangent −∂f/∂x of the vertex's and of the segment vertices'
//     forces with respect to the vertex (its own block p'(g) A n⊗n and the
//     reactions' blocks) against a difference quotient, and the layout
//     couplings (self_contact_couplings) hold those pairs;
//  3. without penetration, and with the squares at rest (the corners of one
//     surface are not contact), there is no force.
// 1–3 with the contact distance 0 (the gap from the segment itself). With
// the default distance c = 0.25 (segment length 1):
//  4. at rest, the gap 0.1 lies 0.15 inside the contact distance: f_y =
//     ε_N A (0.15 − δ/2); at a gap of 0.3 there is no force; 0.2 behind the
//     segment it is still contact (0.45 inside), 0.3 behind it is not;
//  5. a vertex that slides across the meeting point of two segments of
//     lengths 0.5 and 1 feels the same force on either side (the contact
//     distance interpolates the boundary lengths of the segments' ends; one
//     from each segment's own length would jump from 0.125 to 0.25), and the
//     tangent, with the distance varying along the segment, against a
//     difference quotient.
#include <pfem_cut/contact/self_contact.h>
#include <pfem_cut/geometry/simplex_mesh.h>

#include <deal.II/base/mpi.h>

#include "test_checks.h"

#include <cmath>
#include <map>
#include <stdexcept>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  /// Lower square: 4 vertices, 2 cells. Upper square: its bottom edge has a
  /// middle vertex (0.5, 1.1), 5 vertices, 3 cells.
  SimplexMesh<2>
  two_squares()
  {
    SimplexMesh<2> m;
    m.vertices = {Point<2>(0, 0),   Point<2>(1, 0),   Point<2>(1, 1),   Point<2>(0, 1),
                  Point<2>(0, 1.1), Point<2>(0.5, 1.1), Point<2>(1, 1.1), Point<2>(1, 2.1), Point<2>(0, 2.1)};
    m.cells    = {{{0, 1, 2}}, {{0, 2, 3}}, {{4, 5, 8}}, {{5, 7, 8}}, {{5, 6, 7}}};
    m.orient_positively();
    m.boundary_faces = boundary_faces_of(m);
    return m;
  }

  /// Lower body: top vertices at x = 0, 0.5, 1.5 (segments of 0.5 and 1),
  /// bottom y = 0. Upper body: [0.3, 0.9] × [1.1, 1.7] with a middle vertex
  /// (0.6, 1.1) on its bottom.
  SimplexMesh<2>
  unequal_segments()
  {
    SimplexMesh<2> m;
    m.vertices = {Point<2>(0, 0),     Point<2>(1.5, 0),   Point<2>(1.5, 1),   Point<2>(0.5, 1),
                  Point<2>(0, 1),     Point<2>(0.3, 1.1), Point<2>(0.6, 1.1), Point<2>(0.9, 1.1),
                  Point<2>(0.9, 1.7), Point<2>(0.3, 1.7)};
    m.cells    = {{{0, 1, 2}}, {{0, 2, 3}}, {{0, 3, 4}}, {{5, 6, 9}}, {{6, 8, 9}}, {{6, 7, 8}}};
    m.orient_positively();
    m.boundary_faces = boundary_faces_of(m);
    return m;
  }

  /// The index of the vertex at p.
  unsigned int
  vertex_at(const std::vector<Point<2>> &x, const Point<2> &p)
  {
    for (unsigned int v = 0; v < x.size(); ++v)
      if (x[v].distance(p) < 1e-12)
        return v;
    throw std::runtime_error("no vertex at the point");
  }

  struct Forces
  {
    std::map<unsigned int, Tensor<1, 2>> f;
    std::map<std::pair<unsigned int, unsigned int>, Tensor<2, 2>> k;
  };

  Forces
  evaluate(const SelfContact<2> &contact, const std::vector<Point<2>> &x, const std::vector<Tensor<1, 2>> &du)
  {
    Forces         out;
    NodalSystem<2> system;
    system.add_force     = [&](unsigned int v, const Tensor<1, 2> &f) { out.f[v] += f; };
    system.add_stiffness = [&](unsigned int a, unsigned int b, const Tensor<2, 2> &k) { out.k[{a, b}] += k; };
    contact.assemble(x, du, std::vector<double>(x.size(), 1.0), 0, 1, system);
    return out;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const SimplexMesh<2>            mesh = two_squares();
  Triangulation<2>                tria;
  build_triangulation(mesh, tria);
  const double      penalty = 1e3;
  ContactParameters law;
  law.penalty           = penalty;
  law.penalty_smoothing = 0.02;
  law.self_contact_distance = 0;
  SelfContact<2> contact(law, nullptr);
  contact.set_mesh(tria);
  const std::vector<Point<2>> x = tria.get_vertices();
  const unsigned int mid = vertex_at(x, Point<2>(0.5, 1.1)), a = vertex_at(x, Point<2>(0, 1)),
                     b   = vertex_at(x, Point<2>(1, 1));

  // 3. At rest: nothing.
  std::vector<Tensor<1, 2>> du(x.size());
  const Forces              rest = evaluate(contact, x, du);
  check(rest.f.empty(), "at rest: vertices with a force", rest.f.size(), 0, 0);

  // 1. The middle vertex 0.01 behind the lower square's top.
  du[mid][1]       = -0.11;
  const Forces hit = evaluate(contact, x, du);
  const double g = 0.01, A = 0.5, f_expected = penalty * A * g * g / (2 * law.penalty_smoothing);
  check(contact.n_active() == 1, "pushed in: active vertices", contact.n_active(), 1, 0);
  check(std::abs(hit.f.at(mid)[1] - f_expected) < 1e-9 * f_expected && std::abs(hit.f.at(mid)[0]) < 1e-12,
        "pushed in: f_y = eps A g^2/(2 delta) on the vertex", hit.f.at(mid)[1], f_expected, 1e-9);
  check(std::abs(hit.f.at(a)[1] + 0.5 * f_expected) < 1e-9 * f_expected &&
          std::abs(hit.f.at(b)[1] + 0.5 * f_expected) < 1e-9 * f_expected,
        "pushed in: the segment's vertices carry -f/2 each", hit.f.at(a)[1], -0.5 * f_expected, 1e-9);
  Tensor<1, 2> sum;
  for (const auto &[v, f] : hit.f)
    sum += f;
  check(sum.norm() < 1e-12 * f_expected, "pushed in: the forces sum to zero", sum.norm(), 0, 1e-12 * f_expected);
  check(contact.max_penetration() > 0.01 - 1e-12 && contact.max_penetration() < 0.01 + 1e-12,
        "pushed in: max penetration", contact.max_penetration(), 0.01, 1e-12);

  {
    ContactParameters sharp = law;
    sharp.penalty_smoothing = 0.004;
    SelfContact<2> linear(sharp, nullptr);
    linear.set_mesh(tria);
    const double f_linear = penalty * A * (g - 0.5 * sharp.penalty_smoothing);
    const double f_y      = evaluate(linear, x, du).f.at(mid)[1];
    check(std::abs(f_y - f_linear) < 1e-9 * f_linear, "pushed in, delta < g: f_y = eps A (g - delta/2)", f_y,
          f_linear, 1e-9);
  }

  // 2. Tangent −∂f/∂x against a difference quotient.
  // The vertex slid to x = 0.3 as well, so that ξ ≠ 1/2 and its change
  // along the segment moves the reactions.
  du[mid][0]       = -0.2;
  const Forces off = evaluate(contact, x, du);
  const double eps = 1e-6;
  double       err = 0;
  for (unsigned int d = 0; d < 2; ++d)
    {
      std::vector<Tensor<1, 2>> dp = du, dm = du;
      dp[mid][d] += eps;
      dm[mid][d] -= eps;
      const Forces fp = evaluate(contact, x, dp), fm = evaluate(contact, x, dm);
      for (const unsigned int row : {mid, a, b})
        {
          const Tensor<1, 2> df = (fp.f.at(row) - fm.f.at(row)) / (2 * eps);
          for (unsigned int e = 0; e < 2; ++e)
            err = std::max(err, std::abs(off.k.at({row, mid})[e][d] + df[e]) / (penalty * A));
        }
    }
  check(err < 1e-6, "tangent = -df/dx of the vertex and the segment's ends (relative)", err, 0, 1e-6);
  check(off.k.size() == 3, "tangent blocks: (v,v), (a,v), (b,v)", off.k.size(), 3, 0);
  // The layout couplings of the mesh hold both pairs (vertex numbers of the
  // mesh: those of the triangulation built from it).
  const auto   pairs = self_contact_couplings(mesh);
  const auto   has   = [&pairs](unsigned int p, unsigned int q) {
    return std::binary_search(pairs.begin(), pairs.end(), std::array<unsigned int, 2>{{std::min(p, q), std::max(p, q)}});
  };
  check(has(a, mid) && has(b, mid), "couplings: the vertex with both segment ends", pairs.size(), 2, 0);
  du[mid][0] = 0;

  // 3. Pulled back out: nothing.
  du[mid][1]         = -0.05;
  const Forces clear = evaluate(contact, x, du);
  check(clear.f.empty(), "gap 0.05: vertices with a force", clear.f.size(), 0, 0);

  // 4. The default contact distance.
  ContactParameters cushioned = law;
  cushioned.self_contact_distance = ContactParameters().self_contact_distance;
  check(cushioned.self_contact_distance == 0.25, "default Self contact distance", cushioned.self_contact_distance,
        0.25, 0);
  SelfContact<2> held(cushioned, nullptr);
  held.set_mesh(tria);
  const auto f_mid = [&](double dy) {
    std::vector<Tensor<1, 2>> d(x.size());
    d[mid][1]      = dy;
    const Forces r = evaluate(held, x, d);
    return r.f.count(mid) ? r.f.at(mid)[1] : 0.0;
  };
  const double f_rest = penalty * A * (0.15 - 0.5 * law.penalty_smoothing);
  check(std::abs(f_mid(0) - f_rest) < 1e-9 * f_rest, "distance 0.25, gap 0.1: f_y = eps A (0.15 - delta/2)",
        f_mid(0), f_rest, 1e-9);
  check(f_mid(0.2) == 0, "distance 0.25, gap 0.3: no force", f_mid(0.2), 0, 0);
  check(f_mid(-0.3) > 0, "distance 0.25, 0.2 behind the segment: contact", f_mid(-0.3), 0, 0);
  check(f_mid(-0.4) == 0, "distance 0.25, 0.3 behind the segment: no contact", f_mid(-0.4), 0, 0);

  // 5. Segments of different lengths.
  {
    Triangulation<2> t2;
    build_triangulation(unequal_segments(), t2);
    SelfContact<2> sliding(cushioned, nullptr);
    sliding.set_mesh(t2);
    const std::vector<Point<2>> y = t2.get_vertices();
    const unsigned int          v = vertex_at(y, Point<2>(0.6, 1.1)), q = vertex_at(y, Point<2>(0.5, 1)),
                       r = vertex_at(y, Point<2>(1.5, 1));
    // The vertex 0.05 above the lower top, at x = 0.5 ∓ 1e-4.
    const auto at = [&](double x, double dy = 0, unsigned int d = 0) {
      std::vector<Tensor<1, 2>> u(y.size());
      u[v][0] = x - 0.6;
      u[v][1] = -0.05;
      u[v][d] += dy;
      return evaluate(sliding, y, u);
    };
    const double left = at(0.5 - 1e-4).f.at(v)[1], right = at(0.5 + 1e-4).f.at(v)[1];
    // L = 0.75 at x = 0.5 on both segments; a distance from each segment's
    // own length would jump from 0.125 to 0.25 there.
    check(std::abs(left - right) < 1e-3 * left, "unequal segments: f_y on either side of x = 0.5 (relative)",
          std::abs(left - right) / left, 0, 1e-3);
    check(left > 0, "unequal segments: in contact at x = 0.5", left, 0, 0);
    // Tangent at x = 0.8 (on the long segment, L from 0.75 to 1).
    const Forces base = at(0.8);
    double       e    = 0;
    for (unsigned int d = 0; d < 2; ++d)
      {
        const Forces fp = at(0.8, 1e-6, d), fm = at(0.8, -1e-6, d);
        for (const unsigned int row : {v, q, r})
          {
            const Tensor<1, 2> df = (fp.f.at(row) - fm.f.at(row)) / 2e-6;
            for (unsigned int k = 0; k < 2; ++k)
              e = std::max(e, std::abs(base.k.at({row, v})[k][d] + df[k]) / (penalty * 0.5));
          }
      }
    check(e < 1e-6, "unequal segments: tangent = -df/dx with the distance varying along the segment", e, 0, 1e-6);
  }
  return test_checks::finish();
}
