// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Static storage for one object that is constructed later, at run time.
///
/// The Crazyflie firmware never runs global constructors, and a function-local `static`
/// object with a constructor pulls in `__cxa_guard_*` (and with it the exception runtime). A
/// `constinit StaticSlot<T>` is zero-filled static storage (.bss: counted by the linker,
/// not by the task stack) that `emplace` constructs in place, once, from `appMain`.
/// The object is never destroyed: appMain does not return.

#include <cstddef>
#include <new>
#include <utility>

namespace batdeck_cf {

template <class T>
class StaticSlot {
public:
    constexpr StaticSlot() noexcept = default;
    StaticSlot(const StaticSlot&) = delete;
    StaticSlot& operator=(const StaticSlot&) = delete;

    /// Constructs the object (the first call only) and returns it.
    template <class... Args>
    T& emplace(Args&&... args) noexcept {
        if (object_ == nullptr) {
            object_ = ::new (static_cast<void*>(storage_)) T(std::forward<Args>(args)...);
        }
        return *object_;
    }

    [[nodiscard]] T* get() const noexcept { return object_; }

    static constexpr std::size_t size_bytes = sizeof(T);

private:
    alignas(T) unsigned char storage_[sizeof(T)]{};
    T* object_ = nullptr;
};

}  // namespace batdeck_cf
