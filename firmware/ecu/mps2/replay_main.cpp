// On-target replay (QEMU mps2-an386, Cortex-M4F): a candump log is read
// through semihosting, the control task (betamu::task::ControlTask, the
// production image's code) runs once per SysTick period, and its published
// frames are written back through semihosting in candump -L format, as
// betamu-replay writes them on the host:
//   qemu-system-arm -machine mps2-an386 ... -icount shift=0,sleep=off
//     -semihosting-config enable=on,target=native,arg=replay,arg=IN.log,arg=OUT.log
//     -kernel betamu-ecu-replay.elf
// The schedule is the host replay's (interfaces.md): tick k at t0 + k *
// period on the log's clock, t0 the first frame's time, every frame with a
// time <= the tick's time delivered before it, ticks while t0 + k * period <=
// the last frame's time. What differs is only where it runs: the tick is
// released by the emulated SysTick interrupt (WFI in between), the floating
// point is the Cortex-M4F's FPU and newlib's libm.
// The log must be in time order (candump writes it so); an earlier time is
// reported and fails the run.
// Printed: the frame counts, each tick's cost in instructions (QEMU -icount,
// SysTick counted), and the stack high-water mark of the control loop.
#include <cstdint>

#include "betamu/build_params.hpp"
#include "betamu/hal/cortexm/systick_timebase.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/control_task.hpp"
#include "betamu/task/tick_loop.hpp"
#include "candump_reader.hpp"
#include "cycle_counter.hpp"
#include "frame_buffer.hpp"
#include "semihosting.hpp"
#include "startup.hpp"

namespace {

using betamu::kBuildParams;
using betamu::ecu::Line;

constexpr std::uint32_t kCoreHz = 25000000u;  // MPS2 AN386 SYSCLK (QEMU)
constexpr std::uint64_t kPeriodUs = static_cast<std::uint64_t>(kBuildParams.observer.period_ms) * 1000u;

betamu::hal::cortexm::SysTickTimebase g_timebase(kCoreHz);
betamu::task::ControlTask g_task;

class LogSource final : public betamu::task::FrameSource {
 public:
  explicit LogSource(betamu::ecu::SemihostLineReader& r) : reader_(r) {}
  std::uint64_t limit_us = 0;

  /// Reads ahead to the next deliverable frame; false at end of log.
  bool peek() {
    while (!have_) {
      std::uint32_t n = 0;
      if (!reader_.next(line_, sizeof(line_), n)) return false;
      ++lines;
      if (n == 0u) continue;
      betamu::ecu::LogLine l;
      if (!betamu::ecu::parse_candump_line(line_, n, l)) {
        ++bad_lines;
        continue;
      }
      if (seen_any && l.time_us < last_time_us) ++out_of_order;
      if (!seen_any) {
        for (std::uint32_t k = 0; k < sizeof(iface); ++k) iface[k] = l.iface[k];
        first_time_us = l.time_us;
      }
      seen_any = true;
      last_time_us = l.time_us > last_time_us ? l.time_us : last_time_us;
      if (l.error_frame) {
        ++skipped_error;
        continue;
      }
      if (l.frame.fd) {
        ++skipped_fd;
        continue;
      }
      pending_.time_us = l.time_us;
      pending_.frame = l.frame;
      have_ = true;
    }
    return true;
  }

  bool next(betamu::hal::TimedCanFrame& out) override {
    if (!peek() || pending_.time_us > limit_us) return false;
    out = pending_;
    have_ = false;
    ++delivered;
    return true;
  }

  std::uint32_t lines = 0;
  std::uint32_t bad_lines = 0;
  std::uint32_t out_of_order = 0;
  std::uint32_t skipped_error = 0;
  std::uint32_t skipped_fd = 0;
  std::uint32_t delivered = 0;
  bool seen_any = false;
  std::uint64_t first_time_us = 0;
  std::uint64_t last_time_us = 0;
  char iface[16] = {};

