// The SocketCAN driver against a real bus: the SAME binary runs on the vcan
// shim (ctest: tests/drivers/socketcan/run-on-shim, its own network
// namespace) and on a Linux kernel's vcan under QEMU (tools/qemu-vcan). It
// needs the interfaces vcan0 and vcan1 (MTU 72, CAN FD) and the Debian
// can-utils (cansend, candump, canplayer, cangen) on PATH, and root for
// taking vcan0 down and up.
//
// BETAMU_CAN_TMP: directory for logs (default $TMPDIR, else /tmp). BETAMU_TC: iproute2's tc
// (default: tc on PATH), for a real full transmit queue on a kernel vcan.
#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/drivers/socketcan.hpp"
#include "betamu/hal/linux/linux_clock.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/control_task.hpp"

#include <CppUTest/TestHarness.h>

using betamu::drivers::SocketCan;
using betamu::drivers::SocketCanConfig;
using betamu::hal::CanBusState;
using betamu::hal::CanFilter;
using betamu::hal::CanFrame;
using betamu::hal::CanStatus;
using betamu::hal::TimedCanFrame;
using betamu::hal::linux_::monotonic_now_us;
namespace proto = betamu::protocol;

namespace {

constexpr std::uint64_t kGuardUs = 10u * 1000u * 1000u;  // hang guard for waits, not a pass criterion

const std::uint32_t kMatrixInputIds[] = {proto::kIdImu,           proto::kIdSteering,
                                         proto::kIdWheelSpeedFront, proto::kIdWheelSpeedRear,
                                         proto::kIdMotorCurrentFront, proto::kIdMotorCurrentRear,
                                         proto::kIdGroundSpeed};

std::string tmp_path(const char* name) {
  const char* dir = std::getenv("BETAMU_CAN_TMP");
  if (dir == nullptr || dir[0] == '\0') dir = std::getenv("TMPDIR");
  std::string p = dir != nullptr && dir[0] != '\0' ? dir : "/tmp";
  return p + "/betamu-can-" + std::to_string(getpid()) + "-" + name;
}

SocketCanConfig config(const char* ifname, bool fd = false) {
  SocketCanConfig c;
  CHECK(betamu::drivers::set_ifname(c, ifname));
  c.fd = fd;
  return c;
}

CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t seed = 0x10, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = extended;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 3 * i);
  return f;
}

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

pid_t spawn(const std::string& cmd) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

void stop(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
}

bool exited(pid_t pid, int& status) {
  int st = 0;
  if (waitpid(pid, &st, WNOHANG) != pid) return false;
  status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return true;
}

void nap_ms(int ms) {
  timespec ts{ms / 1000, static_cast<long>(ms % 1000) * 1000000L};
  nanosleep(&ts, nullptr);
}

/// Receives into out until pred() holds (checked after every frame and every
/// idle poll) or the hang guard expires. Returns pred().
bool pump_until(SocketCan& bus, std::vector<TimedCanFrame>* out, const std::function<bool()>& pred,
                std::uint64_t guard_us = kGuardUs) {
  const std::uint64_t end = monotonic_now_us() + guard_us;
  while (!pred() && monotonic_now_us() < end) {
    TimedCanFrame f;
    const CanStatus st = bus.receive(f);
    if (st == CanStatus::Ok) {
      if (out != nullptr) out->push_back(f);
      continue;
    }
    if (bus.fd() >= 0 && st == CanStatus::NoFrame) {
      pollfd p{bus.fd(), POLLIN, 0};
      poll(&p, 1, 5);
    } else {
      nap_ms(2);
    }
  }
  return pred();
}

/// Receives exactly `want` frames (hang guard), then keeps receiving for a
/// short quiet time to catch any frame that should not be there.
std::vector<TimedCanFrame> collect(SocketCan& bus, std::size_t want, int quiet_ms = 100) {
  std::vector<TimedCanFrame> out;
  pump_until(bus, &out, [&] { return out.size() >= want; });
  const std::uint64_t quiet_end = monotonic_now_us() + static_cast<std::uint64_t>(quiet_ms) * 1000u;
  pump_until(bus, &out, [&] { return monotonic_now_us() >= quiet_end; }, static_cast<std::uint64_t>(quiet_ms) * 2000u);
  return out;
}

std::string hex(const std::uint8_t* d, std::size_t n) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[d[i] >> 4];
    s += digits[d[i] & 15];
  }
  return s;
}

/// The frame as candump -L prints it, without the timestamp.
std::string candump_text(const char* ifname, const CanFrame& f) {
  char id[16];
  std::snprintf(id, sizeof id, f.extended ? "%08X" : "%03X", static_cast<unsigned>(f.id));
  std::string s = std::string(ifname) + " " + id;
  if (f.fd) {
    char flags[4];
    // The driver (like Linux >= 6.0 itself) marks FD frames with CANFD_FDF.
    std::snprintf(flags, sizeof flags, "%X", static_cast<unsigned>(f.flags | CANFD_FDF));
    return s + "##" + flags + hex(f.data, f.len);
  }
  if (f.remote) return s + "#R";
  return s + "#" + hex(f.data, f.len);
}

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

/// "(1700000000.123456) vcan0 123#11" -> "vcan0 123#11"
std::string strip_stamp(const std::string& line) {
  const std::size_t p = line.find(") ");
  return p == std::string::npos ? line : line.substr(p + 2);
}

