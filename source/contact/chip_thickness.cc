#include <pfem_cut/contact/chip_thickness.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pfem_cut
{
  template <int dim>
  double
  chip_thickness(const Triangulation<dim> &tria, const RigidTool<dim> &tool, double t, double surface_y)
  {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if constexpr (dim != 2)
      return nan;
    else
      {
        const double       r      = tool.parameters().edge_radius;
        const Point<2>     c      = tool.edge_centre(t);
        const Tensor<1, 2> n      = tool.rake_normal();
        const Tensor<1, 2> along  = tool.rake_direction();
        const double       depth  = surface_y - tool.position(t)[1];
        const Point<2>     arc_end = c + r * n;
        if (!(depth > 0) || !(along[1] > 0))
          return nan;
        // The rake-face point one uncut thickness above the free surface.
        const double   s      = (surface_y + depth - arc_end[1]) / along[1];
        const Point<2> origin = arc_end + std::max(s, 0.0) * along;

        // Crossings of the ray origin + λ n (λ > 0) with the boundary faces.
        std::vector<double> crossing;
        for (const auto &cell : tria.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const Point<2>     a = cell->face(f)->vertex(0), b = cell->face(f)->vertex(1);
                const Tensor<1, 2> e = b - a, w = a - origin;
                const double       det = n[0] * (-e[1]) - n[1] * (-e[0]);
                if (std::abs(det) < 1e-300)
                  continue;
                // origin + λ n = a + μ e  →  λ n − μ e = a − origin.
                const double lambda = (w[0] * (-e[1]) - w[1] * (-e[0])) / det;
                const double mu     = (n[0] * w[1] - n[1] * w[0]) / det;
                if (lambda > 0 && mu >= 0 && mu < 1)
                  crossing.push_back(lambda);
              }
        if (crossing.empty())
          return nan;
        std::sort(crossing.begin(), crossing.end());
        // The origin lies in material iff the ray leaves it an odd number of
        // times (the chip's rake side touches the tool, so usually it does).
        const bool inside = crossing.size() % 2 == 1;
        if (inside)
          return crossing[0];
        return crossing.size() >= 2 ? crossing[1] - crossing[0] : nan;
      }
  }

  template double chip_thickness(const Triangulation<2> &, const RigidTool<2> &, double, double);
  template double chip_thickness(const Triangulation<3> &, const RigidTool<3> &, double, double);
} // namespace pfem_cut
