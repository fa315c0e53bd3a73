/*
 * libvcanshim.so — user-space SocketCAN raw sockets for kernels without CAN.
 *
 * Loaded with LD_PRELOAD (tools/vcan COMMAND ...), it turns
 * socket(PF_CAN, SOCK_RAW, CAN_RAW) into a UDP socket on a loopback multicast
 * group, so that betamu and the unmodified Debian can-utils (candump, cansend,
 * canplayer, cangen) share virtual buses vcan0 .. vcan199. Design and limits:
 * docs/can.md.
 *
 * Wire format: one datagram per CAN frame, whose payload is exactly the
 * struct can_frame (16 bytes) or struct canfd_frame (72 bytes) the sender
 * wrote, so read(), poll() and select() work unchanged on the socket.
 * - Every socket of every vcanN receives on the same group:port
 *   (239.192.67.1:47867, joined on lo). The sender's SOURCE address tells the
 *   bus: a frame on vcanN is sent from 127.77.0.(N+1), from a per-socket
 *   send socket bound to an ephemeral port, so (source address, port) also
 *   identifies the sending CAN socket.
 * - Each CAN socket gets a classic BPF socket filter (SO_ATTACH_FILTER),
 *   rebuilt whenever its options change, that keeps exactly what SocketCAN
 *   would deliver: the bound interface, the own-message rule
 *   (CAN_RAW_RECV_OWN_MSGS), CAN FD only with CAN_RAW_FD_FRAMES, error frames
 *   by CAN_RAW_ERR_FILTER, data frames by CAN_RAW_FILTER (inverted filters,
 *   CAN_RAW_JOIN_FILTERS), with the kernel's mask reduction. Filtering in the
 *   kernel keeps poll() truthful.
 * - recvmsg/recvfrom return a struct sockaddr_can (can_ifindex of the bus)
 *   and MSG_DONTROUTE (local origin), plus MSG_CONFIRM for own frames.
 *   SO_TIMESTAMP passes through from UDP. SO_RXQ_OVFL does not: the UDP
 *   socket counts the frames its socket filter rejects (other buses, own
 *   frames, CAN_RAW_FILTER) as drops too, where SocketCAN counts only frames
 *   the full receive queue had no room for. The shim splits the UDP counter
 *   (see take_sample) and reports the overruns alone, cumulative, in place
 *   of the UDP value.
 * - Interface indices: vcanN is ifindex 7000 + N (SIOCGIFINDEX,
 *   if_nametoindex, SIOCGIFNAME, if_indextoname, SIOCGIFMTU = 72, SIOCGIFFLAGS).
 * - SIOCSIFFLAGS on vcanN takes the interface down or up FOR THIS PROCESS
 *   ONLY (so a test can exercise link-down recovery): while down, recvmsg and
 *   recvfrom report ENETDOWN once, then EAGAIN (pending frames are dropped),
 *   and sends fail with ENETDOWN.
 * - Error frames: write a frame with CAN_ERR_FLAG set (cansend vcan0
 *   20000040#...) to inject one; sockets whose CAN_RAW_ERR_FILTER matches
 *   receive it, as on a kernel vcan.
 *
 * Not supported, with a clear error: CAN protocols other than CAN_RAW (BCM,
 * ISO-TP, J1939: EPROTONOSUPPORT), CAN XL, netlink configuration of vcanN
 * (ip link ... vcanN: EOPNOTSUPP), receiving on a socket bound to all
 * interfaces is supported for vcan0..vcan199 but read() there reports no
 * interface (use recvmsg/recvfrom). No back-pressure: a sender never waits
 * for slow receivers; size receive buffers (SO_RCVBUF) for bursts.
 */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/filter.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <linux/sock_diag.h>
#include <net/if.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#ifndef CAN_ISOTP
#define CAN_ISOTP 6
#endif
#ifndef CAN_J1939
#define CAN_J1939 7
#endif

#define VCAN_MAX_IF 200
#define VCAN_IFINDEX_BASE 7000
#define VCAN_GROUP "239.192.67.1"
#define VCAN_PORT 47867
#define VCAN_SRC_NET 0x7F4D0000u /* 127.77.0.0/24; vcanN sends from 127.77.0.(N+1) */
#define MAX_FDS 16384
#define MAX_SEND_IFS 8
#define BPF_MAX_INSNS 4096
#define ACCEPT 0xFFFFFFFFu
#define FRAME_TRUESIZE_MAX 2048 /* bytes a queued frame takes at most (take_sample) */

/* Offsets from the IP header (loopback UDP: 20-byte IP header, no options). */
#define OFF_SRC_IP (SKF_NET_OFF + 12)
#define OFF_SRC_PORT (SKF_NET_OFF + 20)
#define OFF_UDP_LEN (SKF_NET_OFF + 24)
#define OFF_CAN_ID (SKF_NET_OFF + 28)

struct send_sock {
  int ifn;          /* vcan number */
  int fd;           /* UDP socket bound to 127.77.0.(ifn+1):ephemeral */
  uint16_t port;    /* host order */
};

struct vsock {
  int bound;        /* bind() done */
  int ifn;          /* vcan number, -1 = all interfaces */
  int loopback;     /* CAN_RAW_LOOPBACK */
  int recv_own;     /* CAN_RAW_RECV_OWN_MSGS */
  int fd_frames;    /* CAN_RAW_FD_FRAMES */
  int join_filters; /* CAN_RAW_JOIN_FILTERS */
  int down_reported;
  can_err_mask_t err_mask;
  struct can_filter *filters;
  int nfilters;
  struct send_sock send[MAX_SEND_IFS];
  int nsend;
  int rxq_ovfl;          /* SO_RXQ_OVFL on */
  uint32_t udp_drops;    /* the UDP socket's drop counter, last seen */
  uint32_t overruns;     /* of those, the receive-queue overruns: SO_RXQ_OVFL */
  /* Lazy sampling of SO_MEMINFO (take_sample): */
  int sampled;           /* udp_drops and rcvbuf hold a sample */
  int wakeup;            /* a receive found the queue empty since the last sample */
  long rcvbuf;           /* SK_MEMINFO_RCVBUF at the last sample, bytes */
  long reads;            /* frames read since the last sample */
  int loaded;            /* the last sample found the queue more than half full */
};