bool set_link(const char* ifname, bool up) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  bool ok = ioctl(s, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
    ok = ioctl(s, SIOCSIFFLAGS, &ifr) == 0;
  }
  close(s);
  return ok;
}

/// A raw socket of our own (not the driver) that writes error frames, as a
/// CAN controller reports them.
void inject_error(const char* ifname, std::uint32_t err_class, std::uint8_t ctrl = 0, std::uint8_t tec = 0,
                  std::uint8_t rec = 0) {
  const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  CHECK(s >= 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
  CHECK(bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | err_class;
  f.can_dlc = CAN_ERR_DLC;
  f.data[1] = ctrl;
  f.data[6] = tec;
  f.data[7] = rec;
  CHECK(write(s, &f, sizeof f) == static_cast<ssize_t>(sizeof f));
  close(s);
}

void check_same(const CanFrame& want, const CanFrame& got) {
  UNSIGNED_LONGS_EQUAL(want.id, got.id);
  CHECK_EQUAL(want.extended, got.extended);
  CHECK_EQUAL(want.remote, got.remote);
  CHECK_EQUAL(want.fd, got.fd);
  UNSIGNED_LONGS_EQUAL(want.len, got.len);
  if (!want.remote) MEMCMP_EQUAL(want.data, got.data, want.len);
}

}  // namespace

TEST_GROUP(SocketCan) {
  void teardown() override { set_link("vcan0", true); }
};

TEST(SocketCan, UnknownInterfaceIsDownAndRetried) {
  SocketCan bus(config("nosuchcan0"));
  CHECK(bus.open() == CanStatus::Down);
  CHECK(bus.state() == CanBusState::Stopped);
  TimedCanFrame f;
  CHECK(bus.receive(f) == CanStatus::Down);
  CHECK(bus.send(frame(0x200, 8)) == CanStatus::Down);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().link_down_events);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().tx_dropped_other);
  SocketCan never(config("vcan0"));
  CHECK(never.receive(f) == CanStatus::NotOpen);
  CHECK(never.send(frame(0x200, 8)) == CanStatus::NotOpen);
}

TEST(SocketCan, CansendFramesArriveExactlyWithTimestamps) {
  SocketCan bus(config("vcan0", true));
  CHECK(bus.open() == CanStatus::Ok);
  CHECK(bus.state() == CanBusState::ErrorActive);
  struct Case {
    const char* text;
    CanFrame frame;
  };
  CanFrame fd = frame(0x321, 12, 0x00);
  fd.fd = true;
  fd.flags = 0x01;
  for (std::uint8_t i = 0; i < 12; ++i) fd.data[i] = static_cast<std::uint8_t>(0x11 * i);
  CanFrame ext = frame(0x1FFFFFFF, 1, 0x01, true);
  CanFrame empty = frame(0x7FF, 0);
  CanFrame dead = frame(0x123, 4);
  const std::uint8_t dead_bytes[] = {0xDE, 0xAD, 0xBE, 0xEF};
  std::memcpy(dead.data, dead_bytes, 4);
  CanFrame imu = frame(0x100, 8);
  for (std::uint8_t i = 0; i < 8; ++i) imu.data[i] = static_cast<std::uint8_t>(0x11 * i);
  const Case cases[] = {{"123#DEADBEEF", dead},
                        {"100#0011223344556677", imu},
                        {"1FFFFFFF#01", ext},
                        {"7FF#", empty},
                        {"321##100112233445566778899AABB", fd}};
  std::vector<std::uint64_t> before, after;
  for (const Case& c : cases) {
    before.push_back(monotonic_now_us());
    LONGS_EQUAL(0, sh(std::string("cansend vcan0 ") + c.text));
    after.push_back(monotonic_now_us());
  }
  const std::vector<TimedCanFrame> got = collect(bus, 5);
  UNSIGNED_LONGS_EQUAL(5, got.size());
  for (std::size_t i = 0; i < got.size() && i < 5; ++i) {
    check_same(cases[i].frame, got[i].frame);
    // SO_TIMESTAMP, moved to the monotonic clock: inside the cansend call (1 us rounding each side).
    CHECK(got[i].time_us + 2 >= before[i]);
    CHECK(got[i].time_us <= after[i] + 2);
  }
  UNSIGNED_LONGS_EQUAL(5, bus.stats().rx_frames);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().rx_overruns);
}

