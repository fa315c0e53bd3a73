// One tick's received frames held in a fixed array and handed to the control
// task in order (betamu::task::TickFrameSource: frames after the limit stay):
// the self-test's synthetic bus and the on-target replay's frames read from
// the log before the tick. No heap.
#pragma once

#include <cstdint>

#include "betamu/hal/can_frame.hpp"
#include "betamu/task/tick_loop.hpp"

namespace betamu::ecu {

template <std::uint32_t N>
class FrameBuffer final : public task::TickFrameSource {
 public:
  /// Empties the buffer (a new tick).
  void clear() {
    n_ = 0;
    next_ = 0;
  }
  /// Appends a frame; false when the buffer is full.
  bool push(const hal::TimedCanFrame& f) {
    if (n_ >= N) return false;
    frames_[n_++] = f;
    return true;
  }
  bool full() const { return n_ >= N; }
  /// Frames after limit_us stay in the buffer (no bound until it is set).
  void set_limit(std::uint64_t limit_us) override { limit_us_ = limit_us; }
  bool next(hal::TimedCanFrame& out) override {
    if (next_ >= n_ || frames_[next_].time_us > limit_us_) return false;
    out = frames_[next_++];
    return true;
  }

 private:
  hal::TimedCanFrame frames_[N];
  std::uint32_t n_ = 0;
  std::uint32_t next_ = 0;
  std::uint64_t limit_us_ = ~0ull;  ///< us; no bound by default
};

}  // namespace betamu::ecu
