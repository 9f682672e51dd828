// SPDX-License-Identifier: Apache-2.0
// A deliberately bad image for the self-test of the symbol check (m4.symbols.selftest.flags_bad):
// heap, operator new/delete, a guarded local static, an exception, RTTI and double arithmetic.
// Compiled with -fexceptions -frtti (on purpose, this file only). Built, never run.

#include <cstdlib>
#include <typeinfo>

namespace {

volatile double scale = 1.5;
volatile float input = 2.0F;
volatile int choice = 0;

struct Base {
    virtual ~Base() = default;
    virtual int value() const { return 1; }
};
struct Derived : Base {
    int value() const override { return 2; }
};

int counter() {
    static int start = choice + 1;  // guarded local static: __cxa_guard_acquire
    return start++;
}

}  // namespace

extern "C" int batdeck_image_main() {
    void* block = std::malloc(16);                          // heap: malloc, _sbrk
    int* boxed = new int(3);                                // operator new
    const double x = static_cast<double>(input) * scale;    // __aeabi_f2d, __aeabi_dmul
    int result = static_cast<int>(x) + *boxed + counter();  // __aeabi_d2iz
    Derived d;
    Base& b = d;
    if (typeid(b) == typeid(Derived)) { ++result; }  // RTTI: _ZTI*, _ZTS*
    try {
        if (choice == 0) { throw result; }  // __cxa_throw, _Unwind_*, __gxx_personality_v0
    } catch (int e) { result += e; }
    delete boxed;
    std::free(block);
    return result + dynamic_cast<Derived*>(&b)->value();
}
