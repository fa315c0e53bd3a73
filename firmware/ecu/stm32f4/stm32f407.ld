/* betamu PRODUCTION image for the STM32F407 (Cortex-M4F, 168 MHz):
 *   0x08000000  1 MB   flash (vector table at its start: the boot address)
 *   0x20000000  128 KB SRAM (SRAM1 112 KB + SRAM2 16 KB, contiguous)
 *   0x10000000  64 KB  CCM data RAM (core only, no DMA)
 * .data/.bss in SRAM, then the fault record in a NOLOAD section the start-up
 * code never touches (SRAM keeps its contents over a reset), the stack at the
 * top of SRAM (BETAMU_STACK_SIZE, painted at reset). CCM is unused (and QEMU's
 * STM32F405 model has none, so keeping the record out of it lets the image
 * boot there). No heap.
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

BETAMU_STACK_SIZE = 0x4000;   /* 16 KB */

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  .noinit (NOLOAD) : ALIGN(4)
  {
    __noinit_start__ = .;
    KEEP(*(.noinit .noinit.*))
    __noinit_end__ = .;
  } > RAM

  __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
  __stack_bottom__ = __stack_top__ - BETAMU_STACK_SIZE;
  ASSERT(__noinit_end__ <= __stack_bottom__, "RAM overflow: .data + .bss + .noinit collide with the stack")
  ASSERT(__data_load__ + (__data_end__ - __data_start__) <= ORIGIN(FLASH) + LENGTH(FLASH), "flash overflow")
}
