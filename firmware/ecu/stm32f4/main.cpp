// betamu PRODUCTION firmware for the STM32F407 ECU.
//
// Start: reset cause and fault record kept; clock tree to 168 MHz (PLL from
// the 8 MHz crystal, 5 flash wait states); CAN1 (bxCAN, 500 kbit/s, filters
// for the matrix's input identifiers) opened; the control task initialised
// with the vehicle parameters compiled in at configure time; the independent
// watchdog started; SysTick started at the control period.
// Loop: wait for the SysTick period (WFI), run one control-task tick on the
// frames the CAN receive interrupts queued before the tick's deadline,
// publish through the bxCAN mailboxes (three frames a tick; BETAMU_INFO, the
// fourth once a second, waits in the driver's transmit queue until the
// transmit-complete interrupt finds a mailbox free), kick the watchdog. A step that never
// completes (hang, endless fault) lets the watchdog reset the chip.
// If the clock tree cannot be brought up the firmware stays silent (no CAN
// output: the consumers' timeouts take over) with the cause in the record.
#include <cstdint>

#include "betamu/build_params.hpp"
#include "betamu/drivers/bxcan.hpp"
#include "betamu/hal/cortexm/systick_timebase.hpp"
#include "betamu/hal/stm32f4/board.hpp"
#include "betamu/hal/stm32f4/iwdg.hpp"
#include "betamu/hal/stm32f4/rcc.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/control_task.hpp"
#include "betamu/task/tick_loop.hpp"
#include "fault_record.hpp"

namespace {

namespace bx = betamu::drivers::bxcan;
namespace f4 = betamu::hal::stm32f4;
using betamu::kBuildParams;

static_assert(betamu::config_hash(kBuildParams) == betamu::kBuildConfigHash,
              "the build-time configuration hash is FNV-1a-64 of the compiled-in parameters");

constexpr std::uint64_t kPeriodUs = static_cast<std::uint64_t>(kBuildParams.observer.period_ms) * 1000u;
static_assert(kPeriodUs * (f4::kSysclkHz / 1000000u) <= 0x01000000u,
              "the control period does not fit SysTick's 24-bit reload at 168 MHz");
/// Watchdog timeout: five control periods, at least 20 ms.
constexpr std::uint32_t kWatchdogMs =
    kBuildParams.observer.period_ms * 5u > 20u ? kBuildParams.observer.period_ms * 5u : 20u;

/// The CAN matrix's bit rate (docs/can-matrix.md: 500 kbit/s), bit/s.
constexpr std::uint32_t kCanBitrate = 500000u;
/// CAN1's timing: the HAL's calculator over the bxCAN's limits, from the
/// board's APB1 clock (42 MHz). 42 MHz / 500 kbit/s = 84 clocks per bit; no tq
/// count in 8..25 that divides 84 is a multiple of 8, so 87.5 % itself is not
/// reachable: 14 tq (BRP 6, BS1 11, BS2 2) give 85.7 %, the nearest below.
/// CiA's tolerance window for 500 kbit/s is 85..90 %.
constexpr bx::BitTiming kCan1Timing = bx::compute_bit_timing(f4::kApb1Hz, kCanBitrate);
static_assert(bx::timing_valid(kCan1Timing), "no bxCAN bit timing for 500 kbit/s from APB1");
static_assert(kCan1Timing.exact(kCanBitrate), "500 kbit/s must be exact, not rounded");
static_assert(kCan1Timing.sample_point_permille() >= 850u &&
                  kCan1Timing.sample_point_permille() <= 900u,
              "sample point outside 85..90 %");
static_assert(bx::btr(kCan1Timing) == 0x011A0005u, "CAN_BTR: SJW 2, BS2 2, BS1 11, prescaler 6");

constexpr bx::Config can1_config() {
  bx::Config c;
  c.timing = kCan1Timing;
  return c;
}

betamu::hal::cortexm::SysTickTimebase g_timebase(f4::kSysclkHz);
bx::BxCan g_can(reinterpret_cast<bx::Registers*>(bx::kCan1Base), g_timebase, can1_config());
betamu::task::ControlTask g_task;

constexpr std::uint32_t kInputCount = betamu::protocol::kRxMsgCount;  ///< the frame table's inputs

[[noreturn]] void stay_silent() {
  for (;;) {
    __asm__ volatile("wfi" ::: "memory");
  }
}

}  // namespace

extern "C" void SysTick_Handler() { g_timebase.on_irq(); }
extern "C" void CAN1_RX0_IRQHandler() { g_can.on_rx_irq(0); }
extern "C" void CAN1_RX1_IRQHandler() { g_can.on_rx_irq(1); }
extern "C" void CAN1_SCE_IRQHandler() { g_can.on_sce_irq(); }
extern "C" void CAN1_TX_IRQHandler() { g_can.on_tx_irq(); }  // a mailbox freed: queued frames move in

int main() {
  (void)betamu::ecu::fault_record_start(f4::take_reset_flags());
  const f4::ClockStatus clock = f4::clock_init();
  betamu::ecu::betamu_fault_record.clock_status = static_cast<std::uint32_t>(clock);
  if (clock != f4::ClockStatus::Ok) stay_silent();

  f4::can1_pins_and_clock();
  betamu::hal::CanFilter filters[kInputCount];
  (void)betamu::protocol::make_rx_filters(betamu::protocol::kRxFrames, filters);
  (void)g_can.set_filters(filters, kInputCount);
  // A failed open (no bus, transceiver off) leaves the task running: it
  // reports the missing inputs and the transmit failures (FaultCode 9).
  (void)g_can.open();
  f4::can1_enable_interrupts();

  // BETAMU_INFO's configuration hash: the build-time value (betamu-config-gen),
  // the one every host program computes (proven at compile time, below).
  g_task.init(kBuildParams, nullptr, betamu::kBuildConfigHash);
  betamu::task::BusSource source(g_can);
  betamu::task::BusSink sink(g_can);
  betamu::task::HalExecClock exec_clock(g_timebase);

  (void)f4::iwdg_start(kWatchdogMs);
  (void)g_timebase.start(kPeriodUs);
  for (;;) {
    betamu::hal::TickInfo info;
    if (g_timebase.wait(info) != betamu::hal::TickStatus::Ok) continue;
    betamu::task::run_tick(g_task, info, source, sink, &exec_clock);  // the body every loop shares
    f4::iwdg_kick();
  }
}
