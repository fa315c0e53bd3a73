#include "betamu/drivers/socketcan.hpp"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include "betamu/hal/linux/linux_clock.hpp"

#ifndef CAN_ERR_CNT
#define CAN_ERR_CNT 0x00000200U
#endif

namespace betamu::drivers {

using hal::CanBusState;
using hal::CanFilter;
using hal::CanFrame;
using hal::CanStatus;
using hal::TimedCanFrame;

namespace {

constexpr std::size_t kMaxSkipPerReceive = 256;  // error/filtered frames consumed per receive()

bool is_link_error(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }

std::uint64_t realtime_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

can_filter to_kernel(const CanFilter& f) {
  can_filter k{};
  const std::uint32_t id_mask = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  k.can_id = (f.id & id_mask) | (f.extended ? CAN_EFF_FLAG : 0u) | (f.invert ? CAN_INV_FILTER : 0u);
  k.can_mask = (f.mask & id_mask) | CAN_EFF_FLAG | CAN_RTR_FLAG;  // format must match, no RTR
  return k;
}

}  // namespace

bool set_ifname(SocketCanConfig& config, const char* name) {
  if (name == nullptr) return false;
  const std::size_t n = strnlen(name, sizeof config.ifname);
  if (n == 0 || n >= sizeof config.ifname) return false;
  memcpy(config.ifname, name, n + 1);
  return true;
}

SocketCan::SocketCan(const SocketCanConfig& config) : config_(config) {
  config_.ifname[sizeof config_.ifname - 1] = '\0';
}

SocketCan::~SocketCan() { close(); }

CanStatus SocketCan::open() {
  close();
  stats_ = {};
  counters_ = {};
  kernel_drops_ = 0;
  last_errno_ = 0;
  const CanStatus st = reopen();
  if (st == CanStatus::Down) {
    link_ = Link::Down;  // receive() keeps trying
    ++stats_.link_down_events;
    return st;
  }
  if (st != CanStatus::Ok) {
    link_ = Link::Closed;
    return st;
  }
  return CanStatus::Ok;
}

void SocketCan::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  link_ = Link::Closed;
  state_ = CanBusState::Stopped;
}

CanStatus SocketCan::reopen() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    last_errno_ = errno;
    return CanStatus::IoError;  // EAFNOSUPPORT: no CAN in this kernel (use tools/vcan)
  }
  ifreq ifr{};
  memcpy(ifr.ifr_name, config_.ifname, sizeof config_.ifname);
  auto fail = [&](CanStatus st) {
    last_errno_ = errno;
    ::close(s);
    return st;
  };
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) return fail(errno == ENODEV ? CanStatus::Down : CanStatus::IoError);
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0) return fail(is_link_error(errno) ? CanStatus::Down : CanStatus::IoError);
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    errno = ENETDOWN;
    return fail(CanStatus::Down);
  }
  if (config_.fd) {
    memcpy(ifr.ifr_name, config_.ifname, sizeof config_.ifname);
    if (::ioctl(s, SIOCGIFMTU, &ifr) < 0) return fail(CanStatus::IoError);
    if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
      errno = EOPNOTSUPP;
      return fail(CanStatus::Unsupported);
    }
    const int on = 1;
    if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) return fail(CanStatus::Unsupported);
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int own = config_.receive_own ? 1 : 0;
  const int on = 1;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0 ||
      ::setsockopt(s, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) < 0 ||
      ::setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0 ||
      ::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return fail(CanStatus::IoError);
  }
  if (config_.rcvbuf_bytes > 0) {
    const int size = config_.rcvbuf_bytes;
    if (::setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) < 0) {
      (void)::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);  // capped by rmem_max
    }
  }
  fd_ = s;
  if (apply_kernel_filters() != CanStatus::Ok) {
    fd_ = -1;
    return fail(CanStatus::IoError);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    fd_ = -1;
    return fail(is_link_error(errno) ? CanStatus::Down : CanStatus::IoError);
  }
  link_ = Link::Up;
  kernel_drops_ = 0;
  counters_ = {};
  set_state(CanBusState::ErrorActive);
  return CanStatus::Ok;
}

