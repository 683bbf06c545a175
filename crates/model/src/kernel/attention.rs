//! Attention of a step's queries over the keys and values in the cache: portable and AVX2.

use crate::rows::{dot, softmax_row};

/// One layer's cached keys and values ([token][d] each), as attention reads them.
pub(super) struct Context<'a> {
    pub(super) keys: &'a [f32],
    pub(super) values: &'a [f32],
    pub(super) d: usize,
    pub(super) n_heads: usize,
}

/// Attention's work buffers: one score per cached token, one scaled query head.
#[derive(Clone, Default)]
pub(super) struct AttnScratch {
    pub(super) scores: Vec<f32>,
    pub(super) query: Vec<f32>,
}

/// Attention of the query rows in `qkv` ([row][q | k | v], 3d each) over every cached token,
/// heads side by side; writes [row][d] into `out`. `scores(q, keys, head_start, out)` writes
/// the product of the (scaled) query head with each key's head; `mix(p, values, head_start, out)`
/// adds each value's head weighted by `p` to `out` (zeroed), token by token.
#[inline(always)]
pub(super) fn attend_body(
    c: &Context,
    qkv: &[f32],
    w: &mut AttnScratch,
    out: &mut [f32],
    scores: impl Fn(&[f32], &[f32], usize, &mut [f32]),
    mix: impl Fn(&[f32], &[f32], usize, &mut [f32]),
) {
    let (d, dh) = (c.d, c.d / c.n_heads);
    let scale = 1.0 / (dh as f32).sqrt();
    w.scores.resize(c.keys.len() / d, 0.0);
    out.fill(0.0);
    for (row, o) in qkv.chunks_exact(3 * d).zip(out.chunks_exact_mut(d)) {
        for h in 0..c.n_heads {
            let head = h * dh..(h + 1) * dh;
            // As the full pass: q is scaled before the products.
            w.query.clear();
            w.query.extend(row[head.clone()].iter().map(|v| v * scale));
            scores(&w.query, c.keys, h * dh, &mut w.scores);
            softmax_row(&mut w.scores);
            mix(&w.scores, c.values, h * dh, &mut o[head]);
        }
    }
}

/// `attend_body`'s products, one key at a time.
#[inline(always)]
pub(super) fn scores_portable(q: &[f32], keys: &[f32], at: usize, out: &mut [f32], d: usize) {
    for (sc, k) in out.iter_mut().zip(keys.chunks_exact(d)) {
        *sc = dot(q, &k[at..at + q.len()]);
    }
}

/// `attend_body`'s weighted sum, one value at a time.
#[inline(always)]
pub(super) fn mix_portable(p: &[f32], values: &[f32], at: usize, out: &mut [f32], d: usize) {
    let dh = out.len();
    for (&p, v) in p.iter().zip(values.chunks_exact(d)) {
        for (x, &vv) in out.iter_mut().zip(&v[at..at + dh]) {
            *x += p * vv;
        }
    }
}

/// `scores_portable` for heads of a multiple of 8 values, eight keys at a time: each key's
/// eight partial sums as in `fused::dot`, then the eight keys' pairwise reductions together
/// (the same additions in the same order, so the same bits).
///
/// # Safety
/// The CPU must have AVX2; `q.len()` must be a multiple of 8 and `keys` whole rows of `d` with
/// `at + q.len() ≤ d`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn scores_avx2(q: &[f32], keys: &[f32], at: usize, out: &mut [f32], d: usize) {
    use std::arch::x86_64::*;
    let n = out.len().min(keys.len() / d);
    let dh = q.len();
    let mut t = 0;
    while t + 8 <= n {
        let mut acc = [_mm256_setzero_ps(); 8];
        let base = keys.as_ptr().add(t * d + at);
        for i in (0..dh).step_by(8) {
            let x = _mm256_loadu_ps(q.as_ptr().add(i));
            for (j, a) in acc.iter_mut().enumerate() {
                *a = _mm256_add_ps(*a, _mm256_mul_ps(x, _mm256_loadu_ps(base.add(j * d + i))));
            }
        }
        // Per key [a0+a4, a1+a5, a2+a6, a3+a7], two keys per register.
        let pair = |a: __m256, b: __m256| {
            _mm256_add_ps(_mm256_permute2f128_ps::<0x20>(a, b), _mm256_permute2f128_ps::<0x31>(a, b))
        };
        let (p01, p23, p45, p67) =
            (pair(acc[0], acc[1]), pair(acc[2], acc[3]), pair(acc[4], acc[5]), pair(acc[6], acc[7]));
        // (a0+a4)+(a1+a5) and (a2+a6)+(a3+a7), then their sum: keys in the order 0 2 4 6 1 3 5 7.
        let s = _mm256_hadd_ps(_mm256_hadd_ps(p01, p23), _mm256_hadd_ps(p45, p67));
        let s = _mm256_permutevar8x32_ps(s, _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
        _mm256_storeu_ps(out.as_mut_ptr().add(t), s);
        t += 8;
    }
    for (sc, k) in out[t..n].iter_mut().zip(keys[t * d..].chunks_exact(d)) {
        *sc = dot_avx2(q, &k[at..at + dh]);
    }
}