static struct vsock *g_socks[MAX_FDS];
static int g_if_down[VCAN_MAX_IF];
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;

static int (*real_socket)(int, int, int);
static int (*real_bind)(int, const struct sockaddr *, socklen_t);
static int (*real_close)(int);
static int (*real_setsockopt)(int, int, int, const void *, socklen_t);
static int (*real_getsockopt)(int, int, int, void *, socklen_t *);
static int (*real_getsockname)(int, struct sockaddr *, socklen_t *);
static int (*real_ioctl)(int, unsigned long, ...);
static unsigned (*real_if_nametoindex)(const char *);
static char *(*real_if_indextoname)(unsigned, char *);
static ssize_t (*real_write)(int, const void *, size_t);
static ssize_t (*real_send)(int, const void *, size_t, int);
static ssize_t (*real_sendto)(int, const void *, size_t, int, const struct sockaddr *, socklen_t);
static ssize_t (*real_sendmsg)(int, const struct msghdr *, int);
static ssize_t (*real_recvmsg)(int, struct msghdr *, int);
static ssize_t (*real_recvfrom)(int, void *, size_t, int, struct sockaddr *, socklen_t *);

static pthread_once_t g_once = PTHREAD_ONCE_INIT;

static void resolve(void) {
  real_socket = dlsym(RTLD_NEXT, "socket");
  real_bind = dlsym(RTLD_NEXT, "bind");
  real_close = dlsym(RTLD_NEXT, "close");
  real_setsockopt = dlsym(RTLD_NEXT, "setsockopt");
  real_getsockopt = dlsym(RTLD_NEXT, "getsockopt");
  real_getsockname = dlsym(RTLD_NEXT, "getsockname");
  real_ioctl = dlsym(RTLD_NEXT, "ioctl");
  real_if_nametoindex = dlsym(RTLD_NEXT, "if_nametoindex");
  real_if_indextoname = dlsym(RTLD_NEXT, "if_indextoname");
  real_write = dlsym(RTLD_NEXT, "write");
  real_send = dlsym(RTLD_NEXT, "send");
  real_sendto = dlsym(RTLD_NEXT, "sendto");
  real_sendmsg = dlsym(RTLD_NEXT, "sendmsg");
  real_recvmsg = dlsym(RTLD_NEXT, "recvmsg");
  real_recvfrom = dlsym(RTLD_NEXT, "recvfrom");
}

static inline void init(void) { pthread_once(&g_once, resolve); }

static struct vsock *lookup(int fd) {
  if (fd < 0 || fd >= MAX_FDS) return NULL;
  return __atomic_load_n(&g_socks[fd], __ATOMIC_ACQUIRE);
}

static void complain(const char *fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf, sizeof buf - 1, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if (n > (int)sizeof buf - 2) n = (int)sizeof buf - 2;
  buf[n++] = '\n';
  ssize_t w = real_write(2, buf, (size_t)n);
  (void)w;
}

/* "vcanN" with 0 <= N < VCAN_MAX_IF -> N, else -1. */
static int parse_ifname(const char *name) {
  if (name == NULL || strncmp(name, "vcan", 4) != 0) return -1;
  const char *p = name + 4;
  if (*p < '0' || *p > '9') return -1;
  if (p[0] == '0' && p[1] != '\0') return -1;
  int n = 0;
  for (; *p; ++p) {
    if (*p < '0' || *p > '9' || n >= VCAN_MAX_IF) return -1;
    n = n * 10 + (*p - '0');
  }
  return n < VCAN_MAX_IF ? n : -1;
}

static int ifn_of_index(int ifindex) {
  int n = ifindex - VCAN_IFINDEX_BASE;
  return (n >= 0 && n < VCAN_MAX_IF) ? n : -1;
}

static uint32_t src_ip_of(int ifn) { return VCAN_SRC_NET + (uint32_t)ifn + 1u; }

static int ifn_of_src(uint32_t ip_host) {
  if ((ip_host & 0xFFFFFF00u) != VCAN_SRC_NET) return -1;
  int n = (int)(ip_host & 0xFFu) - 1;
  return (n >= 0 && n < VCAN_MAX_IF) ? n : -1;
}

static struct sockaddr_in group_addr(void) {
  struct sockaddr_in a;
  memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_port = htons(VCAN_PORT);
  inet_pton(AF_INET, VCAN_GROUP, &a.sin_addr);
  return a;
}

/* ---- BPF program ------------------------------------------------------- */

struct prog {
  struct sock_filter insn[BPF_MAX_INSNS];
  int n;
  int overflow;
};

static void emit(struct prog *p, uint16_t code, uint8_t jt, uint8_t jf, uint32_t k) {
  if (p->n >= BPF_MAX_INSNS) {
    p->overflow = 1;
    return;
  }
  struct sock_filter f = {code, jt, jf, k};
  p->insn[p->n++] = f;
}

/* The payload's can_id is host-endian (x86: little); BPF word loads are
 * big-endian, so every constant compared with it is byte-swapped. */
