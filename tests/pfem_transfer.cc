// PFEM variable transfer (Section 3, points 2 and 6): Gauss → node smoothing,
// remesh (with refinement), node → Gauss interpolation. Checks: a linear
// field is transferred exactly through the whole chain (2D, 3D); the
// internal variables keep their bounds (ξ ≥ 0, det b̄ᵉ = 1, b̄ᵉ SPD); the
// increment transfer keeps each particle's values through remesh cycles on
// one mesh, where the plain fit diffuses a kink.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/pfem/transfer.h>

#include "pfem_test_utils.h"
#include "test_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace pfem_cut;

namespace
{
  int failures = 0;

  void
  check(bool ok, const std::string &what, double value, double limit)
  {
    std::printf("%-4s %-72s %.3e (limit %.3e)\n", ok ? "ok" : "FAIL", what.c_str(), value, limit);
    if (!ok)
      ++failures;
  }

  test_checks::PseudoRandom rnd(2026);

  template <int dim>
  double
  linear(const Point<dim> &x)
  {
    double f = 0.3 + 0.3 * x[0] - 0.2 * x[1]; // > 0 on the blocks used
    if constexpr (dim == 3)
      f += 0.15 * x[2];
    return f;
  }

  /// A smooth SPD tensor field (not linear), b = M Mᵀ with M upper
  /// triangular with positive diagonal, made unimodular.
  template <int dim>
  SymmetricTensor<2, 3>
  be_field(const Point<dim> &x, double amplitude)
  {
    Tensor<2, 3> M = unit_symmetric_tensor<3>();
    M[0][0] += amplitude * (0.5 + 0.4 * std::sin(3 * x[0]));
    M[1][1] += amplitude * (0.3 + 0.2 * std::cos(2 * x[1]));
    M[0][1] = amplitude * 0.3 * std::sin(x[0] + x[1]);
    if constexpr (dim == 3)
      M[1][2] = amplitude * 0.2 * std::cos(x[2]);
    return transfer::unimodular(symmetrize(M * transpose(M)));
  }

  /// The test block (1.2 × 1.0 in 2D, 1.0 × 1.0 × 0.8 in 3D) with its
  /// interior vertices jittered, so that nothing is symmetric.
  template <int dim>
  SimplexMesh<dim>
  jittered_block()
  {
    auto       mesh = dim == 2 ? pfem_test::block<dim>({12, 10}, {1.2, 1.0}) :
                                 pfem_test::block<dim>({5, 5, 4}, {1.0, 1.0, 0.8});
    const auto tags = boundary_tags_of(mesh);
    for (unsigned int v = 0; v < mesh.vertices.size(); ++v)
      if (tags[v] == 0)
        for (unsigned int d = 0; d < dim; ++d)
          mesh.vertices[v][d] += 0.25 * rnd() / 10;
    return mesh;
  }

