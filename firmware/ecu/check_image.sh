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
