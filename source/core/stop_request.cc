#include <pfem_cut/core/stop_request.h>

namespace pfem_cut
{
  namespace
  {
    volatile std::sig_atomic_t received = 0;

    extern "C" void
    note_signal(int signal)
    {
      if (received != 0)
        {
          // The second request: the default action (termination) now.
          std::signal(signal, SIG_DFL);
          std::raise(signal);
          return;
        }
      received = signal;
    }
  } // namespace

  StopRequest::StopRequest()
  {
    received = 0;
    struct sigaction action = {};
    action.sa_handler       = note_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int);
    sigaction(SIGTERM, &action, &previous_term);
  }

  StopRequest::~StopRequest()
  {
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
  }

  int
  StopRequest::signal()
  {
    return received;
  }
} // namespace pfem_cut
