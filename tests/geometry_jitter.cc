// Geometry/Jitter and Geometry/Jitter seed on the box lattice, 2D and 3D:
// no jitter gives the exact lattice; a jittered node moves by less than
// Jitter times the spacing per axis, face nodes stay in their faces, the
// box keeps its measure and every cell stays positive; the displacements
// are uniform in (−Jitter, Jitter) (mean and RMS); the seed changes the
// lattice, and the same seed gives the same lattice again.
#include <pfem_cut/geometry/initial_geometry.h>

#include "test_checks.h"

#include <cmath>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  template <int dim>
  void
  check_box(const std::vector<unsigned int> &n)
  {
    const std::string tag = std::to_string(dim) + "D: ";
    std::vector<double> lower(dim, 0.0), upper(dim);
    for (unsigned int d = 0; d < dim; ++d)
      upper[d] = 1e-3 * (d + 2); // 2, 3(, 4) mm: the spacing differs per axis
    GeometryParameters p = GeometryParameters::box(lower, upper, n);
    const SimplexMesh<dim> lattice = make_initial_mesh<dim>(p);

    p.jitter = 0.1;
    const SimplexMesh<dim> seed0 = make_initial_mesh<dim>(p);
    p.jitter_seed = 7;
    const SimplexMesh<dim> seed7  = make_initial_mesh<dim>(p);
    const SimplexMesh<dim> again7 = make_initial_mesh<dim>(p);

    // On the lattice, vertex v = i + (n0+1)(j + (n1+1) k) sits at lower + ijk·h.
    double lattice_error = 0, max_move = 0, sum = 0, sum2 = 0, face_move = 0, seed_difference = 0, repeat = 0;
    unsigned int n_moved = 0;
    for (unsigned int v = 0; v < lattice.vertices.size(); ++v)
      {
        unsigned int rest = v;
        for (unsigned int d = 0; d < dim; ++d)
          {
            const unsigned int i = rest % (n[d] + 1);
            rest /= n[d] + 1;
            const double h = (upper[d] - lower[d]) / n[d];
            lattice_error  = std::max(lattice_error, std::abs(lattice.vertices[v][d] - (lower[d] + i * h)) / h);
            const double s = (seed7.vertices[v][d] - lattice.vertices[v][d]) / h;
            seed_difference = std::max(seed_difference, std::abs(seed7.vertices[v][d] - seed0.vertices[v][d]) / h);
            repeat          = std::max(repeat, std::abs(seed7.vertices[v][d] - again7.vertices[v][d]));
            if (i == 0 || i == n[d])
              face_move = std::max(face_move, std::abs(s));
            else
              {
                max_move = std::max(max_move, std::abs(s));
                sum += s;
                sum2 += s * s;
                ++n_moved;
              }
          }
      }
    check(lattice_error < 1e-12, tag + "Jitter = 0 is the lattice (max |x − x_lattice|/h)", lattice_error, 0, 1e-12);
    check(face_move == 0, tag + "face nodes keep their face coordinate (max |Δ|/h)", face_move, 0, 0);
    check(max_move < 0.1, tag + "interior moves below Jitter·h (max |Δ|/h)", max_move, 0.1, 0);
    check(max_move > 0.09, tag + "interior moves reach ~Jitter·h (max |Δ|/h)", max_move, 0.1, 0.01);
    // Uniform in (−a, a): mean 0 with standard error a/√(3 n), RMS a/√3.
    const double mean = sum / n_moved, rms = std::sqrt(sum2 / n_moved), a = 0.1;
    const double se_mean = a / std::sqrt(3.0 * n_moved);
    check(std::abs(mean) < 4 * se_mean, tag + "mean move (4 standard errors)", mean, 0, 4 * se_mean);
    check(std::abs(rms - a / std::sqrt(3.0)) < 0.1 * a / std::sqrt(3.0), tag + "RMS move = Jitter/√3 (10%)", rms,
          a / std::sqrt(3.0), 0.1 * a / std::sqrt(3.0));
    check(seed_difference > 0.1, tag + "seed 7 differs from seed 0 (max |Δx|/h)", seed_difference, 0.2, 0.1);
    check(repeat == 0, tag + "the same seed gives the same lattice (max |Δx|)", repeat, 0, 0);

    double box = 1;
    for (unsigned int d = 0; d < dim; ++d)
      box *= upper[d] - lower[d];
    double min_ratio = 1e300;
    const double cell_lattice = lattice.cell_measure(0);
    for (unsigned int c = 0; c < seed7.cells.size(); ++c)
      min_ratio = std::min(min_ratio, seed7.cell_measure(c) / cell_lattice);
    check(std::abs(seed7.total_measure() / box - 1) < 1e-12, tag + "jittered mesh fills the box (measure / box)",
          seed7.total_measure() / box, 1, 1e-12);
    check(min_ratio > 0.3, tag + "smallest jittered cell / lattice cell", min_ratio, 1, 0.7);
  }
} // namespace

int
main()
{
  check_box<2>({20, 15});
  check_box<3>({8, 6, 5});
  return test_checks::finish();
}
