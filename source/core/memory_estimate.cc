#include <pfem_cut/base/input_error.h>
#include <pfem_cut/core/memory_estimate.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace pfem_cut
{
  namespace
  {
    /// The program with deal.II, Trilinos, CGAL and MPI loaded, before any
    /// mesh: peak RSS of the smallest scenes (uniaxial_3d, 108 DoFs: 172 MB).
    constexpr double program_bytes = 170e6;
    /// Bytes per DoF besides the factors, and LU factor entries per
    /// n·log2(n): fitted to the peak RSS of cut2d (15k-228k DoFs) and
    /// prandtl_punch (124k) in 2D, cut3d (25k-178k) and a 32³ uniaxial cube
    /// (144k) in 3D, within ±10% for n > 50k (doc/validation.md). In 3D the
    /// runs show no growth beyond n·log n up to 178k DoFs; the factor term
    /// is kept at the size that still fits them.
    constexpr double bytes_per_dof[2]     = {3500, 21200};
    constexpr double factor_per_growth[2] = {3.4, 6};
    /// A factor entry: a double and its row index (UMFPACK, 64-bit ints).
    constexpr double bytes_per_factor_entry = 16;
    /// Vertices adjacent to a vertex of the lattice, itself included: the
    /// alternating-diagonal triangles (6 neighbours) and the Kuhn split of
    /// the cube (14 neighbours).
    constexpr double adjacent_vertices[2] = {7, 15};

    std::string
    with_unit(double bytes)
    {
      std::ostringstream s;
      s << std::fixed;
      if (bytes >= 1e9)
        s << std::setprecision(1) << bytes / 1e9 << " GB";
      else
        s << std::setprecision(0) << bytes / 1e6 << " MB";
      return s.str();
    }
  } // namespace

  std::string
  MemoryEstimate::summary() const
  {
    std::ostringstream s;
    s << std::setprecision(3) << particles << " particles, " << cells << " cells, " << dofs << " DoFs, "
      << matrix_nonzeros << " matrix nonzeros, " << factor_entries << " LU factor entries";
    return s.str();
  }

  MemoryEstimate
  estimate_memory(const GeometryParameters &geometry, unsigned int dim)
  {
    MemoryEstimate e;
    e.particles = 1;
    e.cells     = dim == 2 ? 2 : 6;
    for (const unsigned int n : geometry.subdivisions)
      {
        e.particles *= n + 1.0;
        e.cells *= n;
      }
    const unsigned int k = dim == 2 ? 0 : 1;
    e.dofs               = (dim + 1) * e.particles;
    e.matrix_nonzeros    = (dim + 1) * e.dofs * adjacent_vertices[k];
    const double growth  = e.dofs * std::log2(std::max(e.dofs, 2.0));
    e.factor_entries     = factor_per_growth[k] * growth;
    e.bytes = program_bytes + bytes_per_dof[k] * e.dofs + bytes_per_factor_entry * e.factor_entries;
    return e;
  }

  double
  available_memory()
  {
    std::ifstream meminfo("/proc/meminfo");
    std::string   key;
    double        kilobytes = 0;
    std::string   unit;
    while (meminfo >> key >> kilobytes >> unit)
      if (key == "MemAvailable:")
        return kilobytes * 1024;
    return 0;
  }

  void
  check_memory(const MemoryEstimate &estimate, double available_bytes)
  {
    require_input(available_bytes <= 0 || estimate.bytes <= available_bytes, "Geometry/Subdivisions",
                  "the scene needs about " + with_unit(estimate.bytes) + " (" + estimate.summary() +
                    ") but only " + with_unit(available_bytes) +
                    " are available (MemAvailable); use fewer subdivisions");
  }
} // namespace pfem_cut
