#!/bin/sh
# Checks of the linked ECU image (ctest tests of the ecu preset).
#
#   check_image.sh doubles ELF NM OBJDUMP [canary]
#       fails when the image contains any double-precision helper routine
#       (soft-float double arithmetic, comparison or conversion: __aeabi_d*,
#       __aeabi_*2d, libgcc's __*df* names), listing each one and the
#       functions that call it. The Cortex-M4F's FPU is single precision, so
#       every double operation would be one of these calls. With "canary" the
#       verdict is inverted: ELF is a deliberately double program.
#   check_image.sh runtime ELF NM OBJDUMP
#       fails when the image contains the heap (malloc, free, _sbrk, operator
#       new/delete), stdio formatting, getenv, text-to-number parsing or
#       assert's handler (which formats with fiprintf), with their callers.
#   check_image.sh hostonly ELF NM OBJDUMP [canary]
#       fails when the image contains any symbol of the host-only vehicle-file
#       loader (namespace betamu::config, firmware/config) or of toml++
#       (namespace toml): the ECU gets its parameters as constant data from
#       the build (betamu-config-gen) and never parses text. With "canary"
#       the verdict is inverted: ELF is a host program that links the loader
#       (the host test ecu_hostonly_check_detects proves the check can fail).
#   check_image.sh vectors ELF NM OBJDUMP
#       the production (STM32F407) image's vector table: at 0x08000000 with
#       16 + 82 entries, initial SP = __stack_top__ (top of the 128 KB SRAM),
#       reset = Reset_Handler, SysTick and CAN1 RX0/RX1/SCE at their
#       handlers, the fault record in the NOLOAD .noinit section.
#   check_image.sh size ELF SIZE FLASH_BUDGET RAM_BUDGET NM
#       prints text/data/bss (arm-none-eabi-size) and the reserved stack, and
#       fails when text + data > FLASH_BUDGET or data + bss + stack > RAM_BUDGET.
set -eu
mode=$1; elf=$2
[ -f "$elf" ] || { echo "check_image: no image $elf" >&2; exit 1; }

# callers OBJDUMP ELF "SYMBOLS": for each symbol, the functions whose code
# branches to it.
callers() {
  "$1" -d -C "$2" | awk -v list="$3" '
    BEGIN { n = split(list, h, "\n"); for (i = 1; i <= n; i++) want[h[i]] = 1 }
    /^[0-9a-f]+ <.*>:$/ { fn = $0; sub(/^[0-9a-f]+ </, "", fn); sub(/>:$/, "", fn); next }
    /\t(bl|b|b\.w|blx)\t/ {
      if (match($0, /<[^>+]+>/)) {
        t = substr($0, RSTART + 1, RLENGTH - 2)
        if (t in want && !((t, fn) in seen)) { seen[t, fn] = 1; callers[t] = callers[t] " [" fn "]" }
      }
    }
    END {
      for (t in want) if (t in callers) printf "  %s  called from:%s\n", t, callers[t]
      for (t in want) if (!(t in callers)) { rest = rest " " t; nrest++ }
      if (nrest) printf "  and %d more without a direct call (aliases, or called by the symbols above):%s\n", nrest, rest
    }'
}

case "$mode" in
doubles)
  nm=$3; objdump=$4; canary=${5:-}
  pattern='^(__aeabi_d[a-z0-9]+|__aeabi_[a-z0-9]*2d|__[a-z]*df[0-9]|__(float|fix)[a-z]*df[a-z]*|__extendsfdf2|__truncdfsf2)$'
  found=$("$nm" "$elf" | awk '{ print $NF }' | grep -E "$pattern" | sort -u || true)
  total=$("$nm" "$elf" | wc -l)
  if [ -z "$found" ]; then
    if [ -n "$canary" ]; then
      echo "ecu_no_double_helpers_detects: FAILED, no helper found in the double-precision canary"
      exit 1
    fi
    echo "ecu_no_double_helpers: OK, none of the $total symbols of $(basename "$elf") is a double-precision helper"
    exit 0
  fi
  if [ -n "$canary" ]; then
    echo "ecu_no_double_helpers_detects: OK, the check finds the canary's double-precision helpers:"
  else
    echo "ecu_no_double_helpers: FAILED, the image links double-precision helper routines:"
  fi
  callers "$objdump" "$elf" "$found"
  [ -n "$canary" ] && exit 0
  exit 1
  ;;
runtime)
  nm=$3; objdump=$4
  pattern='^(malloc|_malloc_r|calloc|_calloc_r|realloc|_realloc_r|free|_free_r|_sbrk|_sbrk_r|_Zn[wa][jm].*|_Zd[la]Pv.*|[a-z_]*printf[a-z_]*|[a-z_]*scanf[a-z_]*|fopen|fwrite|fputs|puts|getenv|_getenv_r|strto[dfl][a-z_]*|_strtod_[lr]|atof|__assert_func)$'
  found=$("$nm" "$elf" | awk '{ print $NF }' | grep -E "$pattern" | sort -u || true)
  if [ -z "$found" ]; then
    echo "ecu_no_heap_no_stdio: OK, no heap, stdio, getenv, text parsing or assert handler in $(basename "$elf")"
    exit 0
  fi
  echo "ecu_no_heap_no_stdio: FAILED, the image links run-time code the ECU must not have:"
  callers "$objdump" "$elf" "$found"
  exit 1
  ;;
