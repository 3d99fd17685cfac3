#pragma once

/// @file
/// Scheduling of latency-sensitive threads.

namespace uamp::server {

/// The shortest time slice Linux gives a fair (SCHED_OTHER) thread [ns].
inline constexpr unsigned long kShortTimeSliceNs = 100'000;

/// Asks Linux for the shortest time slice (0.1 ms) for the calling thread, keeping its policy
/// (SCHED_OTHER) and its nice value. Under the EEVDF scheduler (Linux >= 6.6; a fair task's slice
/// is settable since 6.12) a thread that wakes with a shorter slice than the running one gets an
/// earlier deadline and preempts it, rather than waiting for the running thread's slice (1.4 ms on
/// two cores) to end. For a thread that only does short pieces of work between waits (the server's
/// I/O thread, a client waiting for an answer), a short slice costs nothing. For a busy thread
/// (a worker) it shortens the time it keeps the CPU, after it was picked, before a waking thread
/// that is due may take it; its share of the CPU stays what its nice value gives. Needs no privilege.
/// Returns false where the kernel does not know the call or the slice; nothing changes then.
bool RequestShortTimeSlice();

/// As RequestShortTimeSlice, with a slice of `slice_ns` [ns] (the kernel takes 0.1 … 100 ms).
bool RequestTimeSlice(unsigned long slice_ns);

}  // namespace uamp::server
