#pragma once
// The minimum element size of the refinement near the cutting edge of a
// rigid tool (RemeshParameters::tool_edge_size_factor).

#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/pfem/remesh_parameters.h>

#include <functional>

namespace pfem_cut
{
  /**
   * The local minimum element size for Remesher::set_minimum_element_size:
   * min(Minimum element size, f r) within (1 + 4 f) r of the centre of the
   * edge arc (in the cross-section plane; in 3D along the whole edge), and
   * Minimum element size elsewhere; f = Tool edge element size, r = the
   * edge radius, the tool at `time` (read at every call).
   *
   * Empty (Minimum element size everywhere) without refinement, with f = 0,
   * or where f r is not below Minimum element size: an edge the global
   * minimum already resolves needs no zone of its own.
   */
  template <int dim>
  std::function<double(const Point<dim> &)>
  tool_edge_element_size(const RigidTool<dim> &tool, const double &time, const RemeshParameters &parameters);
  /// The field reads `tool` and `time` at every call: neither may be a
  /// temporary.
  template <int dim>
  std::function<double(const Point<dim> &)>
  tool_edge_element_size(const RigidTool<dim> &tool, const double &&time, const RemeshParameters &) = delete;
  template <int dim>
  std::function<double(const Point<dim> &)>
  tool_edge_element_size(const RigidTool<dim> &&tool, const double &time, const RemeshParameters &) = delete;

  /// Makes the tool at `time` the remeshing's obstacle and its edge zone the
  /// local minimum element size, for anything with set_obstacle() and
  /// set_minimum_element_size() (Remesher, PfemStep). `tool` and `time` are
  /// read at every remesh: they must outlive `remeshing`.
  template <int dim, typename Remeshing>
  void
  attach_tool(Remeshing &remeshing, const RigidTool<dim> &tool, const double &time, const RemeshParameters &parameters)
  {
    remeshing.set_obstacle([&tool, &time](const Point<dim> &x) { return tool.signed_distance(x, time); });
    remeshing.set_minimum_element_size(tool_edge_element_size(tool, time, parameters));
  }
} // namespace pfem_cut
