//! The policy's incremental forward pass on plain `f32` arrays, for closed-loop control.
//!
//! A control step feeds one time step's block of tokens (state, tactile, and image features when
//! the model has them) through the transformer, attending to the keys and values of every earlier
//! token, kept in a [`KvCache`]. burn's tensors cost a few microseconds of bookkeeping per
//! operation, and a batch-1 step is hundreds of small operations; here a step is a handful of
//! loops over the weights, which are read once per step whatever the number of tokens.
//!
//! The arithmetic is the network's ([`TacStyleNet`]'s full block-causal pass, which the tests
//! check this against): pre-norm layers, exact (erf) GELU, LayerNorm ε = 1e-5, the same
//! sinusoidal time embedding. Sums run in a fixed order with no fused multiply-add, so the
//! vectorised and the portable loops give bit-identical results.

use burn::module::Param;
use burn::nn::{LayerNorm, Linear};
use burn::tensor::Tensor;

use crate::fused::{dot, gelu_in_place, softmax_row};
use crate::net::{time_row, Block, InputMlp, TacStyleNet};
use crate::ModelError;

/// burn's `LayerNormConfig` default, which the network uses.
const LN_EPS: f32 = 1e-5;

/// A parameter's values; a NaN or infinite one is an error (a corrupt checkpoint), never a
/// silent wrong action (8-bit packing would otherwise turn it into a finite weight).
fn values<const D: usize>(p: &Param<Tensor<D>>, what: &str) -> Result<Vec<f32>, ModelError> {
    let v = p.val().into_data().try_to_vec::<f32>().map_err(|e| ModelError::Checkpoint(format!("{what}: {e:?}")))?;
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ModelError::Checkpoint(format!("{what}: parameter value {i} is {}", v[i]))),
        None => Ok(v),
    }
}

/// Output columns per packed panel: four AVX2 or two AVX-512 registers per token row.
const PANEL: usize = 32;

/// How the kernel stores the weights of its matrix products (biases, norms and embeddings stay
/// `f32`; every sum is `f32` whatever the storage).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WeightPrecision {
    /// The trained weights as they are.
    #[default]
    F32,
    /// Rounded to IEEE half precision (11 significant bits): half the bytes a step streams, at a
    /// relative error of at most 2⁻¹¹ per weight. Its products accumulate with fused
    /// multiply-adds (software ones, slow, on a CPU without FMA).
    F16,
    /// Symmetric 8-bit integers with one scale per output column (the column's largest |w| maps
    /// to 127): a quarter of the bytes, an absolute error of at most half a step (max|w|/254)
    /// per weight. The integer sums accumulate in `f32` with fused multiply-adds, then
    /// `bias + scale · sum`.
    I8,
}

impl std::str::FromStr for WeightPrecision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "f32" => Ok(Self::F32),
            "f16" => Ok(Self::F16),
            "i8" => Ok(Self::I8),
            other => Err(format!("weight precision `{other}`: expected f32, f16 or i8")),
        }
    }
}

impl std::fmt::Display for WeightPrecision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::F32 => "f32",
            Self::F16 => "f16",
            Self::I8 => "i8",
        })
    }
}

/// Packed weights in one of the precisions ([panel][in][PANEL], zero-padded).
enum Packed {
    F32(Vec<f32>),
    /// IEEE half-precision bit patterns.
    F16(Vec<u16>),
    /// Integers; `Dense::scale` holds each column's step.
    I8(Vec<i8>),
}

/// A weight element the portable products read, and how its products accumulate: `f32` weights
/// as a product then a sum (the default kernel's sums do not depend on the CPU having FMA), the
/// others fused (`mul_add`, as their vectorised paths, which require FMA). `SCALED` weights sum
/// from zero and finish as `bias + scale · sum`; the others start from the bias.
trait Weight: Copy {
    const SCALED: bool = false;
    fn accumulate(self, acc: f32, x: f32) -> f32;
}

impl Weight for f32 {
    #[inline(always)]
    fn accumulate(self, acc: f32, x: f32) -> f32 {
        acc + x * self
    }
}

impl Weight for u16 {
    #[inline(always)]
    fn accumulate(self, acc: f32, x: f32) -> f32 {
        x.mul_add(half::f16::from_bits(self).to_f32(), acc)
    }
}

impl Weight for i8 {
    const SCALED: bool = true;
    #[inline(always)]
    fn accumulate(self, acc: f32, x: f32) -> f32 {
        x.mul_add(self as f32, acc)
    }
}

/// x·W + b, with burn's `Linear` weight [in][out] repacked into panels of `PANEL` output columns
/// ([panel][in][PANEL], zero-padded), so that a step streams the weights once, contiguously,
/// while the partial sums of up to three token rows stay in registers.
struct Dense {
    packed: Packed,
    /// The bias, zero-padded to whole panels.
    b: Vec<f32>,
    /// Per-column steps of `I8` weights (zero-padded); empty otherwise.
    scale: Vec<f32>,
    n_in: usize,
    n_out: usize,
    /// The widest products this CPU runs for `packed`, chosen once when packing.
    isa: Isa,
}

impl Dense {
    fn from(l: &Linear, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        let [n_in, n_out] = l.weight.val().dims();
        let w = values(&l.weight, what)?;
        let b = match &l.bias {
            Some(b) => values(b, what)?,
            None => vec![0.0; n_out],
        };
        Ok(Self::pack(&w, b, n_in, n_out, precision))
    }