static uint32_t bx(uint32_t v) {
  const uint8_t *b = (const uint8_t *)&v;
  return ((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) | b[3];
}

/* The kernel's reduction of a raw filter (net/can/af_can.c, find_rcv_list). */
static void reduce_filter(const struct can_filter *in, uint32_t *id, uint32_t *mask, int *inv) {
  uint32_t m = in->can_mask;
  *inv = (in->can_id & CAN_INV_FILTER) != 0;
  if (in->can_id & CAN_EFF_FLAG)
    m &= (CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG);
  else
    m &= (CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG);
  *mask = m;
  *id = in->can_id & m;
}

static void build_prog(const struct vsock *v, struct prog *p) {
  p->n = 0;
  p->overflow = 0;
  if (!v->bound) {
    emit(p, BPF_RET | BPF_K, 0, 0, 0);
    return;
  }
  /* 1. the bus: source address 127.77.0.(N+1) */
  emit(p, BPF_LD | BPF_W | BPF_ABS, 0, 0, (uint32_t)OFF_SRC_IP);
  if (v->ifn >= 0) {
    emit(p, BPF_JMP | BPF_JEQ | BPF_K, 1, 0, src_ip_of(v->ifn));
  } else {
    emit(p, BPF_ALU | BPF_AND | BPF_K, 0, 0, 0xFFFFFF00u);
    emit(p, BPF_JMP | BPF_JEQ | BPF_K, 1, 0, VCAN_SRC_NET);
  }
  emit(p, BPF_RET | BPF_K, 0, 0, 0);
  /* 2. own-message rule: drop frames from this socket's own send sockets */
  if (!v->recv_own) {
    for (int i = 0; i < v->nsend; ++i) {
      emit(p, BPF_LD | BPF_W | BPF_ABS, 0, 0, (uint32_t)OFF_SRC_IP);
      emit(p, BPF_JMP | BPF_JEQ | BPF_K, 0, 3, src_ip_of(v->send[i].ifn));
      emit(p, BPF_LD | BPF_H | BPF_ABS, 0, 0, (uint32_t)OFF_SRC_PORT);
      emit(p, BPF_JMP | BPF_JEQ | BPF_K, 0, 1, v->send[i].port);
      emit(p, BPF_RET | BPF_K, 0, 0, 0);
    }
  }
  /* 3. frame size: classic (8 + 16) always, FD (8 + 72) with CAN_RAW_FD_FRAMES */
  emit(p, BPF_LD | BPF_H | BPF_ABS, 0, 0, (uint32_t)OFF_UDP_LEN);
  emit(p, BPF_JMP | BPF_JEQ | BPF_K, 3, 0, 8 + CAN_MTU);
  emit(p, BPF_JMP | BPF_JEQ | BPF_K, 0, 1, 8 + CANFD_MTU);
  if (v->fd_frames)
    emit(p, BPF_JMP | BPF_JA, 0, 0, 1);
  else
    emit(p, BPF_RET | BPF_K, 0, 0, 0);
  emit(p, BPF_RET | BPF_K, 0, 0, 0);
  /* 4. error frames: only by CAN_RAW_ERR_FILTER */
  emit(p, BPF_LD | BPF_W | BPF_ABS, 0, 0, (uint32_t)OFF_CAN_ID);
  emit(p, BPF_JMP | BPF_JSET | BPF_K, 0, 4, bx(CAN_ERR_FLAG));
  emit(p, BPF_ALU | BPF_AND | BPF_K, 0, 0, bx(v->err_mask & CAN_ERR_MASK));
  emit(p, BPF_JMP | BPF_JEQ | BPF_K, 0, 1, 0);
  emit(p, BPF_RET | BPF_K, 0, 0, 0);
  emit(p, BPF_RET | BPF_K, 0, 0, ACCEPT);
  /* 5. data frames: CAN_RAW_FILTER (any filter matches, or all with JOIN) */
  for (int i = 0; i < v->nfilters; ++i) {
    uint32_t id, mask;
    int inv;
    reduce_filter(&v->filters[i], &id, &mask, &inv);
    emit(p, BPF_LD | BPF_W | BPF_ABS, 0, 0, (uint32_t)OFF_CAN_ID);
    emit(p, BPF_ALU | BPF_AND | BPF_K, 0, 0, bx(mask));
    if (v->join_filters) {
      /* match: go on (skip the drop); no match: drop */
      emit(p, BPF_JMP | BPF_JEQ | BPF_K, inv ? 0 : 1, inv ? 1 : 0, bx(id));
      emit(p, BPF_RET | BPF_K, 0, 0, 0);
    } else {
      /* match: accept; no match: next filter */
      emit(p, BPF_JMP | BPF_JEQ | BPF_K, inv ? 1 : 0, inv ? 0 : 1, bx(id));
      emit(p, BPF_RET | BPF_K, 0, 0, ACCEPT);
    }
  }
  emit(p, BPF_RET | BPF_K, 0, 0, (v->join_filters && v->nfilters > 0) ? ACCEPT : 0);
}

static int apply_filter(int fd, const struct vsock *v) {
  struct prog *p = malloc(sizeof *p); /* large: keep off the stack */
  if (p == NULL) {
    errno = ENOMEM;
    return -1;
  }
  build_prog(v, p);
  int rc;
  if (p->overflow) {
    errno = EINVAL;
    rc = -1;
  } else {
    struct sock_fprog fp = {(unsigned short)p->n, p->insn};
    rc = real_setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fp, sizeof fp);
  }
  int e = errno;
  free(p);
  errno = e;
  return rc;
}

/* ---- sockets ----------------------------------------------------------- */

static int lo_ifindex(void) {
  unsigned i = real_if_nametoindex("lo");
  return i ? (int)i : 1;
}

