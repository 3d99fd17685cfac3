#pragma once

// ODE's process and thread set-up. ODE's own error handlers abort or must not return; ours throw
// OdeError instead (ODE is C++ inside, so the exception unwinds through it). The simulator checks its
// state before every step so that these never fire in practice.

#include <stdexcept>
#include <string>

namespace uamp::sim {

class OdeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// dInitODE2 once per process, dAllocateODEDataForThread once per thread, our handlers installed.
void EnsureOdeForThisThread();

}  // namespace uamp::sim
