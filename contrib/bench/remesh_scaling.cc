// Remesh time against particle count (doc/pfem.md): jittered block clouds,
// 1e3..1e6 particles in 2D and 1e3..1e5 in 3D, default RemeshParameters,
// one remesh per size (best of `repeats`). Prints CSV:
//   dim,particles,cells,seconds_total,seconds_delaunay,seconds_alpha,relative_change,
//   quality_passes,removed,status
#include <pfem_cut/pfem/remesher.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace pfem_cut;

namespace
{
  std::uint64_t state = 7;
  double
  rnd()
  {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(state >> 11) / double(1ULL << 53) - 0.5;
  }

  RemeshParameters parameters;

  template <int dim>
  void
  run(unsigned int target, unsigned int repeats)
  {
    const unsigned int n = std::max(2u, (unsigned int)std::lround(std::pow(double(target), 1.0 / dim)));
    ParticleCloud<dim> cloud({"pp"});
    const double       h = 1.0 / (n - 1);
    for (unsigned int k = 0; k < (dim == 3 ? n : 1); ++k)
      for (unsigned int j = 0; j < n; ++j)
        for (unsigned int i = 0; i < n; ++i)
          {
            Point<dim>    x;
            unsigned int  idx[3] = {i, j, k};
            std::uint64_t tags   = 0;
            for (unsigned int d = 0; d < dim; ++d)
              {
                x[d] = idx[d] * h;
                if (idx[d] == 0)
                  tags |= 1u << (2 * d);
                if (idx[d] == n - 1)
                  tags |= 1u << (2 * d + 1);
              }
            if (tags == 0) // jitter the interior: no degenerate co-spherical sets
              for (unsigned int d = 0; d < dim; ++d)
                x[d] += 0.2 * h * rnd();
            cloud.add_particle(x, tags);
          }
    double best = 1e300, dl = 0, al = 0;
    RemeshResult<dim> r;
    for (unsigned int rep = 0; rep < repeats; ++rep)
      {
        r = Remesher<dim>(parameters).remesh(cloud, 1.0, 1);
        if (r.report.seconds_total < best)
          {
            best = r.report.seconds_total;
            dl   = r.report.seconds_delaunay;
            al   = r.report.seconds_alpha;
          }
      }
    std::printf("%d,%u,%u,%.6f,%.6f,%.6f,%.3e,%u,%u,%s\n", dim, cloud.size(), r.report.cells, best, dl, al,
                r.report.relative_change, r.report.quality_iterations,
                r.report.removed_short_edge + r.report.removed_sliver, r.report.success ? "ok" : "FAILED");
    std::fflush(stdout);
  }
} // namespace

int
main(int argc, char **argv)
{
  // Arguments: [max N 2D] [max N 3D] [Sliver factor]
  const unsigned int max2 = argc > 1 ? std::atoi(argv[1]) : 1000000, max3 = argc > 2 ? std::atoi(argv[2]) : 100000;
  if (argc > 3)
    parameters.sliver_factor = std::atof(argv[3]);
  std::printf("dim,particles,cells,seconds_total,seconds_delaunay,seconds_alpha,relative_change,quality_passes,removed,status\n");
  for (double n = 1e3; n <= max2 * 1.0001; n *= std::sqrt(10.0))
    run<2>(std::lround(n), n < 1e5 ? 3 : 1);
  for (double n = 1e3; n <= max3 * 1.0001; n *= std::sqrt(10.0))
    run<3>(std::lround(n), n < 3e4 ? 3 : 1);
}
