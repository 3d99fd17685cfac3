#include "worker_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

namespace uamp::server {

WorkerPool::WorkerPool(int workers, int queue_capacity, bool short_slice)
    : capacity_(queue_capacity), short_slice_(short_slice) {
  alive_ = workers;
  threads_.reserve(static_cast<std::size_t>(workers));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { Loop(); });
}

WorkerPool::~WorkerPool() {
  Shutdown();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

bool WorkerPool::TrySubmit(std::shared_ptr<Job> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Jobs an idle worker is about to take do not count against the queue's capacity.
    const int idle = alive_ - running_;
    if (stopping_ || static_cast<int>(queue_.size()) >= capacity_ + idle) return false;
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::RemoveQueued(const Job* job) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find_if(queue_.begin(), queue_.end(),
                               [job](const std::shared_ptr<Job>& j) { return j.get() == job; });
  if (it == queue_.end()) return false;
  queue_.erase(it);
  return true;
}

std::vector<std::shared_ptr<Job>> WorkerPool::Shutdown() {
  std::vector<std::shared_ptr<Job>> dropped;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    dropped.assign(queue_.begin(), queue_.end());
    queue_.clear();
  }
  wake_.notify_all();
  return dropped;
}

bool WorkerPool::WaitIdle(std::chrono::steady_clock::time_point deadline) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!idle_.wait_until(lock, deadline, [this] { return alive_ == 0; })) return false;
    if (joined_) return true;
    joined_ = true;
  }
  for (std::thread& t : threads_) t.join();
  return true;
}

int WorkerPool::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

int WorkerPool::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(queue_.size());
}

void WorkerPool::Loop() {
  // Workers run at a lower priority than the I/O thread, so that on a machine whose cores are all
  // busy planning, a ping still gets the CPU as soon as it arrives (Linux: per-thread nice value;
  // raising one's own nice value needs no privilege; a failure changes nothing but latency).
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorkerNice);
  // A short slice changes how soon a waking thread preempts a worker, not the worker's share.
  if (short_slice_) (void)RequestTimeSlice(kWorkerSliceNs);
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) break;  // stopping_
    std::shared_ptr<Job> job = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    job->run(job->cancel);
    job.reset();
    lock.lock();
    --running_;
  }
  --alive_;
  idle_.notify_all();
}

}  // namespace uamp::server
