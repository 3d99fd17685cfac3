#pragma once

// ODE's process and thread set-up. ODE's own error handlers abort or must not return; ours throw
// OdeError instead (ODE is C++ inside, so the exception unwinds through it). The simulator checks its
// state before every step so that these never fire in practice.

#include <mutex>
#include <stdexcept>
#include <string>

namespace uamp::sim {

class OdeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// dInitODE2 once per process, dAllocateODEDataForThread once per thread, our handlers installed.
void EnsureOdeForThisThread();

/// Held around everything that builds, collides, steps or destroys an ODE world. Debian's ODE 0.16
/// is built without thread-local collider data (dGetConfiguration() lists no ODE_OU and no
/// ODE_EXT_mt_collisions), so OPCODE's trimesh caches are process-global: two worlds colliding at
/// once on two threads (the server simulating on two workers) corrupt them and crash or hang.
/// Simulations on several threads take turns step by step; everything else runs in parallel.
std::mutex& OdeMutex();

}  // namespace uamp::sim
