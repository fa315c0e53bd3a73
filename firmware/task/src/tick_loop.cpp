#include "betamu/task/tick_loop.hpp"

namespace betamu::task {

void run_tick(ControlTask& task, const hal::TickInfo& info, std::uint64_t tick_time_us,
              TickFrameSource& rx, FrameSink& tx, const ExecClock* clock) {
  if (info.missed > 0u) {
    task.note_missed_deadlines(info.missed, tick_time_us);
  }
  rx.set_limit(tick_time_us);
  task.tick(tick_time_us, rx, tx, clock);
}

}  // namespace betamu::task