/* The send socket of v for interface ifn (created on first use), or NULL. */
static struct send_sock *send_sock_for(struct vsock *v, int cfd, int ifn) {
  for (int i = 0; i < v->nsend; ++i)
    if (v->send[i].ifn == ifn) return &v->send[i];
  if (v->nsend >= MAX_SEND_IFS) {
    errno = ENOBUFS;
    return NULL;
  }
  int s = real_socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s < 0) return NULL;
  struct sockaddr_in src;
  memset(&src, 0, sizeof src);
  src.sin_family = AF_INET;
  src.sin_addr.s_addr = htonl(src_ip_of(ifn));
  src.sin_port = 0;
  unsigned char ttl = 0, loop = 1; /* ttl 0: the loopback copy only, never a second one */
  struct ip_mreqn mif;
  memset(&mif, 0, sizeof mif);
  mif.imr_ifindex = lo_ifindex();
  socklen_t sl = sizeof src;
  if (real_bind(s, (struct sockaddr *)&src, sizeof src) < 0 ||
      real_setsockopt(s, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) < 0 ||
      real_setsockopt(s, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) < 0 ||
      real_setsockopt(s, IPPROTO_IP, IP_MULTICAST_IF, &mif, sizeof mif) < 0 ||
      real_getsockname(s, (struct sockaddr *)&src, &sl) < 0) {
    int e = errno;
    real_close(s);
    complain("vcanshim: cannot open the send socket of vcan%d: %s (is lo up?)", ifn, strerror(e));
    errno = e;
    return NULL;
  }
  struct send_sock *ss = &v->send[v->nsend++];
  ss->ifn = ifn;
  ss->fd = s;
  ss->port = ntohs(src.sin_port);
  if (apply_filter(cfd, v) < 0) return NULL; /* the own-message rule now knows this port */
  return ss;
}

int socket(int domain, int type, int protocol) {
  init();
  if (domain != PF_CAN) return real_socket(domain, type, protocol);
  int base = type & ~(SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (base != SOCK_RAW || protocol != CAN_RAW) {
    const char *what = protocol == CAN_ISOTP   ? "ISO-TP (CAN_ISOTP)"
                       : protocol == CAN_J1939 ? "J1939 (CAN_J1939)"
                       : protocol == CAN_BCM   ? "the broadcast manager (CAN_BCM)"
                                               : "this CAN protocol";
    complain("vcanshim: %s is not supported, only raw sockets (SOCK_RAW, CAN_RAW); "
             "use a kernel with CAN (tools/qemu-vcan) for it", what);
    errno = EPROTONOSUPPORT;
    return -1;
  }
  struct vsock *v = calloc(1, sizeof *v);
  if (v == NULL) {
    errno = ENOMEM;
    return -1;
  }
  v->ifn = -1;
  v->loopback = 1;
  v->filters = calloc(1, sizeof *v->filters); /* default: {0, 0}, every frame */
  v->nfilters = 1;
  int fd = real_socket(AF_INET, SOCK_DGRAM | (type & (SOCK_NONBLOCK | SOCK_CLOEXEC)), 0);
  if (fd < 0 || fd >= MAX_FDS || v->filters == NULL) {
    int e = fd < 0 ? errno : EMFILE;
    if (fd >= 0) real_close(fd);
    free(v->filters);
    free(v);
    errno = e;
    return -1;
  }
  if (apply_filter(fd, v) < 0) { /* receives nothing until bound */
    int e = errno;
    real_close(fd);
    free(v->filters);
    free(v);
    errno = e;
    return -1;
  }
  __atomic_store_n(&g_socks[fd], v, __ATOMIC_RELEASE);
  return fd;
}

static void free_vsock(struct vsock *v) {
  for (int i = 0; i < v->nsend; ++i) real_close(v->send[i].fd);
  free(v->filters);
  free(v);
}

int close(int fd) {
  init();
  struct vsock *v = lookup(fd);
  if (v != NULL) {
    __atomic_store_n(&g_socks[fd], NULL, __ATOMIC_RELEASE);
    free_vsock(v);
  }
  return real_close(fd);
}

int bind(int fd, const struct sockaddr *addr, socklen_t len) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_bind(fd, addr, len);
  const struct sockaddr_can *ca = (const struct sockaddr_can *)addr;
  if (addr == NULL || len < (socklen_t)offsetof(struct sockaddr_can, can_addr) || ca->can_family != AF_CAN) {
    errno = EINVAL;
    return -1;
  }
  int ifn = -1;
  if (ca->can_ifindex != 0) {
    ifn = ifn_of_index(ca->can_ifindex);
    if (ifn < 0) {
      errno = ENODEV;
      return -1;
    }
  }
  pthread_mutex_lock(&g_lock);
  int rc = 0;
  if (!v->bound) {
    int one = 1, zero = 0;
    struct sockaddr_in g = group_addr();
    struct ip_mreqn mr;
    memset(&mr, 0, sizeof mr);
    mr.imr_multiaddr = g.sin_addr;
    mr.imr_ifindex = lo_ifindex();
    if (real_setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0 ||
        real_bind(fd, (struct sockaddr *)&g, sizeof g) < 0 ||
        real_setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero) < 0 ||
        real_setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr) < 0) {
      int e = errno;
      complain("vcanshim: cannot join the vcan bus on lo: %s (is lo up? in a new network "
               "namespace run 'ip link set lo up')", strerror(e));
      errno = e;
      rc = -1;
    }
  }
  if (rc == 0) {
    v->bound = 1;
    v->ifn = ifn;
    v->down_reported = 0;
    if (ifn >= 0 && send_sock_for(v, fd, ifn) == NULL) rc = -1;
    if (rc == 0) rc = apply_filter(fd, v);
  }
  pthread_mutex_unlock(&g_lock);
  return rc;
}

