#include "progress.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace uamp::cli {
namespace {

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Progress::Progress(std::string what, bool force)
    : what_(std::move(what)), shown_(force || isatty(STDERR_FILENO) != 0), start_s_(NowS()) {
  if (shown_) thread_ = std::thread([this] { Loop(); });
}

Progress::~Progress() {
  if (!shown_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  Draw();
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

void Progress::Set(std::string status) {
  if (!shown_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::move(status);
  }
  wake_.notify_all();
}

void Progress::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_) {
    Draw();
    wake_.wait_for(lock, std::chrono::milliseconds(200));
  }
}

void Progress::Draw() {
  char line[512];
  const int n = std::snprintf(line, sizeof(line), "%s %6.1f s  %s", what_.c_str(), NowS() - start_s_,
                              status_.c_str());
  const std::size_t width = n > 0 ? static_cast<std::size_t>(n) : 0;
  // Pad with spaces over what the previous, longer line left.
  std::fprintf(stderr, "\r%s%*s", line, static_cast<int>(last_width_ > width ? last_width_ - width : 0), "");
  std::fflush(stderr);
  last_width_ = width;
}

}  // namespace uamp::cli
