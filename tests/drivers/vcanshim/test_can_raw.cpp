// SocketCAN raw-socket semantics, at the socket API (no betamu driver). The
// same binary runs on the vcan shim (ctest test_can_raw_shim) and on a real
// kernel's vcan under QEMU (tools/qemu-vcan): what passes on both is what the
// shim reproduces faithfully. Needs vcan0 and vcan1 with MTU 72.
// The last group checks the shim's clear errors and runs only under the shim.
#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include <CppUTest/TestHarness.h>

namespace {

constexpr int kWaitMs = 10000;  // hang guard for an expected frame, not a pass criterion

int can_socket(const char* ifname, bool fd = false) {
  const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  CHECK(s >= 0);
  if (fd) {
    const int on = 1;
    CHECK(setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) == 0);
  }
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = ifname != nullptr ? static_cast<int>(if_nametoindex(ifname)) : 0;
  if (ifname != nullptr) CHECK(a.can_ifindex > 0);
  CHECK(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  return s;
}

void send_classic(int s, canid_t id, std::uint8_t len = 1, std::uint8_t b0 = 0x42) {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = len;
  f.data[0] = b0;
  CHECK(write(s, &f, sizeof f) == static_cast<ssize_t>(sizeof f));
}

bool readable(int s, int timeout_ms) {
  pollfd p{s, POLLIN, 0};
  return poll(&p, 1, timeout_ms) == 1 && (p.revents & POLLIN);
}

struct Rx {
  ssize_t n = -1;
  canfd_frame frame{};
  int ifindex = -1;
  int flags = 0;
};

/// Waits (hang guard) for one frame and reads it with recvmsg.
Rx receive(int s, int timeout_ms = kWaitMs) {
  Rx r;
  if (!readable(s, timeout_ms)) return r;
  sockaddr_can from{};
  iovec iov{&r.frame, sizeof r.frame};
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  r.n = recvmsg(s, &msg, MSG_DONTWAIT);
  if (r.n >= 0) {
    CHECK_EQUAL(static_cast<int>(AF_CAN), static_cast<int>(from.can_family));
    r.ifindex = from.can_ifindex;
    r.flags = msg.msg_flags;
  }
  return r;
}

/// A socket that takes everything on ifname: receiving a frame there proves
/// the bus delivered it to every socket (delivery is one pass over all).
struct Sync {
  int s;
  explicit Sync(const char* ifname) : s(can_socket(ifname)) {}
  ~Sync() { close(s); }
  void expect(canid_t id) {
    const Rx r = receive(s);
    LONGS_EQUAL(static_cast<long>(CAN_MTU), static_cast<long>(r.n));
    UNSIGNED_LONGS_EQUAL(id, r.frame.can_id);
  }
};

bool under_shim() {
  const char* p = std::getenv("LD_PRELOAD");
  return p != nullptr && std::strstr(p, "vcanshim") != nullptr;
}

}  // namespace

TEST_GROUP(CanRaw){};

TEST(CanRaw, DefaultsAreSocketCans) {
  const int s = can_socket("vcan0");
  int v = -1;
  socklen_t len = sizeof v;
  CHECK(getsockopt(s, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &v, &len) == 0);
  LONGS_EQUAL(1, v);
  CHECK(getsockopt(s, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &v, &len) == 0);
  LONGS_EQUAL(0, v);
  CHECK(getsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &v, &len) == 0);
  LONGS_EQUAL(0, v);
  can_filter f[4];
  socklen_t flen = sizeof f;
  CHECK(getsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, f, &flen) == 0);
  LONGS_EQUAL(sizeof(can_filter), flen);  // one filter: everything
  UNSIGNED_LONGS_EQUAL(0, f[0].can_id);
  UNSIGNED_LONGS_EQUAL(0, f[0].can_mask);
  ifreq ifr{};
  std::strcpy(ifr.ifr_name, "vcan0");
  CHECK(ioctl(s, SIOCGIFMTU, &ifr) == 0);
  LONGS_EQUAL(static_cast<long>(CANFD_MTU), ifr.ifr_mtu);
  std::strcpy(ifr.ifr_name, "vcan1");
  CHECK(ioctl(s, SIOCGIFINDEX, &ifr) == 0);
  UNSIGNED_LONGS_EQUAL(if_nametoindex("vcan1"), static_cast<unsigned>(ifr.ifr_ifindex));
  ifreq byindex{};
  byindex.ifr_ifindex = ifr.ifr_ifindex;
  CHECK(ioctl(s, SIOCGIFNAME, &byindex) == 0);
  STRCMP_EQUAL("vcan1", byindex.ifr_name);
  char name[IF_NAMESIZE];
  STRCMP_EQUAL("vcan1", if_indextoname(if_nametoindex("vcan1"), name));
  close(s);
}

