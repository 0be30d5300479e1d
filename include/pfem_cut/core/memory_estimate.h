#pragma once

#include <pfem_cut/geometry/initial_geometry.h>

#include <string>

namespace pfem_cut
{
  /**
   * The memory a scene needs, estimated from its initial lattice before
   * anything is built, so that a resolution beyond the machine is refused at
   * once instead of running into swap.
   *
   * Model (P1/P1 mixed u-p, dim+1 DoFs per particle; doc/validation.md,
   * "Memory estimate", lists the calibration runs):
   *
   *   bytes = B0 + a_dim·n + 16·(UMFPACK factor entries),
   *   factor entries = k_dim·n·log2(n),
   *
   * with n the mechanical DoFs; B0 is the program with its libraries, a_dim
   * covers the CSR matrix, the quadrature-point states, the triangulation
   * and the remesher per DoF, and the factor term is the fill-in of the
   * direct solver. The constants are fitted to the peak RSS (/usr/bin/time
   * -v) of cut2d and cut3d at several spacings (thermally coupled, remeshed
   * every step) and of two fixed-mesh scenes. Particles that adaptive
   * refinement adds later are not foreseen.
   */
  struct MemoryEstimate
  {
    double particles       = 0;
    double cells           = 0;
    double dofs            = 0; ///< mechanical DoFs, (dim+1)·particles
    double matrix_nonzeros = 0; ///< CSR nonzeros of the u-p tangent
    double factor_entries  = 0; ///< estimated nonzeros of the LU factors
    double bytes           = 0; ///< estimated peak resident memory

    /// "N particles, C cells, D DoFs, Z matrix nonzeros, F factor entries".
    std::string summary() const;
  };

  /// The estimate for the initial lattice of `geometry` in `dim` dimensions.
  MemoryEstimate estimate_memory(const GeometryParameters &geometry, unsigned int dim);

  /// MemAvailable of /proc/meminfo [bytes]; 0 if it cannot be read.
  double available_memory();

  /// Throws InputError naming Geometry/Subdivisions, with the estimate and
  /// the available memory, if the estimate exceeds `available_bytes`
  /// (nothing is checked when `available_bytes` is 0: unknown).
  void check_memory(const MemoryEstimate &estimate, double available_bytes);
} // namespace pfem_cut
