#include <pfem_cut/core/time_step_control.h>

#include <algorithm>
#include <cmath>

namespace pfem_cut
{
  TimeStepControl::TimeStepControl(const RunParameters &parameters)
    : dt_nominal(parameters.time_step)
    , dt_min(parameters.min_time_step * parameters.time_step)
    , t_end(parameters.n_steps * parameters.time_step)
    , easy_iterations(parameters.easy_iterations)
    , retry_without_remesh_after(parameters.retry_without_remesh_after)
    , dt(parameters.time_step)
    , dt_first_try(parameters.time_step)
  {}

  bool
  TimeStepControl::finished(double time) const
  {
    return time >= t_end * (1 - 1e-12);
  }

  double
  TimeStepControl::next_step(double time) const
  {
    return std::min(dt, t_end - time);
  }

  void
  TimeStepControl::remeshed()
  {
    remeshed_this_step = true;
    dt_first_try       = dt;
  }

  TimeStepControl::Retry
  TimeStepControl::failed(double dt_tried)
  {
    if (remeshed_this_step && !remesh_undone_this_step && retry_without_remesh_after > 0 &&
        dt_tried <= dt_first_try / std::pow(2.0, retry_without_remesh_after) * (1 + 1e-12))
      {
        remesh_undone_this_step = true;
        ++n_cut_backs;
        dt = dt_first_try;
        return Retry::on_mesh_before_remesh;
      }
    if (dt_tried / 2 >= dt_min * (1 - 1e-12))
      {
        ++n_cut_backs;
        dt = dt_tried / 2;
        return Retry::with_half_step;
      }
    return Retry::give_up;
  }

  void
  TimeStepControl::accepted(unsigned int newton_iterations)
  {
    remeshed_this_step      = false;
    remesh_undone_this_step = false;
    if (newton_iterations <= easy_iterations && dt < dt_nominal)
      dt = std::min(2 * dt, dt_nominal);
  }
} // namespace pfem_cut