    fn panels(&self) -> usize {
        self.n_out.div_ceil(PANEL)
    }

    /// From W [in][out] and the bias.
    fn pack(w: &[f32], mut b: Vec<f32>, n_in: usize, n_out: usize, precision: WeightPrecision) -> Self {
        let panels = n_out.div_ceil(PANEL);
        let mut packed = vec![0.0; panels * n_in * PANEL];
        for p in 0..panels {
            for i in 0..n_in {
                for j in 0..PANEL.min(n_out - p * PANEL) {
                    packed[(p * n_in + i) * PANEL + j] = w[i * n_out + p * PANEL + j];
                }
            }
        }
        b.resize(panels * PANEL, 0.0);
        let mut scale = Vec::new();
        let packed = match precision {
            WeightPrecision::F32 => Packed::F32(packed),
            WeightPrecision::F16 => Packed::F16(packed.iter().map(|&v| half::f16::from_f32(v).to_bits()).collect()),
            WeightPrecision::I8 => {
                scale = vec![0.0f32; panels * PANEL];
                for (p, panel) in packed.chunks_exact(n_in * PANEL).enumerate() {
                    for row in panel.chunks_exact(PANEL) {
                        for (s, &v) in scale[p * PANEL..].iter_mut().zip(row) {
                            *s = s.max(v.abs());
                        }
                    }
                }
                for s in scale.iter_mut() {
                    *s = if *s > 0.0 && s.is_finite() { *s / 127.0 } else { 1.0 };
                }
                let q = packed
                    .chunks_exact(n_in * PANEL)
                    .enumerate()
                    .flat_map(|(p, panel)| {
                        let steps = &scale[p * PANEL..(p + 1) * PANEL];
                        panel.chunks_exact(PANEL).flat_map(move |row| {
                            row.iter().zip(steps).map(|(&v, &s)| (v / s).round().clamp(-127.0, 127.0) as i8)
                        })
                    })
                    .collect();
                Packed::I8(q)
            }
        };
        Self { packed, b, scale, n_in, n_out, isa: Isa::best(precision) }
    }

    fn bytes(&self) -> usize {
        match &self.packed {
            Packed::F32(w) => w.len() * 4,
            Packed::F16(w) => w.len() * 2,
            Packed::I8(w) => w.len() + self.scale.len() * 4,
        }
    }

    /// `rows` (at most 3) input rows of `n_in` values → `rows` output rows of `n_out` values.
    fn apply(&self, x: &[f32], rows: usize, out: &mut [f32]) {
        match rows {
            1 => matmul::<1>(self, x, out),
            2 => matmul::<2>(self, x, out),
            _ => matmul::<3>(self, x, out),
        }
    }
}