  template <int dim>
  void
  test_chain()
  {
    const std::string D    = std::to_string(dim) + "D";
    auto              mesh = jittered_block<dim>();

    Triangulation<dim> tria;
    build_triangulation(mesh, tria);
    const QGaussSimplex<dim> quadrature(2);
    const auto               xq = transfer::quadrature_points(tria, quadrature);
    // The standard state layout (b̄ᵉ, J, ξ, ξ̇, σ_y, plastic power), which the
    // indices first + 0 … first + 10 below follow.
    const NeoHooke model;

    // Material states: ξ, ξ̇, J, σ_y linear in x; b̄ᵉ a smooth SPD field.
    std::vector<MaterialState> states(xq.size());
    for (unsigned int i = 0; i < xq.size(); ++i)
      {
        states[i].xi           = linear(xq[i]);
        states[i].xi_rate      = 2 + linear(xq[i]);
        states[i].J            = 1 + 0.1 * linear(xq[i]);
        states[i].yield_stress = 3e8 * (1 + linear(xq[i]));
        states[i].be_bar       = be_field(xq[i], 0.5);
      }

    // 1. Gauss → nodes.
    ParticleCloud<dim> cloud = make_particle_cloud(mesh, {"marker"});
    const unsigned int first = transfer::smooth_to_vertices(tria, quadrature, states, model, cloud);
    double             err_v = 0, det_err = 0;
    for (unsigned int v = 0; v < cloud.size(); ++v)
      {
        const auto &x = cloud.positions[v];
        err_v         = std::max(err_v, std::abs(cloud.field(v, first + 7) - linear(x)));
        err_v         = std::max(err_v, std::abs(cloud.field(v, first + 8) - (2 + linear(x))));
        err_v         = std::max(err_v, std::abs(cloud.field(v, first + 6) - (1 + 0.1 * linear(x))));
        SymmetricTensor<2, 3> b;
        b[0][0] = cloud.field(v, first + 0), b[1][1] = cloud.field(v, first + 1), b[2][2] = cloud.field(v, first + 2);
        b[0][1] = cloud.field(v, first + 3), b[0][2] = cloud.field(v, first + 4), b[1][2] = cloud.field(v, first + 5);
        det_err = std::max(det_err, std::abs(determinant(b) - 1));
      }
    check(err_v < 1e-12, D + " smoothing: linear fields exact at every vertex (incl. boundary)", err_v, 1e-12);
    check(det_err < 1e-12, D + " smoothing: |det b_e - 1| at vertices", det_err, 1e-12);

    // 2. Move the particles affinely (a linear field stays linear), remesh
    //    with refinement (new particles get interpolated values).
    Tensor<2, dim> A = unit_symmetric_tensor<dim>();
    A[0][1]          = 0.8; // shear
    A[1][1]          = 0.9;
    Tensor<1, dim> c;
    c[0] = 0.3;
    for (auto &x : cloud.positions)
      x = Point<dim>(A * x + c);
    const Tensor<2, dim> Ainv = invert(A);
    auto original = [&](const Point<dim> &y) { return Point<dim>(Ainv * (y - c)); };
    SimplexMesh<dim> moved = mesh;
    moved.vertices         = cloud.positions;

    RemeshParameters prm;
    prm.adaptive_refinement = true;
    prm.coarsening_factor   = 0;
    // Plastic power field: refine where σ_y ξ̇ is large; TOL at ~ the mean.
    double mean_power = 0;
    for (unsigned int c2 = 0; c2 < moved.cells.size(); ++c2)
      {
        double s = 0;
        for (const unsigned int v : moved.cells[c2])
          s += cloud.field(v, transfer::plastic_power_field(cloud)) / (dim + 1);
        mean_power += moved.cell_measure(c2) * s / moved.cells.size();
      }
    prm.refinement_tolerance = mean_power;
    const auto r = Remesher<dim>(prm).remesh(cloud, moved.total_measure(), 1, transfer::plastic_power_field(cloud));
    std::printf("[%s remesh] %s\n", D.c_str(), r.report.summary().c_str());
    check(r.report.success && r.report.inserted > 0, D + " remesh with refinement succeeded, particles inserted",
          r.report.inserted, 1);

    // 3. Nodes → Gauss on the new mesh.
    Triangulation<dim> tria2;
    build_triangulation(r.mesh, tria2);
    std::vector<MaterialState> states2;
    transfer::interpolate_to_quadrature(tria2, quadrature, r.cloud, model, states2);
    const auto xq2     = transfer::quadrature_points(tria2, quadrature);
    double     err_q   = 0, det_q = 0, min_xi = 1e300, min_eig = 1e300;
    for (unsigned int i = 0; i < xq2.size(); ++i)
      {
        const Point<dim> X = original(xq2[i]);
        err_q              = std::max(err_q, std::abs(states2[i].xi - linear(X)));
        err_q              = std::max(err_q, std::abs(states2[i].xi_rate - (2 + linear(X))));
        err_q              = std::max(err_q, std::abs(states2[i].J - (1 + 0.1 * linear(X))));
        err_q              = std::max(err_q, std::abs(states2[i].yield_stress / 3e8 - (1 + linear(X))));
        det_q              = std::max(det_q, std::abs(determinant(states2[i].be_bar) - 1));
        min_xi             = std::min(min_xi, states2[i].xi);
        min_eig            = std::min(min_eig, eigenvalues(states2[i].be_bar)[2]);
      }
    std::printf("[%s chain] %zu -> %zu quadrature points\n", D.c_str(), xq.size(), xq2.size());
    check(err_q < 1e-12, D + " smooth→remesh→interpolate: linear fields exact at new Gauss points", err_q, 1e-12);
    check(det_q < 1e-12, D + " after transfer: |det b_e - 1| at Gauss points", det_q, 1e-12);
    check(min_eig > 0, D + " after transfer: b_e positive definite (min eigenvalue)", min_eig, 0);
    check(min_xi >= 0, D + " after transfer: min xi >= 0", min_xi, 0);

    // 4. Bounds with a kinked ξ = max(0, x − 0.5) and a strongly varying b̄ᵉ:
    //    the linear fit overshoots below 0 next to the kink; it must be clamped.
    for (unsigned int i = 0; i < xq.size(); ++i)
      {
        states[i].xi      = std::max(0.0, xq[i][0] - 0.5);
        states[i].xi_rate = std::max(0.0, 0.5 - xq[i][0]);
        states[i].be_bar  = be_field(xq[i], 5.0 + 20 * (xq[i][0] > 0.5));
      }
    for (const auto method : {transfer::Smoothing::volume_weighted_linear_fit, transfer::Smoothing::volume_weighted_average})
      {
        ParticleCloud<dim> c2 = make_particle_cloud(mesh);
        const unsigned int f2 = transfer::smooth_to_vertices(tria, quadrature, states, model, c2, method);
        double             mn = 1e300, dt = 0, mn_rate = 1e300;
        for (unsigned int v = 0; v < c2.size(); ++v)
          {
            mn      = std::min(mn, c2.field(v, f2 + 7));
            mn_rate = std::min(mn_rate, c2.field(v, f2 + 8));
            SymmetricTensor<2, 3> b;
            b[0][0] = c2.field(v, f2 + 0), b[1][1] = c2.field(v, f2 + 1), b[2][2] = c2.field(v, f2 + 2);
            b[0][1] = c2.field(v, f2 + 3), b[0][2] = c2.field(v, f2 + 4), b[1][2] = c2.field(v, f2 + 5);
            dt = std::max(dt, std::abs(determinant(b) - 1));
          }
        const std::string m = method == transfer::Smoothing::volume_weighted_average ? "average" : "linear fit";
        check(mn >= 0 && mn_rate >= 0, D + " kinked xi, " + m + ": min nodal xi, xi_rate >= 0", std::min(mn, mn_rate), 0);
        check(dt < 1e-12, D + " strongly varying b_e, " + m + ": |det b_e - 1| at vertices", dt, 1e-12);
        std::vector<MaterialState> s3;
        transfer::interpolate_to_quadrature(tria, quadrature, c2, model, s3);
        double dq = 0, mq = 1e300;
        for (const auto &s : s3)
          {
            dq = std::max(dq, std::abs(determinant(s.be_bar) - 1));
            mq = std::min(mq, s.xi);
          }
        check(dq < 1e-12 && mq >= 0, D + " kinked, " + m + ": back at Gauss points |det b_e - 1|, xi >= 0", dq, 1e-12);
      }
  }
  /// Largest |ξ| difference and largest |b̄ᵉ| component difference between
  /// the state values at first + k of two clouds.
  template <int dim>
  std::array<double, 2>
  state_difference(const ParticleCloud<dim> &a, unsigned int fa, const ParticleCloud<dim> &b, unsigned int fb)
  {
    std::array<double, 2> d{};
    for (unsigned int v = 0; v < a.size(); ++v)
      {
        d[0] = std::max(d[0], std::abs(a.field(v, fa + 7) - b.field(v, fb + 7)));
        for (unsigned int k = 0; k < 6; ++k)
          d[1] = std::max(d[1], std::abs(a.field(v, fa + k) - b.field(v, fb + k)));
      }
    return d;
  }

