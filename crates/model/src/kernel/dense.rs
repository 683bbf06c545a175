//! Dense products of the kernel: packed weights at a precision (f32, f16, i8) and the portable,
//! AVX2 and AVX-512 variants of the matrix-vector loop, chosen once per CPU.

use burn::nn::Linear;

use super::values;
use crate::ModelError;

/// Output columns per packed panel: four AVX2 or two AVX-512 registers per token row.
pub(super) const PANEL: usize = 32;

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
pub(super) enum Packed {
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
pub(super) trait Weight: Copy {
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
pub(super) struct Dense {
    pub(super) packed: Packed,
    /// The bias, zero-padded to whole panels.
    pub(super) b: Vec<f32>,
    /// Per-column steps of `I8` weights (zero-padded); empty otherwise.
    pub(super) scale: Vec<f32>,
    pub(super) n_in: usize,
    pub(super) n_out: usize,
    /// The widest products this CPU runs for `packed`, chosen once when packing.
    pub(super) isa: Isa,
}

impl Dense {
    pub(super) fn from(l: &Linear, what: &str, precision: WeightPrecision) -> Result<Self, ModelError> {
        let [n_in, n_out] = l.weight.val().dims();
        let w = values(&l.weight, what)?;
        let b = match &l.bias {
            Some(b) => values(b, what)?,
            None => vec![0.0; n_out],
        };
        Ok(Self::pack(&w, b, n_in, n_out, precision))
    }

    pub(super) fn panels(&self) -> usize {
        self.n_out.div_ceil(PANEL)
    }

    /// From W [in][out] and the bias.
    pub(super) fn pack(w: &[f32], mut b: Vec<f32>, n_in: usize, n_out: usize, precision: WeightPrecision) -> Self {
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

    pub(super) fn bytes(&self) -> usize {
        match &self.packed {
            Packed::F32(w) => w.len() * 4,
            Packed::F16(w) => w.len() * 2,
            Packed::I8(w) => w.len() + self.scale.len() * 4,
        }
    }

    /// `rows` (at most 3) input rows of `n_in` values → `rows` output rows of `n_out` values.
    pub(super) fn apply(&self, x: &[f32], rows: usize, out: &mut [f32]) {
        match rows {
            1 => matmul::<1>(self, x, out),
            2 => matmul::<2>(self, x, out),
            _ => matmul::<3>(self, x, out),
        }
    }
}

#[inline(always)]
pub(super) fn matmul_body<const R: usize, W: Weight>(d: &Dense, packed: &[W], x: &[f32], out: &mut [f32]) {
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
pub(super) enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    /// The widest this CPU has for weights of `precision`.
    pub(super) fn best(precision: WeightPrecision) -> Self {
        Self::available(precision).last().copied().unwrap_or(Self::Portable)
    }

    /// Every variant this CPU runs for weights of `precision`, narrowest first.
    pub(super) fn available(precision: WeightPrecision) -> Vec<Self> {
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

pub(super) fn matmul<const R: usize>(d: &Dense, x: &[f32], out: &mut [f32]) {
    matmul_with::<R>(d.isa, d, x, out)
}

pub(super) fn matmul_with<const R: usize>(isa: Isa, d: &Dense, x: &[f32], out: &mut [f32]) {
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
