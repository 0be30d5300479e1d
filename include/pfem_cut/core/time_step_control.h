#pragma once

#include <pfem_cut/core/run_parameters.h>

namespace pfem_cut
{
  /**
   * The adaptive time step of the time loop ("subsection Time"):
   *  - a step that fails is retried with Δt/2, down to the minimum Δt;
   *  - after a step with at most `Easy step iterations` Newton iterations,
   *    Δt doubles back, up to the nominal Δt;
   *  - a remeshed step that still fails after `Retry without remesh after`
   *    halvings is retried once on the mesh before its remesh, at the Δt of
   *    its first attempt: a remesh can leave a configuration that no Δt
   *    resolves (e.g. a particle inside the tool that the α-shape made
   *    interior, so it gets no contact force), while the previous mesh holds the
   *    converged state of the last step.
   *
   * The run ends at `Number of steps` × nominal Δt; the last step is
   * shortened to end there.
   */
  class TimeStepControl
  {
  public:
    /// What to do after a failed attempt.
    enum class Retry
    {
      on_mesh_before_remesh, ///< undo this step's remesh, Δt of its first attempt
      with_half_step,        ///< same mesh, Δt halved
      give_up                ///< the attempt had the minimum Δt
    };

    explicit TimeStepControl(const RunParameters &parameters);

    /// Whether `time` has reached the end of the run.
    bool finished(double time) const;
    /// Δt of the next attempt from `time` (never past the end).
    double next_step(double time) const;

    /// This step's remesh happened (with the Δt it starts with).
    void remeshed();
    /// Whether this step has remeshed already (a retry does not remesh again).
    bool step_remeshed() const { return remeshed_this_step; }

    /// The attempt with Δt `dt_tried` failed: decides the retry and sets Δt
    /// for it. Every retry counts as a cut-back.
    Retry failed(double dt_tried);
    /// The step converged in `newton_iterations`: the next step may grow Δt.
    void accepted(unsigned int newton_iterations);

    double       nominal() const { return dt_nominal; }
    double       minimum() const { return dt_min; }
    double       end_time() const { return t_end; }
    /// Δt that the next attempt uses if it is not shortened by the end.
    double       current() const { return dt; }
    unsigned int cut_backs() const { return n_cut_backs; }

    /// Between steps, all the state there is: the Δt of the next attempt
    /// (current()) and the cut-backs so far (a checkpoint stores them).
    void restore(double next_dt, unsigned int cut_backs)
    {
      dt          = next_dt;
      n_cut_backs = cut_backs;
    }

  private:
    double       dt_nominal, dt_min, t_end;
    unsigned int easy_iterations, retry_without_remesh_after;

    double       dt;
    double       dt_first_try; ///< Δt of the remeshed step's first attempt
    bool         remeshed_this_step = false, remesh_undone_this_step = false;
    unsigned int n_cut_backs = 0;
  };
} // namespace pfem_cut
