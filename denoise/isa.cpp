#include "isa.h"

#include <atomic>
#include <stdexcept>

namespace mcnr {
namespace {

Isa widestIsa() {
    static const Isa isa = [] {
#if defined(__x86_64__) && !defined(__clang__)
        __builtin_cpu_init();
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
            __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
            return Isa::Avx512;
        // (every processor with these has F16C too)
        if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
            __builtin_cpu_supports("bmi2"))
            return Isa::Avx2;
#endif
        return Isa::Plain;
    }();
    return isa;
}

std::atomic<int> forced{-1};

}  // namespace

Isa processorIsa() {
    const int f = forced.load(std::memory_order_relaxed);
    return f < 0 ? widestIsa() : Isa(f);
}

bool processorRuns(Isa isa) {
    return int(isa) <= int(widestIsa());
}

void forceIsa(std::optional<Isa> isa) {
    if (isa && !processorRuns(*isa))
        throw std::invalid_argument("forceIsa: this processor cannot run that build");
    forced.store(isa ? int(*isa) : -1, std::memory_order_relaxed);
}

}  // namespace mcnr
