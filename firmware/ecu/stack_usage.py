#!/usr/bin/env python3
"""Worst-case stack of the ECU image by static analysis of its machine code.

  stack_usage.py OBJDUMP NM ELF [--su-dir DIR] [--max-bytes N]

Each function's frame is read from its Thumb-2 code (push/stmdb, vpush,
sub sp): the same numbers GCC's -fstack-usage writes into the .su files,
which are cross-checked when --su-dir is given. The call graph is built from
bl/b.w instructions; an indirect call (blx rN: the virtual calls of the HAL
and task interfaces) is taken to reach the deepest function of any vtable in
the image (conservative). Recursion or a dynamic frame (sub sp, rN) makes the
bound unknown and is reported.

Prints the worst case of the control step (ControlTask::tick), of the main
loop (main, which calls it), of each interrupt handler, and the total:
main + each preemption level's deepest handler + its exception frame
(26 words with the FPU context), for the priorities of hal/stm32f4/board.hpp
(CAN RX above CAN SCE and CAN TX, which share a level, above SysTick: three
levels can nest).
"""
import argparse
import glob
import os
import re
import subprocess
import sys

FUNC = re.compile(r'^([0-9a-f]+) <(.+)>:$')
INSN = re.compile(r'^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$')
REGLIST = re.compile(r'\{([^}]*)\}')
EXC_FRAME_FPU = 26 * 4  # R0-R3, R12, LR, PC, xPSR, S0-S15, FPSCR, reserved


def reg_count(text):
    m = REGLIST.search(text)
    if not m:
        return 0, False
    n, double = 0, False
    for part in m.group(1).split(','):
        part = part.strip()
        if '-' in part:
            a, b = part.split('-')
            n += int(b[1:]) - int(a[1:]) + 1
        elif part:
            n += 1
        double = double or part.startswith('d')
    return n, double


