// The instruction sets the vectorised kernels are built for (AVX-512, AVX2 with FMA, plain
// x86-64) and the one this processor runs, chosen once, so that the pixels do not depend on the
// thread count (the builds may differ from each other by rounding).
//
// A kernel is written once, over denoise/simd.h's vectors, in a file of its own that
// denoise/isa_builds.inc includes three times, in namespaces avx512, avx2 and plain, each
// within a GCC target region; MCNR_ISA_DISPATCH(name) then defines `name(args...)`, which runs
// this processor's build. The kernel's text must be inside the region: with target_clones, or
// an always-inlined body outside the region, GCC 12 built float comparisons and selects of the
// AVX-512 build lane by lane (an extract, a test and a branch per lane), half of the noise
// estimate's instructions. clang (the sanitizer build) ignores the regions: all three are plain.
#pragma once

#include <optional>

namespace mcnr {

enum class Isa { Plain, Avx2, Avx512 };

// The build the kernels run: the widest this processor has, unless a test forced another.
Isa processorIsa();
// Whether this processor can run `isa`'s build.
bool processorRuns(Isa isa);
// Tests: run `isa`'s builds from now on (it must be one the processor runs), or the
// processor's widest again (nullopt). Not while a kernel runs.
void forceIsa(std::optional<Isa> isa);

}  // namespace mcnr

#if defined(__GNUC__) && !defined(__clang__)
#define MCNR_TARGET_REGION(isa) _Pragma("GCC push_options") _Pragma(isa)
#define MCNR_END_TARGET_REGION _Pragma("GCC pop_options")
#else
#define MCNR_TARGET_REGION(isa)
#define MCNR_END_TARGET_REGION
#endif

#define MCNR_ISA_DISPATCH(name)                              \
    template <class... A>                                    \
    void name(A&&... a) {                                    \
        switch (::mcnr::processorIsa()) {                    \
            case ::mcnr::Isa::Avx512:                        \
                return avx512::name(static_cast<A&&>(a)...); \
            case ::mcnr::Isa::Avx2:                          \
                return avx2::name(static_cast<A&&>(a)...);   \
            case ::mcnr::Isa::Plain:                         \
                break;                                       \
        }                                                    \
        plain::name(static_cast<A&&>(a)...);                 \
    }
