#pragma once
// Progress on a terminal (count, rate, ETA), silent when stderr is not a TTY.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace dgkit {

class Progress {
 public:
  // enabled: usually stderr_is_terminal(); tests force it.
  Progress(std::string label, std::int64_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe; redraws at most ten times a second.
  void tick(std::int64_t n = 1);
  // A short status shown after the ETA (e.g. "loss 0.123"); thread-safe.
  void set_note(std::string note);
  // Prints the final line (if enabled).
  void finish();

  static bool stderr_is_terminal();

 private:
  void draw(bool final_line);
  std::string label_;
  std::string note_;
  std::int64_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::int64_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::int64_t> last_draw_ns_{0};
  std::mutex mutex_;
};

}  // namespace dgkit
