#include <pfem_cut/output/csv_file.h>
#include <pfem_cut/output/newton_trace.h>

#include <iomanip>

namespace pfem_cut
{
  namespace
  {
    const char *
    outcome_name(NewtonIterate::Outcome outcome)
    {
      switch (outcome)
        {
          case NewtonIterate::Outcome::accepted:
            return "accepted";
          case NewtonIterate::Outcome::halved:
            return "halved";
          case NewtonIterate::Outcome::inverted:
            return "inverted";
          case NewtonIterate::Outcome::reassembled:
            return "reassembled";
          case NewtonIterate::Outcome::reset:
            return "reset";
          case NewtonIterate::Outcome::failed:
            return "failed";
        }
      return "unknown";
    }
  } // namespace

  NewtonTrace::NewtonTrace(const std::filesystem::path &path, std::uintmax_t continue_at)
    : file(open_csv(path, continue_at))
  {
    if (continue_at == 0)
      file << "step,attempt,dt,converged,iteration,outcome,residual,residual_u,residual_p,step_length,"
              "largest_node_residual,x,y,z,on_boundary,tool_distance\n";
  }

  void
  NewtonTrace::write_attempt(unsigned int step, unsigned int attempt, double dt, const NewtonReport &report)
  {
    for (const NewtonIterate &i : report.trace)
      {
        file << step << "," << attempt << "," << std::setprecision(6) << std::scientific << dt << ","
             << int(report.converged) << "," << i.iteration << "," << outcome_name(i.outcome) << ","
             << i.residual << "," << i.residual_u << "," << i.residual_p << "," << i.step_length << ","
             << i.largest_node_residual;
        for (const double x : i.largest_node_position)
          file << "," << std::setprecision(9) << x;
        file << "," << int(i.largest_node_on_boundary) << "," << std::setprecision(6)
             << i.largest_node_tool_distance << "\n";
      }
    file.flush();
  }
} // namespace pfem_cut
