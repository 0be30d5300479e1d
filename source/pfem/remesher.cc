// PFEM mesh regeneration (Section 3, points 3–4; Sections 3.1, 3.2): the
// sequence of steps; each step lives in its own file (see remesh_state.h).
#include <deal.II/base/exceptions.h>

#include <pfem_cut/pfem/bodies.h>
#include <pfem_cut/pfem/boundary_ids.h>
#include <pfem_cut/pfem/material_preservation.h>
#include <pfem_cut/pfem/node_removal.h>
#include <pfem_cut/pfem/refinement.h>
#include <pfem_cut/pfem/remesh_state.h>
#include <pfem_cut/pfem/remesher.h>

#include <limits>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    using namespace remeshing;

    template <int dim>
    void
    check_input(const ParticleCloud<dim> &input, unsigned int plastic_power_field)
    {
      AssertThrow(input.boundary_tags.empty() || input.boundary_tags.size() == input.size(),
                  ExcMessage("Remesher: " + std::to_string(input.boundary_tags.size()) + " tag masks for " +
                             std::to_string(input.size()) + " particles"));
      AssertThrow(input.values.size() == std::size_t(input.size()) * input.n_fields(),
                  ExcMessage("Remesher: the cloud has " + std::to_string(input.values.size()) +
                             " nodal values, expected " + std::to_string(input.size()) + " particles x " +
                             std::to_string(input.n_fields()) + " fields"));
      AssertThrow(plastic_power_field == numbers::invalid_unsigned_int || plastic_power_field < input.n_fields(),
                  ExcMessage("Remesher: plastic power field " + std::to_string(plastic_power_field) + " of " +
                             std::to_string(input.n_fields())));
    }

    /// The new cloud: the particles of kept simplices, survivors in their
    /// old order, then the inserted ones; counts the others that were
    /// alive (isolated by the α-shape, or in a dropped body). Returns the
    /// new index of every particle of the state.
    template <int dim>
    std::vector<unsigned int>
    collect_particles(const RemeshState<dim> &s, const Bodies &bodies, RemeshResult<dim> &result)
    {
      std::vector<char> used(s.cloud.size(), 0);
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          for (const unsigned int v : s.cells[c])
            used[v] = 1;
      std::vector<unsigned int> new_index(s.cloud.size(), numbers::invalid_unsigned_int);
      ParticleCloud<dim>       &out = result.cloud;
      out                            = ParticleCloud<dim>(s.cloud.field_names());
      for (unsigned int p = 0; p < s.cloud.size(); ++p)
        if (used[p])
          {
            new_index[p] = out.add_particle(s.cloud.positions[p], s.cloud.boundary_tags[p], s.cloud.fields_of(p));
            result.source.push_back(p < s.input.size() ? p : numbers::invalid_unsigned_int);
          }
        else if (s.alive[p])
          ++(bodies.in_dropped_body[p] ? result.report.removed_small_body : result.report.removed_isolated);
      result.report.particles_out = out.size();
      return new_index;
    }

    /// The mesh of the kept simplices, positively oriented, with its
    /// boundary faces and their ids.
    template <int dim>
    void
    make_mesh(const RemeshState<dim> &s, const Bodies &bodies, const std::vector<unsigned int> &new_index,
              RemeshResult<dim> &result)
    {
      SimplexMesh<dim> &mesh = result.mesh;
      mesh.vertices          = result.cloud.positions;
      mesh.cells.reserve(s.cells.size());
      result.cell_body.reserve(s.cells.size());
      for (unsigned int c = 0; c < s.cells.size(); ++c)
        if (s.keep[c])
          {
            typename RemeshState<dim>::Cell cell;
            for (unsigned int v = 0; v <= dim; ++v)
              cell[v] = new_index[s.cells[c][v]];
            mesh.cells.push_back(cell);
            result.cell_body.push_back(bodies.cell_body[c]);
          }
      mesh.orient_positively();
      mesh.boundary_faces = boundary_faces_of(mesh);
      assign_boundary_ids(mesh, result.cloud.boundary_tags, s.parameters.free_surface_id);
      result.report.cells          = mesh.cells.size();
      result.report.boundary_faces = mesh.boundary_faces.size();
      result.report.delaunay_cells = s.cells.size();
    }

    /// Never lets an empty, inverted or zero-measure mesh through, and never
    /// runs on silently after losing material. Fewer bodies: lost, if the
    /// α-shape isolated particles; dropped, if only a fragment below
    /// Minimum cells per body went (a 3D fragment of 8 tetrahedra that lost
    /// cells stopped the 3D cut at seed 2 as "lost"); else merged (a separated fragment
    /// touched its body again and the Delaunay joined them, PFEM's contact
    /// between bodies; the measure check bounds the gap filled). cut2d with
    /// TOL refinement at 0.1 mm: a 3-cell fragment of the entry corner
    /// rejoins the workpiece at step 120.
    template <int dim>
    void
    check_result(const SimplexMesh<dim> &mesh, const RemeshParameters &P, unsigned int bodies_before,
                 RemeshReport &rep)
    {
      rep.measure_after    = 0;
      rep.min_cell_measure = std::numeric_limits<double>::infinity();
      for (unsigned int c = 0; c < mesh.cells.size(); ++c)
        {
          const double m = mesh.cell_measure(c);
          rep.measure_after += m;
          rep.min_cell_measure = std::min(rep.min_cell_measure, m);
        }
      std::ostringstream why;
      if (mesh.cells.empty())
        why << "no simplex left (all particles collinear/coplanar, or Remeshing/Alpha too small)";
      else if (!(rep.min_cell_measure > 0))
        why << "a cell of measure " << rep.min_cell_measure << " would reach deal.II";
      if (rep.measure_before > 0)
        {
          rep.relative_change = rep.measure_after / rep.measure_before - 1.0;
          if (why.str().empty() && !(std::abs(rep.relative_change) <= P.max_measure_change))
            why << "the area/volume changed by " << 100 * rep.relative_change << "% (" << rep.measure_before
                << " -> " << rep.measure_after << "), more than Remeshing/Maximum volume loss fraction = "
                << P.max_measure_change << "; Remeshing/Alpha (" << P.alpha << ") may be too small";
        }
      if (why.str().empty() && bodies_before > 0 && rep.bodies < bodies_before)
        {
          if (rep.removed_isolated > 0)
            why << "a body was lost: " << bodies_before << " before, " << rep.bodies << " after ("
                << rep.removed_isolated << " particles isolated by the alpha-shape, " << rep.removed_small_body
                << " in bodies below Remeshing/Minimum cells per body)";
          else if (rep.removed_small_body == 0)
            rep.bodies_merged = bodies_before - rep.bodies;
          // Else a fragment shrank below Minimum cells per body and was
          // dropped: no chip has so few cells, and its measure is in the
          // change checked above.
        }
      rep.success = why.str().empty();
      rep.message = why.str();
    }
  } // namespace

  template <int dim>
  Remesher<dim>::Remesher(const RemeshParameters &parameters)
    : parameters(parameters)
  {
    parameters.check();
  }

  template <int dim>
  RemeshResult<dim>
  Remesher<dim>::remesh(const ParticleCloud<dim> &input,
                        double                    measure_before,
                        unsigned int              bodies_before,
                        unsigned int              plastic_power_field) const
  {
    const auto t_start = Clock::now();
    check_input(input, plastic_power_field);
    RemeshResult<dim> result;
    result.report.particles_in   = input.size();
    result.report.measure_before = measure_before;
    RemeshState<dim> state(input, parameters, obstacle, minimum_element_size, result.report);

    // Section 3, point 4: Delaunay triangulation of all particles.
    state.triangulate(0);
    // Section 3.1: α-shape and quality control by node removal.
    run_quality_control(state);
    // The α-shape keeps material at the tool and material that grew
    // (doc/pfem.md).
    if (parameters.keep_material_at_obstacle)
      keep_material_at_obstacle(state);
    if (parameters.preserve_material)
      preserve_grown_material(state);
    // Section 3.2: refinement and coarsening by plastic power.
    if (parameters.adaptive_refinement && plastic_power_field < input.n_fields() && !state.cells.empty())
      refine_and_coarsen(state, plastic_power_field);
    // Section 3.1: bodies (a chip that separates); the new cloud and mesh.
    const Bodies bodies  = find_bodies(state);
    result.report.bodies = bodies.n_bodies;
    make_mesh(state, bodies, collect_particles(state, bodies, result), result);
    check_result(result.mesh, parameters, bodies_before, result.report);
    result.report.seconds_total = seconds_since(t_start);
    return result;
  }

  template class Remesher<2>;
  template class Remesher<3>;
  template struct RemeshResult<2>;
  template struct RemeshResult<3>;
} // namespace pfem_cut