CanStatus SocketCan::apply_kernel_filters() {
  if (fd_ < 0) return CanStatus::Ok;  // applied at the next open
  can_filter k[hal::kCanMaxFilters];
  std::size_t n = 0;
  if (accept_all_ || !config_.kernel_filters) {
    k[0] = can_filter{0u, 0u};  // every frame; the driver filters (and counts)
    n = 1;
  } else {
    for (std::size_t i = 0; i < filter_count_; ++i) k[i] = to_kernel(filters_[i]);
    n = filter_count_;
  }
  const socklen_t len = static_cast<socklen_t>(n * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, n > 0 ? k : nullptr, len) < 0) {
    last_errno_ = errno;
    return CanStatus::IoError;
  }
  return CanStatus::Ok;
}

CanStatus SocketCan::set_filters(const CanFilter* filters, std::size_t count) {
  if (count > hal::kCanMaxFilters || (filters == nullptr && count > 0)) return CanStatus::Invalid;
  for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  accept_all_ = false;
  return apply_kernel_filters();
}

CanBusState SocketCan::state() const {
  if (link_ != Link::Up) return CanBusState::Stopped;
  return state_;
}

void SocketCan::set_state(CanBusState s) {
  if (s != state_) {
    ++stats_.state_changes;
    if (s == CanBusState::BusOff) ++stats_.bus_off_events;
  }
  state_ = s;
}

void SocketCan::mark_down(int err) {
  last_errno_ = err;
  if (link_ == Link::Up) ++stats_.link_down_events;
  link_ = Link::Down;
}

bool SocketCan::try_recover() {
  if (link_ == Link::Up) return true;
  if (link_ == Link::Closed) return false;
  if (fd_ >= 0) {  // cheap check first: one ioctl on the old socket
    ifreq ifr{};
    memcpy(ifr.ifr_name, config_.ifname, sizeof config_.ifname);
    if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) return false;
  }
  const CanStatus st = reopen();
  if (st != CanStatus::Ok) {
    link_ = Link::Down;
    return false;
  }
  ++stats_.recoveries;
  return true;
}

void SocketCan::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++stats_.error_frames;
  const std::uint32_t cls = can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_CNT) {
    counters_.tx = data[6];
    counters_.rx = data[7];
  }
  CanBusState next = state_;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      next = CanBusState::ErrorPassive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      next = CanBusState::ErrorWarning;
    } else if (c & CAN_ERR_CRTL_ACTIVE) {
      next = CanBusState::ErrorActive;
    }
  } else if ((cls & CAN_ERR_CNT) && state_ != CanBusState::BusOff) {
    next = hal::state_from_counters(counters_);
  }
  if (cls & CAN_ERR_RESTARTED) {
    next = CanBusState::ErrorActive;
    counters_ = {};
  }
  if (cls & CAN_ERR_BUSOFF) {
    next = CanBusState::BusOff;
    if (counters_.tx <= 255) counters_.tx = 256;
  }
  if (state_ == CanBusState::BusOff && next != CanBusState::BusOff && !(cls & CAN_ERR_RESTARTED) &&
      !((cls & CAN_ERR_CRTL) && (data[1] & CAN_ERR_CRTL_ACTIVE))) {
    next = CanBusState::BusOff;  // only a restart (or traffic) ends bus-off
  }
  set_state(next);
}