TEST(SocketCan, DriverSendsCandumpPrintsExactlyThoseFrames) {
  SocketCan bus(config("vcan0", true));
  CHECK(bus.open() == CanStatus::Ok);
  const std::string out = tmp_path("candump.log");
  const pid_t dump = spawn("exec candump -L vcan0 > " + out);
  // Handshake: candump is listening once a sync frame (0x7FE) shows up.
  const CanFrame sync = frame(0x7FE, 1, 0x55);
  bool ready = false;
  for (int i = 0; i < 500 && !ready; ++i) {
    CHECK(bus.send(sync) == CanStatus::Ok);
    nap_ms(20);
    ready = !read_lines(out).empty();
  }
  CHECK(ready);
  CanFrame fd = frame(0x2A0, 64, 0x40);
  fd.fd = true;
  fd.flags = 0x01;  // BRS
  const CanFrame sent[] = {frame(proto::kIdBetaMu, 8), frame(proto::kIdObserverState, 8, 0x80),
                           frame(0x12345678, 3, 0x20, true), frame(0x202, 0), fd};
  std::vector<std::string> want;
  for (const CanFrame& f : sent) {
    CHECK(bus.send(f) == CanStatus::Ok);
    want.push_back(candump_text("vcan0", f));
  }
  std::vector<std::string> lines;
  const std::uint64_t end = monotonic_now_us() + kGuardUs;
  while (monotonic_now_us() < end) {
    lines = read_lines(out);
    std::size_t data = 0;
    for (const std::string& l : lines) data += strip_stamp(l) != candump_text("vcan0", sync) ? 1u : 0u;
    if (data >= want.size()) break;
    nap_ms(10);
  }
  nap_ms(100);  // anything extra would show now
  stop(dump);
  lines = read_lines(out);
  std::vector<std::string> got;
  bool leading = true;
  for (const std::string& l : lines) {
    const std::string text = strip_stamp(l);
    if (leading && text == candump_text("vcan0", sync)) continue;
    leading = false;
    got.push_back(text);
  }
  UNSIGNED_LONGS_EQUAL(want.size(), got.size());
  for (std::size_t i = 0; i < want.size() && i < got.size(); ++i) STRCMP_EQUAL(want[i].c_str(), got[i].c_str());
  CHECK(lines.front().rfind("(", 0) == 0);  // candump -L stamps every line
  std::remove(out.c_str());
}

TEST(SocketCan, CanplayerReplaysTenThousandFramesInOrder) {
  constexpr std::uint32_t kFrames = 10000;
  const std::string log = tmp_path("replay.log");
  {
    std::ofstream f(log);
    for (std::uint32_t i = 0; i < kFrames; ++i) {
      const std::uint32_t id = kMatrixInputIds[i % 7];
      char line[96];
      std::snprintf(line, sizeof line, "(%u.%06u) vcan0 %03X#%02X%02X%02X0000000000\n", 1700000000u + i / 10000u,
                    (i % 10000u) * 100u, static_cast<unsigned>(id), i & 0xFFu, (i >> 8) & 0xFFu, (i >> 16) & 0xFFu);
      f << line;
    }
  }
  SocketCanConfig c = config("vcan0");
  c.rcvbuf_bytes = 32 * 1024 * 1024;  // the shim has no back-pressure: hold the whole burst
  SocketCan bus(c);
  CHECK(bus.open() == CanStatus::Ok);
  CanFilter filters[7];
  CHECK(betamu::hal::make_standard_id_filters(kMatrixInputIds, 7, filters));
  CHECK(bus.set_filters(filters, 7) == CanStatus::Ok);
  std::vector<TimedCanFrame> got;
  got.reserve(kFrames);
  const std::uint64_t t0 = monotonic_now_us();
  const pid_t player = spawn("exec canplayer -t -I " + log);  // -t: as fast as it can
  int status = -1;
  bool done = false;
  pump_until(bus, &got, [&] {
    if (!done) done = exited(player, status);
    return got.size() >= kFrames;
  }, 60u * 1000u * 1000u);
  const std::uint64_t t1 = monotonic_now_us();
  if (!done) {
    pump_until(bus, nullptr, [&] { return exited(player, status); });
  }
  LONGS_EQUAL(0, status);
  UNSIGNED_LONGS_EQUAL(kFrames, got.size());
  std::uint32_t out_of_order = 0;
  for (std::uint32_t i = 0; i < got.size(); ++i) {
    const CanFrame& f = got[i].frame;
    const std::uint32_t seq = f.data[0] | (f.data[1] << 8) | (f.data[2] << 16);
    if (seq != i || f.id != kMatrixInputIds[i % 7] || f.len != 8) ++out_of_order;
    if (i > 0 && got[i].time_us < got[i - 1].time_us) ++out_of_order;
  }
  UNSIGNED_LONGS_EQUAL(0, out_of_order);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().rx_overruns);
  if (got.size() == kFrames) {
    const double span_s = static_cast<double>(got.back().time_us - got.front().time_us) * 1e-6;
    std::printf("\n[rate] canplayer -t, %u frames: first-to-last receive %.3f s = %.0f frames/s; "
                "wall %.3f s\n",
                kFrames, span_s, span_s > 0 ? (kFrames - 1) / span_s : 0.0, static_cast<double>(t1 - t0) * 1e-6);
  }
  std::remove(log.c_str());
}

TEST(SocketCan, CangenFramesArrive) {
  SocketCan bus(config("vcan0"));
  CHECK(bus.open() == CanStatus::Ok);
  LONGS_EQUAL(0, sh("cangen vcan0 -n 50 -I 321 -L 8 -D 0011223344556677 -g 1"));
  const std::vector<TimedCanFrame> got = collect(bus, 50);
  UNSIGNED_LONGS_EQUAL(50, got.size());
  const std::uint8_t want[8] = {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77};
  for (const TimedCanFrame& f : got) {
    UNSIGNED_LONGS_EQUAL(0x321, f.frame.id);
    UNSIGNED_LONGS_EQUAL(8, f.frame.len);
    MEMCMP_EQUAL(want, f.frame.data, 8);
  }
}