int setsockopt(int fd, int level, int name, const void *val, socklen_t len) {
  init();
  struct vsock *v = lookup(fd);
  if (v != NULL && level == SOL_SOCKET && name == SO_RXQ_OVFL) {
    int rc = real_setsockopt(fd, level, name, val, len);
    if (rc == 0) {
      int on = 0;
      memcpy(&on, val, len < sizeof on ? len : sizeof on);
      pthread_mutex_lock(&g_lock);
      if (on && !v->rxq_ovfl) {  /* count from here on: what came before was filtered */
        uint32_t mem[SK_MEMINFO_VARS];
        socklen_t ml = sizeof mem;
        v->sampled = 0;
        if (real_getsockopt(fd, SOL_SOCKET, SO_MEMINFO, mem, &ml) == 0 && ml > SK_MEMINFO_DROPS * sizeof(uint32_t)) {
          v->udp_drops = mem[SK_MEMINFO_DROPS];
          v->rcvbuf = (long)mem[SK_MEMINFO_RCVBUF];
          v->reads = 0;
          v->loaded = 0;
          v->sampled = 1;
        }
      }
      v->rxq_ovfl = on != 0;
      pthread_mutex_unlock(&g_lock);
    }
    return rc;
  }
  if (v != NULL && level == SOL_SOCKET && (name == SO_RCVBUF || name == SO_RCVBUFFORCE)) {
    int rc = real_setsockopt(fd, level, name, val, len);
    if (rc == 0) __atomic_store_n(&v->wakeup, 1, __ATOMIC_RELAXED); /* sample again before the next read */
    return rc;
  }
  if (v == NULL || level != SOL_CAN_RAW) return real_setsockopt(fd, level, name, val, len);
  pthread_mutex_lock(&g_lock);
  int rc = 0, ival = 0;
  int is_int = name == CAN_RAW_LOOPBACK || name == CAN_RAW_RECV_OWN_MSGS || name == CAN_RAW_FD_FRAMES ||
               name == CAN_RAW_JOIN_FILTERS;
  if (is_int) {
    if (val == NULL || len != sizeof(int)) {
      errno = EINVAL;
      rc = -1;
      goto out;
    }
    memcpy(&ival, val, sizeof ival);
  }
  switch (name) {
    case CAN_RAW_FILTER: {
      if (len % sizeof(struct can_filter) != 0 || (len > 0 && val == NULL)) {
        errno = EINVAL;
        rc = -1;
        break;
      }
      int n = (int)(len / sizeof(struct can_filter));
      if (n > CAN_RAW_FILTER_MAX) {
        errno = EINVAL;
        rc = -1;
        break;
      }
      struct can_filter *f = calloc((size_t)(n > 0 ? n : 1), sizeof *f);
      if (f == NULL) {
        errno = ENOMEM;
        rc = -1;
        break;
      }
      if (n > 0) memcpy(f, val, len);
      free(v->filters);
      v->filters = f;
      v->nfilters = n;
      break;
    }
    case CAN_RAW_ERR_FILTER:
      if (val == NULL || len != sizeof(can_err_mask_t)) {
        errno = EINVAL;
        rc = -1;
        break;
      }
      memcpy(&v->err_mask, val, sizeof v->err_mask);
      break;
    case CAN_RAW_LOOPBACK: v->loopback = ival != 0; break;
    case CAN_RAW_RECV_OWN_MSGS: v->recv_own = ival != 0; break;
    case CAN_RAW_FD_FRAMES: v->fd_frames = ival != 0; break;
    case CAN_RAW_JOIN_FILTERS: v->join_filters = ival != 0; break;
    default:
      complain("vcanshim: CAN_RAW socket option %d is not supported (CAN XL?)", name);
      errno = ENOPROTOOPT;
      rc = -1;
  }
  if (rc == 0) rc = apply_filter(fd, v);
out:
  pthread_mutex_unlock(&g_lock);
  return rc;
}

int getsockopt(int fd, int level, int name, void *val, socklen_t *len) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL || level != SOL_CAN_RAW) return real_getsockopt(fd, level, name, val, len);
  if (len == NULL || val == NULL) {
    errno = EFAULT;
    return -1;
  }
  if (name == CAN_RAW_FILTER) {
    socklen_t need = (socklen_t)(v->nfilters * (int)sizeof(struct can_filter));
    if (*len < need) {
      *len = need;
      errno = ERANGE;
      return -1;
    }
    memcpy(val, v->filters, need);
    *len = need;
    return 0;
  }
  if (name == CAN_RAW_ERR_FILTER) {
    if (*len < sizeof(can_err_mask_t)) {
      errno = EINVAL;
      return -1;
    }
    memcpy(val, &v->err_mask, sizeof v->err_mask);
    *len = sizeof v->err_mask;
    return 0;
  }
  int x;
  switch (name) {
    case CAN_RAW_LOOPBACK: x = v->loopback; break;
    case CAN_RAW_RECV_OWN_MSGS: x = v->recv_own; break;
    case CAN_RAW_FD_FRAMES: x = v->fd_frames; break;
    case CAN_RAW_JOIN_FILTERS: x = v->join_filters; break;
    default: errno = ENOPROTOOPT; return -1;
  }
  if (*len < sizeof(int)) {
    errno = EINVAL;
    return -1;
  }
  memcpy(val, &x, sizeof x);
  *len = sizeof x;
  return 0;
}

int getsockname(int fd, struct sockaddr *addr, socklen_t *len) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_getsockname(fd, addr, len);
  struct sockaddr_can ca;
  memset(&ca, 0, sizeof ca);
  ca.can_family = AF_CAN;
  ca.can_ifindex = v->ifn >= 0 ? VCAN_IFINDEX_BASE + v->ifn : 0;
  if (addr != NULL && len != NULL) {
    memcpy(addr, &ca, *len < sizeof ca ? *len : sizeof ca);
    *len = sizeof ca;
  }
  return 0;
}

/* ---- interfaces -------------------------------------------------------- */

unsigned if_nametoindex(const char *name) {
  init();
  int n = parse_ifname(name);
  if (n >= 0) return (unsigned)(VCAN_IFINDEX_BASE + n);
  return real_if_nametoindex(name);
}

char *if_indextoname(unsigned index, char name[IF_NAMESIZE]) {
  init();
  int n = ifn_of_index((int)index);
  if (n >= 0) {
    snprintf(name, IF_NAMESIZE, "vcan%d", n);
    return name;
  }
  return real_if_indextoname(index, name);
}

