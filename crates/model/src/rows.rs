//! Row functions shared by the fused training operations (`fused`) and the inference kernel
//! (`kernel`), so training and closed-loop steps compute the same activations: `exp`, GELU,
//! softmax over a row, `dot`. Plain Rust the compiler vectorises; on x86-64 with AVX2 each is
//! compiled a second time for it and picked at run time (`vectorised!`). Neither copy uses fused
//! multiply-add and every sum runs over the same eight partial sums, so both give bit-identical
//! results.

/// `e^x` to about one ulp (Cephes' single-precision polynomial after a Cody–Waite reduction),
/// branch-free so loops over it vectorise. Exactly 0 below −87 (where `e^x` leaves the normal
/// range), `e^88` above 88 (only non-positive arguments occur here), NaN for NaN.
#[inline(always)]
pub(crate) fn exp(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5·2²³: adding it rounds to an integer
    const LN2_HI: f32 = 0.693_359_4; // few mantissa bits: n·LN2_HI is exact
    const LN2_LO: f32 = -2.121_944_4e-4;
    let xc = x.clamp(-87.0, 88.0); // NaN stays NaN
    let t = xc * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    let p = (((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 0.166_666_65)
        * r
        + 0.5)
        * (r * r)
        + r
        + 1.0;
    // n sits in the low mantissa bits of t; build 2ⁿ from it.
    let n_int = (t.to_bits() as i32).wrapping_sub(0x4B40_0000);
    let scale = f32::from_bits((n_int.wrapping_add(127) << 23) as u32);
    if x < -87.0 {
        0.0
    } else {
        p * scale
    }
}

/// `(1 + erf(x/√2), e^{−x²/2})`: GELU's doubled normal CDF and its unnormalised density.
/// erfc by Abramowitz & Stegun 7.1.26 (absolute error ≤ 1.5e-7), evaluated on |x| so the negative
/// side keeps its small values.
#[inline(always)]
pub(crate) fn gelu_parts(x: f32) -> (f32, f32) {
    const P: f32 = 0.327_591_1;
    const A: [f32; 5] = [0.254_829_6, -0.284_496_74, 1.421_413_8, -1.453_152, 1.061_405_4];
    let u = x * std::f32::consts::FRAC_1_SQRT_2;
    let a = if u < 0.0 { -u } else { u };
    let t = 1.0 / (1.0 + P * a);
    let e = exp(-(u * u));
    let q = t * (A[0] + t * (A[1] + t * (A[2] + t * (A[3] + t * A[4])))) * e;
    (if u >= 0.0 { 2.0 - q } else { q }, e)
}

/// 1/√(2π).
const FRAC_1_SQRT_2PI: f32 = 0.398_942_3;

/// Sum of `a[i]·b[i]` over eight partial sums, added pairwise at the end.
#[inline(always)]
pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for j in 0..8 {
            acc[j] += x[j] * y[j];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Softmax of one row in place.
#[inline(always)]
pub(crate) fn softmax_row(row: &mut [f32]) {
    let mut m = [f32::NEG_INFINITY; 8];
    let chunks = row.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            m[j] = if c[j] > m[j] { c[j] } else { m[j] };
        }
    }
    let mut max = f32::NEG_INFINITY;
    for &v in m.iter().chain(rest) {
        max = if v > max { v } else { max };
    }
    // Separate passes: each is a plain element-wise loop the compiler vectorises.
    for v in row.iter_mut() {
        *v = exp(*v - max);
    }
    let mut acc = [0.0f32; 8];
    let chunks = row.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            acc[j] += c[j];
        }
    }
    let mut sum = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for &v in rest {
        sum += v;
    }
    for v in row.iter_mut() {
        *v /= sum;
    }
}

#[inline(always)]
pub(crate) fn gelu_in_place_body(x: &mut [f32]) {
    for v in x {
        let (c, _) = gelu_parts(*v);
        *v = 0.5 * *v * c;
    }
}

#[inline(always)]
pub(crate) fn add_rows(x: &[f32], bias: &[f32], out: &mut [f32]) {
    for ((o, &a), &b) in out.iter_mut().zip(x).zip(bias) {
        *o = a + b;
    }
}

