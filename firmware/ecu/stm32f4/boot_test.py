#!/usr/bin/env python3
"""Boot smoke test of the PRODUCTION image on QEMU's STM32F405 board model.

  boot_test.py QEMU NM ELF

QEMU's netduinoplus2 machine is an STM32F405 (Cortex-M4F, flash at
0x08000000, 128 KB SRAM at 0x20000000) without an RCC or bxCAN model. The
production image boots there from its own vector table: reset handler (FPU,
.data, .bss, constructors), main, the fault record set up, and the clock
tree programming, whose HSE-ready wait times out (QEMU's unimplemented RCC
reads 0). The firmware must then be running, not locked up, in thread mode,
with a valid fault record holding clock_status 1 (HseTimeout) and no fault.
QEMU is driven through QMP; the record is polled until it shows the result
(the timeout only guards against a hang).
"""
import json
import subprocess
import sys
import time

MAGIC = 0xFA017EC0
CLOCK_STATUS_WORD = 12   # fault_record.hpp: magic, count, ipsr, pc, lr, xpsr, cfsr, hfsr, mmfar, bfar, exc_return, reset_flags, clock_status
HSE_TIMEOUT = 1


def main():
    qemu, nm, elf = sys.argv[1:4]
    syms = subprocess.run([nm, elf], capture_output=True, text=True, check=True).stdout
    addr = next(int(l.split()[0], 16) for l in syms.splitlines() if l.split()[-1] == 'betamu_fault_record')
    p = subprocess.Popen([qemu, '-machine', 'netduinoplus2', '-nographic', '-serial', 'null',
                          '-monitor', 'none', '-qmp', 'stdio', '-kernel', elf],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True)

    def cmd(obj):
        p.stdin.write(json.dumps(obj) + '\n')
        p.stdin.flush()
        while True:
            line = p.stdout.readline()
            if not line:
                raise SystemExit('boot_test: FAILED, QEMU exited')
            if 'fatal' in line:
                raise SystemExit('boot_test: FAILED, ' + line.strip())
            try:
                msg = json.loads(line)
            except ValueError:
                continue
            if 'return' in msg or 'error' in msg:
                return msg

    def hmp(text):
        return cmd({'execute': 'human-monitor-command', 'arguments': {'command-line': text}})['return']

    try:
        p.stdout.readline()  # greeting
        cmd({'execute': 'qmp_capabilities'})
        words = []
        for _ in range(600):  # up to a minute: a guard against a hang, not a speed limit
            out = hmp(f'xp /13wx {addr:#x}')
            words = [int(w, 16) for line in out.splitlines() for w in line.split(':')[1].split()]
            if len(words) == 13 and words[0] == MAGIC and words[CLOCK_STATUS_WORD] != 0:
                break
            time.sleep(0.1)
        regs = hmp('info registers')
        hmp('quit')
    finally:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
    pc = next((t.split('=')[1] for t in regs.split() if t.startswith('R15=')), '?')
    print(f'boot_test: fault record at {addr:#010x}: ' + ' '.join(f'{w:08x}' for w in words))
    print(f'boot_test: PC {pc}, ' + ('thread mode' if 'thread' in regs else 'handler mode'))
    ok = (len(words) == 13 and words[0] == MAGIC and words[1] == 0 and
          words[CLOCK_STATUS_WORD] == HSE_TIMEOUT and 'priv-thread' in regs)
    print('boot_test: ' + ('OK, booted to main, clock tree failed cleanly (no RCC in QEMU), '
                           'no fault, not locked up' if ok else 'FAILED'))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