int ioctl(int fd, unsigned long req, ...) {
  init();
  va_list ap;
  va_start(ap, req);
  void *arg = va_arg(ap, void *);
  va_end(ap);
  struct ifreq *ifr = (struct ifreq *)arg;
  if (ifr != NULL) {
    switch (req) {
      case SIOCGIFINDEX: {
        char name[IF_NAMESIZE + 1];
        memcpy(name, ifr->ifr_name, IF_NAMESIZE);
        name[IF_NAMESIZE] = '\0';
        int n = parse_ifname(name);
        if (n >= 0) {
          ifr->ifr_ifindex = VCAN_IFINDEX_BASE + n;
          return 0;
        }
        break;
      }
      case SIOCGIFNAME: {
        int n = ifn_of_index(ifr->ifr_ifindex);
        if (n >= 0) {
          snprintf(ifr->ifr_name, IF_NAMESIZE, "vcan%d", n);
          return 0;
        }
        break;
      }
      case SIOCGIFMTU:
      case SIOCSIFMTU:
      case SIOCGIFFLAGS:
      case SIOCSIFFLAGS: {
        char name[IF_NAMESIZE + 1];
        memcpy(name, ifr->ifr_name, IF_NAMESIZE);
        name[IF_NAMESIZE] = '\0';
        int n = parse_ifname(name);
        if (n < 0) break;
        if (req == SIOCGIFMTU) {
          ifr->ifr_mtu = CANFD_MTU;
        } else if (req == SIOCSIFMTU) {
          if (ifr->ifr_mtu != CAN_MTU && ifr->ifr_mtu != CANFD_MTU) {
            errno = EINVAL;
            return -1;
          }
        } else if (req == SIOCGIFFLAGS) {
          ifr->ifr_flags = (short)(IFF_NOARP | (__atomic_load_n(&g_if_down[n], __ATOMIC_ACQUIRE)
                                                    ? 0 : (IFF_UP | IFF_RUNNING)));
        } else {
          __atomic_store_n(&g_if_down[n], (ifr->ifr_flags & IFF_UP) ? 0 : 1, __ATOMIC_RELEASE);
        }
        return 0;
      }
      default: break;
    }
  }
  return real_ioctl(fd, req, arg);
}

/* ---- netlink: a clear error for configuring vcanN ----------------------- */

/* True (and a message printed) when the netlink request tries to create,
 * change or delete a vcan/can link, which the shim cannot do. */
static int netlink_targets_vcan(const void *buf, size_t len) {
  const struct nlmsghdr *nh = buf;
  if (len < NLMSG_HDRLEN + sizeof(struct ifinfomsg)) return 0;
  if (nh->nlmsg_type != RTM_NEWLINK && nh->nlmsg_type != RTM_SETLINK && nh->nlmsg_type != RTM_DELLINK)
    return 0;
  size_t total = nh->nlmsg_len < len ? nh->nlmsg_len : len;
  const struct ifinfomsg *ifi = NLMSG_DATA(nh);
  int hit = ifn_of_index(ifi->ifi_index) >= 0;
  size_t off = NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(struct ifinfomsg));
  while (!hit && off + sizeof(struct rtattr) <= total) {
    const struct rtattr *ra = (const struct rtattr *)((const char *)buf + off);
    if (ra->rta_len < sizeof(struct rtattr) || off + ra->rta_len > total) break;
    const char *data = (const char *)RTA_DATA(ra);
    size_t dlen = ra->rta_len - sizeof(struct rtattr);
    if (ra->rta_type == IFLA_IFNAME && dlen > 0) {
      char name[IF_NAMESIZE + 1] = {0};
      memcpy(name, data, dlen < IF_NAMESIZE ? dlen : IF_NAMESIZE);
      hit = parse_ifname(name) >= 0;
    } else if (ra->rta_type == IFLA_LINKINFO) {
      size_t o2 = 0;
      while (o2 + sizeof(struct rtattr) <= dlen) {
        const struct rtattr *in = (const struct rtattr *)(data + o2);
        if (in->rta_len < sizeof(struct rtattr) || o2 + in->rta_len > dlen) break;
        if (in->rta_type == IFLA_INFO_KIND) {
          const char *kind = (const char *)RTA_DATA(in);
          size_t kl = in->rta_len - sizeof(struct rtattr);
          if ((kl >= 4 && memcmp(kind, "vcan", 4) == 0) || (kl >= 3 && memcmp(kind, "can", 3) == 0 &&
                                                            (kl == 3 || kind[3] == '\0')))
            hit = 1;
        }
        o2 += RTA_ALIGN(in->rta_len);
      }
    }
    off += RTA_ALIGN(ra->rta_len);
  }
  if (hit)
    complain("vcanshim: netlink configuration of CAN interfaces (ip link add/set/del ... vcan) is not "
             "supported: the shim's vcan0..vcan%d always exist and are up", VCAN_MAX_IF - 1);
  return hit;
}

/* ---- send -------------------------------------------------------------- */

static ssize_t shim_send(struct vsock *v, int fd, const void *buf, size_t n, int ifn) {
  unsigned char fdbuf[CANFD_MTU] __attribute__((aligned(8)));
  if (ifn < 0) {
    errno = ENXIO; /* as SocketCAN: no interface bound and none given */
    return -1;
  }
  if (n == CAN_MTU) {
    const struct can_frame *cf = buf;
    if (cf->can_dlc > CAN_MAX_DLEN) {
      errno = EINVAL;
      return -1;
    }
  } else if (n == CANFD_MTU && v->fd_frames) {
    const struct canfd_frame *cf = buf;
    if (cf->len > CANFD_MAX_DLEN) {
      errno = EINVAL;
      return -1;
    }
    if (!(cf->flags & CANFD_FDF)) { /* as Linux >= 6.0: every FD frame carries CANFD_FDF */
      memcpy(fdbuf, buf, CANFD_MTU);
      ((struct canfd_frame *)fdbuf)->flags |= CANFD_FDF;
      buf = fdbuf;
    }
  } else {
    errno = EINVAL;
    return -1;
  }
  if (__atomic_load_n(&g_if_down[ifn], __ATOMIC_ACQUIRE)) {
    errno = ENETDOWN;
    return -1;
  }
  if (!v->loopback) return (ssize_t)n; /* vcan without local loopback: nobody receives it */
  pthread_mutex_lock(&g_lock);
  struct send_sock *ss = send_sock_for(v, fd, ifn);
  int sfd = ss ? ss->fd : -1;
  pthread_mutex_unlock(&g_lock);
  if (sfd < 0) return -1;
  struct sockaddr_in g = group_addr();
  ssize_t rc = real_sendto(sfd, buf, n, 0, (struct sockaddr *)&g, sizeof g);
  if (rc < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) errno = ENOBUFS; /* SocketCAN's full queue */
  return rc;
}

