#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/string_lists.h>
#include <pfem_cut/geometry/graded_cloud.h>
#include <pfem_cut/geometry/initial_geometry.h>

#include <deal.II/base/function_parser.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <sstream>

namespace pfem_cut
{
  void
  GeometryParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Geometry");
    prm.declare_entry("Shape", "box", Patterns::Selection("box|cook membrane"),
                      "Initial workpiece. 'box': axis-aligned, from Lower/Upper corner. "
                      "'cook membrane': Cook's tapered panel, corners (0,0), (48,44), (48,60), "
                      "(0,44) in mm (2D only).");
    prm.declare_entry("Lower corner", "0, 0", Patterns::List(Patterns::Double()),
                      "Box lower corner [m], dim values.");
    prm.declare_entry("Upper corner", "3.7e-3, 1.8e-3", Patterns::List(Patterns::Double()),
                      "Box upper corner [m], dim values.");
    prm.declare_entry("Subdivisions", "37, 18", Patterns::List(Patterns::Integer(1)),
                      "Cells per axis (each box cell is split into 2 triangles or 6 tetrahedra).");
    prm.declare_entry("Grading", "", Patterns::List(Patterns::Double()),
                      "Per-axis power g ≥ 1 that clusters nodes towards 'Cluster point' "
                      "(default the lower corner): on each side of it, the distance from it grows "
                      "like t^g. Empty = uniform.");
    prm.declare_entry("Cluster point", "", Patterns::List(Patterns::Double()),
                      "Box only: dim coordinates [m] where 'Grading' clusters the nodes, e.g. the "
                      "edge of a punch. Empty = the lower corner.");
    prm.declare_entry("Boundary regions", "", Patterns::Anything(),
                      "Semicolon-separated 'id: expression' pairs; a boundary face whose "
                      "centroid (x,y,z) makes the expression non-zero gets that id.");
    prm.declare_entry("Jitter", "0", Patterns::Double(0, 0.25),
                      "Box only: each lattice node is moved along each axis by a deterministic "
                      "pseudo-random fraction in (-Jitter, Jitter) of the smaller adjacent spacing; "
                      "nodes on a box face move only within the face, edges along the edge, corners "
                      "stay. 0 = the regular lattice. In 3D a regular lattice is degenerate for "
                      "Delaunay (eight co-spherical nodes per cell), see doc/cutting3d.md.");
    prm.declare_entry("Fine region", "", Patterns::List(Patterns::Double()),
                      "Box only, 2D: lower and upper corner [m] (x0, y0, x1, y1) of the region "
                      "where the particles keep the spacing of Subdivisions; away from it the "
                      "spacing grows with the distance d as h0 + Coarsening rate · d (nested "
                      "lattices of spacings h0·2^l, Delaunay-triangulated). Put the whole path of "
                      "the tool and the chip in it: particles are not refined later unless "
                      "Remeshing/Adaptive refinement is on. Empty = the uniform lattice.");
    prm.declare_entry("Coarsening rate", "0.5", Patterns::Double(0),
                      "Growth of the particle spacing per unit distance from the Fine region "
                      "(dimensionless; 0.5 doubles the spacing within two spacings).");
    prm.declare_entry("Maximum spacing", "0", Patterns::Double(0),
                      "Largest particle spacing of the graded cloud [m]; 0 = no bound but the box.");
    prm.declare_entry("Jitter seed", "0", Patterns::Integer(0, 1000000),
                      "Box only: selects the pseudo-random sequence of 'Jitter' (0 = the default "
                      "sequence). Different seeds give statistically equivalent lattices: "
                      "an ensemble of them measures how much a result depends on where the "
                      "particles happen to sit (contrib/bench_cut.py, doc/performance.md).");
    prm.leave_subsection();
  }

  namespace
  {
    /// Cells and DoFs are numbered with 32-bit integers: 1e8 particles give
    /// at most 6e8 tetrahedra and 4e8 DoFs, and far more memory than any
    /// machine this runs on (core/memory_estimate.h refuses what does not fit
    /// the machine at hand). The product is formed in double precision, so a
    /// huge count cannot overflow before it is refused.
    constexpr double max_particles = 1e8;

    void
    check_lattice_size(const std::vector<unsigned int> &subdivisions)
    {
      double particles = 1;
      for (const unsigned int n : subdivisions)
        particles *= n + 1.0;
      std::ostringstream why;
      why << "gives " << particles << " particles, more than the " << max_particles << " a scene may have";
      require_input(particles <= max_particles, "Geometry/Subdivisions", why.str());
    }
  } // namespace

  void
  GeometryParameters::check_fine_region(unsigned int dim) const
  {
    require_input(shape == "box" && dim == 2, "Geometry/Fine region",
                  "only for Shape = box in 2D (a cube lattice is degenerate for 3D Delaunay)");
    require_input(fine_region.size() == 4, "Geometry/Fine region", "needs 4 values: x0, y0, x1, y1");
    require_input(jitter == 0, "Geometry/Fine region", "cannot be combined with Jitter");
    for (const double g : grading)
      require_input(g == 1.0, "Geometry/Fine region", "cannot be combined with Grading");
    require_input(coarsening_rate > 0, "Geometry/Coarsening rate", "must be > 0 with a Fine region");
    for (unsigned int d = 0; d < 2; ++d)
      require_input(fine_region[d] < fine_region[2 + d] && fine_region[d] < upper[d] &&
                      fine_region[2 + d] > lower[d],
                    "Geometry/Fine region", "must be a non-empty box that overlaps the workpiece");
  }

  void
  GeometryParameters::parse_parameters(ParameterHandler &prm, unsigned int dim)
  {
    prm.enter_subsection("Geometry");
    shape            = prm.get("Shape");
    lower            = Utilities::string_to_double(Utilities::split_string_list(prm.get("Lower corner")));
    upper            = Utilities::string_to_double(Utilities::split_string_list(prm.get("Upper corner")));
    grading          = Utilities::string_to_double(Utilities::split_string_list(prm.get("Grading")));
    boundary_regions = prm.get("Boundary regions");
    jitter           = prm.get_double("Jitter");
    jitter_seed      = prm.get_integer("Jitter seed");
    cluster_point    = Utilities::string_to_double(Utilities::split_string_list(prm.get("Cluster point")));
    fine_region      = Utilities::string_to_double(Utilities::split_string_list(prm.get("Fine region")));
    coarsening_rate  = prm.get_double("Coarsening rate");
    maximum_spacing  = prm.get_double("Maximum spacing");
    for (const int s : Utilities::string_to_int(Utilities::split_string_list(prm.get("Subdivisions"))))
      subdivisions.push_back(s);
    prm.leave_subsection();

    const unsigned int n_axes = (shape == "cook membrane") ? 2 : dim;
    require_input(jitter == 0 || shape == "box", "Geometry/Jitter", "only for Shape = box");
    require_input(jitter_seed == 0 || jitter > 0, "Geometry/Jitter seed", "has no effect unless Jitter > 0");
    require_input(shape != "cook membrane" || dim == 2, "Geometry/Shape",
                  "'cook membrane' is a 2D scene; set Dimension = 2");
    require_input(subdivisions.size() == n_axes, "Geometry/Subdivisions",
                  "needs " + std::to_string(n_axes) + " values");
    check_lattice_size(subdivisions);
    if (grading.empty())
      grading.assign(n_axes, 1.0);
    require_input(grading.size() == n_axes, "Geometry/Grading", "needs " + std::to_string(n_axes) + " values or none");
    for (const double g : grading)
      require_input(g >= 1.0, "Geometry/Grading", "each value must be >= 1");
    if (shape == "box")
      {
        require_input(lower.size() == dim, "Geometry/Lower corner", "needs " + std::to_string(dim) + " values");
        require_input(upper.size() == dim, "Geometry/Upper corner", "needs " + std::to_string(dim) + " values");
        for (unsigned int d = 0; d < dim; ++d)
          require_input(upper[d] > lower[d], "Geometry/Upper corner", "must exceed Lower corner in every axis");
        if (cluster_point.empty())
          cluster_point = lower;
        require_input(cluster_point.size() == dim, "Geometry/Cluster point", "needs " + std::to_string(dim) + " values or none");
        for (unsigned int d = 0; d < dim; ++d)
          require_input(cluster_point[d] >= lower[d] && cluster_point[d] <= upper[d], "Geometry/Cluster point",
                        "must lie inside the box");
      }
    if (!fine_region.empty())
      check_fine_region(dim);
    for (const auto &[id, expr] : parse_id_list(boundary_regions, "Geometry/Boundary regions"))
      {
        (void)id;
        FunctionParser<3> f(1);
        // deal.II parses the expression at its first evaluation and prints
        // muparser's report to std::cerr first: evaluate once, silenced.
        std::ostringstream muparser_report;
        std::streambuf    *cerr_buffer = std::cerr.rdbuf(muparser_report.rdbuf());
        bool               parsed      = true;
        try
          {
            f.initialize("x,y,z", expr, {});
            f.value(Point<3>());
          }
        catch (...)
          {
            parsed = false;
          }
        std::cerr.rdbuf(cerr_buffer);
        require_input(parsed, "Geometry/Boundary regions", "cannot parse expression '" + expr + "'");
      }
  }

  namespace
  {
    /// Structured grid of (n_0+1)×…×(n_{d-1}+1) vertices on the unit cube;
    /// `map` sends unit coordinates to physical points.
    template <int dim, typename Map>
    SimplexMesh<dim>
    structured_simplices(const std::vector<unsigned int> &n, const Map &map,
                         const std::vector<double> &grading)
    {
      SimplexMesh<dim> mesh;
      const unsigned int nx = n[0], ny = n[1], nz = dim == 3 ? n[2] : 0;
      auto index = [&](unsigned int i, unsigned int j, unsigned int k) {
        return i + (nx + 1) * (j + (ny + 1) * k);
      };
      for (unsigned int k = 0; k <= nz; ++k)
        for (unsigned int j = 0; j <= ny; ++j)
          for (unsigned int i = 0; i <= nx; ++i)
            {
              Point<dim> t;
              t[0] = std::pow(double(i) / nx, grading[0]);
              t[1] = std::pow(double(j) / ny, grading[1]);
              if constexpr (dim == 3)
                t[2] = std::pow(double(k) / nz, grading[2]);
              mesh.vertices.push_back(map(t));
            }

      if constexpr (dim == 2)
        {
          for (unsigned int j = 0; j < ny; ++j)
            for (unsigned int i = 0; i < nx; ++i)
              {
                const unsigned int a = index(i, j, 0), b = index(i + 1, j, 0),
                                   c = index(i, j + 1, 0), d = index(i + 1, j + 1, 0);
                // Alternate the diagonal so the mesh has no preferred direction.
                if ((i + j) % 2 == 0)
                  {
                    mesh.cells.push_back({{a, b, d}});
                    mesh.cells.push_back({{a, d, c}});
                  }
                else
                  {
                    mesh.cells.push_back({{a, b, c}});
                    mesh.cells.push_back({{b, d, c}});
                  }
              }
        }
      else
        {
          // Kuhn (Freudenthal) split of every hex into 6 tetrahedra along the
          // main diagonal: conforming because all hexes use the same diagonal.
          static const unsigned int paths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                                   {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
          for (unsigned int k = 0; k < nz; ++k)
            for (unsigned int j = 0; j < ny; ++j)
              for (unsigned int i = 0; i < nx; ++i)
                for (const auto &path : paths)
                  {
                    std::array<unsigned int, 3> ijk = {i, j, k};
                    std::array<unsigned int, 4> tet;
                    tet[0] = index(ijk[0], ijk[1], ijk[2]);
                    for (unsigned int s = 0; s < 3; ++s)
                      {
                        ++ijk[path[s]];
                        tet[s + 1] = index(ijk[0], ijk[1], ijk[2]);
                      }
                    mesh.cells.push_back(tet);
                  }
        }
      mesh.orient_positively();
      return mesh;
    }

    /// Deterministic value in (−1, 1) from integers (splitmix64).
    inline double
    hash_unit(std::uint64_t a)
    {
      a += 0x9e3779b97f4a7c15ULL;
      a = (a ^ (a >> 30)) * 0xbf58476d1ce4e5b9ULL;
      a = (a ^ (a >> 27)) * 0x94d049bb133111ebULL;
      a ^= a >> 31;
      return 2.0 * (double(a >> 11) / double(1ULL << 53)) - 1.0;
    }

    /// Moves the nodes of a structured lattice (numbered as in
    /// structured_simplices) by up to ±jitter of the smaller adjacent
    /// spacing per axis; nodes on the first/last plane of an axis keep that
    /// coordinate, so the box faces stay plane. The seed goes into the high
    /// 32 bits of the hash's argument: seed 0 is the original sequence.
    template <int dim>
    void
    jitter_lattice(SimplexMesh<dim> &mesh, const std::vector<unsigned int> &n, double jitter, unsigned int seed)
    {
      const unsigned int nx = n[0], ny = n[1], nz = dim == 3 ? n[2] : 0;
      const std::vector<Point<dim>> x0 = mesh.vertices;
      std::array<unsigned int, 3>   stride = {1, nx + 1, (nx + 1) * (ny + 1)};
      std::array<unsigned int, 3>   count  = {nx, ny, nz};
      for (unsigned int k = 0; k <= nz; ++k)
        for (unsigned int j = 0; j <= ny; ++j)
          for (unsigned int i = 0; i <= nx; ++i)
            {
              const std::array<unsigned int, 3> ijk = {i, j, k};
              const unsigned int                v   = i + stride[1] * j + stride[2] * k;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  if (ijk[d] == 0 || ijk[d] == count[d])
                    continue;
                  const double h = std::min(x0[v + stride[d]][d] - x0[v][d], x0[v][d] - x0[v - stride[d]][d]);
                  mesh.vertices[v][d] = x0[v][d] + jitter * h * hash_unit((std::uint64_t(seed) << 32) + std::uint64_t(v) * 4 + d);
                }
            }
    }

    /// The cells and vertices of the initial workpiece: Cook's panel or a
    /// (graded, possibly jittered) box.
    template <int dim>
    SimplexMesh<dim>
    lattice_mesh(const GeometryParameters &p)
    {
      SimplexMesh<dim> mesh;
      if (p.shape == "cook membrane")
        {
          if constexpr (dim == 2)
            mesh = structured_simplices<2>(
              p.subdivisions,
              [](const Point<2> &t) {
                // Bilinear map of the unit square to Cook's panel [mm → m].
                const double x = 48.0 * t[0];
                const double y = 44.0 * t[0] + t[1] * (44.0 + t[0] * (16.0 - 44.0));
                return Point<2>(1e-3 * x, 1e-3 * y);
              },
              p.grading);
        }
      else
        {
          // Grading about the cluster point c: the unit parameter s ∈ [0,1]
          // is split at s_c = (c − lower)/(upper − lower), and on each side the
          // distance from c grows like ((s − s_c)/(side length))^g.
          std::vector<double> uniform(dim, 1.0);
          mesh = structured_simplices<dim>(
            p.subdivisions,
            [&](const Point<dim> &s) {
              Point<dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const double lo = p.lower[d], hi = p.upper[d];
                  const double c  = p.cluster_point.empty() ? lo : p.cluster_point[d];
                  const double sc = (c - lo) / (hi - lo), g = p.grading.empty() ? 1.0 : p.grading[d];
                  if (s[d] < sc)
                    x[d] = c - (c - lo) * std::pow((sc - s[d]) / sc, g);
                  else if (s[d] > sc)
                    x[d] = c + (hi - c) * std::pow((s[d] - sc) / (1 - sc), g);
                  else
                    x[d] = c;
                }
              return x;
            },
            uniform);
          if (p.jitter > 0)
            {
              jitter_lattice<dim>(mesh, p.subdivisions, p.jitter, p.jitter_seed);
              mesh.orient_positively();
            }
        }
      return mesh;
    }

    /// Boundary ids: by the side of the bounding box (box) or of the unit
    /// square (Cook) a face lies on, then the Geometry/Boundary regions.
    template <int dim>
    void
    assign_boundary_ids(SimplexMesh<dim> &mesh, const GeometryParameters &p)
    {
      Point<dim> lo = mesh.vertices[0], hi = mesh.vertices[0];
      for (const auto &v : mesh.vertices)
        for (unsigned int d = 0; d < dim; ++d)
          {
            lo[d] = std::min(lo[d], v[d]);
            hi[d] = std::max(hi[d], v[d]);
          }
      const double tol = 1e-9 * lo.distance(hi);
      std::vector<std::pair<unsigned int, std::unique_ptr<FunctionParser<3>>>> regions;
      for (const auto &[id, expr] : parse_id_list(p.boundary_regions, "Geometry/Boundary regions"))
        {
          auto f = std::make_unique<FunctionParser<3>>(1);
          f->initialize("x,y,z", expr, {});
          regions.emplace_back(id, std::move(f));
        }
      for (auto &face : mesh.boundary_faces)
        {
          Point<dim> c;
          for (const unsigned int v : face.vertices)
            c += mesh.vertices[v] / double(dim);
          face.id = 0;
          if (p.shape == "cook membrane")
            {
              // Sides of the unit square in the map's parameters.
              const bool left = std::abs(c[0]) < tol, right = std::abs(c[0] - 48e-3) < tol;
              const bool bottom = std::abs(c[1] - 44.0 / 48.0 * c[0]) < tol;
              face.id = left ? 0 : right ? 1 : bottom ? 2 : 3;
            }
          else
            for (unsigned int d = 0; d < dim; ++d)
              {
                if (std::abs(c[d] - lo[d]) < tol)
                  face.id = 2 * d;
                else if (std::abs(c[d] - hi[d]) < tol)
                  face.id = 2 * d + 1;
              }
          Point<3> c3;
          for (unsigned int d = 0; d < dim; ++d)
            c3[d] = c[d];
          for (const auto &[id, f] : regions)
            if (f->value(c3) != 0.0)
              face.id = id;
        }
    }
  } // namespace

  template <int dim>
  SimplexMesh<dim>
  make_initial_mesh(const GeometryParameters &p)
  {
    SimplexMesh<dim> mesh;
    if constexpr (dim == 2)
      if (!p.fine_region.empty())
        mesh = graded_box_mesh(GradedBox{p.lower, p.upper, p.subdivisions, {p.fine_region[0], p.fine_region[1]},
                                         {p.fine_region[2], p.fine_region[3]}, p.coarsening_rate, p.maximum_spacing});
    if (mesh.vertices.empty())
      mesh = lattice_mesh<dim>(p);
    // Boundary faces: the faces that belong to exactly one cell.
    mesh.boundary_faces = boundary_faces_of(mesh);
    assign_boundary_ids(mesh, p);
    return mesh;
  }

  template SimplexMesh<2> make_initial_mesh<2>(const GeometryParameters &);
  template SimplexMesh<3> make_initial_mesh<3>(const GeometryParameters &);
} // namespace pfem_cut
