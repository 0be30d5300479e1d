// Bodies of the α-shape (Section 3.1) and of a mesh.
#include <pfem_cut/pfem/bodies.h>
#include <pfem_cut/pfem/face_adjacency.h>
#include <pfem_cut/pfem/remesher.h>

namespace pfem_cut
{
  template <int dim>
  remeshing::Bodies
  remeshing::find_bodies(RemeshState<dim> &s)
  {
    std::vector<unsigned int>       component;
    const std::vector<unsigned int> size = label_components<dim>(s.nbr, s.keep, component);
    std::vector<unsigned int>       body_id(size.size(), numbers::invalid_unsigned_int);
    Bodies                          bodies;
    for (unsigned int b = 0; b < size.size(); ++b)
      if (size[b] >= s.parameters.min_cells_per_body)
        body_id[b] = bodies.n_bodies++;
    bodies.cell_body.assign(s.cells.size(), numbers::invalid_unsigned_int);
    bodies.in_dropped_body.assign(s.cloud.size(), 0);
    for (unsigned int c = 0; c < s.cells.size(); ++c)
      if (s.keep[c])
        {
          bodies.cell_body[c] = body_id[component[c]];
          if (bodies.cell_body[c] != numbers::invalid_unsigned_int)
            continue;
          s.keep[c] = 0;
          for (const unsigned int v : s.cells[c])
            bodies.in_dropped_body[v] = 1;
        }
    return bodies;
  }

  template <int dim>
  unsigned int
  count_bodies(const SimplexMesh<dim> &mesh)
  {
    std::vector<unsigned int> component;
    return remeshing::label_components<dim>(remeshing::face_neighbours<dim>(mesh.cells),
                                            std::vector<char>(mesh.cells.size(), 1), component)
      .size();
  }

  template remeshing::Bodies remeshing::find_bodies(RemeshState<2> &);
  template remeshing::Bodies remeshing::find_bodies(RemeshState<3> &);
  template unsigned int count_bodies(const SimplexMesh<2> &);
  template unsigned int count_bodies(const SimplexMesh<3> &);
} // namespace pfem_cut
