#include "denoise/half.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace mcnr::half {
namespace {

#if defined(__x86_64__)
// Every processor with AVX2 has F16C (which clang 14's __builtin_cpu_supports cannot name).
bool hasF16c() {
    static const bool f16c = __builtin_cpu_supports("avx2");
    return f16c;
}

__attribute__((target("avx,f16c"))) void fromFloatsF16c(const float* in, uint16_t* out, size_t n) {
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                         _mm256_cvtps_ph(_mm256_loadu_ps(in + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; ++i) out[i] = fromFloat(in[i]);
}

__attribute__((target("avx,f16c"))) void toFloatsF16c(const uint16_t* in, float* out, size_t n) {
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm256_storeu_ps(
            out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
    for (; i < n; ++i) out[i] = toFloat(in[i]);
}
#endif

}  // namespace

void fromFloats(const float* in, uint16_t* out, size_t n) {
#if defined(__x86_64__)
    if (hasF16c()) return fromFloatsF16c(in, out, n);
#endif
    for (size_t i = 0; i < n; ++i) out[i] = fromFloat(in[i]);
}

void toFloats(const uint16_t* in, float* out, size_t n) {
#if defined(__x86_64__)
    if (hasF16c()) return toFloatsF16c(in, out, n);
#endif
    for (size_t i = 0; i < n; ++i) out[i] = toFloat(in[i]);
}

}  // namespace mcnr::half