TEST(CanRaw, OwnMessageRuleLocalFlagsAndAddress) {
  const int a = can_socket("vcan0"), b = can_socket("vcan0"), c = can_socket("vcan0");
  const int on = 1;
  CHECK(setsockopt(c, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) == 0);
  send_classic(a, 0x123);
  Rx r = receive(b);
  LONGS_EQUAL(static_cast<long>(CAN_MTU), static_cast<long>(r.n));
  UNSIGNED_LONGS_EQUAL(0x123, r.frame.can_id);
  LONGS_EQUAL(static_cast<long>(if_nametoindex("vcan0")), r.ifindex);
  CHECK(r.flags & MSG_DONTROUTE);       // sent from this host
  CHECK_FALSE(r.flags & MSG_CONFIRM);   // not b's own
  r = receive(c);
  UNSIGNED_LONGS_EQUAL(0x123, r.frame.can_id);
  send_classic(c, 0x124);
  r = receive(c);
  UNSIGNED_LONGS_EQUAL(0x124, r.frame.can_id);
  CHECK(r.flags & MSG_CONFIRM);  // its own, by CAN_RAW_RECV_OWN_MSGS
  r = receive(a);
  UNSIGNED_LONGS_EQUAL(0x124, r.frame.can_id);
  CHECK_FALSE(readable(a, 0));  // a never got its own 0x123
  close(a);
  close(b);
  close(c);
}

