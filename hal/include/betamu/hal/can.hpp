// betamu HAL: the CAN controller interface.
//
// One abstract class per peripheral (ArduPilot AP_HAL style). Controllers
// implement it in drivers/, chosen at build time by what a program links
// (every backend: docs/hal.md):
//   drivers/bxcan     STM32 bxCAN peripheral (betamu_bxcan), the production ECU
//   drivers/socketcan Linux raw socket (betamu_socketcan), on a kernel vcan/can
//                     interface or on the vcan shim (drivers/vcanshim)
//   drivers/loopback  in-memory bus for unit tests (betamu_loopback_can)
// Bit timing: can_bit_timing.hpp, one calculator over a controller's limits.
//
// Threading: a CanBus object is used by one task; it is not thread-safe.
// Allocation: no call allocates heap memory after construction.
// Blocking: no call blocks. receive() returns NoFrame when nothing waits,
// send() returns TxFull when the transmit queue is full (the frame is dropped
// and counted: the control task never waits for the bus).
//
// Return codes follow the Zephyr CAN API (the errno it would return is given in
// brackets); every call below lists the codes it can return.
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/hal/can_frame.hpp"

namespace betamu::hal {

/// Result of a CAN call.
enum class CanStatus : std::int8_t {
  Ok = 0,       ///< done (0)
  NoFrame,      ///< receive(): nothing waiting; not an error (-EAGAIN)
  TxFull,       ///< send(): transmit queue full; frame dropped and counted in tx_dropped_full (-ENOBUFS)
  BusOff,       ///< send(): controller is bus-off; frame dropped and counted in tx_dropped_other (-ENETUNREACH)
  Down,         ///< interface down, gone or not yet reopened; frame dropped, counted in
                ///< tx_dropped_other (send) (-ENETDOWN). The backend keeps trying to recover.
  Invalid,      ///< bad argument: len > 8 (> 64 for FD), id out of range, FD frame on a classic
                ///< bus, too many filters (-EINVAL)
  NotOpen,      ///< open() was not called or failed (-EBADF)
  Unsupported,  ///< the backend cannot do this (-ENOTSUP)
  IoError,      ///< any other failure of the OS or the controller; counted (-EIO)
};

/// Short name of a status ("ok", "no-frame", ...), for logs.
constexpr const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::Ok: return "ok";
    case CanStatus::NoFrame: return "no-frame";
    case CanStatus::TxFull: return "tx-full";
    case CanStatus::BusOff: return "bus-off";
    case CanStatus::Down: return "down";
    case CanStatus::Invalid: return "invalid";
    case CanStatus::NotOpen: return "not-open";
    case CanStatus::Unsupported: return "unsupported";
    case CanStatus::IoError: return "io-error";
  }
  return "?";
}

/// Fault confinement state of the controller (ISO 11898-1), plus Stopped.
enum class CanBusState : std::uint8_t {
  ErrorActive = 0,  ///< normal: both error counters < 96
  ErrorWarning,     ///< a counter reached the warning limit (>= 96)
  ErrorPassive,     ///< a counter reached 128: the node sends passive error flags
  BusOff,           ///< transmit error counter passed 255: the node is off the bus
  Stopped,          ///< not open, or the interface is down (Zephyr CAN_STATE_STOPPED)
};

constexpr const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::ErrorActive: return "error-active";
    case CanBusState::ErrorWarning: return "error-warning";
    case CanBusState::ErrorPassive: return "error-passive";
    case CanBusState::BusOff: return "bus-off";
    case CanBusState::Stopped: return "stopped";
  }
  return "?";
}

/// The controller's error counters, as last reported by it (0 when the
/// backend has no report yet).
struct CanErrorCounters {
  std::uint16_t tx = 0;  ///< transmit error counter (TEC), 0..255 (bus-off above)
  std::uint16_t rx = 0;  ///< receive error counter (REC), 0..255
};

/// Counters of a CanBus since open(). They only increase (they wrap at 2^32).
struct CanStats {
  std::uint32_t rx_frames = 0;          ///< frames returned by receive() with Ok
  std::uint32_t rx_dropped_filter = 0;  ///< frames that reached the backend but matched no filter
                                        ///< (software filtering only; a kernel filter drops silently)
  std::uint32_t rx_overruns = 0;        ///< frames lost before receive(): full receive queue
  std::uint32_t rx_errors = 0;          ///< malformed frames or failed reads
  std::uint32_t tx_frames = 0;          ///< frames accepted by send() (Ok)
  std::uint32_t tx_dropped_full = 0;    ///< send() returned TxFull
  std::uint32_t tx_dropped_other = 0;   ///< send() returned BusOff, Down or IoError
  std::uint32_t error_frames = 0;       ///< controller error reports (error frames) seen
  std::uint32_t bus_off_events = 0;     ///< transitions into BusOff
  std::uint32_t state_changes = 0;      ///< any change of state()
  std::uint32_t link_down_events = 0;   ///< times the interface was found down or gone
  std::uint32_t recoveries = 0;         ///< times the backend came back after Down (reopen)
};

