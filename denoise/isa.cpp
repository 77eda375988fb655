#include "isa.h"

namespace mcnr {

Isa processorIsa() {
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

}  // namespace mcnr