namespace {
// What the filter tests send: matrix inputs interleaved with frames that are not.
std::vector<CanFrame> mixed_traffic() {
  std::vector<CanFrame> v;
  CanFrame rtr = frame(0x150, 0);
  rtr.remote = true;
  const CanFrame list[] = {frame(0x0FF, 8),           frame(proto::kIdImu, 8),
                           frame(0x102, 8),           frame(proto::kIdSteering, 8),
                           frame(proto::kIdBetaMu, 8), frame(0x12345678, 8, 0x10, true),
                           frame(0x100, 8, 0x10, true), frame(proto::kIdWheelSpeedFront, 8),
                           frame(proto::kIdWheelSpeedRear, 8), frame(proto::kIdMotorCurrentFront, 8),
                           frame(proto::kIdMotorCurrentRear, 8), frame(proto::kIdGroundSpeed, 8),
                           frame(0x7FF, 8),           rtr};
  for (const CanFrame& f : list) v.push_back(f);
  return v;
}

void check_matrix_filter(bool kernel) {
  SocketCanConfig c = config("vcan0");
  c.kernel_filters = kernel;
  SocketCan ecu(c);
  SocketCan sensors(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(sensors.open() == CanStatus::Ok);
  CanFilter filters[7];
  CHECK(betamu::hal::make_standard_id_filters(kMatrixInputIds, 7, filters));
  CHECK(ecu.set_filters(filters, 7) == CanStatus::Ok);
  const std::vector<CanFrame> traffic = mixed_traffic();
  for (const CanFrame& f : traffic) CHECK(sensors.send(f) == CanStatus::Ok);
  const std::vector<TimedCanFrame> got = collect(ecu, 7);
  UNSIGNED_LONGS_EQUAL(7, got.size());
  for (std::size_t i = 0; i < got.size() && i < 7; ++i) {
    UNSIGNED_LONGS_EQUAL(kMatrixInputIds[i], got[i].frame.id);
    CHECK_FALSE(got[i].frame.extended);
  }
  // Kernel filter: the others never reach the driver. Driver filter: counted.
  UNSIGNED_LONGS_EQUAL(kernel ? 0u : traffic.size() - 7u, ecu.stats().rx_dropped_filter);
}

void check_inverted_filter(bool kernel) {
  SocketCanConfig c = config("vcan0");
  c.kernel_filters = kernel;
  SocketCan ecu(c);
  SocketCan sensors(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(sensors.open() == CanStatus::Ok);
  const CanFilter not_1xx{0x100, 0x700, false, true};
  CHECK(ecu.set_filters(&not_1xx, 1) == CanStatus::Ok);
  for (const CanFrame& f : mixed_traffic()) CHECK(sensors.send(f) == CanStatus::Ok);
  const std::vector<TimedCanFrame> got = collect(ecu, 6);
  // Not an 11-bit data frame 0x1xx: 0x0FF, 0x200, both 29-bit frames, 0x7FF, the remote 0x150.
  UNSIGNED_LONGS_EQUAL(6, got.size());
  if (got.size() != 6) return;
  UNSIGNED_LONGS_EQUAL(0x0FF, got[0].frame.id);
  UNSIGNED_LONGS_EQUAL(0x200, got[1].frame.id);
  UNSIGNED_LONGS_EQUAL(0x12345678, got[2].frame.id);
  CHECK(got[2].frame.extended);
  UNSIGNED_LONGS_EQUAL(0x100, got[3].frame.id);
  CHECK(got[3].frame.extended);
  UNSIGNED_LONGS_EQUAL(0x7FF, got[4].frame.id);
  UNSIGNED_LONGS_EQUAL(0x150, got[5].frame.id);
  CHECK(got[5].frame.remote);
}
}  // namespace

TEST(SocketCan, KernelFilterPassesOnlyMatrixIds) { check_matrix_filter(true); }
TEST(SocketCan, DriverFilterPassesOnlyMatrixIdsAndCountsTheRest) { check_matrix_filter(false); }
TEST(SocketCan, InvertedKernelFilter) { check_inverted_filter(true); }
TEST(SocketCan, InvertedDriverFilter) { check_inverted_filter(false); }

TEST(SocketCan, EmptyFilterListReceivesNoDataButErrors) {
  SocketCan ecu(config("vcan0"));
  SocketCan peer(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(peer.open() == CanStatus::Ok);
  CHECK(ecu.set_filters(nullptr, 0) == CanStatus::Ok);
  CHECK(peer.send(frame(0x100, 8)) == CanStatus::Ok);
  inject_error("vcan0", CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 97, 0);
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::ErrorWarning; }));
  UNSIGNED_LONGS_EQUAL(0, ecu.stats().rx_frames);
}