/// `mix_portable` for heads of 8 to 64 values in multiples of 8: the head's sums stay in
/// registers across all the values (the same products and additions in the same order).
///
/// # Safety
/// The CPU must have AVX2; `out.len()` must be a multiple of 8 no larger than 64, and `values`
/// whole rows of `d` with `at + out.len() ≤ d`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn mix_avx2(p: &[f32], values: &[f32], at: usize, out: &mut [f32], d: usize) {
    use std::arch::x86_64::*;
    let vectors = out.len() / 8;
    let mut acc = [_mm256_setzero_ps(); 8];
    for (j, a) in acc.iter_mut().enumerate().take(vectors) {
        *a = _mm256_loadu_ps(out.as_ptr().add(8 * j));
    }
    let n = p.len().min(values.len() / d);
    for (t, &pt) in p[..n].iter().enumerate() {
        let pv = _mm256_set1_ps(pt);
        let v = values.as_ptr().add(t * d + at);
        for (j, a) in acc.iter_mut().enumerate().take(vectors) {
            *a = _mm256_add_ps(*a, _mm256_mul_ps(pv, _mm256_loadu_ps(v.add(8 * j))));
        }
    }
    for (j, a) in acc.iter().enumerate().take(vectors) {
        _mm256_storeu_ps(out.as_mut_ptr().add(8 * j), *a);
    }
}

/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn attend_avx2(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    let d = c.d;
    let dh = d / c.n_heads;
    let vector_heads = dh.is_multiple_of(8);
    attend_body(
        c,
        qkv,
        w,
        out,
        // SAFETY (both): the CPU has AVX2 (this function's contract); the heads' sizes are
        // checked here, `attend_body` passes whole cache rows and heads inside them.
        |q, keys, at, s| {
            if vector_heads {
                unsafe { scores_avx2(q, keys, at, s, d) }
            } else {
                scores_portable(q, keys, at, s, d)
            }
        },
        |p, values, at, o| {
            if vector_heads && dh <= 64 {
                unsafe { mix_avx2(p, values, at, o, d) }
            } else {
                mix_portable(p, values, at, o, d)
            }
        },
    )
}

/// `fused::dot` with explicit AVX2 (the compiler's version of that loop shuffles lanes through
/// 128-bit registers): the same eight partial sums, the same pairwise reduction.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn dot_avx2(a: &[f32], b: &[f32]) -> f32 {
    use std::arch::x86_64::*;
    let n = a.len().min(b.len());
    let mut acc = _mm256_setzero_ps();
    let mut i = 0;
    while i + 8 <= n {
        let x = _mm256_loadu_ps(a.as_ptr().add(i));
        let y = _mm256_loadu_ps(b.as_ptr().add(i));
        acc = _mm256_add_ps(acc, _mm256_mul_ps(x, y));
        i += 8;
    }
    // [a0+a4, a1+a5, a2+a6, a3+a7], then (a0+a4)+(a1+a5) and (a2+a6)+(a3+a7), then their sum.
    let t = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps::<1>(acc));
    let t = _mm_hadd_ps(t, t);
    let t = _mm_hadd_ps(t, t);
    let mut s = _mm_cvtss_f32(t);
    while i < n {
        s += a[i] * b[i];
        i += 1;
    }
    s
}

/// `attend_body`, vectorised where the CPU allows; the sums are the same in either case.
pub(super) fn attend(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above); the body is safe Rust.
        return unsafe { attend_avx2(c, qkv, w, out) };
    }
    attend_portable(c, qkv, w, out)
}

pub(super) fn attend_portable(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    let d = c.d;
    attend_body(
        c,
        qkv,
        w,
        out,
        |q, keys, at, s| scores_portable(q, keys, at, s, d),
        |p, values, at, o| mix_portable(p, values, at, o, d),
    )
}
