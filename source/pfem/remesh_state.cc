// The working state of one mesh regeneration: triangulation and insertion.
#include <pfem_cut/pfem/remesh_state.h>

namespace pfem_cut::remeshing
{
  template <int dim>
  RemeshState<dim>::RemeshState(const ParticleCloud<dim>                        &input,
                                const RemeshParameters                          &parameters,
                                const std::function<double(const Point<dim> &)> &obstacle,
                                const std::function<double(const Point<dim> &)> &minimum_element_size,
                                RemeshReport                                    &report)
    : input(input)
    , parameters(parameters)
    , obstacle(obstacle)
    , minimum_element_size(minimum_element_size)
    , report(report)
    , cloud(input)
    , alive(input.size(), 1)
  {
    cloud.boundary_tags.resize(cloud.size(), 0);
    if (!input.previous_cells.empty())
      previous = std::make_unique<const PreviousMesh<dim>>(input);
  }

  template <int dim>
  Simplex<dim>
  RemeshState<dim>::simplex(const Cell &cell) const
  {
    Simplex<dim> x;
    for (unsigned int v = 0; v <= dim; ++v)
      x[v] = cloud.positions[cell[v]];
    return x;
  }

  template <int dim>
  Point<dim>
  RemeshState<dim>::onto_obstacle_surface(const Point<dim> &p, double length) const
  {
    if (!obstacle)
      return p;
    const double phi = obstacle(p);
    if (!(phi < 0))
      return p;
    const Tensor<1, dim> gradient = obstacle_gradient(p, length);
    const double         g2       = gradient.norm_square();
    return g2 > 0 ? Point<dim>(p - (phi / g2) * gradient) : p;
  }

  template <int dim>
  Tensor<1, dim>
  RemeshState<dim>::obstacle_gradient(const Point<dim> &p, double length) const
  {
    Tensor<1, dim> gradient;
    if (!obstacle)
      return gradient;
    const double h = 1e-3 * length;
    for (unsigned int d = 0; d < dim; ++d)
      {
        Point<dim> a = p, b = p;
        a[d] -= h;
        b[d] += h;
        gradient[d] = (obstacle(b) - obstacle(a)) / (2 * h);
      }
    return gradient;
  }

  template <int dim>
  void
  RemeshState<dim>::triangulate(unsigned int first_new)
  {
    const auto t = Clock::now();
    delaunay.build(cloud.positions, alive);
    for (unsigned int p = first_new; p < cloud.size(); ++p)
      {
        alive[p] = delaunay.has(p);
        report.removed_duplicate += !alive[p];
      }
    report.seconds_delaunay += seconds_since(t);
  }

  template <int dim>
  unsigned int
  RemeshState<dim>::insert(const NewParticles<dim> &particles)
  {
    const unsigned int first = cloud.size();
    const unsigned int nf    = cloud.n_fields();
    for (unsigned int k = 0; k < particles.points.size(); ++k)
      cloud.add_particle(particles.points[k], particles.tags[k], particles.values.data() + std::size_t(k) * nf);
    alive.resize(cloud.size(), 1);
    triangulate(first);
    report.inserted += cloud.size() - first;
    return cloud.size() - first;
  }

  template struct RemeshState<2>;
  template struct RemeshState<3>;
} // namespace pfem_cut::remeshing
