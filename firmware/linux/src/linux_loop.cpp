#include "betamu/linuxfw/linux_loop.hpp"

#include <cinttypes>

#include "betamu/protocol/rx_check.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/tick_loop.hpp"

namespace betamu::linuxfw {

int LinuxLoop::run(hal::CanBus& bus, hal::PeriodicTick& tick, const hal::Clock& clock,
                   const volatile std::sig_atomic_t* stop, std::uint64_t duration_us) {
  stats_ = LoopStatistics{};
  const std::uint64_t period = period_us(task_.params());
  if (tick.start(period) != hal::TickStatus::Ok) {
    return 1;
  }
  task::BusSource src(bus);
  task::BusSink sink(bus);
  task::HalExecClock exec_clock(clock);
  const std::uint64_t start_us = clock.now_us();
  std::uint64_t last_woke_us = 0;
  bool have_last = false;
  while (stop == nullptr || *stop == 0) {
    hal::TickInfo info;
    const hal::TickStatus st = tick.wait(info);
    if (st == hal::TickStatus::Interrupted) {
      continue;  // a signal: the loop condition decides
    }
    if (st != hal::TickStatus::Ok) {
      ++stats_.tick_errors;
      if (stats_.tick_errors > 100u) return 1;
      continue;
    }
    stats_.missed_deadlines += info.missed;
    stats_.latency.add(info.woke_us >= info.deadline_us ? info.woke_us - info.deadline_us : 0u);
    if (have_last) {
      const std::uint64_t dt = info.woke_us - last_woke_us;
      const std::uint64_t expect = period * (1u + info.missed);
      const std::uint64_t dev = dt > expect ? dt - expect : expect - dt;
      if (dev > stats_.period_dev_max_us) stats_.period_dev_max_us = dev;
    }
    last_woke_us = info.woke_us;
    have_last = true;

    task::run_tick(task_, info, src, sink, &exec_clock);  // the body every loop shares
    stats_.exec.add(task_.stats().exec_time_last_us);
    if (task_.last().data_age_valid) {
      const std::uint64_t late_us = info.woke_us >= info.deadline_us ? info.woke_us - info.deadline_us : 0u;
      stats_.data_age.add(task_.last().data_age_us + late_us);
    }
    ++stats_.cycles;
    if (duration_us > 0u && info.deadline_us >= start_us + duration_us) {
      break;
    }
  }
  return 0;
}

void LinuxLoop::print_statistics(std::FILE* out, const hal::CanBus& bus) const {
  const task::TaskStatistics& ts = task_.stats();
  std::fprintf(out, "betamu-linux statistics\n");
  std::fprintf(out, "  cycles: %" PRIu64 "\n", stats_.cycles);
  std::fprintf(out, "  overruns: %" PRIu64 " (missed deadlines %" PRIu64 ")\n", ts.overruns,
               stats_.missed_deadlines);
  std::fprintf(out,
               "  period jitter (wake-up after deadline): median %" PRIu64 " us, p99 %" PRIu64
               " us, max %" PRIu64 " us; largest period deviation %" PRIu64 " us\n",
               stats_.latency.quantile_us(500), stats_.latency.quantile_us(990),
               stats_.latency.max_us(), stats_.period_dev_max_us);
  std::fprintf(out,
               "  execution time: max %" PRIu64 " us, last %" PRIu64 " us (period %" PRIu64
               " us); per tick median %" PRIu64 " us, p99 %" PRIu64 " us\n",
               ts.exec_time_max_us, ts.exec_time_last_us, period_us(task_.params()),
               stats_.exec.quantile_us(500), stats_.exec.quantile_us(990));
  std::fprintf(out,
               "  data age (BETA_MU send time minus the instant its inputs describe): median %" PRIu64
               " us, p99 %" PRIu64 " us, max %" PRIu64 " us; alignment delay %" PRIu64
               " us (chosen from the measured sender phases: %" PRIu64 " us%s)\n",
               stats_.data_age.quantile_us(500), stats_.data_age.quantile_us(990),
               stats_.data_age.max_us(), ts.align_delay_us, ts.align_delay_chosen_us,
               ts.align_chosen ? "" : ", not chosen yet");
  std::fprintf(out, "  frames per ID: accepted rejected ignored\n");
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const auto m = static_cast<protocol::RxMsg>(i);
    const protocol::RxCheckEntry& e = task_.rx_checks().entry(m);
    std::fprintf(out,
                 "    0x%03" PRIX32 ": %" PRIu32 " %" PRIu32 " %" PRIu32
                 " (crc %" PRIu32 ", counter %" PRIu32 ", dlc %" PRIu32 ", lost %" PRIu32
                 ": counter-detected %" PRIu32 ", gap-estimated %" PRIu32 ")\n",
                 protocol::rx_id_of(m), ts.accepted[i], ts.rejected[i], ts.ignored[i],
                 e.crc_failures, e.counter_failures, e.dlc_failures, e.lost_frames,
                 e.lost_counter, e.lost_gap);
  }
  std::fprintf(out, "  unknown ids: %" PRIu32 "; frames sent %" PRIu32 ", transmit failures %" PRIu32
               "\n",
               ts.unknown_frames, ts.tx_frames, ts.tx_failures);
  const hal::CanStats bs = bus.stats();
  std::fprintf(out,
               "  bus: state %s, rx %" PRIu32 ", rx overruns %" PRIu32 ", rx errors %" PRIu32
               ", error frames %" PRIu32 ", bus-off events %" PRIu32 ", recoveries %" PRIu32 "\n",
               hal::to_string(bus.state()), bs.rx_frames, bs.rx_overruns, bs.rx_errors,
               bs.error_frames, bs.bus_off_events, bs.recoveries);
}

}  // namespace betamu::linuxfw