#[inline(always)]
fn matmul_body<const R: usize, W: Weight>(d: &Dense, packed: &[W], x: &[f32], out: &mut [f32]) {
    let (n_in, n_out) = (d.n_in, d.n_out);
    for (p, panel) in packed.chunks_exact(n_in * PANEL).enumerate() {
        let cols = PANEL.min(n_out - p * PANEL);
        let bias = &d.b[p * PANEL..(p + 1) * PANEL];
        let mut acc = [[0.0f32; PANEL]; R];
        if !W::SCALED {
            for row in acc.iter_mut() {
                row.copy_from_slice(bias);
            }
        }
        for (i, w) in panel.chunks_exact(PANEL).enumerate() {
            for (r, row) in acc.iter_mut().enumerate() {
                let xv = x[r * n_in + i];
                for (a, &wv) in row.iter_mut().zip(w) {
                    *a = wv.accumulate(*a, xv);
                }
            }
        }
        if W::SCALED {
            let scale = &d.scale[p * PANEL..(p + 1) * PANEL];
            for row in acc.iter_mut() {
                for ((a, &b), &s) in row.iter_mut().zip(bias).zip(scale) {
                    *a = b + *a * s;
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            out[r * n_out + p * PANEL..r * n_out + p * PANEL + cols].copy_from_slice(&row[..cols]);
        }
    }
}

/// The same sums as `matmul_body`, in the same order, one vector of `$lanes` columns per
/// instruction, `G` panels side by side (so that at least eight independent sums are in flight
/// whatever `R`). `$load` reads `$lanes` weights as `f32`, `$acc(acc, x, w)` accumulates as
/// `Weight::accumulate` does; `$scaled` as `Weight::SCALED`. Returns the first panel it did not
/// do (the caller finishes a remainder with `G = 1`).
macro_rules! matmul_simd {
    (avx2: $(#[$m:meta])* $name:ident, $elem:ty, $features:literal, $scaled:literal, load: $load:expr, acc: $acc:expr) => {
        matmul_simd!($(#[$m])* $name, $elem, $features, std::arch::x86_64::__m256, 8, $scaled,
            zero: std::arch::x86_64::_mm256_setzero_ps, loadu: std::arch::x86_64::_mm256_loadu_ps,
            storeu: std::arch::x86_64::_mm256_storeu_ps, set1: std::arch::x86_64::_mm256_set1_ps,
            add: std::arch::x86_64::_mm256_add_ps, mul: std::arch::x86_64::_mm256_mul_ps,
            load: $load, acc: $acc);
    };
    (avx512: $(#[$m:meta])* $name:ident, $elem:ty, $scaled:literal, load: $load:expr, acc: $acc:expr) => {
        matmul_simd!($(#[$m])* $name, $elem, "avx512f", std::arch::x86_64::__m512, 16, $scaled,
            zero: std::arch::x86_64::_mm512_setzero_ps, loadu: std::arch::x86_64::_mm512_loadu_ps,
            storeu: std::arch::x86_64::_mm512_storeu_ps, set1: std::arch::x86_64::_mm512_set1_ps,
            add: std::arch::x86_64::_mm512_add_ps, mul: std::arch::x86_64::_mm512_mul_ps,
            load: $load, acc: $acc);
    };
    ($(#[$m:meta])* $name:ident, $elem:ty, $features:literal, $vec:ty, $lanes:literal, $scaled:literal,
     zero: $zero:path, loadu: $loadu:path, storeu: $storeu:path, set1: $set1:path, add: $add:path, mul: $mul:path,
     load: $load:expr, acc: $acc:expr) => {
        $(#[$m])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<const R: usize, const G: usize>(
            d: &Dense,
            packed: &[$elem],
            x: &[f32],
            out: &mut [f32],
            first: usize,
        ) -> usize {
            const V: usize = PANEL / $lanes;
            let load = $load;
            let accumulate = $acc;
            let (n_in, n_out) = (d.n_in, d.n_out);
            let panels = d.panels();
            let mut p = first;
            while p + G <= panels {
                let mut acc: [[[$vec; V]; G]; R] = [[[$zero(); V]; G]; R];
                if !$scaled {
                    for row in acc.iter_mut() {
                        for (g, a) in row.iter_mut().enumerate() {
                            for (v, av) in a.iter_mut().enumerate() {
                                *av = $loadu(d.b.as_ptr().add((p + g) * PANEL + v * $lanes));
                            }
                        }
                    }
                }
                let w = packed.as_ptr().add(p * n_in * PANEL);
                for i in 0..n_in {
                    let mut ws: [[$vec; V]; G] = [[$zero(); V]; G];
                    for (g, wg) in ws.iter_mut().enumerate() {
                        for (v, wv) in wg.iter_mut().enumerate() {
                            *wv = load(w.add((g * n_in + i) * PANEL + v * $lanes));
                        }
                    }
                    for (r, row) in acc.iter_mut().enumerate() {
                        let xv = $set1(*x.get_unchecked(r * n_in + i));
                        for (a, wg) in row.iter_mut().zip(&ws) {
                            for (av, &wv) in a.iter_mut().zip(wg) {
                                *av = accumulate(*av, xv, wv);
                            }
                        }
                    }
                }
                for (r, row) in acc.iter().enumerate() {
                    for (g, a) in row.iter().enumerate() {
                        let mut buf = [0.0f32; PANEL];
                        for (v, &av) in a.iter().enumerate() {
                            let at = (p + g) * PANEL + v * $lanes;
                            let value = if $scaled {
                                $add($loadu(d.b.as_ptr().add(at)), $mul(av, $loadu(d.scale.as_ptr().add(at))))
                            } else {
                                av
                            };
                            $storeu(buf.as_mut_ptr().add(v * $lanes), value);
                        }
                        let cols = PANEL.min(n_out - (p + g) * PANEL);
                        let o = r * n_out + (p + g) * PANEL;
                        out[o..o + cols].copy_from_slice(&buf[..cols]);
                    }
                }
                p += G;
            }
            p
        }
    };
}

matmul_simd!(avx2:
    /// # Safety
    /// The CPU must have AVX2, `x` must hold `R * n_in` values, `out` `R * n_out` and `packed`
    /// whole panels.
    matmul_avx2_f32, f32, "avx2", false,
    load: |p: *const f32| unsafe { std::arch::x86_64::_mm256_loadu_ps(p) },
    acc: |a, x, w| std::arch::x86_64::_mm256_add_ps(a, std::arch::x86_64::_mm256_mul_ps(x, w))
);
matmul_simd!(avx2:
    /// # Safety
    /// As `matmul_avx2_f32`, and the CPU must have F16C and FMA.
    matmul_avx2_f16, u16, "avx2,f16c,fma", false,
    load: |p: *const u16| unsafe {
        std::arch::x86_64::_mm256_cvtph_ps(std::arch::x86_64::_mm_loadu_si128(p as *const std::arch::x86_64::__m128i))
    },
    acc: |a, x, w| std::arch::x86_64::_mm256_fmadd_ps(x, w, a)
);
matmul_simd!(avx2:
    /// # Safety
    /// As `matmul_avx2_f32`, and the CPU must have FMA.
    matmul_avx2_i8, i8, "avx2,fma", true,
    load: |p: *const i8| unsafe {
        use std::arch::x86_64::*;
        _mm256_cvtepi32_ps(_mm256_cvtepi8_epi32(_mm_loadl_epi64(p as *const __m128i)))
    },
    acc: |a, x, w| std::arch::x86_64::_mm256_fmadd_ps(x, w, a)
);
matmul_simd!(avx512:
    /// # Safety
    /// As `matmul_avx2_f32`, with AVX-512F instead of AVX2.
    matmul_avx512_f32, f32, false,
    load: |p: *const f32| unsafe { std::arch::x86_64::_mm512_loadu_ps(p) },
    acc: |a, x, w| std::arch::x86_64::_mm512_add_ps(a, std::arch::x86_64::_mm512_mul_ps(x, w))
);
matmul_simd!(avx512:
    /// # Safety
    /// As `matmul_avx512_f32` (AVX-512F converts half precision and has FMA).
    matmul_avx512_f16, u16, false,
    load: |p: *const u16| unsafe {
        std::arch::x86_64::_mm512_cvtph_ps(std::arch::x86_64::_mm256_loadu_si256(p as *const std::arch::x86_64::__m256i))
    },
    acc: |a, x, w| std::arch::x86_64::_mm512_fmadd_ps(x, w, a)
);
matmul_simd!(avx512:
    /// # Safety
    /// As `matmul_avx512_f32`.
    matmul_avx512_i8, i8, true,
    load: |p: *const i8| unsafe {
        use std::arch::x86_64::*;
        _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_loadu_si128(p as *const __m128i)))
    },
    acc: |a, x, w| std::arch::x86_64::_mm512_fmadd_ps(x, w, a)
);

/// Runs a `matmul_simd!` kernel over every panel: groups of as many panels as make at least
/// eight independent sums (`vectors` per panel row, `R` rows), then the remainder one by one.
macro_rules! grouped {
    ($kernel:ident, $vectors:expr, $d:expr, $w:expr, $x:expr, $out:expr) => {{
        let next = match 8usize.div_ceil(R * $vectors) {
            g if g >= 4 => $kernel::<R, 4>($d, $w, $x, $out, 0),
            2 | 3 => $kernel::<R, 2>($d, $w, $x, $out, 0),
            _ => 0,
        };
        $kernel::<R, 1>($d, $w, $x, $out, next);
    }};
}

/// Which vector units the products may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    /// The widest this CPU has for weights of `precision`.
    fn best(precision: WeightPrecision) -> Self {
        Self::available(precision).last().copied().unwrap_or(Self::Portable)
    }

    /// Every variant this CPU runs for weights of `precision`, narrowest first.
    fn available(precision: WeightPrecision) -> Vec<Self> {
        #[allow(unused_mut)]
        let mut isas = vec![Self::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            let avx2 = has!("avx2")
                && match precision {
                    WeightPrecision::F32 => true,
                    WeightPrecision::F16 => has!("f16c") && has!("fma"),
                    WeightPrecision::I8 => has!("fma"),
                };
            if avx2 {
                isas.push(Self::Avx2);
            }
            if has!("avx512f") {
                isas.push(Self::Avx512);
            }
        }
        isas
    }
}

fn matmul<const R: usize>(d: &Dense, x: &[f32], out: &mut [f32]) {
    matmul_with::<R>(d.isa, d, x, out)
}

fn matmul_with<const R: usize>(isa: Isa, d: &Dense, x: &[f32], out: &mut [f32]) {
    assert!(x.len() >= R * d.n_in && out.len() >= R * d.n_out, "kernel buffers too small");
    match (isa, &d.packed) {
        (Isa::Portable, Packed::F32(w)) => matmul_body::<R, f32>(d, w, x, out),
        (Isa::Portable, Packed::F16(w)) => matmul_body::<R, u16>(d, w, x, out),
        (Isa::Portable, Packed::I8(w)) => matmul_body::<R, i8>(d, w, x, out),
        // SAFETY (every arm below): `Isa::available` checked the CPU's features for this
        // precision; the buffers' sizes were asserted and `pack` writes whole panels.
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx2, Packed::F32(w)) => unsafe { grouped!(matmul_avx2_f32, 4, d, w, x, out) },
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx2, Packed::F16(w)) => unsafe { grouped!(matmul_avx2_f16, 4, d, w, x, out) },
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx2, Packed::I8(w)) => unsafe { grouped!(matmul_avx2_i8, 4, d, w, x, out) },
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx512, Packed::F32(w)) => unsafe { grouped!(matmul_avx512_f32, 2, d, w, x, out) },
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx512, Packed::F16(w)) => unsafe { grouped!(matmul_avx512_f16, 2, d, w, x, out) },
        #[cfg(target_arch = "x86_64")]
        (Isa::Avx512, Packed::I8(w)) => unsafe { grouped!(matmul_avx512_i8, 2, d, w, x, out) },
    }
}