TEST(SocketCan, FrameWithWrongDlcReachesTheCallerWhichRejectsAndCountsIt) {
  SocketCan ecu(config("vcan0"));
  SocketCan sensors(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(sensors.open() == CanStatus::Ok);
  CanFilter filters[7];
  CHECK(betamu::hal::make_standard_id_filters(kMatrixInputIds, 7, filters));
  CHECK(ecu.set_filters(filters, 7) == CanStatus::Ok);
  proto::ImuSignals imu;
  imu.yaw_rate_radps = 0.1f;
  imu.yaw_rate_valid = true;
  CanFrame good_imu, short_imu, good_steer;
  proto::pack_imu(imu, 1, good_imu);
  proto::pack_imu(imu, 2, short_imu);
  short_imu.len = 2;  // DLC 2: not the matrix's
  proto::pack_steering(proto::SteeringSignals{}, 1, good_steer);
  CHECK(sensors.send(good_imu) == CanStatus::Ok);
  CHECK(sensors.send(short_imu) == CanStatus::Ok);
  CHECK(sensors.send(good_steer) == CanStatus::Ok);
  LONGS_EQUAL(0, sh("cansend vcan0 101#00112233445566"));  // DLC 7, from can-utils
  const std::vector<TimedCanFrame> got = collect(ecu, 4);
  UNSIGNED_LONGS_EQUAL(4, got.size());
  // The caller's receive checks (the control task's, can-matrix.md).
  proto::RxCheckTable checks;
  std::uint32_t accepted = 0, bad_dlc = 0;
  for (const TimedCanFrame& f : got) {
    const proto::RxVerdict v = checks.check(f.frame, f.time_us);
    accepted += v == proto::RxVerdict::Accepted ? 1u : 0u;
    bad_dlc += v == proto::RxVerdict::BadDlc ? 1u : 0u;
  }
  UNSIGNED_LONGS_EQUAL(2, accepted);
  UNSIGNED_LONGS_EQUAL(2, bad_dlc);
  UNSIGNED_LONGS_EQUAL(1, checks.entry(proto::RxMsg::Imu).dlc_failures);
  UNSIGNED_LONGS_EQUAL(1, checks.entry(proto::RxMsg::Steering).dlc_failures);
  if (got.size() == 4) {
    UNSIGNED_LONGS_EQUAL(2, got[1].frame.len);  // delivered as sent, not padded
    UNSIGNED_LONGS_EQUAL(7, got[3].frame.len);
  }
}

TEST(SocketCan, OwnMessageRule) {
  SocketCan a(config("vcan0")), b(config("vcan0"));
  SocketCanConfig own = config("vcan0");
  own.receive_own = true;
  SocketCan c(own);
  CHECK(a.open() == CanStatus::Ok);
  CHECK(b.open() == CanStatus::Ok);
  CHECK(c.open() == CanStatus::Ok);
  CHECK(a.send(frame(0x123, 8)) == CanStatus::Ok);
  CHECK(c.send(frame(0x124, 8)) == CanStatus::Ok);
  const std::vector<TimedCanFrame> at_a = collect(a, 1);
  const std::vector<TimedCanFrame> at_b = collect(b, 2);
  const std::vector<TimedCanFrame> at_c = collect(c, 2);
  UNSIGNED_LONGS_EQUAL(1, at_a.size());  // not its own 0x123
  if (!at_a.empty()) UNSIGNED_LONGS_EQUAL(0x124, at_a[0].frame.id);
  UNSIGNED_LONGS_EQUAL(2, at_b.size());
  UNSIGNED_LONGS_EQUAL(2, at_c.size());  // CAN_RAW_RECV_OWN_MSGS: its own 0x124 too
}

// rx_overruns counts frames lost for room in the receive queue, nothing else:
// not the frames the kernel filters keep away, not its own frames, not another
// bus's (once ~5,600 per demo run on the vcan shim, which passed the UDP
// socket's drop counter through).
TEST(SocketCan, FilteredOwnAndOtherBusFramesAreNoOverruns) {
  SocketCan ecu(config("vcan0")), sensors(config("vcan0")), other(config("vcan1"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(sensors.open() == CanStatus::Ok);
  CHECK(other.open() == CanStatus::Ok);
  CanFilter filters[7];
  CHECK(betamu::hal::make_standard_id_filters(kMatrixInputIds, 7, filters));
  CHECK(ecu.set_filters(filters, 7) == CanStatus::Ok);
  for (int i = 0; i < 1000; ++i) {
    CHECK(sensors.send(frame(static_cast<std::uint32_t>(0x600 + (i % 64)), 8)) == CanStatus::Ok);
    CHECK(other.send(frame(proto::kIdImu, 8)) == CanStatus::Ok);
    if (i % 10 == 0) CHECK(ecu.send(frame(proto::kIdImu, 8)) == CanStatus::Ok);  // its own
  }
  CHECK(sensors.send(frame(proto::kIdSteering, 8)) == CanStatus::Ok);
  const std::vector<TimedCanFrame> got = collect(ecu, 1);
  UNSIGNED_LONGS_EQUAL(1, got.size());
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().rx_frames);
  UNSIGNED_LONGS_EQUAL(0, ecu.stats().rx_overruns);
}

// ... and a queue too small for a burst loses frames, every one counted.
TEST(SocketCan, AReceiveQueueOverflowIsCountedFrameForFrame) {
  SocketCanConfig small = config("vcan0");
  small.rcvbuf_bytes = 4096;  // a few frames (the kernel doubles it)
  SocketCanConfig big = config("vcan0");
  big.rcvbuf_bytes = 4 * 1024 * 1024;
  SocketCan ecu(small), witness(big), sensors(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(witness.open() == CanStatus::Ok);
  CHECK(sensors.open() == CanStatus::Ok);
  constexpr std::uint32_t kBurst = 200;
  for (std::uint32_t i = 0; i < kBurst; ++i) CHECK(sensors.send(frame(proto::kIdImu, 8)) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(kBurst, collect(witness, kBurst).size());  // the bus delivered all of it
  std::size_t kept = 0;  // what the queue held: all there now, read without waiting
  TimedCanFrame f;
  while (kept <= kBurst && ecu.receive(f) == CanStatus::Ok) ++kept;
  CHECK(kept > 0 && kept < kBurst);
  // The count comes with the next frame queued (the kernel attaches it then).
  CHECK(sensors.send(frame(proto::kIdSteering, 8)) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, collect(ecu, 1).size());
  UNSIGNED_LONGS_EQUAL(kept + 1, ecu.stats().rx_frames);
  UNSIGNED_LONGS_EQUAL(kBurst - kept, ecu.stats().rx_overruns);
}

TEST(SocketCan, TwoInterfacesAreSeparateBuses) {
  SocketCan on0(config("vcan0")), on1(config("vcan1")), peer0(config("vcan0"));
  CHECK(on0.open() == CanStatus::Ok);
  CHECK(on1.open() == CanStatus::Ok);
  CHECK(peer0.open() == CanStatus::Ok);
  LONGS_EQUAL(0, sh("cansend vcan1 555#01"));
  CHECK(on0.send(frame(0x556, 2)) == CanStatus::Ok);
  const std::vector<TimedCanFrame> at1 = collect(on1, 1);
  const std::vector<TimedCanFrame> at0 = collect(on0, 0);
  const std::vector<TimedCanFrame> atp = collect(peer0, 1);
  UNSIGNED_LONGS_EQUAL(1, at1.size());
  if (!at1.empty()) UNSIGNED_LONGS_EQUAL(0x555, at1[0].frame.id);
  UNSIGNED_LONGS_EQUAL(0, at0.size());
  UNSIGNED_LONGS_EQUAL(1, atp.size());
  if (!atp.empty()) UNSIGNED_LONGS_EQUAL(0x556, atp[0].frame.id);
}

TEST(SocketCan, CanFdRoundTripBetweenDrivers) {
  SocketCan a(config("vcan0", true)), b(config("vcan0", true)), classic(config("vcan0"));
  CHECK(a.open() == CanStatus::Ok);
  CHECK(b.open() == CanStatus::Ok);
  CHECK(classic.open() == CanStatus::Ok);
  CanFrame f = frame(0x1ABCDEF, 64, 0x03, true);
  f.fd = true;
  f.flags = 0x01;
  CHECK(a.send(f) == CanStatus::Ok);
  CHECK(classic.send(f) == CanStatus::Invalid);  // no FD on a classic socket
  const std::vector<TimedCanFrame> got = collect(b, 1);
  UNSIGNED_LONGS_EQUAL(1, got.size());
  if (!got.empty()) {
    check_same(f, got[0].frame);
    UNSIGNED_LONGS_EQUAL(0x01, got[0].frame.flags);
  }
  UNSIGNED_LONGS_EQUAL(0, collect(classic, 0).size());  // FD frames never reach a classic socket
}

TEST(SocketCan, ErrorFramesMoveTheBusStateAndTheDriverRecovers) {
  SocketCan ecu(config("vcan0")), peer(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(peer.open() == CanStatus::Ok);
  inject_error("vcan0", CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 100, 5);
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::ErrorWarning; }));
  UNSIGNED_LONGS_EQUAL(100, ecu.error_counters().tx);
  UNSIGNED_LONGS_EQUAL(5, ecu.error_counters().rx);
  inject_error("vcan0", CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130, 5);
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::ErrorPassive; }));
  UNSIGNED_LONGS_EQUAL(130, ecu.error_counters().tx);
  // Bus-off, injected with can-utils: cansend parses 8 hex digits with
  // CAN_ERR_FLAG (0x20000000) as an error frame; 0x40 is CAN_ERR_BUSOFF.
  LONGS_EQUAL(0, sh("cansend vcan0 20000040#0000000000000000"));
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::BusOff; }));
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().bus_off_events);
  CHECK(ecu.send(frame(proto::kIdBetaMu, 8)) == CanStatus::BusOff);
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().tx_dropped_other);
  // A warning report does not end bus-off; the controller's restart does.
  inject_error("vcan0", CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING);
  inject_error("vcan0", CAN_ERR_RESTARTED);
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::ErrorActive; }));
  UNSIGNED_LONGS_EQUAL(0, ecu.error_counters().tx);
  CHECK(ecu.send(frame(proto::kIdBetaMu, 8)) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, collect(peer, 1).size());
  // Bus-off again; this time traffic on the bus shows the controller is back.
  inject_error("vcan0", CAN_ERR_BUSOFF);
  CHECK(pump_until(ecu, nullptr, [&] { return ecu.state() == CanBusState::BusOff; }));
  CHECK(peer.send(frame(proto::kIdImu, 8)) == CanStatus::Ok);
  std::vector<TimedCanFrame> got;
  CHECK(pump_until(ecu, &got, [&] { return !got.empty(); }));
  CHECK(ecu.state() == CanBusState::ErrorActive);
  UNSIGNED_LONGS_EQUAL(2, ecu.stats().bus_off_events);
  CHECK(ecu.stats().error_frames >= 6);
}