static int ifn_of_addr(const struct vsock *v, const struct sockaddr *addr, socklen_t len) {
  if (addr == NULL || len < (socklen_t)sizeof(sa_family_t)) return v->ifn;
  const struct sockaddr_can *ca = (const struct sockaddr_can *)addr;
  if (ca->can_family != AF_CAN || len < (socklen_t)(offsetof(struct sockaddr_can, can_ifindex) + sizeof(int)))
    return -2;
  if (ca->can_ifindex == 0) return v->ifn;
  int n = ifn_of_index(ca->can_ifindex);
  return n >= 0 ? n : -3;
}

ssize_t write(int fd, const void *buf, size_t n) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_write(fd, buf, n);
  return shim_send(v, fd, buf, n, v->ifn);
}

ssize_t send(int fd, const void *buf, size_t n, int flags) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_send(fd, buf, n, flags);
  return shim_send(v, fd, buf, n, v->ifn);
}

ssize_t sendto(int fd, const void *buf, size_t n, int flags, const struct sockaddr *addr, socklen_t len) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) {
    if (addr != NULL && addr->sa_family == AF_NETLINK && netlink_targets_vcan(buf, n)) {
      errno = EOPNOTSUPP;
      return -1;
    }
    return real_sendto(fd, buf, n, flags, addr, len);
  }
  int ifn = ifn_of_addr(v, addr, len);
  if (ifn == -2) {
    errno = EINVAL;
    return -1;
  }
  if (ifn == -3) {
    errno = ENODEV;
    return -1;
  }
  return shim_send(v, fd, buf, n, ifn);
}

ssize_t sendmsg(int fd, const struct msghdr *msg, int flags) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) {
    if (msg != NULL && msg->msg_name != NULL && ((struct sockaddr *)msg->msg_name)->sa_family == AF_NETLINK &&
        msg->msg_iovlen >= 1 && netlink_targets_vcan(msg->msg_iov[0].iov_base, msg->msg_iov[0].iov_len)) {
      errno = EOPNOTSUPP;
      return -1;
    }
    return real_sendmsg(fd, msg, flags);
  }
  unsigned char buf[CANFD_MTU];
  size_t n = 0;
  for (size_t i = 0; i < msg->msg_iovlen; ++i) {
    size_t l = msg->msg_iov[i].iov_len;
    if (n + l > sizeof buf) {
      errno = EINVAL;
      return -1;
    }
    memcpy(buf + n, msg->msg_iov[i].iov_base, l);
    n += l;
  }
  int ifn = ifn_of_addr(v, msg->msg_name, msg->msg_namelen);
  if (ifn == -2) {
    errno = EINVAL;
    return -1;
  }
  if (ifn == -3) {
    errno = ENODEV;
    return -1;
  }
  return shim_send(v, fd, buf, n, ifn);
}

/* ---- receive ----------------------------------------------------------- */

/* While the bound interface is down (this process): ENETDOWN once, then
 * EAGAIN, dropping whatever arrives. Returns 1 when the call must fail. */
static int down_check(struct vsock *v, int fd) {
  if (v->ifn < 0 || !__atomic_load_n(&g_if_down[v->ifn], __ATOMIC_ACQUIRE)) {
    v->down_reported = 0;
    return 0;
  }
  unsigned char junk[CANFD_MTU];
  for (int i = 0; i < 100000; ++i) {
    if (real_recvfrom(fd, junk, sizeof junk, MSG_DONTWAIT, NULL, NULL) < 0) break;
    ++v->reads; /* what it frees enters the next sample's bound (take_sample) */
  }
  errno = v->down_reported ? EAGAIN : ENETDOWN;
  v->down_reported = 1;
  return 1;
}

/* The UDP socket's drop counter (SK_MEMINFO_DROPS, what UDP reports as
 * SO_RXQ_OVFL) counts two kinds of drops alike: frames the socket filter
 * rejects (a real CAN socket never sees those) and frames the full receive
 * queue has no room for (SocketCAN's SO_RXQ_OVFL). The kernel drops a frame
 * for room only when the queue's memory (SK_MEMINFO_RMEM_ALLOC) plus the
 * frame's (its truesize, 832 bytes for a shim frame on Linux 6) exceeds
 * SK_MEMINFO_RCVBUF; only reading frees memory (UDP defers freeing up to a
 * quarter of the buffer).
 *
 * One SO_MEMINFO ("a sample") classifies every drop since the previous one.
 * With k frames read in between, the queue's memory at any instant of that
 * interval was at most the memory now plus what those k reads freed, so at
 * most rmem + k FRAME_TRUESIZE_MAX + rcvbuf/4 (when k > 0): when that plus one
 * frame fits the buffer, no drop of the interval can have been an overrun,
 * and they are all filtered frames; otherwise they count as overruns.
 * A sample is taken before a read only when
 *   - a receive since the last sample found the queue empty (EAGAIN): the
 *     first read of each wake-up, at most one sample per poll wake-up;
 *   - k reached the point where k frames fill a quarter of the buffer, so
 *     that the bound above stays within half the buffer plus a frame (a
 *     reader that never empties the queue);
 *   - the last sample found the queue more than half full ("loaded"): then
 *     every read is bracketed as before (one sample before, one after), so
 *     an overflow is counted frame for frame.
 * Frames the filters reject while the queue is more than half full count as
 * overruns too (they cannot be told apart); otherwise the count is exact.
 * Returns 0, or -1 when SO_MEMINFO fails (then the UDP value passes through,
 * as before). Called with SO_RXQ_OVFL on only. */