/// One layer's cached keys and values ([token][d] each), as attention reads them.
struct Context<'a> {
    keys: &'a [f32],
    values: &'a [f32],
    d: usize,
    n_heads: usize,
}

/// Attention's work buffers: one score per cached token, one scaled query head.
#[derive(Default)]
struct AttnScratch {
    scores: Vec<f32>,
    query: Vec<f32>,
}

/// Attention of the query rows in `qkv` ([row][q | k | v], 3d each) over every cached token,
/// heads side by side; writes [row][d] into `out`. `scores(q, keys, head_start, out)` writes
/// the product of the (scaled) query head with each key's head; `mix(p, values, head_start, out)`
/// adds each value's head weighted by `p` to `out` (zeroed), token by token.
#[inline(always)]
fn attend_body(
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
fn scores_portable(q: &[f32], keys: &[f32], at: usize, out: &mut [f32], d: usize) {
    for (sc, k) in out.iter_mut().zip(keys.chunks_exact(d)) {
        *sc = dot(q, &k[at..at + q.len()]);
    }
}

/// `attend_body`'s weighted sum, one value at a time.
#[inline(always)]
fn mix_portable(p: &[f32], values: &[f32], at: usize, out: &mut [f32], d: usize) {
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
unsafe fn scores_avx2(q: &[f32], keys: &[f32], at: usize, out: &mut [f32], d: usize) {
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
unsafe fn mix_avx2(p: &[f32], values: &[f32], at: usize, out: &mut [f32], d: usize) {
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
unsafe fn attend_avx2(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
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
unsafe fn dot_avx2(a: &[f32], b: &[f32]) -> f32 {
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
fn attend(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above); the body is safe Rust.
        return unsafe { attend_avx2(c, qkv, w, out) };
    }
    attend_portable(c, qkv, w, out)
}

fn attend_portable(c: &Context, qkv: &[f32], w: &mut AttnScratch, out: &mut [f32]) {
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

struct Norm {
    gamma: Vec<f32>,
    beta: Vec<f32>,
}

impl Norm {
    fn from(l: &LayerNorm, what: &str) -> Result<Self, ModelError> {
        let gamma = values(&l.gamma, what)?;
        let beta = match &l.beta {
            Some(b) => values(b, what)?,
            None => vec![0.0; gamma.len()],
        };
        Ok(Self { gamma, beta })
    }

    /// Normalises each row of `x` into `out`.
    fn apply(&self, x: &[f32], out: &mut [f32]) {
        let d = self.gamma.len();
        for (xr, or) in x.chunks_exact(d).zip(out.chunks_exact_mut(d)) {
            let mean = xr.iter().sum::<f32>() / d as f32;
            let var = xr.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / d as f32;
            let inv = 1.0 / (var + LN_EPS).sqrt();
            for (((o, &v), &g), &b) in or.iter_mut().zip(xr).zip(&self.gamma).zip(&self.beta) {
                *o = (v - mean) * inv * g + b;
            }
        }
    }
}

/// LayerNorm → Linear → GELU → Linear, one row: the step encoders and the action head.
struct Mlp {
    norm: Norm,
    fc1: Dense,
    fc2: Dense,
}

impl Mlp {
    fn from(m: &InputMlp, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        Ok(Self {
            norm: Norm::from(&m.norm, what)?,
            fc1: Dense::from(&m.fc1, what, precision)?,
            fc2: Dense::from(&m.fc2, what, precision)?,
        })
    }

    /// `buf` holds the normalised input and the hidden layer between calls (no allocation once
    /// they have grown).
    fn apply(&self, x: &[f32], out: &mut [f32], buf: &mut [Vec<f32>; 2]) {
        let [n, h] = buf;
        n.resize(x.len(), 0.0);
        self.norm.apply(x, n);
        h.resize(self.fc1.n_out, 0.0);
        self.fc1.apply(n, 1, h);
        gelu_in_place(h);
        self.fc2.apply(h, 1, out);
    }
}

struct Layer {
    ln1: Norm,
    qkv: Dense,
    out: Dense,
    ln2: Norm,
    ff1: Dense,
    ff2: Dense,
}

impl Layer {
    fn from(b: &Block, precision: WeightPrecision) -> Result<Self, ModelError> {
        let w = "transformer layer";
        Ok(Self {
            ln1: Norm::from(&b.ln1, w)?,
            qkv: Dense::from(&b.qkv, w, precision)?,
            out: Dense::from(&b.out, w, precision)?,
            ln2: Norm::from(&b.ln2, w)?,
            ff1: Dense::from(&b.ff1, w, precision)?,
            ff2: Dense::from(&b.ff2, w, precision)?,
        })
    }
}

/// The keys and values of every token fed so far, per layer ([token][d_model] each), and the
/// work buffers of a step.
pub struct KvCache {
    keys: Vec<Vec<f32>>,
    values: Vec<Vec<f32>>,
    steps: usize,
    scratch: Scratch,
    d: usize,
}

#[derive(Default)]
struct Scratch {
    norm: Vec<f32>,
    qkv: Vec<f32>,
    attn: Vec<f32>,
    proj: Vec<f32>,
    ff: Vec<f32>,
    attention: AttnScratch,
    /// `Mlp::apply`'s buffers.
    mlp: [Vec<f32>; 2],
}

impl KvCache {
    /// Time steps fed so far (front pad included).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Tokens held (the style token and every step's block).
    pub fn tokens(&self) -> usize {
        self.keys.first().map_or(0, |k| k.len() / self.d.max(1))
    }
}

/// The policy half of a [`TacStyleNet`] as plain arrays: style token, step tokens, layers, head.
pub struct PolicyKernel {
    d: usize,
    n_heads: usize,
    state_dim: usize,
    tactile_dim: usize,
    image_dim: usize,
    state_enc: Mlp,
    tactile_enc: Mlp,
    image_enc: Option<Mlp>,
    image_type: Vec<f32>,
    style_fc1: Dense,
    style_fc2: Dense,
    style_norm: Norm,
    style_base: Vec<f32>,
    /// [3][d]: style, state, tactile.
    type_embed: Vec<f32>,
    layers: Vec<Layer>,
    head: Mlp,
}

impl PolicyKernel {
    /// Copies the policy's weights out of the network.
    pub fn new(net: &TacStyleNet) -> Result<Self, ModelError> {
        Self::with_precision(net, WeightPrecision::F32)
    }

    /// The same with the weights of the per-step matrix products stored at `precision` (the style
    /// token, computed once per rollout, keeps `f32`).
    pub fn with_precision(net: &TacStyleNet, precision: WeightPrecision) -> Result<Self, ModelError> {
        let d = net.d_model;
        let n_heads = net.blocks.first().map_or(1, |b| b.n_heads);
        if d == 0 || n_heads == 0 || !d.is_multiple_of(n_heads) {
            return Err(ModelError::Checkpoint(format!("d_model {d} is not a multiple of {n_heads} heads")));
        }
        let image_enc = net.image_enc.as_ref().map(|m| Mlp::from(m, "image encoder", precision)).transpose()?;
        let image_type = match &net.image_type {
            Some(p) => values(p, "image type embedding")?,
            None => Vec::new(),
        };
        let kernel = Self {
            d,
            n_heads,
            state_dim: net.state_enc.fc1.weight.val().dims()[0],
            tactile_dim: net.tactile_enc.fc1.weight.val().dims()[0],
            image_dim: net.image_enc.as_ref().map_or(0, |m| m.fc1.weight.val().dims()[0]),
            state_enc: Mlp::from(&net.state_enc, "state encoder", precision)?,
            tactile_enc: Mlp::from(&net.tactile_enc, "tactile encoder", precision)?,
            image_enc,
            image_type,
            style_fc1: Dense::from(&net.style_fc1, "style token", WeightPrecision::F32)?,
            style_fc2: Dense::from(&net.style_fc2, "style token", WeightPrecision::F32)?,
            style_norm: Norm::from(&net.style_norm, "style token")?,
            style_base: values(&net.style_base, "style token")?,
            type_embed: values(&net.type_embed, "type embedding")?,
            layers: net.blocks.iter().map(|b| Layer::from(b, precision)).collect::<Result<_, _>>()?,
            head: Mlp {
                norm: Norm::from(&net.head_norm, "action head")?,
                fc1: Dense::from(&net.head_fc1, "action head", precision)?,
                fc2: Dense::from(&net.head_fc2, "action head", precision)?,
            },
        };
        Ok(kernel)
    }

    /// Tokens per time step: state and tactile, plus image features when the model has them.
    pub fn tokens_per_step(&self) -> usize {
        if self.image_enc.is_some() {
            3
        } else {
            2
        }
    }

    pub fn style_dim(&self) -> usize {
        self.style_fc1.n_in
    }

    /// Bytes of weights a step reads (every layer, the step encoders and the action head).
    pub fn step_weight_bytes(&self) -> usize {
        let dense = |d: &Dense| d.bytes();
        let mlp = |m: &Mlp| dense(&m.fc1) + dense(&m.fc2);
        let layers: usize =
            self.layers.iter().map(|l| dense(&l.qkv) + dense(&l.out) + dense(&l.ff1) + dense(&l.ff2)).sum();
        layers
            + mlp(&self.state_enc)
            + mlp(&self.tactile_enc)
            + self.image_enc.as_ref().map_or(0, mlp)
            + mlp(&self.head)
    }

    /// Starts a rollout with style `z`: the cache holds the style token.
    pub fn start(&self, z: &[f32]) -> Result<KvCache, ModelError> {
        if z.len() != self.style_dim() {
            return Err(ModelError::Dimension { field: "z", expected: self.style_dim(), got: z.len() });
        }
        let d = self.d;
        let mut h = vec![0.0; d];
        self.style_fc1.apply(z, 1, &mut h);
        gelu_in_place(&mut h);
        let mut t = vec![0.0; d];
        self.style_fc2.apply(&h, 1, &mut t);
        let mut x = vec![0.0; d];
        self.style_norm.apply(&t, &mut x);
        for ((v, b), ty) in x.iter_mut().zip(&self.style_base).zip(&self.type_embed[..d]) {
            *v += b + ty;
        }
        let n = self.layers.len();
        let mut cache = KvCache {
            keys: vec![Vec::new(); n],
            values: vec![Vec::new(); n],
            steps: 0,
            scratch: Scratch {
                norm: vec![0.0; 3 * d],
                qkv: vec![0.0; 9 * d],
                attn: vec![0.0; 3 * d],
                proj: vec![0.0; 3 * d],
                ff: vec![0.0; 3 * self.layers.first().map_or(0, |l| l.ff1.n_out)],
                attention: AttnScratch::default(),
                mlp: [Vec::new(), Vec::new()],
            },
            d,
        };
        self.run_layers(&mut cache, &mut x, 1);
        Ok(cache)
    }

    /// Feeds one time step (normalised state and tactile, and image features when the model has
    /// them) and returns its normalised action.
    pub fn step(
        &self,
        cache: &mut KvCache,
        state: &[f32],
        tactile: &[f32],
        image: Option<&[f32]>,
    ) -> Result<Vec<f32>, ModelError> {
        if cache.d != self.d || cache.keys.len() != self.layers.len() {
            return Err(ModelError::Checkpoint("the cache was started by another policy kernel".into()));
        }
        let dims = [("state", state.len(), self.state_dim), ("tactile", tactile.len(), self.tactile_dim)];
        for (field, got, expected) in dims {
            if got != expected {
                return Err(ModelError::Dimension { field, expected, got });
            }
        }
        if let Some(img) = image {
            if self.image_enc.is_none() || img.len() != self.image_dim {
                return Err(ModelError::Dimension { field: "image", expected: self.image_dim, got: img.len() });
            }
        }
        let d = self.d;
        let k = self.tokens_per_step();
        let time = time_row(cache.steps, d);
        let mut x = vec![0.0; k * d];
        let buf = &mut cache.scratch.mlp;
        self.state_enc.apply(state, &mut x[..d], buf);
        self.tactile_enc.apply(tactile, &mut x[d..2 * d], buf);
        if let (Some(enc), Some(img)) = (&self.image_enc, image) {
            // Without features the token is its type and time embedding alone.
            enc.apply(img, &mut x[2 * d..], buf);
        }
        for (j, row) in x.chunks_exact_mut(d).enumerate() {
            let ty: &[f32] = if j < 2 { &self.type_embed[(j + 1) * d..(j + 2) * d] } else { &self.image_type };
            for ((v, t), e) in row.iter_mut().zip(ty).zip(&time) {
                *v = *v + t + e;
            }
        }
        self.run_layers(cache, &mut x, k);
        cache.steps += 1;
        // The action comes from the step's state token.
        let mut a = vec![0.0; self.head.fc2.n_out];
        self.head.apply(&x[..d], &mut a, &mut cache.scratch.mlp);
        Ok(a)
    }

    /// Runs `rows` new tokens `x` ([rows][d]) through every layer, appending their keys and
    /// values. The new tokens attend to every cached token and to each other (one block). In the
    /// last layer only the first token's output is read, so the others stop at their keys and
    /// values.
    fn run_layers(&self, cache: &mut KvCache, x: &mut [f32], rows: usize) {
        let d = self.d;
        let last = self.layers.len().saturating_sub(1);
        let s = &mut cache.scratch;
        for (li, layer) in self.layers.iter().enumerate() {
            let norm = &mut s.norm[..rows * d];
            layer.ln1.apply(&x[..rows * d], norm);
            let qkv = &mut s.qkv[..rows * 3 * d];
            layer.qkv.apply(norm, rows, qkv);
            let (keys, vals) = (&mut cache.keys[li], &mut cache.values[li]);
            for r in 0..rows {
                let row = &qkv[r * 3 * d..(r + 1) * 3 * d];
                keys.extend_from_slice(&row[d..2 * d]);
                vals.extend_from_slice(&row[2 * d..]);
            }
            let live = if li == last { 1 } else { rows };
            let attn = &mut s.attn[..live * d];
            let context = Context { keys, values: vals, d, n_heads: self.n_heads };
            attend(&context, &qkv[..live * 3 * d], &mut s.attention, attn);
            let proj = &mut s.proj[..live * d];
            layer.out.apply(attn, live, proj);
            for (v, p) in x[..live * d].iter_mut().zip(proj.iter()) {
                *v += p;
            }
            let norm = &mut s.norm[..live * d];
            layer.ln2.apply(&x[..live * d], norm);
            let f = layer.ff1.n_out;
            let ff = &mut s.ff[..live * f];
            layer.ff1.apply(norm, live, ff);
            gelu_in_place(ff);
            let proj = &mut s.proj[..live * d];
            layer.ff2.apply(ff, live, proj);
            for (v, p) in x[..live * d].iter_mut().zip(proj.iter()) {
                *v += p;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(n_in: usize, n_out: usize, precision: WeightPrecision) -> Dense {
        // A fixed pseudo-random fill: values of mixed sign and magnitude.
        let v = |k: usize| ((k * 2654435761) % 1000) as f32 / 250.0 - 2.0;
        let w: Vec<f32> = (0..n_in * n_out).map(v).collect();
        let b: Vec<f32> = (0..n_out).map(|k| v(k + 7)).collect();
        Dense::pack(&w, b, n_in, n_out, precision)
    }

    /// The products of `rows` rows by every variant this CPU runs, narrowest (portable) first.
    fn every_variant(d: &Dense, precision: WeightPrecision, x: &[f32], rows: usize) -> Vec<(Isa, Vec<f32>)> {
        Isa::available(precision)
            .into_iter()
            .map(|isa| {
                let mut out = vec![0.0; rows * d.n_out];
                match rows {
                    1 => matmul_with::<1>(isa, d, x, &mut out),
                    2 => matmul_with::<2>(isa, d, x, &mut out),
                    _ => matmul_with::<3>(isa, d, x, &mut out),
                }
                (isa, out)
            })
            .collect()
    }

    #[test]
    fn every_products_variant_is_bit_identical_to_the_portable_one_and_right() {
        // f16 weights: each within 2⁻¹¹ relative, so a sum of n_in products of |x| ≤ 1 and
        // |w| ≤ 2 is within n_in·2·2⁻¹¹ of the exact one; i8 weights within max|w|/254 = 2/254
        // absolute each.
        for precision in [WeightPrecision::F32, WeightPrecision::F16, WeightPrecision::I8] {
            let per_input = match precision {
                WeightPrecision::F32 => 0.0,
                WeightPrecision::F16 => 2.0 * 2.0f64.powi(-11),
                WeightPrecision::I8 => 2.0 / 254.0,
            };
            // Panel counts 1 to 8: every grouping and remainder of the vectorised loops.
            for (n_in, n_out) in [(7, 64), (40, 7), (33, 100), (256, 96), (20, 230), (5, 256)] {
                let d = dense(n_in, n_out, precision);
                let x: Vec<f32> = (0..3 * n_in).map(|k| (k as f32 * 0.37).sin()).collect();
                for rows in 1..=3 {
                    let variants = every_variant(&d, precision, &x, rows);
                    let (isa, portable_out) = &variants[0];
                    assert_eq!(*isa, Isa::Portable);
                    // Against the plain definition, in f64.
                    let v = |k: usize| ((k * 2654435761) % 1000) as f64 / 250.0 - 2.0;
                    let mut worst = 0.0f64;
                    for r in 0..rows {
                        for o in 0..n_out {
                            let exact: f64 =
                                v(o + 7) + (0..n_in).map(|i| x[r * n_in + i] as f64 * v(i * n_out + o)).sum::<f64>();
                            let err = (portable_out[r * n_out + o] as f64 - exact).abs();
                            assert!(err < 1e-3 * (1.0 + exact.abs()) + per_input * n_in as f64, "{precision}");
                            worst = worst.max(err);
                        }
                    }
                    if precision != WeightPrecision::F32 && n_in > 32 {
                        assert!(worst > 1e-4, "{precision} weights were not rounded");
                    }
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    for (isa, out) in &variants[1..] {
                        assert_eq!(bits(portable_out), bits(out), "{precision} {isa:?} {n_in}×{n_out}, {rows} rows");
                    }
                    let mut dispatched = vec![0.0; rows * n_out];
                    d.apply(&x, rows, &mut dispatched);
                    assert_eq!(bits(portable_out), bits(&dispatched), "{precision} {n_in}×{n_out}, {rows} rows");
                }
            }
        }
        let bytes = |p| dense(40, 7, p).bytes();
        assert_eq!(bytes(WeightPrecision::F16) * 2, bytes(WeightPrecision::F32));
        assert_eq!(bytes(WeightPrecision::I8), 40 * 32 + 32 * 4);
    }

    #[test]
    fn vectorised_attention_equals_the_portable_one_bit_for_bit() {
        // Heads of 64 (the vector paths), 24 (vector products, 24-wide sums) and 12 (portable
        // fallbacks); 21 cached tokens: two groups of eight keys and a remainder.
        for (d, heads) in [(256, 4), (48, 2), (48, 4)] {
            let tokens = 21;
            let v = |k: usize, s: f32| ((k * 2654435761) % 2000) as f32 / 1000.0 * s - s;
            let keys: Vec<f32> = (0..tokens * d).map(|k| v(k, 1.5)).collect();
            let values: Vec<f32> = (0..tokens * d).map(|k| v(k + 11, 2.0)).collect();
            let qkv: Vec<f32> = (0..2 * 3 * d).map(|k| v(k + 5, 3.0)).collect();
            let c = Context { keys: &keys, values: &values, d, n_heads: heads };
            let (mut a, mut b) = (vec![0.0; 2 * d], vec![1.0; 2 * d]);
            attend(&c, &qkv, &mut AttnScratch::default(), &mut a);
            attend_portable(&c, &qkv, &mut AttnScratch::default(), &mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "d {d}, {heads} heads");
            // And the portable pass is attention: row 0, head 0 against its definition in f64.
            let dh = d / heads;
            let q: Vec<f64> = qkv[..dh].iter().map(|&x| x as f64 / (dh as f64).sqrt()).collect();
            let s: Vec<f64> = (0..tokens).map(|t| (0..dh).map(|i| q[i] * keys[t * d + i] as f64).sum()).collect();
            let m = s.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let z: f64 = s.iter().map(|x| (x - m).exp()).sum();
            for i in 0..dh {
                let want: f64 = (0..tokens).map(|t| (s[t] - m).exp() / z * values[t * d + i] as f64).sum();
                assert!((b[i] as f64 - want).abs() < 1e-5, "d {d} column {i}: {} vs {want}", b[i]);
            }
        }
    }

    #[test]
    fn a_non_finite_weight_is_refused_in_every_precision() {
        let device = burn::tensor::Device::default();
        let mut l = burn::nn::LinearConfig::new(3, 4).init(&device);
        assert!(Dense::from(&l, "layer", WeightPrecision::I8).is_ok());
        let mut w = vec![0.5f32; 12];
        w[5] = f32::NAN;
        l.weight = Param::from_tensor(Tensor::from_data(burn::tensor::TensorData::new(w, [3, 4]), &device));
        for precision in [WeightPrecision::F32, WeightPrecision::F16, WeightPrecision::I8] {
            let err = Dense::from(&l, "layer", precision).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains("layer") && err.contains("NaN"), "{precision}: {err}");
        }
    }

    #[test]
    fn the_explicit_avx2_dot_equals_the_portable_one_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            for n in 0..70 {
                let a: Vec<f32> = (0..n).map(|k| (k as f32 * 0.731).sin() * 3.0).collect();
                let b: Vec<f32> = (0..n).map(|k| (k as f32 * 1.37).cos()).collect();
                // SAFETY: the CPU has AVX2 (checked above).
                let v = unsafe { dot_avx2(&a, &b) };
                assert_eq!(v.to_bits(), dot(&a, &b).to_bits(), "length {n}");
            }
        }
    }
}
