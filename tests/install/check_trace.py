#!/usr/bin/env python3
"""Reads an `strace -f -y -e trace=%file,%process,fchdir` log and reports
every file a traced process read or looked at outside ROOTS and the system's
directories, and every file it wrote outside ROOTS (docs/install.md, "What
the README's commands touch").

  check_trace.py TRACE CWD ROOT [ROOT...]     exit 0 if none, 1 otherwise

CWD is the working directory of the first traced process. Each process's
working directory is followed through chdir and fchdir and inherited at
clone, fork and vfork, so relative paths are judged where they point; a path
relative to a directory descriptor uses the descriptor's path (-y).

Reading: ROOTS, and the system's own directories (programs, libraries,
configuration in /etc, state in /proc, /sys, /dev, /run). The directories above ROOTS may be
looked at (stat, access, readlink: resolving a root's own path, as bash's cd
and pwd do), not opened. Writing: ROOTS only, and /dev/null, /dev/tty and
/proc/self. Failed calls count as well: looking for ~/.config/x is a
dependence on what is outside, even where it is absent."""
import re
import sys

SYSTEM = ("/usr/", "/lib/", "/lib64/", "/lib32/", "/libx32/", "/bin/", "/sbin/", "/etc/",
          "/proc/", "/sys/", "/dev/", "/selinux/", "/run/")
DEVICES_W = ("/dev/null", "/dev/tty")
WRITE_CALLS = {"mkdir", "mkdirat", "rename", "renameat", "renameat2", "unlink", "unlinkat",
               "rmdir", "symlink", "symlinkat", "link", "linkat", "creat", "truncate", "chmod",
               "fchmodat", "chown", "fchownat", "lchown", "utimensat", "utime", "utimes",
               "mknod", "mknodat", "setxattr", "lsetxattr", "removexattr", "lremovexattr"}
OPEN_CALLS = {"open", "openat", "openat2"}
LOOK_CALLS = {"stat", "lstat", "newfstatat", "fstatat64", "statx", "access", "faccessat",
              "faccessat2", "readlink", "readlinkat", "chdir", "statfs"}
AT_CALLS = {"openat", "openat2", "newfstatat", "fstatat64", "statx", "faccessat", "faccessat2",
            "readlinkat", "mkdirat", "unlinkat", "fchmodat", "fchownat", "utimensat", "mknodat",
            "execveat"}
FORK_CALLS = {"clone", "clone3", "fork", "vfork"}
LINE = re.compile(r'^(\d+)\s+(.*)$')
CALL = re.compile(r'^(\w+)\((.*)$')
RESUMED = re.compile(r'^<\.\.\. (\w+) resumed>(.*)$')
RET = re.compile(r'\)\s+=\s+(-?\d+)')
QUOTED = re.compile(r'"((?:[^"\\]|\\.)*)"')
DIRFD = re.compile(r'^(?:AT_FDCWD|-?\d+<([^>]*)>)')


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
    return path == "/" or any(r.startswith(path + "/") for r in roots)


def unescape(s):
    return bytes(s, "utf-8").decode("unicode_escape")


def main():
    trace, cwd0, roots = sys.argv[1], norm(sys.argv[2]), [norm(r) for r in sys.argv[3:]]
    lines = [m.groups() for m in map(LINE.match, open(trace, errors="replace")) if m]
    # First pass: who made whom (the fork calls' return values).
    parent = {}
    for pid, rest in lines:
        m = CALL.match(rest)
        name = m.group(1) if m else None
        if m and "<unfinished ...>" in rest:
            continue
        r = RESUMED.match(rest)
        if r:
            name = r.group(1)
        if name in FORK_CALLS:
            ret = RET.search(rest)
            if ret and int(ret.group(1)) > 0:
                parent.setdefault(ret.group(1), pid)
    cwd = {}
    bad = {}
    unfinished = {}

    def cwd_of(pid):
        if pid not in cwd:
            p = parent.get(pid)
            cwd[pid] = cwd_of(p) if p and p != pid and p in cwd else cwd0
        return cwd[pid]

    for pid, rest in lines:
        if "<unfinished ...>" in rest:
            unfinished[pid] = rest.replace("<unfinished ...>", "")
            continue
        r = RESUMED.match(rest)
        if r:
            rest = unfinished.pop(pid, r.group(1) + "(") + r.group(2)
        m = CALL.match(rest)
        if not m:
            continue
        call, args = m.group(1), m.group(2)
        ret = RET.search(rest)
        ok = ret is not None and int(ret.group(1)) >= 0
        base = cwd_of(pid)
        if call in AT_CALLS:
            d = DIRFD.match(args)
            if d and d.group(1):
                base = norm(d.group(1))
        if call == "fchdir":
            d = re.match(r'^-?\d+<([^>]*)>', args)
            if ok and d:
                cwd[pid] = norm(d.group(1))
            continue
        # Paths are the quoted arguments, not inside a <...> descriptor decoration.
        plain = re.sub(r'<[^>]*>', '', args)
        paths = [unescape(p) for p in QUOTED.findall(plain)]
        if call in ("execve", "execveat"):
            paths = paths[:1]  # the program; the rest are its arguments
        elif call in ("symlink", "symlinkat"):
            paths = paths[-1:]  # the link's name; the target is only text
        elif call in ("readlink", "readlinkat"):
            paths = paths[:1]  # the link; the second string is what it holds
        else:
            paths = paths[:2]
        if not paths:
            continue
        write = call in WRITE_CALLS or (call in OPEN_CALLS and re.search(r"O_WRONLY|O_RDWR|O_CREAT|O_TRUNC", args))
        for p in paths:
            if p == "":
                continue  # AT_EMPTY_PATH: the descriptor itself, already open
            n = norm(p if p.startswith("/") else base + "/" + p)
            if call == "chdir" and ok:
                cwd[pid] = n
            if inside(n, roots) or (call in LOOK_CALLS and above(n, roots)):
                continue
            if call in ("mkdir", "mkdirat") and "EEXIST" in rest and above(n, roots):
                continue  # mkdir -p of a root walks down from / (and changes nothing above it)
            if write:
                if n not in DEVICES_W and not n.startswith("/proc/self/") and not re.match(r"/proc/\d+/", n):
                    bad.setdefault(("writes", n), call)
            elif not (n + "/").startswith(SYSTEM):
                bad.setdefault(("reads", n), call)
    for (what, path), call in sorted(bad.items()):
        print(f"{what} outside: {path} ({call})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