#[inline(always)]
pub(crate) fn softmax_rows_body(x: &[f32], bias: &[f32], cols: usize, out: &mut [f32]) {
    // Row r of every [S_q, S_k] matrix gets row (r mod S_q) of the bias.
    for (o, xs) in out.chunks_exact_mut(bias.len()).zip(x.chunks_exact(bias.len())) {
        add_rows(xs, bias, o);
        for row in o.chunks_exact_mut(cols) {
            softmax_row(row);
        }
    }
}

#[inline(always)]
pub(crate) fn softmax_grad_body(y: &[f32], g: &[f32], cols: usize, out: &mut [f32]) {
    for ((o, y), g) in out.chunks_exact_mut(cols).zip(y.chunks_exact(cols)).zip(g.chunks_exact(cols)) {
        let d = dot(y, g);
        for ((o, &y), &g) in o.iter_mut().zip(y).zip(g) {
            *o = y * (g - d);
        }
    }
}

#[inline(always)]
pub(crate) fn gelu_body(x: &[f32], out: &mut [f32]) {
    for (o, &v) in out.iter_mut().zip(x) {
        let (c, _) = gelu_parts(v);
        *o = 0.5 * v * c;
    }
}

#[inline(always)]
pub(crate) fn gelu_grad_body(x: &[f32], g: &[f32], out: &mut [f32]) {
    for ((o, &v), &g) in out.iter_mut().zip(x).zip(g) {
        let (c, e) = gelu_parts(v);
        *o = g * (0.5 * c + v * e * FRAC_1_SQRT_2PI);
    }
}

/// Counter-based dropout mask: element `i` is kept when a 32-bit hash of (`seed`, `i`)
/// (MurmurHash3's finaliser) falls below `keep`·2²⁴ in its top 24 bits; kept elements are scaled
/// by `scale`. The same seed gives the same mask, for the forward pass and its backward.
#[inline(always)]
pub(crate) fn dropout_body(x: &[f32], threshold: u32, scale: f32, seed: u64, out: &mut [f32]) {
    let (lo, hi) = (seed as u32, (seed >> 32) as u32);
    for (i, (o, &v)) in out.iter_mut().zip(x).enumerate() {
        let mut h = (i as u32).wrapping_mul(0x9E37_79B9) ^ lo;
        h = h.wrapping_add(hi);
        h ^= h >> 16;
        h = h.wrapping_mul(0x85EB_CA6B);
        h ^= h >> 13;
        h = h.wrapping_mul(0xC2B2_AE35);
        h ^= h >> 16;
        *o = if (h >> 8) < threshold { v * scale } else { 0.0 };
    }
}

/// A row function compiled twice, for AVX2 and portable, picked at run time.
macro_rules! vectorised {
    ($(#[$m:meta])* $name:ident => $body:ident ($($arg:ident: $ty:ty),*)) => {
        $(#[$m])*
        pub(crate) fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                // SAFETY: the CPU has AVX2 (checked just above); the body is safe Rust.
                return unsafe { avx2($($arg),*) };
            }
            $body($($arg),*)
        }
    };
}

vectorised!(
    /// Softmax over rows of `cols` of `x + bias`, `bias` ([S_q, cols]) repeating every S_q rows.
    softmax_rows => softmax_rows_body(x: &[f32], bias: &[f32], cols: usize, out: &mut [f32])
);
vectorised!(
    /// Softmax's backward from its output `y`: `y ⊙ (g − Σ g ⊙ y)` per row of `cols`.
    softmax_grad => softmax_grad_body(y: &[f32], g: &[f32], cols: usize, out: &mut [f32])
);
vectorised!(
    /// GELU of every element.
    gelu_slice => gelu_body(x: &[f32], out: &mut [f32])
);
vectorised!(
    /// Dropout with the mask of `seed` (see `dropout_body`).
    dropout_slice => dropout_body(x: &[f32], threshold: u32, scale: f32, seed: u64, out: &mut [f32])
);
vectorised!(
    /// GELU of every element, in place.
    gelu_in_place => gelu_in_place_body(x: &mut [f32])
);
vectorised!(
    /// GELU's backward: `g ⊙ GELU'(x)`.
    gelu_grad => gelu_grad_body(x: &[f32], g: &[f32], out: &mut [f32])
);
