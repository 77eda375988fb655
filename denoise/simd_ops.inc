// denoise/simd.h's operations on its vectors: included by simd.h in mcnr::simd, and by each
// instruction set's region in a `simd` namespace of its own that also sees mcnr::simd's types
// (denoise/isa_builds.inc). Not a header: no include guard, no includes.

[[gnu::always_inline]] inline Floats load(const float* p) {
    Floats v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline Ints loadInts(const uint32_t* p) {
    Ints v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline void store(float* p, Floats v) {
    std::memcpy(p, &v, sizeof v);
}
[[gnu::always_inline]] inline Floats broadcast(float x) {
    return Floats{} + x;
}
[[gnu::always_inline]] inline Floats select(Mask m, Floats a, Floats b) {
    return m ? a : b;
}
[[gnu::always_inline]] inline Ints select(Mask m, Ints a, Ints b) {
    return m ? a : b;
}
[[gnu::always_inline]] inline Floats min(Floats a, Floats b) {
    return a < b ? a : b;
}
[[gnu::always_inline]] inline Floats max(Floats a, Floats b) {
    return a > b ? a : b;
}
[[gnu::always_inline]] inline Floats abs(Floats a) {
    return a < 0.0f ? -a : a;
}
[[gnu::always_inline]] inline Floats sqrt(Floats a) {
    Floats r;
    for (int l = 0; l < kLanes; ++l) r[l] = __builtin_sqrtf(a[l]);  // one vsqrtps
    return r;
}
// For |a| < 2^31.
[[gnu::always_inline]] inline Floats floor(Floats a) {
    const Floats t = __builtin_convertvector(__builtin_convertvector(a, Ints), Floats);
    return t > a ? t - 1.0f : t;
}
[[gnu::always_inline]] inline bool any(Mask m) {
    Ints folded = m;
    int32_t r = 0;
    for (int l = 0; l < kLanes; ++l) r |= folded[l];
    return r != 0;
}

// exp(-x) for x >= 0 (+inf included), to about 1e-4: 2^t as 2^floor(t) (the exponent bits)
// times a cubic in the fraction. Edge-stopping weights need a smooth fall, not libm's last bit.
[[gnu::always_inline]] inline Floats negativeExp(Floats x) {
    const Floats t = max(x * -1.44269504f, broadcast(-126.0f));
    const Floats whole = floor(t), fraction = t - whole;
    const Floats power =
        1.0f + fraction * (0.695556856f + fraction * (0.226173572f + fraction * 0.0781455737f));
    const Ints bits = __builtin_convertvector(whole + 127.0f, Ints) << 23;
    Floats scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return scale * power;
}
