#!/usr/bin/env python3
"""Compares the on-target replay's frames with the host betamu-replay's.

  compare_replay.py DBC HOST.log TARGET.log [--min-share 0.999] [--per-tick 200,201,203]
                    [--every 202:100]

Both logs are candump -L files of betamu's published frames. They must have
the same frames in the same order (time stamp and identifier). With
--per-tick, every tick (frames of one time stamp) of both logs must carry
exactly those identifiers (hex) in that order; with --every ID:N, also ID
after them on ticks 0, N, 2N, ... and on no other (BETAMU_INFO once a second
at 10 ms: 202:100; 202:1s takes N = 1 s over the host log's tick spacing). A frame counts
as equal when every signal of it that the DBC defines, except the CRC (a
function of the others), differs by at most one raw step. Prints the share
and the largest differences per signal; exit status 1 when the share is
below --min-share or the frame lists differ.
"""
import argparse
import re
import sys

SG = re.compile(r'^\s*SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)')
BO = re.compile(r'^BO_\s+(\d+)\s+(\w+)\s*:')
LINE = re.compile(r'^\((\d+)\.(\d{6})\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$')


def read_dbc(path):
    msgs, cur = {}, None
    for line in open(path, encoding='utf-8', errors='replace'):
        m = BO.match(line)
        if m:
            cur = int(m.group(1)) & 0x1FFFFFFF
            msgs[cur] = (m.group(2), [])
            continue
        m = SG.match(line)
        if m and cur is not None:
            name, start, length, order, sign, scale, _ = m.groups()
            if order != '1':
                sys.exit(f'{path}: {name}: only little-endian signals are supported')
            msgs[cur][1].append((name, int(start), int(length), sign == '-', float(scale)))
    return msgs


def read_log(path):
    out = []
    for n, line in enumerate(open(path, encoding='ascii', errors='replace'), 1):
        if not line.strip():
            continue
        m = LINE.match(line)
        if not m:
            sys.exit(f'{path}:{n}: not a candump frame line: {line.rstrip()}')
        t = int(m.group(1)) * 1000000 + int(m.group(2))
        out.append((t, int(m.group(4), 16), bytes.fromhex(m.group(5))))
    return out


def raw(data, start, length, signed):
    v = (int.from_bytes(data.ljust(8, b'\0'), 'little') >> start) & ((1 << length) - 1)
    if signed and v >> (length - 1):
        v -= 1 << length
    return v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('dbc')
    ap.add_argument('host')
    ap.add_argument('target')
    ap.add_argument('--min-share', type=float, default=0.999)
    ap.add_argument('--per-tick', default='',
                    help='identifiers (hex, comma-separated) every tick carries, in order')
    ap.add_argument('--every', default='',
                    help='ID:N (hex id, ticks): ID follows the per-tick ones on every N-th tick from 0')
    a = ap.parse_args()
    msgs = read_dbc(a.dbc)
    host, target = read_log(a.host), read_log(a.target)
    print(f'compare_replay: {len(host)} host frames, {len(target)} target frames')
    for name, log in (('host', host), ('target', target)):
        counts = {}
        for _, ident, _ in log:
            counts[ident] = counts.get(ident, 0) + 1
        print(f'compare_replay: {name} frames per ID: ' +
              ', '.join(f'{i:03X} {counts[i]}' for i in sorted(counts)))
    if a.per_tick:
        want = [int(x, 16) for x in a.per_tick.split(',')]
        extra, every = None, 0
        if a.every:
            ident_s, n_s = a.every.split(':')
            extra = int(ident_s, 16)
            if n_s == '1s':
                times = sorted({t for t, _, _ in host})
                every = round(1000000 / (times[1] - times[0])) if len(times) > 1 else 1
            else:
                every = int(n_s)
        for name, log in (('host', host), ('target', target)):
            ticks = {}
            for t, ident, _ in log:
                ticks.setdefault(t, []).append(ident)
            bad = [t for k, (t, ids) in enumerate(sorted(ticks.items()))
                   if ids != want + ([extra] if every and k % every == 0 else [])]
            n_extra = sum(1 for ids in ticks.values() if extra is not None and extra in ids)
            print(f'compare_replay: {name}: {len(ticks)} ticks, {len(bad)} not carrying '
                  f'{a.per_tick} in that order' +
                  (f' (+ {extra:03X} on every {every}th tick: {n_extra} of them)' if every else ''))
            if not ticks:
                print(f'compare_replay: FAILED, no {name} ticks')
                return 1
            if bad:
                got = ' '.join(f'{i:03X}' for i in ticks[bad[0]])
                print(f'compare_replay: FAILED, {name} tick at {bad[0]} us carries {got}')
                return 1
    if len(host) != len(target) or not host:
        print('compare_replay: FAILED, the frame counts differ (or no frames)')
        return 1
    exact = within = 0
    worst = {}
    mismatched = []
    for i, ((th, ih, dh), (tt, it, dt)) in enumerate(zip(host, target)):
        if th != tt or ih != it or len(dh) != len(dt):
            print(f'compare_replay: FAILED, frame {i}: host ({th} {ih:03X} len {len(dh)}) '
                  f'target ({tt} {it:03X} len {len(dt)})')
            return 1
        if dh == dt:
            exact += 1
            within += 1
            continue
        ok = True
        for name, start, length, signed, scale in msgs.get(ih, ('?', []))[1]:
            if name.endswith('_CRC'):
                continue
            d = abs(raw(dh, start, length, signed) - raw(dt, start, length, signed))
            if d:
                worst[name] = max(worst.get(name, 0), d)
            if d > 1:
                ok = False
        if ok:
            within += 1
        elif len(mismatched) < 5:
            mismatched.append(i)
    share = within / len(host)
    print(f'compare_replay: {exact} frames identical, {within} of {len(host)} within one raw step '
          f'per signal: {100.0 * share:.3f} % (required {100.0 * a.min_share:.1f} %)')
    for name in sorted(worst):
        print(f'  largest difference of {name}: {worst[name]} raw steps')
    for i in mismatched:
        print(f'  frame {i}: host {host[i][2].hex().upper()} target {target[i][2].hex().upper()}')
    if share < a.min_share:
        print('compare_replay: FAILED')
        return 1
    print('compare_replay: OK')
    return 0


if __name__ == '__main__':
    sys.exit(main())