def demangle(names):
    try:
        out = subprocess.run(['c++filt'], input='\n'.join(names), capture_output=True, text=True,
                             check=True).stdout.split('\n')
        return dict(zip(names, out))
    except (OSError, subprocess.CalledProcessError):
        return {n: n for n in names}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('objdump')
    ap.add_argument('nm')
    ap.add_argument('elf')
    ap.add_argument('--su-dir', help='build directory holding the .su files (cross-check)')
    ap.add_argument('--max-bytes', type=int, help='fail when the worst case exceeds this')
    a = ap.parse_args()

    dis = subprocess.run([a.objdump, '-d', '--no-show-raw-insn', a.elf], capture_output=True,
                         text=True, check=True).stdout
    frame, calls, indirect, dynamic, addr_of = {}, {}, set(), set(), {}
    cur = None
    for line in dis.splitlines():
        m = FUNC.match(line)
        if m:
            cur = m.group(2)
            addr_of[cur] = int(m.group(1), 16)
            frame.setdefault(cur, 0)
            calls.setdefault(cur, set())
            continue
        m = INSN.match(line)
        if not m or cur is None:
            continue
        op, args = m.group(2), m.group(3)
        if op in ('push', 'push.w') or (op.startswith('stmdb') and args.startswith('sp!')):
            frame[cur] += 4 * reg_count(args)[0]
        elif op.startswith('vpush') or (op.startswith('vstmdb') and args.startswith('sp!')):
            n, double = reg_count(args)
            frame[cur] += n * (8 if double else 4)
        elif op in ('sub', 'sub.w', 'subw') and args.startswith('sp,'):
            mm = re.search(r'#(\d+)', args)
            if mm:
                frame[cur] += int(mm.group(1))
            else:
                dynamic.add(cur)
        elif op in ('bl', 'b.w', 'b') and '<' in args:
            t = re.search(r'<([^>+]+)>', args)
            if t and t.group(1) != cur and not re.search(r'<[^>]+\+0x', args):
                calls[cur].add(t.group(1))
        elif op == 'blx':
            t = re.search(r'<([^>+]+)>', args)
            if t:
                calls[cur].add(t.group(1))
            else:
                indirect.add(cur)
    by_addr = {v: k for k, v in addr_of.items()}

    # Functions reachable through vtables (the targets of indirect calls).
    syms = subprocess.run([a.nm, '-S', a.elf], capture_output=True, text=True, check=True).stdout
    vtables = []
    for line in syms.splitlines():
        f = line.split()
        if len(f) == 4 and f[3].startswith('_ZTV'):
            vtables.append((int(f[0], 16), int(f[1], 16)))
    dump = subprocess.run([a.objdump, '-s', '-j', '.text', a.elf], capture_output=True, text=True,
                          check=True).stdout
    mem = {}
    for line in dump.splitlines():
        parts = line.split()
        if len(parts) >= 2 and re.fullmatch(r'[0-9a-f]+', parts[0]):
            base = int(parts[0], 16)
            off = 0
            for w in parts[1:5]:
                if not re.fullmatch(r'[0-9a-f]{2,8}', w):
                    break
                for i in range(0, len(w), 2):
                    mem[base + off] = int(w[i:i + 2], 16)
                    off += 1
    virtual = set()
    for start, size in vtables:
        for p in range(start, start + size, 4):
            if all(p + i in mem for i in range(4)):
                v = mem[p] | mem[p + 1] << 8 | mem[p + 2] << 16 | mem[p + 3] << 24
                if (v & ~1) in by_addr:
                    virtual.add(by_addr[v & ~1])
    # Two levels of interface calls: a virtual function that itself calls
    # through an interface (the HAL-to-task adapters: BusSource::next ->
    # CanBus::receive, BusSink::send -> CanBus::send, the clock adapters)
    # reaches a virtual function that makes no further indirect call.
    INDIRECT = '<indirect call: deepest vtable entry>'
    INDIRECT_LEAF = '<indirect call from an adapter: deepest vtable entry without indirect calls>'
    frame[INDIRECT] = frame[INDIRECT_LEAF] = 0
    calls[INDIRECT] = set(virtual)
    calls[INDIRECT_LEAF] = {v for v in virtual if v not in indirect}
    for f in indirect:
        calls[f].add(INDIRECT_LEAF if f in virtual else INDIRECT)

    memo, problems = {}, []

    def worst(f, stack=()):
        if f in memo:
            return memo[f]
        if f in stack:
            problems.append('recursion: ' + ' -> '.join(stack[stack.index(f):] + (f,)))
            return 0, [f]
        if f in dynamic:
            problems.append(f'dynamic frame: {f}')
        best, path = 0, []
        for c in calls.get(f, ()):
            w, p = worst(c, stack + (f,))
            if w > best:
                best, path = w, p
        memo[f] = (frame.get(f, 0) + best, [f] + path)
        return memo[f]

    names = demangle(list(frame))

    def find(pattern):
        return [f for f in frame if re.search(pattern, f)]

    def show(label, f):
        w, p = worst(f)
        print(f'STACK {label}: {w} bytes  ({names.get(f, f)})')
        print('      deepest path: ' + ' -> '.join(
            f'{names.get(x, x).split("(")[0]} [{frame.get(x, 0)}]' for x in p))
        return w

    ticks = find(r'^_ZN6betamu4task11ControlTask4tickE')
    if not ticks or 'main' not in frame:
        print('stack_usage: ControlTask::tick or main not found in the image')
        return 1
    tick = show('control step (ControlTask::tick)', ticks[0])
    total = show('main loop (main -> tick)', 'main')
    levels = [('CAN1_RX0_IRQHandler', 'CAN1_RX1_IRQHandler'),
              ('CAN1_SCE_IRQHandler', 'CAN1_TX_IRQHandler'),
              ('SysTick_Handler',), ('Fault_Handler',)]
    for level in levels:
        ws = [show(f'interrupt {h}', h) for h in level if h in frame]
        if ws:
            total += max(ws) + EXC_FRAME_FPU
    print(f'STACK worst case, main + nested CAN RX, CAN SCE/TX, SysTick and fault handlers with their '
          f'{EXC_FRAME_FPU}-byte exception frames: {total} bytes')
    if a.su_dir:
        # name (qualified, without parameters and return type) -> frames
        su = {}
        for path in glob.glob(os.path.join(a.su_dir, '**', '*.su'), recursive=True):
            for line in open(path, encoding='utf-8', errors='replace'):
                parts = line.rstrip('\n').split('\t')
                if len(parts) >= 2:
                    fn = parts[0].split(':', 3)[-1].split('(')[0].split(' ')[-1]
                    su.setdefault(fn, set()).add(int(parts[1]))
        checked = mismatch = 0
        for f in frame:
            # A partial-inlining clone ("[clone .part.N]") has its own frame, but GCC's
            # -fstack-usage names it by the bare clone number ("file:line:col:0(args)"), so the
            # entry under the function's name is the inlined wrapper's: not comparable.
            if '[clone .part.' in names.get(f, f):
                continue
            key = names.get(f, f).split('(')[0]
            if key in su and len(su[key]) == 1 and f not in dynamic:
                checked += 1
                if frame[f] not in su[key]:
                    mismatch += 1
                    print(f'  {key}: -fstack-usage {sorted(su[key])}, code {frame[f]}')
        print(f'stack_usage: {checked} frames cross-checked against -fstack-usage, {mismatch} differ')
    for p in sorted(set(problems)):
        print('stack_usage: UNBOUNDED, ' + p)
    if a.max_bytes is not None and total > a.max_bytes:
        print(f'stack_usage: FAILED, worst case {total} bytes above {a.max_bytes}')
        return 1
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
