#pragma once

// A fixed pool of worker threads fed from a bounded FIFO queue.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "uamp/server/scheduling.h"

namespace uamp::server {

/// One unit of work. `run` is called on a worker thread with the job's cancel flag, which another
/// thread may set at any time; the work must then stop soon.
struct Job {
  std::function<void(const std::atomic<bool>& cancel)> run;
  std::atomic<bool> cancel{false};
};

class WorkerPool {
 public:
  /// Nice value of the worker threads (the I/O thread keeps the process's).
  static constexpr int kWorkerNice = 10;
  /// Time slice the workers ask for when `short_slice` is set [ns]. Twice the I/O thread's
  /// (RequestShortTimeSlice): the kernel lets a waking thread cut the running one's slice short
  /// only when its own slice is strictly shorter.
  static constexpr unsigned long kWorkerSliceNs = 2 * kShortTimeSliceNs;

  /// With `short_slice`, every worker asks for a short time slice (kWorkerSliceNs).
  WorkerPool(int workers, int queue_capacity, bool short_slice = false);
  ~WorkerPool();  // Shutdown() + join.
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues `job`; false when the queue already holds queue_capacity jobs or the pool is shut down.
  bool TrySubmit(std::shared_ptr<Job> job);
  /// Removes `job` if it is still waiting in the queue; true when it was (it will never run).
  bool RemoveQueued(const Job* job);
  /// Stops taking jobs; returns the jobs still queued (they will never run). Running ones go on.
  std::vector<std::shared_ptr<Job>> Shutdown();
  /// Waits until every worker has finished (after Shutdown), at most until `deadline`; true when
  /// all have, and then joins them.
  bool WaitIdle(std::chrono::steady_clock::time_point deadline);

  int running() const;
  int queued() const;
  int workers() const { return static_cast<int>(threads_.size()); }
  int queue_capacity() const { return capacity_; }

 private:
  void Loop();

  const int capacity_;
  const bool short_slice_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::deque<std::shared_ptr<Job>> queue_;
  int running_ = 0;
  int alive_ = 0;
  bool stopping_ = false;
  bool joined_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace uamp::server