TEST(CanRaw, SocketOnAllInterfacesSendsWithSendtoAndReceivesFromBoth) {
  const int any = can_socket(nullptr);
  const int on0 = can_socket("vcan0"), on1 = can_socket("vcan1");
  send_classic(on0, 0x100);
  send_classic(on1, 0x101);
  Rx r = receive(any);
  UNSIGNED_LONGS_EQUAL(0x100, r.frame.can_id);
  LONGS_EQUAL(static_cast<long>(if_nametoindex("vcan0")), r.ifindex);
  r = receive(any);
  UNSIGNED_LONGS_EQUAL(0x101, r.frame.can_id);
  LONGS_EQUAL(static_cast<long>(if_nametoindex("vcan1")), r.ifindex);
  // canplayer's way: one socket, sendto() names the interface.
  can_frame f{};
  f.can_id = 0x3AB;
  f.can_dlc = 2;
  sockaddr_can to{};
  to.can_family = AF_CAN;
  to.can_ifindex = static_cast<int>(if_nametoindex("vcan1"));
  CHECK(sendto(any, &f, sizeof f, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(sizeof f));
  r = receive(on1);
  UNSIGNED_LONGS_EQUAL(0x3AB, r.frame.can_id);
  CHECK_FALSE(readable(on0, 0));
  close(any);
  close(on0);
  close(on1);
}

TEST(CanRaw, FiltersIncludingInvertedJoinedAndExtended) {
  const int tx = can_socket("vcan0");
  const int plain = can_socket("vcan0"), inv = can_socket("vcan0"), join = can_socket("vcan0"),
            eff = can_socket("vcan0");
  Sync sync("vcan0");
  const can_filter pf[] = {{0x100, CAN_SFF_MASK}, {0x200, 0x700}};
  CHECK(setsockopt(plain, SOL_CAN_RAW, CAN_RAW_FILTER, pf, sizeof pf) == 0);
  const can_filter inf[] = {{0x100 | CAN_INV_FILTER, 0x700}};
  CHECK(setsockopt(inv, SOL_CAN_RAW, CAN_RAW_FILTER, inf, sizeof inf) == 0);
  const can_filter jf[] = {{0x100, 0x700}, {0x010, 0x0F0}};
  const int on = 1;
  CHECK(setsockopt(join, SOL_CAN_RAW, CAN_RAW_FILTER, jf, sizeof jf) == 0);
  CHECK(setsockopt(join, SOL_CAN_RAW, CAN_RAW_JOIN_FILTERS, &on, sizeof on) == 0);
  const can_filter ef[] = {{0x1234 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}};
  CHECK(setsockopt(eff, SOL_CAN_RAW, CAN_RAW_FILTER, ef, sizeof ef) == 0);
  const canid_t ids[] = {0x100, 0x113, 0x2FF, 0x300, 0x1234 | CAN_EFF_FLAG, 0x100 | CAN_RTR_FLAG};
  for (canid_t id : ids) send_classic(tx, id);
  for (canid_t id : ids) sync.expect(id);
  // plain: 0x100 exactly, 0x2xx; the extended 0x1234 too (0x1234 & 0x700 is
  // 0x200 and the mask has no CAN_EFF_FLAG), and the RTR 0x100 (no RTR flag
  // in its mask either): the kernel compares (id & mask) and nothing more.
  UNSIGNED_LONGS_EQUAL(0x100, receive(plain, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x2FF, receive(plain, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x1234 | CAN_EFF_FLAG, receive(plain, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x100 | CAN_RTR_FLAG, receive(plain, 0).frame.can_id);
  CHECK_FALSE(readable(plain, 0));
  // inverted: everything but 0x1xx (standard or not: 0x1234 EFF has other bits)
  UNSIGNED_LONGS_EQUAL(0x2FF, receive(inv, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x300, receive(inv, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x1234 | CAN_EFF_FLAG, receive(inv, 0).frame.can_id);
  CHECK_FALSE(readable(inv, 0));
  // joined: 0x1xx AND 0x?1x
  UNSIGNED_LONGS_EQUAL(0x113, receive(join, 0).frame.can_id);
  CHECK_FALSE(readable(join, 0));
  UNSIGNED_LONGS_EQUAL(0x1234 | CAN_EFF_FLAG, receive(eff, 0).frame.can_id);
  CHECK_FALSE(readable(eff, 0));
  for (int s : {tx, plain, inv, join, eff}) close(s);
}

TEST(CanRaw, EmptyFilterListAndPollStaysTruthful) {
  const int tx = can_socket("vcan0"), none = can_socket("vcan0");
  Sync sync("vcan0");
  CHECK(setsockopt(none, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) == 0);
  send_classic(tx, 0x555);
  sync.expect(0x555);
  CHECK_FALSE(readable(none, 0));  // filtered before the queue: poll() does not lie
  close(tx);
  close(none);
}

TEST(CanRaw, ErrorFramesOnlyThroughTheErrorFilter) {
  const int tx = can_socket("vcan0"), data_only = can_socket("vcan0"), busoff = can_socket("vcan0");
  Sync sync("vcan0");
  const can_err_mask_t m = CAN_ERR_BUSOFF;
  CHECK(setsockopt(busoff, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof m) == 0);
  const int all = can_socket("vcan0");
  const can_err_mask_t am = CAN_ERR_MASK;
  CHECK(setsockopt(all, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &am, sizeof am) == 0);
  send_classic(tx, CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_DLC, 0);
  send_classic(tx, CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC, 0);
  send_classic(tx, 0x010);
  sync.expect(0x010);  // error frames never pass a data filter
  UNSIGNED_LONGS_EQUAL(CAN_ERR_FLAG | CAN_ERR_CRTL, receive(all, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(CAN_ERR_FLAG | CAN_ERR_BUSOFF, receive(all, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(CAN_ERR_FLAG | CAN_ERR_BUSOFF, receive(busoff, 0).frame.can_id);
  UNSIGNED_LONGS_EQUAL(0x010, receive(busoff, 0).frame.can_id);
  CHECK_FALSE(readable(busoff, 0));
  UNSIGNED_LONGS_EQUAL(0x010, receive(data_only, 0).frame.can_id);
  CHECK_FALSE(readable(data_only, 0));
  for (int s : {tx, data_only, busoff, all}) close(s);
}

TEST(CanRaw, FdFramesOnlyOnFdSocketsClassicFramesEverywhere) {
  const int tx = can_socket("vcan0", true), fd = can_socket("vcan0", true), classic = can_socket("vcan0");
  canfd_frame f{};
  f.can_id = 0x321;
  f.len = 64;
  f.flags = CANFD_BRS;
  for (int i = 0; i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(i);
  CHECK(write(tx, &f, sizeof f) == static_cast<ssize_t>(sizeof f));
  send_classic(tx, 0x322, 8);
  // plain read(): a classic frame is CAN_MTU bytes even on an FD socket
  CHECK(readable(fd, kWaitMs));
  canfd_frame got{};
  LONGS_EQUAL(static_cast<long>(CANFD_MTU), static_cast<long>(read(fd, &got, sizeof got)));
  UNSIGNED_LONGS_EQUAL(0x321, got.can_id);
  UNSIGNED_LONGS_EQUAL(64, got.len);
  CHECK(got.flags & CANFD_BRS);
  MEMCMP_EQUAL(f.data, got.data, 64);
  CHECK(readable(fd, kWaitMs));
  LONGS_EQUAL(static_cast<long>(CAN_MTU), static_cast<long>(read(fd, &got, sizeof got)));
  UNSIGNED_LONGS_EQUAL(0x322, got.can_id);
  CHECK(readable(classic, kWaitMs));
  can_frame cf{};
  LONGS_EQUAL(static_cast<long>(CAN_MTU), static_cast<long>(read(classic, &cf, sizeof cf)));
  UNSIGNED_LONGS_EQUAL(0x322, cf.can_id);  // the FD frame was never queued here
  CHECK_FALSE(readable(classic, 0));
  // A classic socket cannot send FD frames; a bad DLC is refused.
  errno = 0;
  CHECK(write(classic, &f, sizeof f) < 0);
  LONGS_EQUAL(EINVAL, errno);
  can_frame bad{};
  bad.can_id = 0x1;
  bad.can_dlc = 9;
  CHECK(write(classic, &bad, sizeof bad) < 0);
  LONGS_EQUAL(EINVAL, errno);
  for (int s : {tx, fd, classic}) close(s);
}

TEST(CanRaw, NoLocalLoopbackMeansNobodyHereReceives) {
  const int quiet = can_socket("vcan0"), tx = can_socket("vcan0"), rx = can_socket("vcan0");
  const int off = 0;
  CHECK(setsockopt(quiet, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &off, sizeof off) == 0);
  send_classic(quiet, 0x666);
  send_classic(tx, 0x667);
  UNSIGNED_LONGS_EQUAL(0x667, receive(rx).frame.can_id);  // 0x666 never came
  CHECK_FALSE(readable(rx, 0));
  for (int s : {quiet, tx, rx}) close(s);
}

TEST(CanRaw, TwoInterfacesDoNotMix) {
  const int a0 = can_socket("vcan0"), a1 = can_socket("vcan1"), b1 = can_socket("vcan1");
  Sync sync0("vcan0");
  send_classic(a1, 0x111);
  UNSIGNED_LONGS_EQUAL(0x111, receive(b1).frame.can_id);
  send_classic(a0, 0x000);
  sync0.expect(0x000);
  CHECK_FALSE(readable(b1, 0));
  for (int s : {a0, a1, b1}) close(s);
}

namespace {

/// Reads every frame queued on s (recvmsg, no waiting) and the receive-queue
/// drop counter SO_RXQ_OVFL that comes with them (the kernel attaches it only
/// once it is not 0; cumulative). Returns the number of frames read.
int drain_with_drops(int s, std::uint32_t& drops) {
  int frames = 0;
  for (int i = 0; i < 100000; ++i) {
    canfd_frame f{};
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) unsigned char ctrl[CMSG_SPACE(sizeof(std::uint32_t)) + CMSG_SPACE(64)];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    if (recvmsg(s, &msg, MSG_DONTWAIT) < 0) break;
    ++frames;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
    }
  }
  return frames;
}

void enable_rxq_ovfl(int s) {
  const int on = 1;
  CHECK(setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) == 0);
}

}  // namespace

// SO_RXQ_OVFL counts frames the receive queue had no room for, nothing else:
// frames that the socket's filters, the own-message rule or another interface
// keep away never reach the queue (on the shim: its socket filter drops them,
// and the UDP socket counts those as drops too; the shim must not pass them on).
TEST(CanRaw, RxqOvflIgnoresFilteredFramesOwnFramesAndOtherBuses) {
  const int tx = can_socket("vcan0"), other = can_socket("vcan1");
  const int rx = can_socket("vcan0");
  Sync sync("vcan0");
  enable_rxq_ovfl(rx);
  const can_filter f[] = {{0x123, CAN_SFF_MASK}};
  CHECK(setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, f, sizeof f) == 0);
  std::uint32_t drops = 0;
  for (int round = 0; round < 10; ++round) {
    for (int i = 0; i < 200; ++i) {
      send_classic(tx, static_cast<canid_t>(0x200 + (i % 16)));  // filtered out
      send_classic(other, 0x123);                                 // another bus
    }
    for (int i = 0; i < 20; ++i) send_classic(rx, 0x123);  // its own: not received
    send_classic(tx, 0x123);
    for (int i = 0; i < 200; ++i) sync.expect(static_cast<canid_t>(0x200 + (i % 16)));
    for (int i = 0; i < 20; ++i) sync.expect(0x123);
    sync.expect(0x123);
    CHECK(readable(rx, 0));
    LONGS_EQUAL(1, drain_with_drops(rx, drops));
    UNSIGNED_LONGS_EQUAL(0, drops);
  }
  for (int s : {tx, other, rx}) close(s);
}

// ... and a real overflow is counted: a small queue, a burst nobody reads,
// every frame either read or counted; then filtered frames with the queue
// empty: not one counted. (While a queue is full, the shim cannot tell a
// filtered frame from a lost one: docs/can.md.) The
// count comes with the frames read (the kernel attaches it to each frame as it
// was when that frame was queued, and only once it is not 0).
TEST(CanRaw, RxqOvflCountsEveryFrameTheQueueHadNoRoomFor) {
  const int tx = can_socket("vcan0");
  const int rx = can_socket("vcan0");
  Sync sync("vcan0");
  const int big = 4 * 1024 * 1024;
  (void)setsockopt(sync.s, SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);  // where permitted
  (void)setsockopt(sync.s, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  enable_rxq_ovfl(rx);
  const int small = 4096;  // the kernel doubles it: a few frames
  CHECK(setsockopt(rx, SOL_SOCKET, SO_RCVBUF, &small, sizeof small) == 0);
  const can_filter f[] = {{0x300, 0x700}};
  CHECK(setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, f, sizeof f) == 0);
  constexpr int kBurst = 300;
  int matching = 0;
  std::uint32_t drops = 0;
  int read_frames = 0;
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < kBurst; ++i) {
      send_classic(tx, static_cast<canid_t>(0x300 + (i % 256)));
      ++matching;
      if (i % 50 == 49) {  // let the bus deliver (the sync queue holds it all)
        for (int k = 0; k < 50; ++k) sync.expect(static_cast<canid_t>(0x300 + ((i - 49 + k) % 256)));
      }
    }
    read_frames += drain_with_drops(rx, drops);
    CHECK(read_frames > 0);
    CHECK(read_frames < matching);
    // A frame carries the count as it was when the frame was queued: one more
    // frame, queued after the burst, brings the whole count.
    send_classic(tx, 0x3FF);
    sync.expect(0x3FF);
    ++matching;
    LONGS_EQUAL(1, drain_with_drops(rx, drops));
    ++read_frames;
    LONGS_EQUAL(matching, read_frames + static_cast<int>(drops));
  }
  // Then an unhurried reader: no new drops, however many frames are filtered.
  for (int i = 0; i < 400; ++i) {
    send_classic(tx, 0x100);
    if (i % 100 == 99) {
      send_classic(tx, 0x301);
      for (int k = 0; k < 100; ++k) sync.expect(0x100);
      sync.expect(0x301);
      LONGS_EQUAL(1, drain_with_drops(rx, drops));
      ++matching;
      ++read_frames;
    }
  }
  LONGS_EQUAL(matching, read_frames + static_cast<int>(drops));
  close(tx);
  close(rx);
}

// The same with a larger queue (64 KiB asked, the kernel doubles it), where
// the shim samples its drop counter lazily (once per wake-up, docs/can.md):
// an overflow still counted frame for frame, and a reader that never empties
// its queue (one frame read per round, one left behind) counts none of the
// frames the filters reject meanwhile.
TEST(CanRaw, RxqOvflCountsOverflowsOfALargerQueueAndNoFilteredFrames) {
  const int tx = can_socket("vcan0");
  const int rx = can_socket("vcan0");
  Sync sync("vcan0");
  const int big = 4 * 1024 * 1024;
  (void)setsockopt(sync.s, SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);  // where permitted
  (void)setsockopt(sync.s, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  enable_rxq_ovfl(rx);
  const int size = 64 * 1024;
  CHECK(setsockopt(rx, SOL_SOCKET, SO_RCVBUF, &size, sizeof size) == 0);
  const can_filter f[] = {{0x300, 0x700}};
  CHECK(setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, f, sizeof f) == 0);
  constexpr int kBurst = 1000;  // more than 128 KiB of queued frames
  int matching = 0, read_frames = 0;
  std::uint32_t drops = 0;
  for (int i = 0; i < kBurst; ++i) {
    send_classic(tx, static_cast<canid_t>(0x300 + (i % 256)));
    ++matching;
    if (i % 50 == 49) {
      for (int k = 0; k < 50; ++k) sync.expect(static_cast<canid_t>(0x300 + ((i - 49 + k) % 256)));
    }
  }
  read_frames += drain_with_drops(rx, drops);
  CHECK(read_frames > 0);
  CHECK(read_frames < matching);
  send_classic(tx, 0x3FF);
  sync.expect(0x3FF);
  ++matching;
  LONGS_EQUAL(1, drain_with_drops(rx, drops));
  ++read_frames;
  LONGS_EQUAL(matching, read_frames + static_cast<int>(drops));
  // One frame left in the queue throughout: the reader never sees EAGAIN.
  send_classic(tx, 0x301);
  sync.expect(0x301);
  ++matching;
  for (int round = 0; round < 60; ++round) {
    for (int i = 0; i < 50; ++i) send_classic(tx, 0x100);  // filtered
    send_classic(tx, 0x302);
    for (int i = 0; i < 50; ++i) sync.expect(0x100);
    sync.expect(0x302);
    ++matching;
    canfd_frame fr{};
    iovec iov{&fr, sizeof fr};
    alignas(cmsghdr) unsigned char ctrl[CMSG_SPACE(sizeof(std::uint32_t)) + CMSG_SPACE(64)];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    CHECK(recvmsg(rx, &msg, MSG_DONTWAIT) > 0);
    ++read_frames;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
    }
    LONGS_EQUAL(matching - 1, read_frames + static_cast<int>(drops));  // one still queued
  }
  LONGS_EQUAL(1, drain_with_drops(rx, drops));
  ++read_frames;
  LONGS_EQUAL(matching, read_frames + static_cast<int>(drops));
  close(tx);
  close(rx);
}

TEST_GROUP(ShimClearErrors){};

TEST(ShimClearErrors, UnsupportedProtocolsAndNetlinkSayWhy) {
  if (!under_shim()) return;  // the kernel has its own answers
  const int protos[][2] = {{SOCK_DGRAM, CAN_ISOTP}, {SOCK_DGRAM, CAN_J1939}, {SOCK_DGRAM, CAN_BCM}};
  for (const auto& p : protos) {
    errno = 0;
    CHECK(socket(PF_CAN, p[0], p[1]) < 0);
    LONGS_EQUAL(EPROTONOSUPPORT, errno);
  }
  const char* tmpdir = std::getenv("TMPDIR");  // the user's, as every test's scratch file
  const std::string err = std::string(tmpdir != nullptr && tmpdir[0] != '\0' ? tmpdir : "/tmp") +
                          "/betamu-can-raw-" + std::to_string(getpid()) + ".err";
  const std::string cmd = "ip link add dev vcan7 type vcan 2> " + err;
  const int rc = std::system(cmd.c_str());
  CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) != 0);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("vcanshim: netlink configuration of CAN interfaces") != std::string::npos);
  std::remove(err.c_str());
}