namespace {
/// One period of every input frame of the default vehicle (IMU, steering,
/// wheel speeds, motor currents), straight ahead at 20 m/s.
void send_inputs(SocketCan& peer, std::uint8_t counter) {
  CanFrame f;
  proto::ImuSignals imu;
  imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
  proto::pack_imu(imu, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
  proto::SteeringSignals st;
  st.angle_valid = true;
  proto::pack_steering(st, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
  const proto::WheelSpeedSignals ws{71.4f, 71.4f, true, true};
  proto::pack_wheel_speed(proto::kIdWheelSpeedFront, ws, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
  proto::pack_wheel_speed(proto::kIdWheelSpeedRear, ws, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
  const proto::MotorCurrentSignals mc{20.0f, 20.0f, true, true};
  proto::pack_motor_current(proto::kIdMotorCurrentFront, mc, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
  proto::pack_motor_current(proto::kIdMotorCurrentRear, mc, counter, f);
  CHECK(peer.send(f) == CanStatus::Ok);
}
}  // namespace

// The control task on this driver (BusSource, BusSink): a bus-off that the
// next received data frame ends is over before the tick looks at the bus
// state, yet the OBSERVER_STATE frames on the bus carry FaultCode 9 for the
// 100 ms after it, with every input present.
TEST(SocketCan, ABusOffThatTrafficEndsReachesTheBusAsFaultCode9) {
  SocketCan ecu(config("vcan0")), peer(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(peer.open() == CanStatus::Ok);
  betamu::task::ControlTask task;
  task.init(betamu::default_params());
  betamu::task::BusSource src(ecu);
  betamu::task::BusSink sink(ecu);
  std::uint8_t counter = 0;
  std::uint64_t tick_us = 0;
  // One period: the peer sends every input, the task ticks once the first
  // has arrived, the peer reads the task's OBSERVER_STATE. Its FaultCode.
  auto period = [&]() -> unsigned {
    counter = proto::next_counter(counter);
    send_inputs(peer, counter);
    pollfd p{ecu.fd(), POLLIN, 0};
    poll(&p, 1, 100);
    nap_ms(1);
    tick_us = monotonic_now_us();
    src.limit_us = tick_us;
    task.tick(tick_us, src, sink, nullptr);
    std::vector<TimedCanFrame> got;
    CHECK(pump_until(peer, &got, [&] {
      return !got.empty() && got.back().frame.id == proto::kIdObserverState;
    }));
    proto::ObserverStateSignals os;
    CHECK(proto::unpack_observer_state(got.back().frame, os));
    UNSIGNED_LONGS_EQUAL(task.last().observer_state.fault_code, os.fault_code);
    return os.fault_code;
  };
  int healthy = 0;
  for (int i = 0; i < 200 && healthy < 5; ++i) healthy = period() == 0u ? healthy + 1 : 0;
  LONGS_EQUAL(5, healthy);
  inject_error("vcan0", CAN_ERR_BUSOFF);
  UNSIGNED_LONGS_EQUAL(9, period());  // the bus-off and the next data frame in one drain
  const std::uint64_t event_us = tick_us;
  CHECK(ecu.state() == CanBusState::ErrorActive);  // traffic ended it
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().bus_off_events);
  CHECK_FALSE(task.last().conditions.imu_missing);
  const std::uint64_t end = monotonic_now_us() + kGuardUs;
  unsigned code = 9;
  while (code == 9 && monotonic_now_us() < end) {
    code = period();
    if (code == 9) CHECK(tick_us - event_us < 100000u);
  }
  UNSIGNED_LONGS_EQUAL(0, code);
  CHECK(tick_us - event_us >= 100000u);  // held 100 ms after the event
}

TEST(SocketCan, InterfaceDownAndBackRecoversWithoutRestart) {
  SocketCan ecu(config("vcan0")), peer(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(peer.open() == CanStatus::Ok);
  CHECK(set_link("vcan0", false));
  TimedCanFrame f;
  CHECK(ecu.receive(f) == CanStatus::Down);
  CHECK(ecu.state() == CanBusState::Stopped);
  CHECK(ecu.receive(f) == CanStatus::Down);  // still down: checked again, not reopened
  CHECK(ecu.send(frame(proto::kIdBetaMu, 8)) == CanStatus::Down);
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().link_down_events);
  UNSIGNED_LONGS_EQUAL(0, ecu.stats().recoveries);
  CHECK(set_link("vcan0", true));
  CHECK(ecu.receive(f) == CanStatus::NoFrame);  // reopened
  CHECK(ecu.state() == CanBusState::ErrorActive);
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().recoveries);
  // The peer saw the same outage (a kernel socket reports ENETDOWN once, at
  // its next call): its receive() notices and recovers; then traffic flows.
  for (int i = 0; i < 5 && peer.receive(f) != CanStatus::NoFrame; ++i) {
  }
  CHECK(peer.state() == CanBusState::ErrorActive);
  CHECK(peer.send(frame(proto::kIdImu, 8)) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, collect(ecu, 1).size());
  CHECK(ecu.send(frame(proto::kIdBetaMu, 8)) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, collect(peer, 1).size());
}

namespace {
struct TxFault {
  int failures_left = 0;
  int err = ENOBUFS;
  int calls = 0;
};
ssize_t faulty_write(int fd, const void* buf, std::size_t len, void* ctx) {
  TxFault* t = static_cast<TxFault*>(ctx);
  ++t->calls;
  if (t->failures_left > 0) {
    --t->failures_left;
    errno = t->err;
    return -1;
  }
  return write(fd, buf, len);
}
}  // namespace

TEST(SocketCan, FullTransmitQueueDropsAndCountsWithoutBlocking) {
  TxFault fault;
  fault.failures_left = 3;
  SocketCanConfig c = config("vcan0");
  c.write_fn = faulty_write;
  c.write_ctx = &fault;
  SocketCan ecu(c), peer(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CHECK(peer.open() == CanStatus::Ok);
  CHECK(ecu.send(frame(0x200, 8, 1)) == CanStatus::TxFull);
  CHECK(ecu.send(frame(0x200, 8, 2)) == CanStatus::TxFull);
  fault.err = EAGAIN;  // a full socket send buffer counts the same
  CHECK(ecu.send(frame(0x200, 8, 3)) == CanStatus::TxFull);
  CHECK(ecu.send(frame(0x200, 8, 4)) == CanStatus::Ok);
  LONGS_EQUAL(4, fault.calls);  // one attempt each: never retried, never waited
  UNSIGNED_LONGS_EQUAL(3, ecu.stats().tx_dropped_full);
  UNSIGNED_LONGS_EQUAL(1, ecu.stats().tx_frames);
  CHECK(ecu.state() == CanBusState::ErrorActive);
  const std::vector<TimedCanFrame> got = collect(peer, 1);
  UNSIGNED_LONGS_EQUAL(1, got.size());
  if (!got.empty()) UNSIGNED_LONGS_EQUAL(4, got[0].frame.data[0]);
}

namespace {
struct TxErrno {
  int enobufs = 0;
  int eagain = 0;
  int other = 0;
};
ssize_t recording_write(int fd, const void* buf, std::size_t len, void* ctx) {
  const ssize_t n = write(fd, buf, len);
  if (n < 0) {
    TxErrno* t = static_cast<TxErrno*>(ctx);
    const int e = errno;
    if (e == ENOBUFS) ++t->enobufs;
    else if (e == EAGAIN || e == EWOULDBLOCK) ++t->eagain;
    else ++t->other;
    errno = e;
  }
  return n;
}
}  // namespace

// The kernel's own ENOBUFS: a token-bucket qdisc (10 kbit/s, 100 frames of
// burst, 100 queued) on vcan1 makes the transmit queue overflow, as a real
// controller's queue does. Only where iproute2's tc can attach it (a kernel
// vcan, as under tools/qemu-vcan, which names tc in BETAMU_TC: then it must
// work); elsewhere (the shim) it is skipped and the fault-injection test above
// covers the logic.
TEST(SocketCan, KernelFullTransmitQueueGivesEnobufsDroppedAndCounted) {
  const char* tc_env = std::getenv("BETAMU_TC");  // iproute2's tc (a busybox shell prefers its own applet)
  const std::string tc = tc_env != nullptr ? tc_env : "tc";
  const std::string err = tmp_path("tc.err");
  if (sh(tc + " qdisc add dev vcan1 root tbf rate 10kbit burst 1600 limit 1600 2>" + err) != 0) {
    const std::vector<std::string> lines = read_lines(err);
    const std::string why = lines.empty() ? "-" : lines.front();
    std::remove(err.c_str());
    // Named explicitly (tools/qemu-vcan does): it must work, not skip.
    if (tc_env != nullptr) FAIL(("BETAMU_TC is set but tc failed: " + why).c_str());
    std::printf("\n[skip] no tc qdisc on vcan1 (not a kernel vcan? tc: %s): real ENOBUFS not exercised\n",
                why.c_str());
    return;
  }
  std::remove(err.c_str());
  TxErrno seen;
  SocketCanConfig c = config("vcan1");
  c.write_fn = recording_write;
  c.write_ctx = &seen;
  SocketCan ecu(c);
  CHECK(ecu.open() == CanStatus::Ok);
  constexpr std::uint32_t kSends = 1000;
  std::uint32_t ok = 0, full = 0;
  for (std::uint32_t i = 0; i < kSends; ++i) {
    const CanStatus st = ecu.send(frame(0x200, 8, static_cast<std::uint8_t>(i)));
    if (st == CanStatus::Ok) ++ok;
    if (st == CanStatus::TxFull) ++full;
  }
  LONGS_EQUAL(0, sh(tc + " qdisc del dev vcan1 root"));
  UNSIGNED_LONGS_EQUAL(kSends, ok + full);  // nothing else: never blocked, never failed otherwise
  CHECK(seen.enobufs > 0);                   // the kernel's full queue, not a fault injection
  LONGS_EQUAL(0, seen.other);
  UNSIGNED_LONGS_EQUAL(full, ecu.stats().tx_dropped_full);
  UNSIGNED_LONGS_EQUAL(ok, ecu.stats().tx_frames);
  CHECK(ok >= 100);  // the burst went out
  CHECK(ecu.state() == CanBusState::ErrorActive);
  std::printf("\n[enobufs] kernel tbf queue: %u of %u sends dropped (ENOBUFS %d, EAGAIN %d), counted\n", full,
              kSends, seen.enobufs, seen.eagain);
  // The queue is gone: sending works again at once.
  CHECK(ecu.send(frame(0x200, 8)) == CanStatus::Ok);
}

TEST(SocketCan, InvalidFramesAreRefusedWithoutCounting) {
  SocketCan ecu(config("vcan0"));
  CHECK(ecu.open() == CanStatus::Ok);
  CanFrame f = frame(0x200, 8);
  f.len = 9;
  CHECK(ecu.send(f) == CanStatus::Invalid);
  CHECK(ecu.send(frame(0x800, 8)) == CanStatus::Invalid);
  CanFilter many[betamu::hal::kCanMaxFilters + 1];
  CHECK(ecu.set_filters(many, betamu::hal::kCanMaxFilters + 1) == CanStatus::Invalid);
  UNSIGNED_LONGS_EQUAL(0, ecu.stats().tx_dropped_other + ecu.stats().tx_dropped_full + ecu.stats().tx_frames);
}
