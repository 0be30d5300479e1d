#pragma once

#include <pfem_cut/pfem/particle_cloud.h>

#include <map>
#include <string>

namespace pfem_cut
{
  /**
   * A particle cloud as a text file, to the last bit: the input of a remesh
   * that failed, written next to the run's output so that the failure can be
   * replayed by the remesher alone (and stored as a test case).
   *
   * Format: lines "# key: value" (the `context`, e.g. the time and the
   * measure before the remesh; "#" lines without a colon are comments), then "particles" and one line per particle
   * "x y [z] tags field...", then "previous_cells" and dim+1 indices per
   * line. Numbers are written with 17 significant digits.
   */
  template <int dim>
  void write_particle_cloud(const std::string                        &path,
                            const ParticleCloud<dim>                 &cloud,
                            const std::map<std::string, std::string> &context);

  /// Reads what write_particle_cloud() wrote; `context` gets the "# key:
  /// value" lines. Throws with the file and line on a malformed file.
  template <int dim>
  ParticleCloud<dim> read_particle_cloud(const std::string &path, std::map<std::string, std::string> &context);
} // namespace pfem_cut