/// One acceptance filter. A frame matches when it is a data frame (not
/// remote), its `extended` flag equals the filter's and
/// (frame.id & mask) == (id & mask). `invert` makes the filter match exactly
/// the frames the plain filter does not match, of any format, remote frames
/// included (SocketCAN's CAN_INV_FILTER with the EFF and RTR flags in the
/// mask). A frame is delivered when any filter matches. Error reports are not
/// frames and are never filtered.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FFu;   ///< 0x7FF: exact 11-bit match; 0: every id
  bool extended = false;         ///< match 29-bit (true) or 11-bit (false) frames
  bool invert = false;

  constexpr bool matches(const CanFrame& f) const {
    const bool hit = !f.remote && f.extended == extended && (f.id & mask) == (id & mask);
    return invert ? !hit : hit;
  }
};

/// At most this many filters per CanBus (set_filters returns Invalid above).
inline constexpr std::size_t kCanMaxFilters = 32;

/// True when some filter of the list matches (false for an empty list).
constexpr bool any_filter_matches(const CanFilter* filters, std::size_t count, const CanFrame& f) {
  for (std::size_t i = 0; i < count && i < kCanMaxFilters; ++i) {
    if (filters[i].matches(f)) return true;
  }
  return false;
}

/// Fills out[0..count) with exact-match 11-bit filters for ids[0..count).
/// Returns false (and writes nothing) when count > kCanMaxFilters or an id
/// does not fit 11 bits.
constexpr bool make_standard_id_filters(const std::uint32_t* ids, std::size_t count, CanFilter* out) {
  if (count > kCanMaxFilters) return false;
  for (std::size_t i = 0; i < count; ++i) {
    if (ids[i] > 0x7FFu) return false;
  }
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = CanFilter{ids[i], 0x7FFu, false, false};
  }
  return true;
}

/// Checks a frame before sending: id within 11 or 29 bits, len <= 8 (classic)
/// or a valid FD length (0..8, 12, 16, 20, 24, 32, 48, 64), remote frames
/// classic only. Invalid or Ok.
constexpr CanStatus validate_frame(const CanFrame& f) {
  if (f.extended ? f.id > 0x1FFFFFFFu : f.id > 0x7FFu) return CanStatus::Invalid;
  if (!f.fd) return f.len <= 8 ? CanStatus::Ok : CanStatus::Invalid;
  if (f.remote) return CanStatus::Invalid;
  if (f.len <= 8) return CanStatus::Ok;
  switch (f.len) {
    case 12: case 16: case 20: case 24: case 32: case 48: case 64: return CanStatus::Ok;
    default: return CanStatus::Invalid;
  }
}

/// A CAN controller (or a Linux CAN interface). Configuration that differs per
/// backend (interface name, bit rate, queue sizes) is given to the backend's
/// constructor; this interface is what the control task uses.
class CanBus {
 public:
  /// Starts the controller: joins the bus, state() becomes ErrorActive (or
  /// what the controller reports), counters and stats are reset. Calling it
  /// again on an open bus closes and reopens it.
  /// Returns Ok; Down (the interface does not exist or is down: the bus stays
  /// Stopped, and receive() keeps retrying); Invalid (bad configuration);
  /// IoError (the OS refused, e.g. no CAN support).
  virtual CanStatus open() = 0;

  /// Leaves the bus; state() becomes Stopped. Safe to call twice.
  virtual void close() = 0;

  /// Replaces the acceptance filters (default after construction: accept
  /// every data frame). count == 0 accepts no data frame (error reports
  /// still arrive). May be called before or after open(); the list is copied.
  /// Returns Ok; Invalid (count > kCanMaxFilters, or filters == nullptr with
  /// count > 0); IoError (the OS refused the kernel filter).
  virtual CanStatus set_filters(const CanFilter* filters, std::size_t count) = 0;

  /// Takes the oldest received frame that passed the filters, without
  /// waiting. out.time_us is its receive time on the monotonic clock
  /// (hal/clock.hpp), in us. Error reports met on the way update state() and
  /// error_counters() and are consumed. While the bus is Down, every call
  /// tries to recover (reopen) once.
  /// Returns Ok (out filled); NoFrame (nothing waiting; out unchanged);
  /// Down (interface down or gone; recovery attempted); NotOpen; IoError
  /// (read failure, counted in rx_errors).
  virtual CanStatus receive(TimedCanFrame& out) = 0;

  /// Queues one frame for transmission, without waiting.
  /// Returns Ok (queued; tx_frames + 1); TxFull (queue full: dropped,
  /// tx_dropped_full + 1); BusOff or Down (dropped, tx_dropped_other + 1);
  /// Invalid (validate_frame failed, or FD frame on a classic bus; nothing
  /// counted); NotOpen; IoError (dropped, tx_dropped_other + 1).
  virtual CanStatus send(const CanFrame& frame) = 0;

  /// Current fault confinement state (Stopped when not open or down).
  virtual CanBusState state() const = 0;

  /// Error counters last reported by the controller.
  virtual CanErrorCounters error_counters() const = 0;

  /// Counters since open().
  virtual CanStats stats() const = 0;

 protected:
  CanBus() = default;
  CanBus(const CanBus&) = default;
  CanBus& operator=(const CanBus&) = default;
  ~CanBus() = default;  // no deletion through the interface (no heap)
};

/// The state the error counters alone imply (ISO 11898-1 limits: warning at
/// 96, passive at 128, bus-off above 255).
constexpr CanBusState state_from_counters(CanErrorCounters c) {
  if (c.tx > 255) return CanBusState::BusOff;
  if (c.tx >= 128 || c.rx >= 128) return CanBusState::ErrorPassive;
  if (c.tx >= 96 || c.rx >= 96) return CanBusState::ErrorWarning;
  return CanBusState::ErrorActive;
}

}  // namespace betamu::hal