static int take_sample(struct vsock *v, int fd) {
  uint32_t mem[SK_MEMINFO_VARS];
  socklen_t ml = sizeof mem;
  if (real_getsockopt(fd, SOL_SOCKET, SO_MEMINFO, mem, &ml) < 0 || ml <= SK_MEMINFO_DROPS * sizeof(uint32_t))
    return -1;
  const long rmem = (long)mem[SK_MEMINFO_RMEM_ALLOC];
  const long rcvbuf = (long)mem[SK_MEMINFO_RCVBUF];
  pthread_mutex_lock(&g_lock);
  const uint32_t delta = mem[SK_MEMINFO_DROPS] - v->udp_drops; /* cumulative, wraps */
  v->udp_drops = mem[SK_MEMINFO_DROPS];
  const long k = v->reads;
  const long most = rmem + k * FRAME_TRUESIZE_MAX + (k > 0 ? rcvbuf / 4 : 0);
  if (v->sampled && most + FRAME_TRUESIZE_MAX > rcvbuf) v->overruns += delta;
  v->sampled = 1;
  v->rcvbuf = rcvbuf;
  v->reads = 0;
  v->wakeup = 0;
  v->loaded = 2 * rmem > rcvbuf;
  pthread_mutex_unlock(&g_lock);
  return 0;
}

/* Before a read: a sample when one is due (take_sample). Returns 1 when the
 * read must be followed by a sample (the queue was loaded), -1 when
 * SO_MEMINFO fails, else 0. */
static int count_drops_before(struct vsock *v, int fd) {
  const int due = !v->sampled || v->loaded || __atomic_load_n(&v->wakeup, __ATOMIC_RELAXED) ||
                  (v->reads + 1) * FRAME_TRUESIZE_MAX >= v->rcvbuf / 4;
  if (!due) return 0;
  if (take_sample(v, fd) < 0) return -1;
  return v->loaded;
}

/* After a read that returned n (errno e when n < 0). */
static int count_drops_after(struct vsock *v, int fd, int bracket, ssize_t n, int e) {
  if (n >= 0) {
    ++v->reads;
  } else if (e == EAGAIN || e == EWOULDBLOCK) {
    __atomic_store_n(&v->wakeup, 1, __ATOMIC_RELAXED);
  }
  if (bracket > 0) return take_sample(v, fd);
  return 0;
}

/* Puts the shim's overrun count into the SO_RXQ_OVFL message UDP attached. */
static void rewrite_rxq_ovfl(const struct vsock *v, struct msghdr *msg) {
  if (msg->msg_control == NULL || (msg->msg_flags & MSG_CTRUNC)) return;
  for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c != NULL; c = CMSG_NXTHDR(msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
      const uint32_t n = __atomic_load_n(&v->overruns, __ATOMIC_RELAXED);
      memcpy(CMSG_DATA(c), &n, sizeof n);
    }
  }
}

/* Fills a sockaddr_can for a frame from source sin; returns the MSG_ flags to add. */
static int source_info(const struct vsock *v, const struct sockaddr_in *sin, struct sockaddr_can *ca) {
  uint32_t ip = ntohl(sin->sin_addr.s_addr);
  int ifn = ifn_of_src(ip);
  memset(ca, 0, sizeof *ca);
  ca->can_family = AF_CAN;
  ca->can_ifindex = ifn >= 0 ? VCAN_IFINDEX_BASE + ifn : 0;
  int flags = MSG_DONTROUTE; /* every shim frame comes from this host */
  for (int i = 0; i < v->nsend; ++i)
    if (v->send[i].ifn == ifn && v->send[i].port == ntohs(sin->sin_port)) flags |= MSG_CONFIRM;
  return flags;
}

ssize_t recvmsg(int fd, struct msghdr *msg, int flags) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_recvmsg(fd, msg, flags);
  if (down_check(v, fd)) return -1;
  struct sockaddr_in sin;
  void *user_name = msg->msg_name;
  socklen_t user_len = msg->msg_namelen;
  msg->msg_name = &sin;
  msg->msg_namelen = sizeof sin;
  const int ovfl = v->rxq_ovfl;
  const int before = ovfl ? count_drops_before(v, fd) : -1;
  ssize_t n = real_recvmsg(fd, msg, flags);
  const int e = errno;
  if (ovfl && before >= 0 && count_drops_after(v, fd, before, n, e) >= 0 && n >= 0) rewrite_rxq_ovfl(v, msg);
  errno = e;
  msg->msg_name = user_name;
  msg->msg_namelen = user_len;
  if (n < 0) return n;
  struct sockaddr_can ca;
  msg->msg_flags |= source_info(v, &sin, &ca);
  if (user_name != NULL) {
    memcpy(user_name, &ca, user_len < sizeof ca ? user_len : sizeof ca);
    msg->msg_namelen = sizeof ca;
  }
  return n;
}

ssize_t recvfrom(int fd, void *buf, size_t len, int flags, struct sockaddr *addr, socklen_t *alen) {
  init();
  struct vsock *v = lookup(fd);
  if (v == NULL) return real_recvfrom(fd, buf, len, flags, addr, alen);
  if (down_check(v, fd)) return -1;
  struct sockaddr_in sin;
  socklen_t sl = sizeof sin;
  const int ovfl = v->rxq_ovfl; /* no ancillary data here, but the count goes on */
  const int before = ovfl ? count_drops_before(v, fd) : -1;
  ssize_t n = real_recvfrom(fd, buf, len, flags, (struct sockaddr *)&sin, &sl);
  const int e = errno;
  if (ovfl && before >= 0) (void)count_drops_after(v, fd, before, n, e);
  errno = e;
  if (n < 0) return n;
  if (addr != NULL && alen != NULL) {
    struct sockaddr_can ca;
    source_info(v, &sin, &ca);
    memcpy(addr, &ca, *alen < sizeof ca ? *alen : sizeof ca);
    *alen = sizeof ca;
  }
  return n;
}
