/* Linker script of batdeck's bare-metal STM32F405 images (QEMU -M netduinoplus2, Crazyflie MCU).
 *
 * Flash 1 MiB at 0x08000000 (QEMU aliases it at 0, so the vector table is found at reset), SRAM
 * 128 KiB at 0x20000000 (QEMU 7.2 models no CCM). The stack grows down from the end of SRAM to
 * the end of .bss; `__stack_limit` marks its lowest word (the images paint the stack from there to
 * measure their worst stack depth).
 *
 * Global constructors are never run (the Crazyflie firmware does not call __libc_init_array
 * either): an image that needs one fails to link instead of running with an unconstructed object.
 */
ENTRY(batdeck_reset_handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

__stack_top = ORIGIN(RAM) + LENGTH(RAM);
__stack_min_size = 16K;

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
        *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .init_array : ALIGN(4)
    {
        __batdeck_ctors_start = .;
        KEEP(*(.preinit_array*))
        KEEP(*(.init_array*))
        KEEP(*(.ctors*))
        __batdeck_ctors_end = .;
    } > FLASH

    .data : ALIGN(4)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM

    __stack_limit = __bss_end;

    /DISCARD/ : { *(.fini_array*) *(.dtors*) }
}

PROVIDE(__batdeck_allow_ctors = 0);  /* only the symbol-check self-test image sets it */
ASSERT(__batdeck_allow_ctors != 0 || __batdeck_ctors_end == __batdeck_ctors_start,
       "batdeck image: global constructors are not run on this target (nor on the Crazyflie); construct objects inside main")
ASSERT(__stack_top - __stack_limit >= __stack_min_size, "batdeck image: less than 16 KiB left for the stack")
