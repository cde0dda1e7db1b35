#include "daemon/app/termination_signals.hpp"

#include <pthread.h>
#include <signal.h>

namespace rimu::daemon {
namespace {

sigset_t termination_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  return set;
}

}  // namespace

// pthread_sigmask cannot fail with a valid `how` and set, so there is nothing to report.
void block_termination_signals() {
  const sigset_t set = termination_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void unblock_termination_signals() {
  const sigset_t set = termination_set();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

void ignore_broken_pipes() { signal(SIGPIPE, SIG_IGN); }

}  // namespace rimu::daemon
