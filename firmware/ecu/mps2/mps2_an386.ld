/* betamu ECU image for the Arm MPS2 AN386 (Cortex-M4F) as QEMU models it:
 *   0x00000000  4 MB  code memory, used as flash (vector table at 0)
 *   0x20000000  4 MB  SRAM
 * The stack sits at the top of RAM (grows down, BETAMU_STACK_SIZE bytes
 * reserved and painted at reset so peak use can be measured). There is no
 * heap: nothing in the image may call malloc.
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

BETAMU_STACK_SIZE = 0x8000;   /* 32 KB */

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
  end = __bss_end__;   /* newlib's _sbrk expects it; no heap is used */

  __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
  __stack_bottom__ = __stack_top__ - BETAMU_STACK_SIZE;
  ASSERT(__bss_end__ <= __stack_bottom__, "RAM overflow: .data + .bss collide with the stack")
}
