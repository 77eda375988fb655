// A vector whose elements resize() leaves uninitialised, for planes that a stage writes
// wherever it will read them (every float, or the blocks of a BlockMask) rather than after a
// pass of zeros (the spatial stage's planes: about 340 MB a 1080p push).
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace mcnr {

template <class T>
struct UninitialisedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitialisedAllocator<U>;
    };
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T>
using UninitialisedVector = std::vector<T, UninitialisedAllocator<T>>;

}  // namespace mcnr
