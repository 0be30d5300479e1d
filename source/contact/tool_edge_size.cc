// The minimum element size of the refinement near the cutting edge.
#include <pfem_cut/contact/tool_edge_size.h>

namespace pfem_cut
{
  template <int dim>
  std::function<double(const Point<dim> &)>
  tool_edge_element_size(const RigidTool<dim> &tool, const double &time, const RemeshParameters &parameters)
  {
    const double edge_size = parameters.tool_edge_size_factor * tool.parameters().edge_radius;
    const double global    = parameters.min_element_size;
    if (!parameters.adaptive_refinement || !(edge_size > 0) || !(edge_size < global))
      return {};
    // The zone reaches four edge-zone elements beyond the arc, so that the
    // refinement grades from the coarse elements to the fine ones before
    // the material reaches the edge.
    const double zone = tool.parameters().edge_radius + 4 * edge_size;
    return [&tool, &time, edge_size, global, zone](const Point<dim> &x) {
      Tensor<1, dim> d = x - tool.edge_centre(time);
      if constexpr (dim == 3)
        d[2] = 0; // the edge runs along z
      return d.norm_square() <= zone * zone ? edge_size : global;
    };
  }

  template std::function<double(const Point<2> &)>
  tool_edge_element_size(const RigidTool<2> &, const double &, const RemeshParameters &);
  template std::function<double(const Point<3> &)>
  tool_edge_element_size(const RigidTool<3> &, const double &, const RemeshParameters &);
} // namespace pfem_cut