hostonly)
  nm=$3; objdump=$4; canary=${5:-}
  # Mangled names: a function or object in namespace betamu::config or toml
  # (its symbols, template instances and vtables alike).
  pattern='^_Z.*(6betamu6config|N4toml)'
  found=$("$nm" "$elf" | awk '{ print $NF }' | grep -E "$pattern" | sort -u || true)
  if [ -z "$found" ]; then
    if [ -n "$canary" ]; then
      echo "ecu_hostonly_check_detects: FAILED, no loader symbol found in $(basename "$elf")"
      exit 1
    fi
    echo "ecu_no_host_config: OK, no symbol of the vehicle-file loader or toml++ in $(basename "$elf")"
    exit 0
  fi
  if [ -n "$canary" ]; then
    echo "ecu_hostonly_check_detects: OK, $(printf '%s\n' "$found" | grep -c .) loader/toml++ symbols in $(basename "$elf"), e.g."
    printf '%s\n' "$found" | grep -m1 '6betamu6config[0-9]*load_vehicle'
    exit 0
  fi
  echo "ecu_no_host_config: FAILED, the image links the host-only loader:"
  callers "$objdump" "$elf" "$found"
  exit 1
  ;;
vectors)
  nm=$3; objdump=$4
  sym() { "$nm" "$elf" | awk -v s="$1" '$3 == s { print $1 }'; }
  # The table's words, little-endian, in order.
  words=$("$objdump" -s -j .isr_vector "$elf" | awk '/^ [0-9a-f]+ / {
      for (i = 2; i <= 5 && i <= NF; i++) if (length($i) == 8 && $i ~ /^[0-9a-f]+$/)
        print substr($i,7,2) substr($i,5,2) substr($i,3,2) substr($i,1,2) }')
  n=$(printf '%s\n' "$words" | grep -c .)
  word() { printf '%s\n' "$words" | sed -n "$(( $1 + 1 ))p"; }
  status=0
  expect() {  # expect INDEX VALUE WHAT
    if [ "$(word "$1")" = "$2" ]; then echo "  vector $1 = 0x$2 ($3)";
    else echo "ecu_stm32f4_vectors: FAILED, vector $1 is 0x$(word "$1"), want 0x$2 ($3)"; status=1; fi
  }
  thumb() { printf '%08x' $(( 0x$(sym "$1") | 1 )); }
  table=$(sym kVectorTable)
  [ "$table" = "08000000" ] || { echo "ecu_stm32f4_vectors: FAILED, vector table at 0x$table, not 0x08000000"; status=1; }
  [ "$n" -eq 98 ] || { echo "ecu_stm32f4_vectors: FAILED, $n vectors, want 98 (16 + 82)"; status=1; }
  expect 0 "$(sym __stack_top__)" "initial SP = __stack_top__"
  [ "$(sym __stack_top__)" = "20020000" ] || { echo "ecu_stm32f4_vectors: FAILED, stack top not at the end of SRAM"; status=1; }
  expect 1 "$(thumb Reset_Handler)" Reset_Handler
  expect 3 "$(thumb Fault_Handler)" "HardFault -> Fault_Handler"
  expect 15 "$(thumb SysTick_Handler)" SysTick_Handler
  expect 35 "$(thumb CAN1_TX_IRQHandler)" "IRQ 19 CAN1_TX"
  expect 36 "$(thumb CAN1_RX0_IRQHandler)" "IRQ 20 CAN1_RX0"
  expect 37 "$(thumb CAN1_RX1_IRQHandler)" "IRQ 21 CAN1_RX1"
  expect 38 "$(thumb CAN1_SCE_IRQHandler)" "IRQ 22 CAN1_SCE"
  rec=$(sym betamu_fault_record)
  nstart=$(sym __noinit_start__); nend=$(sym __noinit_end__); bend=$(sym __bss_end__)
  if [ -n "$rec" ] && [ $((0x$rec)) -ge $((0x$nstart)) ] && [ $((0x$rec)) -lt $((0x$nend)) ] &&
     [ $((0x$nstart)) -ge $((0x$bend)) ]; then
    echo "  betamu_fault_record at 0x$rec (.noinit, after .bss: not zeroed at reset)"
  else
    echo "ecu_stm32f4_vectors: FAILED, betamu_fault_record at 0x$rec is not in .noinit"; status=1
  fi
  [ $status -eq 0 ] && echo "ecu_stm32f4_vectors: OK, $n vectors"
  exit $status
  ;;
size)
  size=$3; flash_budget=$4; ram_budget=$5; nm=$6
  "$size" -A "$elf" | sed -n '1,/^Total/p'
  "$size" -B "$elf"
  set -- $("$size" -B "$elf" | awk 'NR == 2 { print $1, $2, $3 }')
  text=$1; data=$2; bss=$3
  top=$("$nm" "$elf" | awk '$3 == "__stack_top__" { print $1 }')
  bottom=$("$nm" "$elf" | awk '$3 == "__stack_bottom__" { print $1 }')
  stack=$(( 0x$top - 0x$bottom ))
  flash=$((text + data)); ram=$((data + bss + stack))
  echo "ecu_image_size: flash (text + data) $flash bytes of budget $flash_budget;" \
       "RAM data $data + bss $bss + stack $stack = $ram bytes of budget $ram_budget"
  status=0
  [ "$flash" -le "$flash_budget" ] || { echo "ecu_image_size: FAILED, flash above budget"; status=1; }
  [ "$ram" -le "$ram_budget" ] || { echo "ecu_image_size: FAILED, RAM above budget"; status=1; }
  exit $status
  ;;
*)
  echo "check_image: unknown mode $mode" >&2; exit 2 ;;
esac
