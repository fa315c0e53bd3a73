#!/usr/bin/env python3
"""Reads an `strace -f -e trace=%file` log and reports every file a traced
process read or looked at outside ROOTS and the system's directories, and
every file it wrote outside ROOTS (docs/install.md, "What the README's
commands touch").

  check_trace.py TRACE ROOT [ROOT...]     exit 0 if none, 1 otherwise

Reading: ROOTS, and the system's own directories (programs, libraries,
configuration in /etc, /proc, /sys, /dev). Writing: ROOTS only, and the
character devices /dev/null and /dev/tty. A relative path is relative to the
traced command's working directory, which is one of ROOTS, unless it climbs
out with "..". The directories above ROOTS may be looked at (stat, access,
readlink: resolving a root's own path, as bash's cd and pwd do), not opened.
Failed calls count as well: looking for ~/.config/x is a
dependence on what is outside, even where it is absent."""
import re
import sys

SYSTEM = ("/usr/", "/lib/", "/lib64/", "/lib32/", "/libx32/", "/bin/", "/sbin/", "/etc/",
          "/proc/", "/sys/", "/dev/")
DEVICES_W = ("/dev/null", "/dev/tty")
WRITE_CALLS = {"mkdir", "mkdirat", "rename", "renameat", "renameat2", "unlink", "unlinkat",
               "rmdir", "symlink", "symlinkat", "link", "linkat", "creat", "truncate", "chmod",
               "fchmodat", "chown", "fchownat", "lchown", "utimensat", "utime", "utimes",
               "mknod", "mknodat", "setxattr", "lsetxattr", "removexattr", "lremovexattr"}
OPEN_CALLS = {"open", "openat", "openat2"}
LOOK_CALLS = {"stat", "lstat", "newfstatat", "fstatat64", "statx", "access", "faccessat",
              "faccessat2", "readlink", "readlinkat"}
LINE = re.compile(r'^(?:\[pid\s+)?(\d+)\]?\s+(?:<\.\.\. )?(\w+)\((.*)$')
QUOTED = re.compile(r'"((?:[^"\\]|\\.)*)"')


def norm(path):
    parts = []
    for p in path.split("/"):
        if p in ("", "."):
            continue
        if p == "..":
            if parts:
                parts.pop()
            continue
        parts.append(p)
    return "/" + "/".join(parts)


def inside(path, roots):
    return any(path == r or path.startswith(r + "/") for r in roots)


def above(path, roots):
    return any(r.startswith(path + "/") for r in roots)


def main():
    trace, roots = sys.argv[1], [norm(r) for r in sys.argv[2:]]
    bad = {}
    for line in open(trace, errors="replace"):
        m = LINE.match(line.strip())
        if not m or "resumed>" in line:
            continue
        call, args = m.group(2), m.group(3)
        paths = [bytes(p, "utf-8").decode("unicode_escape") for p in QUOTED.findall(args)]
        if call == "execve":
            paths = paths[:1]  # the program; the rest are its arguments
        if call in ("symlink", "symlinkat"):
            paths = paths[-1:]  # the link's name; the target is only text
        if not paths:
            continue
        write = call in WRITE_CALLS or (call in OPEN_CALLS and re.search(r"O_WRONLY|O_RDWR|O_CREAT|O_TRUNC", args))
        for p in paths[:2]:
            if not p.startswith("/"):
                if p.startswith("../") or p == "..":
                    bad.setdefault(("climbs out", p), call)
                continue
            n = norm(p)
            if inside(n, roots) or (call in LOOK_CALLS and above(n, roots)):
                continue
            if write:
                if n not in DEVICES_W and not n.startswith("/proc/self/") and not re.match(r"/proc/\d+/", n):
                    bad.setdefault(("writes", n), call)
            elif not (n + "/").startswith(SYSTEM) and not any(n + "/" == s for s in SYSTEM) and n != "/":
                bad.setdefault(("reads", n), call)
    for (what, path), call in sorted(bad.items()):
        print(f"{what} outside: {path} ({call})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
