#include <pfem_cut/geometry/graded_cloud.h>
#include <pfem_cut/pfem/delaunay.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace pfem_cut
{
  namespace
  {
    constexpr unsigned int unbounded_level = std::numeric_limits<unsigned int>::max();

    /// How often 2 divides k (unbounded for k = 0).
    unsigned int
    halvings(long k)
    {
      if (k == 0)
        return unbounded_level;
      unsigned int l = 0;
      for (k = std::labs(k); k % 2 == 0; k /= 2)
        ++l;
      return l;
    }

    /// Distance of x from the axis-aligned region [lo, hi].
    double
    distance_to_region(const Point<2> &x, const std::vector<double> &lo, const std::vector<double> &hi)
    {
      double d2 = 0;
      for (unsigned int d = 0; d < 2; ++d)
        {
          const double out = std::max({lo[d] - x[d], x[d] - hi[d], 0.0});
          d2 += out * out;
        }
      return std::sqrt(d2);
    }
  } // namespace

  std::vector<Point<2>>
  graded_box_particles(const GradedBox &box)
  {
    std::array<double, 2> h0;
    std::array<long, 2>   n, centre;
    for (unsigned int d = 0; d < 2; ++d)
      {
        n[d]      = box.subdivisions[d];
        h0[d]     = (box.upper[d] - box.lower[d]) / n[d];
        centre[d] = std::lround((0.5 * (box.fine_lower[d] + box.fine_upper[d]) - box.lower[d]) / h0[d]);
      }
    const double h_fine = std::min(h0[0], h0[1]);
    std::vector<Point<2>> particles;
    for (long j = 0; j <= n[1]; ++j)
      for (long i = 0; i <= n[0]; ++i)
        {
          const std::array<long, 2> index{{i, j}};
          const Point<2>            x(box.lower[0] + i * h0[0], box.lower[1] + j * h0[1]);
          double h = h_fine + box.rate * distance_to_region(x, box.fine_lower, box.fine_upper);
          if (box.max_spacing > 0)
            h = std::min(h, box.max_spacing);
          const unsigned int wanted = static_cast<unsigned int>(std::floor(std::log2(h / h_fine) + 1e-12));
          unsigned int       level  = unbounded_level;
          bool               keep   = true;
          for (unsigned int d = 0; d < 2; ++d)
            {
              const bool on_face = index[d] == 0 || index[d] == n[d];
              if (!on_face)
                {
                  level = std::min(level, halvings(index[d] - centre[d]));
                  // Closer to a face than half this level's spacing.
                  const long half = wanted == 0 ? 0 : (1L << (wanted - 1));
                  if (std::min(index[d], n[d] - index[d]) < half)
                    keep = false;
                }
            }
          if (keep && level >= wanted)
            particles.push_back(x);
        }
    return particles;
  }

  SimplexMesh<2>
  graded_box_mesh(const GradedBox &box)
  {
    SimplexMesh<2> mesh;
    mesh.vertices = graded_box_particles(box);
    remeshing::Delaunay<2> delaunay;
    delaunay.build(mesh.vertices, std::vector<char>(mesh.vertices.size(), 1));
    std::vector<std::array<int, 3>> neighbours;
    delaunay.extract(mesh.cells, neighbours);
    mesh.orient_positively();
    return mesh;
  }
} // namespace pfem_cut
