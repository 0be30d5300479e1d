#pragma once

#include <csignal>

namespace pfem_cut
{
  /**
   * SIGINT and SIGTERM while a run is in its time loop: the handler only
   * notes the signal (async-signal-safe), and the loop stops after the step
   * it is in, with a checkpoint (Simulator::run). A second signal of either
   * kind ends the process at once, as without this handler.
   *
   * The handlers are installed for the lifetime of the object and the
   * previous ones put back after it.
   */
  class StopRequest
  {
  public:
    StopRequest();
    ~StopRequest();
    StopRequest(const StopRequest &) = delete;
    StopRequest &operator=(const StopRequest &) = delete;

    /// The signal received (SIGINT, SIGTERM), 0 if none.
    static int signal();

  private:
    struct sigaction previous_int, previous_term;
  };
} // namespace pfem_cut
