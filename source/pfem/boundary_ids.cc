// Boundary ids of the regenerated mesh from the particles' tags.
#include <pfem_cut/pfem/boundary_ids.h>
#include <pfem_cut/pfem/particle_cloud.h>

#include <algorithm>

namespace pfem_cut::remeshing
{
  namespace
  {
    using Edge = std::pair<unsigned int, unsigned int>;

    Tensor<1, 3>
    unit_normal(const SimplexMesh<3> &mesh, unsigned int f)
    {
      const auto        &v = mesh.boundary_faces[f].vertices;
      const Tensor<1, 3> n =
        cross_product_3d(mesh.vertices[v[1]] - mesh.vertices[v[0]], mesh.vertices[v[2]] - mesh.vertices[v[0]]);
      const double l = n.norm();
      return l > 0 ? Tensor<1, 3>(n / l) : n;
    }

    /// Edge → boundary faces containing it, sorted by edge.
    std::vector<std::pair<Edge, unsigned int>>
    faces_by_edge(const SimplexMesh<3> &mesh)
    {
      const auto                                &faces = mesh.boundary_faces;
      std::vector<std::pair<Edge, unsigned int>> edge_face;
      edge_face.reserve(3 * faces.size());
      for (unsigned int f = 0; f < faces.size(); ++f)
        for (unsigned int i = 0; i < 3; ++i)
          {
            const unsigned int a = faces[f].vertices[i], b = faces[f].vertices[(i + 1) % 3];
            edge_face.push_back({{std::min(a, b), std::max(a, b)}, f});
          }
      std::sort(edge_face.begin(), edge_face.end());
      return edge_face;
    }

    /// The id of ambiguous face f: among its edge-neighbours on the boundary
    /// whose id is one of its shared tags and who are themselves
    /// unambiguous, that of the one whose normal is the most parallel to
    /// its own (boundary_faces_of orients both normals outwards); its own
    /// id if there is none.
    types::boundary_id
    id_from_neighbours(const SimplexMesh<3> &mesh, unsigned int f, const std::vector<std::uint64_t> &common,
                       const std::vector<char> &ambiguous, const std::vector<std::pair<Edge, unsigned int>> &edge_face)
    {
      const auto        &faces = mesh.boundary_faces;
      const Tensor<1, 3> n     = unit_normal(mesh, f);
      types::boundary_id id    = faces[f].id;
      double             best  = -2;
      for (unsigned int i = 0; i < 3; ++i)
        {
          const unsigned int a = faces[f].vertices[i], b = faces[f].vertices[(i + 1) % 3];
          const Edge         key(std::min(a, b), std::max(a, b));
          for (auto it = std::lower_bound(edge_face.begin(), edge_face.end(), std::make_pair(key, 0u));
               it != edge_face.end() && it->first == key; ++it)
            {
              const unsigned int g = it->second;
              if (g == f || ambiguous[g] || faces[g].id >= 64 || !((common[f] >> faces[g].id) & 1))
                continue;
              const double c = scalar_product(n, unit_normal(mesh, g));
              if (c > best)
                best = c, id = faces[g].id;
            }
        }
      return id;
    }

    /// 3D: a boundary face whose three particles share two or more tags
    /// (all three come from an edge of the initial box, e.g. the top-back
    /// edge once it is drawn into the chip) would get the lowest shared tag,
    /// which is right only if the face lies on that side: a face of the back
    /// plane made of three top-back-edge particles would get the top id and
    /// lose the back face's boundary condition (u_z = 0 in prm/cut3d.prm;
    /// measured 6 particles up to 1.2 µm off the plane). Such a face takes
    /// the id of its most parallel unambiguous neighbour (id_from_neighbours).
    /// 2D has no such faces (only corners carry two tags).
    void
    resolve_ambiguous_face_ids(SimplexMesh<3> &mesh, const std::vector<std::uint64_t> &tags)
    {
      auto                      &faces = mesh.boundary_faces;
      const unsigned int         nf    = faces.size();
      std::vector<std::uint64_t> common(nf, ~std::uint64_t(0));
      std::vector<char>          ambiguous(nf, 0);
      bool                       any = false;
      for (unsigned int f = 0; f < nf; ++f)
        {
          for (const unsigned int v : faces[f].vertices)
            common[f] &= tags[v];
          ambiguous[f] = __builtin_popcountll(common[f]) >= 2;
          any          = any || ambiguous[f];
        }
      if (!any)
        return;
      const auto                      edge_face = faces_by_edge(mesh);
      std::vector<types::boundary_id> id(nf);
      for (unsigned int f = 0; f < nf; ++f)
        id[f] = ambiguous[f] ? id_from_neighbours(mesh, f, common, ambiguous, edge_face) : faces[f].id;
      for (unsigned int f = 0; f < nf; ++f)
        faces[f].id = id[f];
    }
  } // namespace

  template <int dim>
  void
  assign_boundary_ids(SimplexMesh<dim> &mesh, const std::vector<std::uint64_t> &tags, types::boundary_id free_surface_id)
  {
    for (auto &face : mesh.boundary_faces)
      {
        std::uint64_t common = ~std::uint64_t(0);
        for (const unsigned int v : face.vertices)
          common &= tags[v];
        face.id = face_boundary_id(common, free_surface_id);
      }
    if constexpr (dim == 3)
      resolve_ambiguous_face_ids(mesh, tags);
  }

  template void assign_boundary_ids(SimplexMesh<2> &, const std::vector<std::uint64_t> &, types::boundary_id);
  template void assign_boundary_ids(SimplexMesh<3> &, const std::vector<std::uint64_t> &, types::boundary_id);
} // namespace pfem_cut::remeshing