  /// Remesh cycles on one mesh with a kinked plastic strain and a strongly
  /// varying b̄ᵉ at the particles (Remeshing/State transfer): each cycle
  /// interpolates the particles' values to the Gauss points, changes them by
  /// `increment` (ξ only), and transfers them back. The plain fit replaces
  /// the particles' values by a smoothed copy at every cycle and so diffuses
  /// the kink; the increment transfer gives back each particle's own value
  /// plus the increment, exactly.
  template <int dim>
  void
  test_increment_transfer()
  {
    const std::string D    = std::to_string(dim) + "D";
    auto              mesh = jittered_block<dim>();
    Triangulation<dim> tria;
    build_triangulation(mesh, tria);
    const QGaussSimplex<dim> quadrature(2);
    const NeoHooke           model;
    const StateLayout       &layout = model.state_layout();

    // The particles' values: ξ = 2 max(0, x − 0.5), b̄ᵉ strongly varying.
    ParticleCloud<dim> initial = make_particle_cloud(mesh);
    unsigned int       f0      = initial.add_field(layout.value_names()[0]);
    for (unsigned int k = 1; k < layout.n_values(); ++k)
      initial.add_field(layout.value_names()[k]);
    for (unsigned int v = 0; v < initial.size(); ++v)
      {
        MaterialState s;
        s.xi     = 2 * std::max(0.0, initial.positions[v][0] - 0.5);
        s.be_bar = be_field(initial.positions[v], 2.0);
        model.pack_state(s, initial.fields_of(v) + f0);
      }
    const unsigned int cycles = 50;
    for (const double increment : {0.0, 0.01})
      {
        // full: the state fields are the particles' values.
        ParticleCloud<dim> full = initial;
        // increment: the particles' own values in the history fields too.
        ParticleCloud<dim> kept = initial;
        const auto         names = transfer::history_field_names(layout);
        const unsigned int h0    = kept.add_field(names[0]);
        for (unsigned int k = 1; k < names.size(); ++k)
          kept.add_field(names[k]);
        for (unsigned int v = 0; v < kept.size(); ++v)
          std::copy(kept.fields_of(v) + f0, kept.fields_of(v) + f0 + layout.n_values(), kept.fields_of(v) + h0);
        std::vector<MaterialState> states;
        for (unsigned int c = 0; c < cycles; ++c)
          {
            transfer::interpolate_to_quadrature(tria, quadrature, full, model, states);
            for (auto &s : states)
              s.xi += increment;
            transfer::smooth_to_vertices(tria, quadrature, states, model, full);
            transfer::interpolate_to_quadrature(tria, quadrature, kept, model, states);
            for (auto &s : states)
              s.xi += increment;
            transfer::smooth_increment_to_vertices(tria, quadrature, states, model, kept);
          }
        // The exact result: the initial values, ξ + cycles · increment.
        ParticleCloud<dim> exact = initial;
        for (unsigned int v = 0; v < exact.size(); ++v)
          exact.field(v, f0 + 7) += cycles * increment;
        const auto        d_full = state_difference(full, f0, exact, f0);
        const auto        d_kept = state_difference(kept, f0, exact, f0);
        const auto        d_hist = state_difference(kept, h0, kept, f0);
        const std::string what   = D + " " + std::to_string(cycles) + " remesh cycles, dxi = " +
                                 std::to_string(increment).substr(0, 4) + ": ";
        check(d_kept[0] < 1e-12 && d_kept[1] < 1e-12, what + "increment transfer keeps xi, b_e (max error)",
              std::max(d_kept[0], d_kept[1]), 1e-12);
        check(d_hist[0] == 0 && d_hist[1] == 0, what + "history fields = state fields", d_hist[0] + d_hist[1], 0);
        // The plain fit diffuses the kink of ξ (a jump in slope of 2, cells
        // of 0.1 in 2D and 0.2 in 3D): measured 0.393 in 2D, 0.418 in 3D.
        check(d_full[0] > 0.02, what + "plain fit moves the kinked xi (max change)", d_full[0], 0.02);
      }
  }
} // namespace

int
main()
{
  try
    {
      test_chain<2>();
      test_chain<3>();
      test_increment_transfer<2>();
      test_increment_transfer<3>();
    }
  catch (const std::exception &e)
    {
      std::printf("FAIL exception: %s\n", e.what());
      return 1;
    }
  std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}
