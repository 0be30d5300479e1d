#pragma once

#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/geometry/simplex_mesh.h>

#include <string>
#include <vector>

namespace pfem_cut
{
  /**
   * The initial workpiece: a structured simplex mesh of a box (rectangle in
   * 2D) or of Cook's membrane, or a box filled with a graded particle cloud
   * (fine only in a region), with boundary ids, from "subsection Geometry".
   *
   * Box faces get deal.II's ids: x-: 0, x+: 1, y-: 2, y+: 3, z-: 4, z+: 5.
   * Cook's membrane (2D): left (clamped) 0, right (loaded) 1, bottom 2, top 3.
   * "Boundary regions" then overrides ids where an expression of the face
   * centroid (x, y, z) is non-zero, e.g. "6: (y > 0.99) * (x < 0.5)".
   */
  struct GeometryParameters
  {
    std::string               shape = "box";
    std::vector<double>       lower, upper;
    std::vector<unsigned int> subdivisions;
    /// Power-law grading per axis towards the cluster point: 1 = uniform.
    std::vector<double>       grading;
    /// Per-axis coordinate where the grading clusters nodes (box only);
    /// empty = the lower corner.
    std::vector<double>       cluster_point;
    std::string               boundary_regions;
    /// Box only: deterministic perturbation of the lattice nodes, per axis a
    /// fraction in (−jitter, jitter) of the smaller adjacent spacing; nodes on
    /// a box face move only within it (0 = the regular lattice).
    double                    jitter = 0;
    /// Which pseudo-random sequence the jitter follows (0 = the original).
    unsigned int              jitter_seed = 0;
    /// Box only (2D): the region [lower corner, upper corner] where the
    /// particles keep the lattice spacing; empty = the whole box
    /// (GradedBox, geometry/graded_cloud.h).
    std::vector<double>       fine_region;
    /// Growth of the particle spacing per unit distance from the fine region.
    double                    coarsening_rate = 0.5;
    /// Largest particle spacing of the graded cloud [m] (0: no bound).
    double                    maximum_spacing = 0;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm, unsigned int dim);
    /// The checks of Fine region and its companions (one-line input errors).
    void        check_fine_region(unsigned int dim) const;

    /// A uniform box [lower, upper] with the given cells per axis (for scenes
    /// set up in code, e.g. tests).
    static GeometryParameters
    box(const std::vector<double> &lower, const std::vector<double> &upper,
        const std::vector<unsigned int> &subdivisions)
    {
      GeometryParameters g;
      g.shape         = "box";
      g.lower         = lower;
      g.upper         = upper;
      g.subdivisions  = subdivisions;
      g.grading.assign(lower.size(), 1.0);
      g.cluster_point = lower;
      return g;
    }
  };

  template <int dim>
  SimplexMesh<dim>
  make_initial_mesh(const GeometryParameters &p);
} // namespace pfem_cut
