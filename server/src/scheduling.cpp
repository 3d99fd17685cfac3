#include "uamp/server/scheduling.h"

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

namespace uamp::server {

bool RequestShortTimeSlice() { return RequestTimeSlice(kShortTimeSliceNs); }

bool RequestTimeSlice(unsigned long slice_ns) {
#if defined(__linux__) && defined(SYS_sched_setattr)
  struct SchedAttr {  // struct sched_attr, SCHED_ATTR_SIZE_VER0 (glibc 2.36 has no wrapper)
    std::uint32_t size;
    std::uint32_t sched_policy;
    std::uint64_t sched_flags;
    std::int32_t sched_nice;
    std::uint32_t sched_priority;
    std::uint64_t sched_runtime;  // [ns] for SCHED_OTHER: the slice, 0.1 … 100 ms
    std::uint64_t sched_deadline;
    std::uint64_t sched_period;
  };
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, tid);  // -1 is a valid nice value: check errno
  if (errno != 0) return false;
  SchedAttr attr{};
  attr.size = sizeof(attr);
  attr.sched_policy = SCHED_OTHER;
  attr.sched_nice = nice;
  attr.sched_runtime = slice_ns;
  return syscall(SYS_sched_setattr, 0, &attr, 0) == 0;
#else
  return false;
#endif
}

}  // namespace uamp::server
