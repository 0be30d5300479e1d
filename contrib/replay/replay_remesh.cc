// pfem_cut_replay_remesh: runs the remesher alone on the input of a remesh
// that failed (the failed_remesh.txt a run writes into its output folder),
// with the Remeshing and Tool parameters of the run, and writes the mesh it
// makes. A failure can so be studied, and stored as a test case, without
// rerunning the scene.
//
//   build/pfem_cut_replay_remesh RUN/parameters.prm RUN/failed_remesh.txt [mesh.csv] [--set S/P=V ...]
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/contact/tool_edge_size.h>
#include <pfem_cut/core/simulator.h>
#include <pfem_cut/pfem/particle_cloud_io.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/pfem/transfer.h>

#include <deal.II/base/mpi.h>

#include <fstream>
#include <iomanip>
#include <iostream>

using namespace pfem_cut;

namespace
{
  template <int dim>
  int
  replay(ParameterHandler &prm, const std::string &dump, const std::string &mesh_file)
  {
    std::map<std::string, std::string> context;
    const ParticleCloud<dim>           cloud = read_particle_cloud<dim>(dump, context);
    RemeshParameters                   parameters;
    parameters.parse_parameters(prm);
    Remesher<dim>                 remesher(parameters);
    std::unique_ptr<RigidTool<dim>> tool;
    const double                  time = std::stod(context.at("time"));
    prm.enter_subsection("Physics");
    const bool rigid_tool = prm.get_bool("Rigid tool");
    prm.leave_subsection();
    if (rigid_tool)
      {
        ToolParameters tp;
        tp.parse_parameters(prm);
        tool = std::make_unique<RigidTool<dim>>(tp);
        attach_tool(remesher, *tool, time, parameters);
      }
    const auto result = remesher.remesh(cloud, std::stod(context.at("measure before")),
                                        std::stoul(context.at("bodies before")), transfer::plastic_power_field(cloud));
    std::cout << result.report.summary() << '\n';
    if (!result.report.success)
      std::cout << "failed: " << result.report.message << '\n';
    if (!mesh_file.empty())
      {
        std::ofstream out(mesh_file);
        out << std::setprecision(17) << "# vertices " << result.mesh.vertices.size() << '\n';
        for (const auto &x : result.mesh.vertices)
          for (unsigned int d = 0; d < dim; ++d)
            out << x[d] << (d + 1 < dim ? ' ' : '\n');
        out << "# cells " << result.mesh.cells.size() << '\n';
        for (const auto &c : result.mesh.cells)
          for (unsigned int v = 0; v <= dim; ++v)
            out << c[v] << (v < dim ? ' ' : '\n');
      }
    return result.report.success ? 0 : 1;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (argc < 3)
    {
      std::cerr << "usage: " << argv[0] << " PARAMETERS.prm FAILED_REMESH.txt [MESH.csv] [--set S/P=V ...]\n";
      return 2;
    }
  ParameterHandler prm;
  declare_all_parameters(prm);
  prm.parse_input(argv[1], "", true);
  std::string mesh_file;
  for (int k = 3; k < argc; ++k)
    if (std::string(argv[k]) == "--set" && k + 1 < argc)
      {
        const std::string s = argv[++k];
        const auto        eq = s.find('=');
        std::string       path = s.substr(0, eq);
        unsigned int      depth = 0;
        for (auto slash = path.find('/'); slash != std::string::npos; slash = path.find('/'), ++depth)
          {
            prm.enter_subsection(path.substr(0, slash));
            path = path.substr(slash + 1);
          }
        prm.set(path, s.substr(eq + 1));
        for (; depth > 0; --depth)
          prm.leave_subsection();
      }
    else
      mesh_file = argv[k];
  try
    {
      return prm.get_integer("Dimension") == 2 ? replay<2>(prm, argv[2], mesh_file) :
                                                 replay<3>(prm, argv[2], mesh_file);
    }
  catch (const std::exception &e)
    {
      std::cerr << argv[0] << ": " << e.what() << '\n';
      return 2;
    }
}
