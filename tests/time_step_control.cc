// The decisions of the adaptive time step (TimeStepControl): the halving
// sequence of a failing step, the growth after easy steps capped at the
// nominal Δt, the retry on the mesh before the remesh after N halvings (once
// per step, only for a remeshed step), the give-up at the minimum Δt, and
// the shortened last step.
#include <pfem_cut/core/time_step_control.h>

#include "test_checks.h"

#include <cmath>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  RunParameters
  parameters(unsigned int retry_after)
  {
    RunParameters p;
    p.time_step                  = 1.0;
    p.n_steps                    = 10;
    p.min_time_step              = 1.0 / 16; // four halvings
    p.easy_iterations            = 4;
    p.retry_without_remesh_after = retry_after;
    return p;
  }

  using Retry = TimeStepControl::Retry;

  void
  check_retry(Retry retry, Retry expected, const std::string &what)
  {
    check(retry == expected, what, static_cast<int>(retry), static_cast<int>(expected), 0);
  }

  void
  halving_and_give_up()
  {
    TimeStepControl c(parameters(0));
    check(c.next_step(0) == 1.0, "first attempt: nominal dt", c.next_step(0), 1.0, 0);
    double dt = c.next_step(0);
    for (unsigned int k = 1; k <= 4; ++k)
      {
        check_retry(c.failed(dt), Retry::with_half_step, "failure " + std::to_string(k) + ": halve");
        dt = c.next_step(0);
        check(dt == std::pow(0.5, k), "dt after " + std::to_string(k) + " halvings", dt, std::pow(0.5, k), 0);
      }
    check_retry(c.failed(dt), Retry::give_up, "failure at the minimum dt: give up");
    check(c.cut_backs() == 4, "cut-backs counted", c.cut_backs(), 4, 0);
  }

  void
  growth_capped_at_nominal()
  {
    TimeStepControl c(parameters(0));
    c.failed(c.next_step(0));
    c.failed(c.next_step(0));
    check(c.current() == 0.25, "two halvings", c.current(), 0.25, 0);
    c.accepted(5); // not easy: no growth
    check(c.current() == 0.25, "no growth after a hard step", c.current(), 0.25, 0);
    c.accepted(4);
    check(c.current() == 0.5, "doubles after an easy step", c.current(), 0.5, 0);
    c.accepted(1);
    c.accepted(1);
    check(c.current() == 1.0, "growth stops at the nominal dt", c.current(), 1.0, 0);
  }

  void
  retry_on_mesh_before_remesh()
  {
    TimeStepControl c(parameters(2));
    // A step without a remesh never goes back to the previous mesh.
    double dt = c.next_step(0);
    for (unsigned int k = 0; k < 4; ++k)
      {
        check_retry(c.failed(dt), Retry::with_half_step, "not remeshed: halve " + std::to_string(k + 1));
        dt = c.next_step(0);
      }
    for (unsigned int k = 0; k < 4; ++k)
      c.accepted(1); // back to the nominal dt
    check(c.current() == 1.0, "back at the nominal dt", c.current(), 1.0, 0);
    // A remeshed step: after two halvings (1/4) it goes back to the previous mesh.
    c.remeshed();
    check(c.step_remeshed(), "the step has remeshed", c.step_remeshed(), 1, 0);
    check_retry(c.failed(1.0), Retry::with_half_step, "remeshed, 1 fails: halve");
    check_retry(c.failed(0.5), Retry::with_half_step, "remeshed, 1/2 fails: halve");
    const unsigned int cuts = c.cut_backs();
    check_retry(c.failed(0.25), Retry::on_mesh_before_remesh, "remeshed, 1/4 = 1/2^2 fails: previous mesh");
    check(c.cut_backs() == cuts + 1, "the retry counts as a cut-back", c.cut_backs(), cuts + 1, 0);
    check(c.current() == 1.0, "the retry has the first attempt's dt", c.current(), 1.0, 0);
    check(c.step_remeshed(), "no new remesh on the retry", c.step_remeshed(), 1, 0);
    // Once per step: further failures halve down to the minimum.
    check_retry(c.failed(1.0), Retry::with_half_step, "after the retry: halve");
    check_retry(c.failed(0.5), Retry::with_half_step, "after the retry: halve again");
    check_retry(c.failed(0.25), Retry::with_half_step, "no second retry on the previous mesh");
    c.accepted(1);
    check(!c.step_remeshed(), "the next step may remesh", c.step_remeshed(), 0, 0);
  }

  void
  end_of_run()
  {
    RunParameters p = parameters(0);
    p.n_steps       = 3;
    TimeStepControl c(p);
    check(c.end_time() == 3.0, "end time = steps x dt", c.end_time(), 3.0, 0);
    check(c.next_step(2.5) == 0.5, "the last step ends at the end time", c.next_step(2.5), 0.5, 0);
    check(!c.finished(2.5) && c.finished(3.0 * (1 - 1e-14)), "finished within round-off", c.finished(3.0), 1, 0);
  }
} // namespace

int
main()
{
  halving_and_give_up();
  growth_capped_at_nominal();
  retry_on_mesh_before_remesh();
  end_of_run();
  return test_checks::failures == 0 ? 0 : 1;
}
