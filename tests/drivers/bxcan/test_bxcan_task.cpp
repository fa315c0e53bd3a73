// The production loop's composition on the host: the control task fed by the
// bxCAN driver (frames delivered to the register model, taken by the receive
// interrupt into the ring, read through task::BusSource) and publishing
// through it (task::BusSink, mailboxes and the driver's transmit queue,
// transmitted by the model one frame at a time with the transmit interrupt
// served after each): what firmware/ecu/stm32f4/main.cpp runs each SysTick
// period, minus the clock tree. Straight driving at 10 m/s on the default
// vehicle, then a bus-off.
#include <cstdint>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/drivers/bxcan.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/control_task.hpp"
#include "bxcan_fixture.hpp"
#include "bxcan_model.hpp"

#include <CppUTest/TestHarness.h>

namespace bx = betamu::drivers::bxcan;
namespace hal = betamu::hal;
namespace proto = betamu::protocol;
using betamu::test::BxCanModel;
using betamu::test::FakeClock;
using betamu::test::kMatrixCount;
using betamu::test::kMatrixIds;
using betamu::test::ModelIo;

TEST_GROUP(BxCanTask) {
  BxCanModel m;
  FakeClock clock{0};
  bx::Driver<ModelIo> can{m.regs(), clock, betamu::test::board_config(), ModelIo{&m}};
  betamu::task::ControlTask task;  // large: a member, not on the stack
  betamu::Params p = betamu::default_params();
  std::uint8_t counter = 0;

  void setup() override { m.require_tx_lock = true; }

  /// One 10 ms period: the inputs arrive 2 ms before the deadline, the
  /// interrupts take them, the task ticks, the model transmits frame by
  /// frame (each completion raising the transmit interrupt, which moves the
  /// queued frame into the freed mailbox).
  std::vector<hal::CanFrame> period(std::uint64_t deadline_us, std::uint32_t& sent) {
    const float v = 10.0f;
    const float w = v / p.wheel.radius_m;
    std::vector<hal::CanFrame> in(7);
    proto::ImuSignals imu;
    imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
    proto::pack_imu(imu, counter, in[0]);
    proto::SteeringSignals st;
    st.angle_valid = true;
    proto::pack_steering(st, counter, in[1]);
    proto::WheelSpeedSignals ws{w, w, true, true};
    proto::pack_wheel_speed(proto::kIdWheelSpeedFront, ws, counter, in[2]);
    proto::pack_wheel_speed(proto::kIdWheelSpeedRear, ws, counter, in[3]);
    proto::MotorCurrentSignals mc{2.0f, 2.0f, true, true};
    proto::pack_motor_current(proto::kIdMotorCurrentFront, mc, counter, in[4]);
    proto::pack_motor_current(proto::kIdMotorCurrentRear, mc, counter, in[5]);
    proto::GroundSpeedSignals gs;
    gs.long_speed_mps = v;
    gs.valid = true;
    proto::pack_ground_speed(gs, counter, in[6]);
    counter = proto::next_counter(counter);
    clock.now = deadline_us - 2000u;
    for (const auto& f : in) {
      if (m.deliver(f) >= 0) ++sent;
      for (std::uint32_t fifo = 0; fifo < 2; ++fifo) {
        while (m.rx_irq(fifo)) can.on_rx_irq(fifo);
      }
    }
    if (m.sce_irq()) can.on_sce_irq();
    clock.now = deadline_us;
    betamu::task::BusSource source(can);
    betamu::task::BusSink sink(can);
    betamu::task::HalExecClock exec(clock);
    source.limit_us = deadline_us;
    task.tick(deadline_us, source, sink, &exec);
    std::vector<hal::CanFrame> wire;
    hal::CanFrame f;
    for (int i = 0; i < 16 && m.transmit_one(f); ++i) {
      wire.push_back(f);
      if (m.tx_irq()) can.on_tx_irq();
    }
    return wire;
  }
};

