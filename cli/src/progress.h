#pragma once

// Progress of long work on a terminal: one status line on stderr, rewritten in place every 0.2 s
// with the elapsed time, and nothing at all when stderr is not a terminal (pipes, files, CI logs).

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace uamp::cli {

class Progress {
 public:
  /// `what` names the work ("planning"). Shows nothing unless stderr is a terminal (or `force`).
  explicit Progress(std::string what, bool force = false);
  /// Ends the line (when one was shown).
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// The status after the elapsed time, e.g. "step 3/8 (place)". Thread-safe.
  void Set(std::string status);
  bool shown() const { return shown_; }

 private:
  void Loop();
  void Draw();

  const std::string what_;
  const bool shown_;
  const double start_s_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string status_;
  bool done_ = false;
  std::size_t last_width_ = 0;
  std::thread thread_;
};

}  // namespace uamp::cli