 private:
  betamu::ecu::SemihostLineReader& reader_;
  betamu::hal::TimedCanFrame pending_{};
  bool have_ = false;
  char line_[256] = {};
};

/// The tick's sent frames, kept as the CAN controller's transmit mailboxes
/// keep them, and written to the output log as candump lines by write_tick()
/// after the tick: the cost measured around ControlTask::tick excludes the
/// text formatting and the semihosting I/O on the output side as it does on
/// the input side (load_tick_frames). A frame beyond the tick's capacity
/// (never: the task sends at most kMaxTxFramesPerTick) is written at once,
/// after the held ones (the order of sending kept).
class LogSink final : public betamu::task::FrameSink {
 public:
  LogSink(betamu::ecu::SemihostWriter& w, const char* iface) : w_(w), iface_(iface) {}
  std::uint64_t time_us = 0;
  std::uint32_t frames = 0;
  bool send(const betamu::hal::CanFrame& f) override {
    if (held_ < kCapacity) {
      tick_[held_++] = f;
      return true;
    }
    return write_tick() && write(f);
  }
  /// Writes the frames the tick sent, in their order; false on a format error.
  bool write_tick() {
    bool ok = true;
    for (std::uint32_t i = 0; i < held_; ++i) ok = write(tick_[i]) && ok;
    held_ = 0;
    return ok;
  }