CanStatus SocketCan::receive(TimedCanFrame& out) {
  if (link_ == Link::Closed) return CanStatus::NotOpen;
  if (link_ == Link::Down && !try_recover()) return CanStatus::Down;
  for (std::size_t attempt = 0; attempt < kMaxSkipPerReceive; ++attempt) {
    iovec iov{rx_buf_, sizeof rx_buf_};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = rx_ctrl_;
    msg.msg_controllen = sizeof rx_ctrl_;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) return CanStatus::NoFrame;
      if (e == EINTR) continue;
      if (is_link_error(e)) {
        mark_down(e);
        return CanStatus::Down;
      }
      last_errno_ = e;
      ++stats_.rx_errors;
      return CanStatus::IoError;
    }
    std::uint64_t stamp_us = 0;
    bool have_stamp = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(timeval))) {
        timeval tv{};
        memcpy(&tv, CMSG_DATA(c), sizeof tv);
        if (tv.tv_sec >= 0 && tv.tv_usec >= 0) {
          stamp_us = static_cast<std::uint64_t>(tv.tv_sec) * 1000000u + static_cast<std::uint64_t>(tv.tv_usec);
          have_stamp = true;
        }
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t drops = 0;
        memcpy(&drops, CMSG_DATA(c), sizeof drops);
        stats_.rx_overruns += drops - kernel_drops_;  // cumulative in the kernel, wraps
        kernel_drops_ = drops;
      }
    }
    const bool is_fd = n == static_cast<ssize_t>(CANFD_MTU);
    if (!(n == static_cast<ssize_t>(CAN_MTU) || (is_fd && config_.fd))) {
      ++stats_.rx_errors;
      continue;
    }
    canfd_frame kf{};
    memcpy(&kf, rx_buf_, static_cast<std::size_t>(n));
    if (kf.can_id & CAN_ERR_FLAG) {
      handle_error_frame(kf.can_id, kf.data);
      continue;
    }
    if (kf.len > (is_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)) {
      ++stats_.rx_errors;
      continue;
    }
    CanFrame& f = out.frame;
    CanFrame tmp;
    tmp.extended = (kf.can_id & CAN_EFF_FLAG) != 0;
    tmp.id = kf.can_id & (tmp.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    tmp.remote = !is_fd && (kf.can_id & CAN_RTR_FLAG) != 0;
    tmp.fd = is_fd;
    tmp.flags = is_fd ? static_cast<std::uint8_t>(kf.flags & (CANFD_BRS | CANFD_ESI)) : 0u;
    tmp.len = kf.len;
    if (!tmp.remote) memcpy(tmp.data, kf.data, kf.len);
    if (!accept_all_ && !hal::any_filter_matches(filters_, filter_count_, tmp)) {
      ++stats_.rx_dropped_filter;  // only without kernel filters (or a filter the kernel widened)
      continue;
    }
    if (state_ == CanBusState::BusOff) {  // traffic again: the controller is back on the bus
      counters_ = {};
      set_state(CanBusState::ErrorActive);
    }
    const std::uint64_t mono = hal::linux_::monotonic_now_us();
    std::uint64_t t = mono;
    if (have_stamp) {
      const std::uint64_t real = realtime_now_us();
      const std::uint64_t age = real > stamp_us ? real - stamp_us : 0;
      t = age < mono ? mono - age : 0;
    }
    if (t < last_rx_us_) t = last_rx_us_;  // the conversion's 1 us jitter must not reorder frames
    last_rx_us_ = t;
    f = tmp;
    out.time_us = t;
    ++stats_.rx_frames;
    return CanStatus::Ok;
  }
  return CanStatus::NoFrame;  // bounded: more may be waiting, the next call goes on
}

CanStatus SocketCan::send(const CanFrame& frame) {
  if (link_ == Link::Closed) return CanStatus::NotOpen;
  if (hal::validate_frame(frame) != CanStatus::Ok || (frame.fd && !config_.fd)) return CanStatus::Invalid;
  if (link_ == Link::Down && !try_recover()) {
    ++stats_.tx_dropped_other;
    return CanStatus::Down;
  }
  if (state_ == CanBusState::BusOff) {
    ++stats_.tx_dropped_other;
    return CanStatus::BusOff;
  }
  std::size_t len = 0;
  if (frame.fd) {
    canfd_frame kf{};
    kf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u);
    kf.len = frame.len;
    kf.flags = static_cast<std::uint8_t>((frame.flags & (CANFD_BRS | CANFD_ESI)) | CANFD_FDF);
    memcpy(kf.data, frame.data, frame.len);
    memcpy(tx_buf_, &kf, sizeof kf);
    len = CANFD_MTU;
  } else {
    can_frame kf{};
    kf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
    kf.can_dlc = frame.len;
    if (!frame.remote) memcpy(kf.data, frame.data, frame.len);
    memcpy(tx_buf_, &kf, sizeof kf);
    len = CAN_MTU;
  }
  ssize_t n = -1;
  for (int attempt = 0; attempt < 2; ++attempt) {  // one retry on EINTR
    n = config_.write_fn != nullptr ? config_.write_fn(fd_, tx_buf_, len, config_.write_ctx)
                                    : ::write(fd_, tx_buf_, len);
    if (n >= 0 || errno != EINTR) break;
  }
  if (n == static_cast<ssize_t>(len)) {
    ++stats_.tx_frames;
    return CanStatus::Ok;
  }
  const int e = n < 0 ? errno : EIO;
  last_errno_ = e;
  if (e == ENOBUFS || e == EAGAIN || e == EWOULDBLOCK) {
    ++stats_.tx_dropped_full;
    return CanStatus::TxFull;
  }
  ++stats_.tx_dropped_other;
  if (is_link_error(e)) {
    mark_down(e);
    return CanStatus::Down;
  }
  return CanStatus::IoError;
}

}  // namespace betamu::drivers
