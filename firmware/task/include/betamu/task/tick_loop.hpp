// The body of every fixed-rate loop: what one period does once the backend's
// PeriodicTick::wait() has returned Ok. The backend owns the loop (how it
// waits, what it does on Interrupted or an error, its statistics, the
// watchdog); the body is written once, here, and run by betamu-linux
// (firmware/linux), the production ECU (firmware/ecu/stm32f4) and the
// on-target replay (firmware/ecu/mps2). docs/control-task.md, "The tick
// loop", states the rules. No heap.
#pragma once

#include <cstdint>

#include "betamu/hal/tick.hpp"
#include "betamu/task/control_task.hpp"

namespace betamu::task {

/// A frame source that can be bounded to a tick's time: next() delivers no
/// frame received after the limit (it stays for a later tick).
class TickFrameSource : public FrameSource {
 public:
  /// From now on deliver only frames with time_us <= limit_us.
  virtual void set_limit(std::uint64_t limit_us) = 0;

 protected:
  TickFrameSource() = default;
  TickFrameSource(const TickFrameSource&) = default;
  TickFrameSource& operator=(const TickFrameSource&) = default;
  ~TickFrameSource() = default;
};

/// One period, after wait() returned Ok with `info`, at tick_time_us (the
/// task's time base: the deadline on the tick's clock, or the log's time of
/// the same period in a replay paced by a real tick):
///   1. the deadlines skipped before this one (info.missed) are reported to
///      the task at tick_time_us, so that FaultCode 7 is set on this very tick
///      and held from it (never at the wake-up time, which lies after the tick
///      time and would hide the code until a later tick);
///   2. rx is bounded to tick_time_us: a frame received during the wake-up
///      latency waits for the next tick, as in replay;
///   3. the task runs one tick at tick_time_us.
void run_tick(ControlTask& task, const hal::TickInfo& info, std::uint64_t tick_time_us,
              TickFrameSource& rx, FrameSink& tx, const ExecClock* clock);

/// The same at the deadline itself (betamu-linux, the production ECU).
inline void run_tick(ControlTask& task, const hal::TickInfo& info, TickFrameSource& rx,
                     FrameSink& tx, const ExecClock* clock) {
  run_tick(task, info, info.deadline_us, rx, tx, clock);
}

}  // namespace betamu::task