 private:
  static constexpr std::uint32_t kCapacity = betamu::task::kMaxTxFramesPerTick;
  bool write(const betamu::hal::CanFrame& f) {
    char line[64];
    const std::uint32_t n = betamu::ecu::format_candump_line(time_us, iface_, f, line, sizeof(line));
    if (n == 0u) return false;
    w_.write(line, n);
    ++frames;
    return true;
  }
  betamu::ecu::SemihostWriter& w_;
  const char* iface_;
  betamu::hal::CanFrame tick_[kCapacity] = {};
  std::uint32_t held_ = 0;
};

/// This tick's frames, read from the log before the tick so that the cost
/// measured around ControlTask::tick excludes the semihosting I/O and the
/// log parsing.
using TickFrames = betamu::ecu::FrameBuffer<betamu::task::kMaxFramesPerTick>;

/// Takes the log's frames with time <= limit_us (at most the task's drain
/// bound; the rest stays in the log for the next tick, as the task would
/// leave it in the bus queue). Not inlined: its frame and the log parser's
/// stay out of main's frame, under which the control task runs.
[[gnu::noinline]] void load_tick_frames(LogSource& log, std::uint64_t limit_us, TickFrames& out) {
  log.limit_us = limit_us;
  out.clear();
  betamu::hal::TimedCanFrame f;
  while (!out.full() && log.next(f)) (void)out.push(f);
}

/// Splits "replay IN OUT" (semihosting command line) in place.
bool split_args(char* cmd, const char*& in, const char*& out) {
  const char* parts[3] = {nullptr, nullptr, nullptr};
  std::uint32_t count = 0;
  char* p = cmd;
  for (std::uint32_t guard = 0; *p != '\0' && guard < 1024u && count < 3u; ++guard) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    parts[count++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  if (count < 3u) return false;
  in = parts[1];
  out = parts[2];
  return true;
}

int fail(const char* what) {
  Line().str("REPLAY FAILED: ").str(what).flush();
  return 1;
}

}  // namespace

extern "C" void SysTick_Handler() { g_timebase.on_irq(); }

int main() {
  // Instructions per SysTick count, measured before SysTick becomes the timebase.
  betamu::ecu::CycleCounter::start();
  const std::uint32_t milli_insns = betamu::ecu::CycleCounter::calibrate_milli_insns_per_tick();

  static char cmd[512];
  const char* in_path = nullptr;
  const char* out_path = nullptr;
  if (!betamu::ecu::semihost_cmdline(cmd, sizeof(cmd)) || !split_args(cmd, in_path, out_path)) {
    return fail("usage: -semihosting-config arg=replay,arg=IN.log,arg=OUT.log");
  }
  // Pass 1: the last frame's time (the end of the tick schedule).
  std::uint64_t t_last = 0;
  {
    const int fd = betamu::ecu::semihost_open(in_path, betamu::ecu::FileMode::ReadBinary);
    if (fd < 0) return fail("cannot open the input log");
    static betamu::ecu::SemihostLineReader scan(fd);
    static LogSource all(scan);
    betamu::hal::TimedCanFrame f;
    all.limit_us = ~0ull;
    while (all.next(f)) {
    }
    t_last = all.last_time_us;
    betamu::ecu::semihost_close(fd);
  }
  // Pass 2: the replay.
  const int in_fd = betamu::ecu::semihost_open(in_path, betamu::ecu::FileMode::ReadBinary);
  if (in_fd < 0) return fail("cannot open the input log");
  const int out_fd = betamu::ecu::semihost_open(out_path, betamu::ecu::FileMode::WriteBinaryTruncate);
  if (out_fd < 0) return fail("cannot open the output log");

  static betamu::ecu::SemihostLineReader reader(in_fd);
  static betamu::ecu::SemihostWriter writer(out_fd);
  static LogSource source(reader);
  if (!source.peek()) return fail("no CAN frame in the log");
  static LogSink sink(writer, source.iface);
  betamu::task::HalExecClock exec_clock(g_timebase);
  static TickFrames tick_frames;
  const std::uint64_t t0 = source.first_time_us;

  g_task.init(kBuildParams, nullptr);
  betamu::ecu::stack_repaint();
  if (g_timebase.start(kPeriodUs) != betamu::hal::TickStatus::Ok) return fail("SysTick period");

  std::uint64_t ticks = 0;
  std::uint64_t missed = 0;
  std::uint64_t cost_total = 0;
  std::uint64_t cost_max = 0;
  // One tick per SysTick period while t0 + k * period <= t_last; the bound
  // (a 24-hour log) only guards against a corrupt time stamp.
  for (std::uint64_t k = 0; k < 24ull * 3600ull * 1000000ull / kPeriodUs; ++k) {
    const std::uint64_t t = t0 + k * kPeriodUs;
    if (t > t_last) break;
    betamu::hal::TickInfo info;
    if (g_timebase.wait(info) != betamu::hal::TickStatus::Ok) return fail("SysTick not running");
    missed += info.missed;
    load_tick_frames(source, t, tick_frames);
    sink.time_us = t;
    const std::uint64_t c0 = g_timebase.now_counts();
    // The body every loop shares, at the log's time of this period.
    betamu::task::run_tick(g_task, info, t, tick_frames, sink, &exec_clock);
    const std::uint64_t c1 = g_timebase.now_counts();
    if (!sink.write_tick()) return fail("a sent frame could not be written as a candump line");
    const std::uint64_t cost = c1 - c0;
    cost_total += cost;
    cost_max = cost > cost_max ? cost : cost_max;
    ++ticks;
  }
  const std::uint32_t stack = betamu::ecu::stack_peak_bytes();
  const bool written = writer.flush();
  betamu::ecu::semihost_close(out_fd);
  betamu::ecu::semihost_close(in_fd);

  const auto insns = [milli_insns](std::uint64_t counts) { return (counts * milli_insns + 500u) / 1000u; };
  const std::uint64_t n = ticks == 0u ? 1u : ticks;
  Line().str("REPLAY ").u64(source.lines).str(" lines, ").u64(source.delivered)
      .str(" frames delivered, ").u64(sink.frames).str(" frames written, ").u64(ticks)
      .str(" ticks of ").u64(kPeriodUs).str(" us; skipped ").u64(source.skipped_fd).str(" FD, ")
      .u64(source.skipped_error).str(" error frames; ").u64(source.bad_lines).str(" bad lines, ")
      .u64(source.out_of_order).str(" out of order; ").u64(missed).str(" missed SysTick periods")
      .flush();
  Line().str("COST control step (run_tick: ControlTask::tick on the log's frames, QEMU -icount): mean ")
      .u64(insns(cost_total) / n).str(" insns, max ").u64(insns(cost_max)).str(" insns").flush();
  Line().str("STACK control loop peak ").u64(stack).str(" bytes (from the top of the stack)").flush();
  if (!written) return fail("write error on the output log");
  if (reader.error()) return fail("read error on the input log");
  if (source.bad_lines != 0u || source.out_of_order != 0u || reader.too_long() != 0u) {
    return fail("the input log has bad, too long or out-of-order lines");
  }
  if (missed != 0u) return fail("a tick overran its SysTick period");
  return 0;
}
