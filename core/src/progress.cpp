#include "dgkit/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace dgkit {

Progress::Progress(std::string label, std::int64_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

bool Progress::stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void Progress::tick(std::int64_t n) {
  done_.fetch_add(n, std::memory_order_relaxed);
  if (!enabled_) return;
  const auto now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_).count();
  std::int64_t last = last_draw_ns_.load(std::memory_order_relaxed);
  if (now_ns - last < 100'000'000) return;
  if (!last_draw_ns_.compare_exchange_strong(last, now_ns)) return;
  std::lock_guard lock(mutex_);
  draw(false);
}

void Progress::set_note(std::string note) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  note_ = std::move(note);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::lock_guard lock(mutex_);
  draw(true);
}

void Progress::draw(bool final_line) {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::int64_t done = done_.load();
  const double rate = secs > 0 ? static_cast<double>(done) / secs : 0.0;
  const double pct = total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  if (final_line)
    std::fprintf(stderr, "\r%s: %lld/%lld (%.0f%%) %.1f/s, done in %.1fs %s   \n", label_.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_), pct, rate, secs, note_.c_str());
  else
    std::fprintf(stderr, "\r%s: %lld/%lld (%.0f%%) %.1f/s ETA %.0fs %s   ", label_.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_), pct, rate, eta, note_.c_str());
  std::fflush(stderr);
}

}  // namespace dgkit
