#pragma once
// The working state of one mesh regeneration, shared by its steps
// (delaunay, alpha_shape, node_removal, material_preservation, refinement,
// bodies): the particles with the inserted ones appended, which of them are
// alive, their Delaunay triangulation and its classification by the
// α-shape. Internal to the remesher.

#include <pfem_cut/pfem/delaunay.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/pfem/previous_mesh.h>
#include <pfem_cut/pfem/remesh_parameters.h>
#include <pfem_cut/pfem/simplex_geometry.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace pfem_cut::remeshing
{
  using Clock = std::chrono::steady_clock;

  inline double
  seconds_since(const Clock::time_point &t0)
  {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  /// Particles to append to the cloud: position, boundary-tag mask and
  /// n_fields() nodal values each.
  template <int dim>
  struct NewParticles
  {
    std::vector<Point<dim>>    points;
    std::vector<std::uint64_t> tags;
    std::vector<double>        values;
  };

  template <int dim>
  struct RemeshState
  {
    using Cell = std::array<unsigned int, dim + 1>;

    RemeshState(const ParticleCloud<dim>                        &input,
                const RemeshParameters                          &parameters,
                const std::function<double(const Point<dim> &)> &obstacle,
                const std::function<double(const Point<dim> &)> &minimum_element_size,
                RemeshReport                                    &report);

    const ParticleCloud<dim>                        &input;
    const RemeshParameters                          &parameters;
    const std::function<double(const Point<dim> &)> &obstacle; ///< empty: none
    /// Local minimum element size; empty: parameters.min_element_size.
    const std::function<double(const Point<dim> &)> &minimum_element_size;
    RemeshReport                                    &report;

    /// The mesh the input particles come from, if the cloud has its cells
    /// (material preservation, the gap rule); else null.
    std::unique_ptr<const PreviousMesh<dim>> previous;
    /// The input particles, then the inserted ones.
    ParticleCloud<dim> cloud;
    /// 0 for a particle removed (or a duplicate): not in the triangulation.
    std::vector<char> alive;
    Delaunay<dim>     delaunay;

    /// The simplices of the current triangulation (after 3D sliver edge
    /// removal) and their neighbours (−1: convex hull).
    std::vector<Cell>                     cells;
    std::vector<std::array<int, dim + 1>> nbr;
    /// Per simplex: |measure|, mean edge length, α radius, h_K.
    std::vector<double> measure, mean_edge, radius, cell_h;
    /// Per particle: h_p, the local mean nodal spacing.
    std::vector<double> node_h;
    /// Per simplex: kept by the α-shape; removed as reaching into the obstacle.
    std::vector<char> keep, in_obstacle;
    /// Per particle: on a face between a kept simplex and a removed one.
    std::vector<char> on_boundary;

    bool
    passes_radius_test(unsigned int c) const
    {
      return radius[c] <= parameters.alpha * cell_h[c];
    }
    /// Section 3.1: measure below the sliver factor times the regular
    /// simplex with the same mean edge length. A shape test: it does not
    /// depend on the neighbours, so refined regions are not slivers.
    bool
    is_sliver(unsigned int c) const
    {
      return measure[c] < parameters.sliver_factor * regular_measure<dim>(mean_edge[c]);
    }
    /// Whether face i of kept simplex c lies on the boundary of the α-shape.
    bool
    is_boundary_face(unsigned int c, unsigned int i) const
    {
      return nbr[c][i] < 0 || !keep[nbr[c][i]];
    }
    Simplex<dim>
    simplex(const Cell &cell) const;
    Point<dim>
    centroid(const Cell &cell) const
    {
      Point<dim> p;
      for (const unsigned int v : cell)
        p += cloud.positions[v] / double(dim + 1);
      return p;
    }

    /// The minimum element size of the refinement at p (Remesher::
    /// set_minimum_element_size).
    double
    min_element_size_at(const Point<dim> &p) const
    {
      return minimum_element_size ? minimum_element_size(p) : parameters.min_element_size;
    }

    /// p itself if it lies outside the obstacle (or there is none), else
    /// its projection onto the obstacle's surface along the distance's
    /// gradient (central differences of step 1e-3·length).
    Point<dim>
    onto_obstacle_surface(const Point<dim> &p, double length) const;
    /// The gradient of the obstacle's signed distance at p (central
    /// differences of step 1e-3·length): its outward normal, of length 1
    /// where the distance is smooth. Zero without an obstacle.
    Tensor<1, dim>
    obstacle_gradient(const Point<dim> &p, double length) const;

    /// Triangulates the alive particles again; the particles from
    /// `first_new` on that coincide with another one are dropped as
    /// duplicates.
    void
    triangulate(unsigned int first_new);

    /// Appends the particles, triangulates again and returns how many were
    /// appended (duplicates included).
    unsigned int
    insert(const NewParticles<dim> &particles);
  };
} // namespace pfem_cut::remeshing
