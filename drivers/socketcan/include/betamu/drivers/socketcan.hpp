// betamu SocketCAN driver: hal::CanBus on a Linux raw CAN socket (CAN_RAW).
//
// Works on a kernel CAN or vcan interface and on the vcan shim
// (tools/vcan, drivers/vcanshim). What it does, per call of hal/can.hpp:
//
// - open(): socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW) bound to the
//   configured interface, with
//     CAN_RAW_FILTER      the acceptance filters (kernel filtering; with
//                         kernel_filters = false every frame is received and
//                         the driver drops and counts non-matching ones),
//     CAN_RAW_ERR_FILTER  all error classes (bus-off, controller state and
//                         counters, restarted, protocol, ack, ...),
//     CAN_RAW_FD_FRAMES   when fd = true (the interface MTU must be 72),
//     CAN_RAW_RECV_OWN_MSGS when receive_own = true (default: SocketCAN's rule,
//                         a socket never receives its own frames),
//     SO_TIMESTAMP        receive timestamps from the control message,
//     SO_RXQ_OVFL         kernel receive-queue drops -> stats().rx_overruns,
//     SO_RCVBUFFORCE      (else SO_RCVBUF) when rcvbuf_bytes > 0.
//   Ok; Down (no such interface, or it is down: receive() retries);
//   Unsupported (fd requested but the interface MTU is not CANFD_MTU);
//   IoError (no CAN in the kernel and no shim: EAFNOSUPPORT, or another
//   socket error).
// - receive(): recvmsg(MSG_DONTWAIT) into buffers owned by the object; error
//   frames update state()/error_counters() and are consumed; the SO_TIMESTAMP
//   wall-clock stamp is converted to the monotonic clock
//   (mono_now - (real_now - stamp)), never later than mono_now and never
//   earlier than the previous frame's time.
// - send(): write() of one can_frame/canfd_frame, non-blocking. ENOBUFS or
//   EAGAIN (full transmit queue) -> TxFull, dropped and counted.
// - Bus state follows the controller's error frames: CAN_ERR_CRTL warning /
//   passive / active, CAN_ERR_BUSOFF, CAN_ERR_RESTARTED, counters in data[6]
//   (TEC) and data[7] (REC) when CAN_ERR_CNT is set. After bus-off the bus is
//   back (ErrorActive) on CAN_ERR_RESTARTED, CAN_ERR_CRTL_ACTIVE, or the next
//   data frame received (the controller is on the bus again). While BusOff,
//   send() drops (BusOff) without calling the OS.
// - Link down: ENETDOWN/ENODEV/ENXIO from the OS puts the bus in Down
//   (state() Stopped); every later receive() or send() checks the interface
//   (SIOCGIFFLAGS, one ioctl) and, once it is up again, reopens the socket
//   (same configuration and filters; stats().recoveries + 1). No restart of
//   the program is needed.
//
// No heap allocation anywhere after construction; receive() and send() use
// only the object's buffers (reopen creates a kernel socket, no heap).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>

#include "betamu/hal/can.hpp"

namespace betamu::drivers {

/// Optional replacement of write(2) for the transmit path (fault injection in
/// tests; nullptr: write(2)). Same contract as write(2): bytes written, or -1
/// with errno set.
using SocketCanWriteFn = ssize_t (*)(int fd, const void* buf, std::size_t len, void* ctx);

struct SocketCanConfig {
  char ifname[16] = "vcan0";   ///< interface name (IFNAMSIZ incl. NUL)
  bool fd = false;             ///< send and receive CAN FD frames
  bool kernel_filters = true;  ///< CAN_RAW_FILTER in the kernel (else: in the driver, counted)
  bool receive_own = false;    ///< CAN_RAW_RECV_OWN_MSGS
  int rcvbuf_bytes = 0;        ///< receive buffer size, bytes (0: the system default)
  SocketCanWriteFn write_fn = nullptr;
  void* write_ctx = nullptr;
};

/// Copies name into config.ifname. False (config unchanged) when it does not
/// fit (15 characters at most) or is empty.
bool set_ifname(SocketCanConfig& config, const char* name);

class SocketCan final : public hal::CanBus {
 public:
  explicit SocketCan(const SocketCanConfig& config);
  ~SocketCan();
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  hal::CanStatus open() override;
  void close() override;
  hal::CanStatus set_filters(const hal::CanFilter* filters, std::size_t count) override;
  hal::CanStatus receive(hal::TimedCanFrame& out) override;
  hal::CanStatus send(const hal::CanFrame& frame) override;
  hal::CanBusState state() const override;
  hal::CanErrorCounters error_counters() const override { return counters_; }
  hal::CanStats stats() const override { return stats_; }

  /// The socket, for poll(2) (POLLIN: receive() has something), or -1.
  int fd() const { return fd_; }
  /// errno of the last OS failure (0: none), for diagnostics.
  int last_errno() const { return last_errno_; }

 private:
  enum class Link : std::uint8_t { Closed, Up, Down };
  hal::CanStatus reopen();
  hal::CanStatus apply_kernel_filters();
  bool try_recover();
  void mark_down(int err);
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data);
  void set_state(hal::CanBusState s);

  SocketCanConfig config_;
  int fd_ = -1;
  Link link_ = Link::Closed;
  hal::CanBusState state_ = hal::CanBusState::Stopped;
  hal::CanErrorCounters counters_{};
  hal::CanStats stats_{};
  hal::CanFilter filters_[hal::kCanMaxFilters] = {};
  std::size_t filter_count_ = 0;
  bool accept_all_ = true;  ///< no set_filters() yet: every data frame
  std::uint32_t kernel_drops_ = 0;  ///< last SO_RXQ_OVFL value
  std::uint64_t last_rx_us_ = 0;    ///< time of the last frame returned, us (times never decrease)
  int last_errno_ = 0;
  // receive and send buffers (no allocation in the paths)
  alignas(8) std::uint8_t rx_buf_[72] = {};
  alignas(8) std::uint8_t rx_ctrl_[128] = {};
  alignas(8) std::uint8_t tx_buf_[72] = {};
};

}  // namespace betamu::drivers
