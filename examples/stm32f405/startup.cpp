// SPDX-License-Identifier: Apache-2.0
// Startup code of batdeck's bare-metal STM32F405 images: vector table, reset handler (FPU on,
// .data copied, .bss zeroed, no global constructors), fault handlers that report through
// semihosting and end the emulation with a non-zero exit code.

#include <cstdint>

#include "semihosting.hpp"
#include "startup.hpp"

extern "C" {
// From stm32f405.ld
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
extern std::uint32_t __stack_top[];

[[noreturn]] void batdeck_reset_handler() noexcept;
[[noreturn]] void batdeck_fault_handler() noexcept;
void batdeck_default_handler() noexcept;
}

namespace {

using Handler = void (*)() noexcept;

struct VectorTable {
    std::uint32_t* initial_sp;
    Handler handlers[15];
};

volatile std::uint32_t& reg(std::uint32_t address) noexcept {
    return *reinterpret_cast<volatile std::uint32_t*>(address);
}

}  // namespace

// Cortex-M4 core exceptions only: the images enable no interrupt.
__attribute__((section(".isr_vector"), used)) constinit const VectorTable batdeck_vectors = {
    __stack_top,
    {
        batdeck_reset_handler,    // Reset
        batdeck_fault_handler,    // NMI
        batdeck_fault_handler,    // HardFault
        batdeck_fault_handler,    // MemManage
        batdeck_fault_handler,    // BusFault
        batdeck_fault_handler,    // UsageFault
        nullptr,                  // reserved
        nullptr,                  // reserved
        nullptr,                  // reserved
        nullptr,                  // reserved
        batdeck_default_handler,  // SVCall
        batdeck_default_handler,  // DebugMonitor
        nullptr,                  // reserved
        batdeck_default_handler,  // PendSV
        batdeck_default_handler,  // SysTick
    },
};

extern "C" void batdeck_reset_handler() noexcept {
    // The FPU stays off after reset, as on the real chip: grant full access to CP10 and CP11
    // before the first floating-point instruction.
    reg(0xE000ED88U) = reg(0xE000ED88U) | (0xFU << 20U);  // SCB->CPACR
    __asm__ volatile("dsb\n\tisb" ::: "memory");

    const std::uint32_t* src = __data_load;
    for (std::uint32_t* dst = __data_start; dst < __data_end;) { *dst++ = *src++; }
    for (std::uint32_t* dst = __bss_start; dst < __bss_end;) { *dst++ = 0U; }

    // No __libc_init_array: global constructors never run on the Crazyflie either (the linker
    // script refuses an image that has any).
    const int status = batdeck_image_main();
    batdeck::image::semihosting::exit(status);
}

extern "C" void batdeck_fault_handler() noexcept {
    using batdeck::image::Line;
    Line line;
    line.str("batdeck image: fault, ICSR ")
        .hex(reg(0xE000ED04U))
        .str(" CFSR ")
        .hex(reg(0xE000ED28U))
        .str(" HFSR ")
        .hex(reg(0xE000ED2CU))
        .str(" BFAR ")
        .hex(reg(0xE000ED38U));
    line.print();
    batdeck::image::semihosting::exit(90);
}

extern "C" void batdeck_default_handler() noexcept {}