TEST(BxCanTask, control_task_over_the_bxcan_driver_and_a_bus_off) {
  hal::CanFilter filters[kMatrixCount];
  CHECK(hal::make_standard_id_filters(kMatrixIds, kMatrixCount, filters));
  CHECK(can.set_filters(filters, kMatrixCount) == hal::CanStatus::Ok);
  CHECK(can.open() == hal::CanStatus::Ok);
  task.init(p, nullptr);

  std::uint32_t delivered = 0;
  std::uint8_t last_counter = 0;
  proto::BetaMuSignals bm;
  proto::ObserverStateSignals os;
  proto::FrictionDetailSignals fd;
  for (std::uint64_t k = 1; k <= 100; ++k) {  // 1 s
    // Three frames per tick: one in each of the three transmit mailboxes,
    // none refused (TxFull), transmitted in the order requested (TXFP); on
    // the first tick BETAMU_INFO as the fourth, through the transmit queue.
    const std::vector<hal::CanFrame> out = period(k * 10000u, delivered);
    UNSIGNED_LONGS_EQUAL(k == 1 ? 4 : 3, out.size());
    UNSIGNED_LONGS_EQUAL(proto::kIdBetaMu, out[0].id);
    UNSIGNED_LONGS_EQUAL(proto::kIdObserverState, out[1].id);
    UNSIGNED_LONGS_EQUAL(proto::kIdFrictionDetail, out[2].id);
    CHECK(proto::unpack_beta_mu(out[0], bm));
    CHECK(proto::unpack_observer_state(out[1], os));
    CHECK(proto::unpack_friction_detail(out[2], fd));
    for (std::size_t i = 0; i < 3; ++i) {
      UNSIGNED_LONGS_EQUAL(proto::frame_crc(out[i].id, out[i].data), out[i].data[7]);
      UNSIGNED_LONGS_EQUAL(proto::frame_counter(out[0]), proto::frame_counter(out[i]));
    }
    if (k == 1) {
      UNSIGNED_LONGS_EQUAL(proto::kIdBetamuInfo, out[3].id);
      UNSIGNED_LONGS_EQUAL(proto::frame_crc(out[3].id, out[3].data), out[3].data[7]);
      proto::BetamuInfoSignals info;
      CHECK(proto::unpack_betamu_info(out[3], info));
      UNSIGNED_LONGS_EQUAL(0xd4caeeu, info.config_hash24);  // the default vehicle's hash, low 24 bits
    }
    if (k > 1) UNSIGNED_LONGS_EQUAL(proto::next_counter(last_counter), proto::frame_counter(out[0]));
    last_counter = proto::frame_counter(out[0]);
  }
  UNSIGNED_LONGS_EQUAL(301, task.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(301, can.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(1, can.tx_queue_peak());  // BETAMU_INFO waited for a mailbox
  UNSIGNED_LONGS_EQUAL(0, can.tx_queue_overflows());
  UNSIGNED_LONGS_EQUAL(0, can.stats().tx_dropped_full);
  CHECK(fd.status.flags.lower_bound_valid);  // it has moved (10 m/s from the first frame)
  const auto& st = task.stats();
  std::uint32_t accepted = 0;
  std::uint32_t rejected = 0;
  for (std::uint32_t i = 0; i < proto::kRxMsgCount; ++i) {
    accepted += st.accepted[i] + st.ignored[i];
    rejected += st.rejected[i];
  }
  UNSIGNED_LONGS_EQUAL(700, delivered);
  UNSIGNED_LONGS_EQUAL(700, accepted);
  UNSIGNED_LONGS_EQUAL(0, rejected);
  UNSIGNED_LONGS_EQUAL(0, st.tx_failures);
  UNSIGNED_LONGS_EQUAL(0, os.fault_code);
  CHECK(bm.status.flags.beta_valid);
  DOUBLES_EQUAL(0.0, bm.body_slip_angle_rad, 0.001);
  DOUBLES_EQUAL(10.0, bm.vehicle_speed_mps, 0.05);

  // Bus-off: nothing goes out, the task reports FaultCode 9 (CAN fault).
  m.tx_errors(32);
  can.on_sce_irq();
  CHECK(can.state() == hal::CanBusState::BusOff);
  for (std::uint64_t k = 101; k <= 105; ++k) {
    UNSIGNED_LONGS_EQUAL(0, period(k * 10000u, delivered).size());
  }
  CHECK(task.stats().tx_failures >= 10u);
  UNSIGNED_LONGS_EQUAL(static_cast<unsigned>(betamu::task::FaultCode::CanFault),
                       static_cast<unsigned>(task.last().decision.fault_code));
  // ABOM recovery: frames flow again; FaultCode 9 holds for 100 ms after the
  // last transmit failure, then clears. (BETAMU_INFO was due at tick 101,
  // during the bus-off, and refused; the next one is due at tick 201.)
  m.recessive_sequences(128);
  std::vector<hal::CanFrame> out = period(106 * 10000u, delivered);
  UNSIGNED_LONGS_EQUAL(3, out.size());
  CHECK(proto::unpack_observer_state(out[1], os));
  UNSIGNED_LONGS_EQUAL(9, os.fault_code);
  for (std::uint64_t k = 107; k <= 130; ++k) out = period(k * 10000u, delivered);
  CHECK(proto::unpack_observer_state(out[1], os));
  UNSIGNED_LONGS_EQUAL(0, os.fault_code);
  UNSIGNED_LONGS_EQUAL(1, can.stats().bus_off_events);
  UNSIGNED_LONGS_EQUAL(1, can.bus_off_recoveries());
  UNSIGNED_LONGS_EQUAL(0, can.stats().rx_overruns);
  STRCMP_EQUAL("", m.violations_text().c_str());
}
