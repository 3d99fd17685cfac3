#include "ode_runtime.h"

#include <ode/ode.h>

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace uamp::sim {
namespace {

std::string Format(const char* format, va_list args) {
  char buffer[512];
  std::vsnprintf(buffer, sizeof buffer, format, args);
  return buffer;
}

[[noreturn]] void ThrowingErrorHandler(int errnum, const char* format, va_list args) {
  throw OdeError("ODE error " + std::to_string(errnum) + ": " + Format(format, args));
}

void QuietMessageHandler(int, const char*, va_list) {
  // ODE's messages (e.g. degenerate rotations) are warnings; the simulator reports its own checks.
}

}  // namespace

void EnsureOdeForThisThread() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetErrorHandler(&ThrowingErrorHandler);
    dSetDebugHandler(&ThrowingErrorHandler);
    dSetMessageHandler(&QuietMessageHandler);
  });
  thread_local bool allocated = false;
  if (!allocated) {
    if (dAllocateODEDataForThread(dAllocateMaskAll) == 0) {
      throw OdeError("ODE could not allocate its per-thread data");
    }
    allocated = true;
  }
}

std::mutex& OdeMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace uamp::sim
