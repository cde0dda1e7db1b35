#pragma once
// The signals that end (SIGTERM, SIGINT) or reload (SIGHUP) rimud, held blocked whenever no
// handler of ours (an asio signal_set) is there to take them: from the start of main until
// the set exists, and again from shutdown until the process exits. Blocked, a signal stays
// pending and is taken once the set is there; its default action, death by the signal, would
// read to systemd as a clean stop (no Restart=on-failure) and skip the final HEALTH.
// Threads started while the signals are blocked inherit the mask, so only the thread that
// unblocks them (the loop's) ever takes them.

namespace rimu::daemon {

void block_termination_signals();
void unblock_termination_signals();

// SIGPIPE's default action would end rimud at its next log line once whatever reads its
// stderr has gone (a wrapper, a `tee`, a log reader restarted by a supervisor); ignored, the
// write fails with EPIPE and rimud runs on. Sockets are written with MSG_NOSIGNAL anyway.
void ignore_broken_pipes();

}  // namespace rimu::daemon
