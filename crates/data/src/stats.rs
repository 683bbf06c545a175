use serde::{Deserialize, Serialize};

/// Per-dimension statistics of one feature over a set of frames (LeRobot's `stats.json` entry).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureStats {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub mean: Vec<f64>,
    /// Population standard deviation.
    pub std: Vec<f64>,
    pub count: Vec<u64>,
    /// Quantiles (linear interpolation between order statistics), as lerobot writes them for its
    /// quantile normalisation (lerobot itself estimates them from histograms).
    #[serde(default)]
    pub q01: Vec<f64>,
    #[serde(default)]
    pub q10: Vec<f64>,
    #[serde(default)]
    pub q50: Vec<f64>,
    #[serde(default)]
    pub q90: Vec<f64>,
    #[serde(default)]
    pub q99: Vec<f64>,
}

/// The quantiles `FeatureStats` carries, by name.
pub const QUANTILES: [(&str, f64); 5] = [("q01", 0.01), ("q10", 0.10), ("q50", 0.50), ("q90", 0.90), ("q99", 0.99)];

fn quantile_linear(sorted: &[f64], q: f64) -> f64 {
    let p = q * (sorted.len() - 1) as f64;
    let lo = p.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let w = p - lo as f64;
    sorted[lo] * (1.0 - w) + sorted[hi] * w
}

impl FeatureStats {
    /// Statistics of `rows` (each of the same length). Two-pass for accuracy.
    pub fn compute<'a, R, I>(rows: I) -> Option<Self>
    where
        R: AsRef<[f32]> + 'a,
        I: IntoIterator<Item = &'a R> + Clone,
    {
        let first = rows.clone().into_iter().next()?;
        let d = first.as_ref().len();
        let mut n = 0u64;
        let mut min = vec![f64::INFINITY; d];
        let mut max = vec![f64::NEG_INFINITY; d];
        let mut sum = vec![0.0; d];
        for r in rows.clone() {
            n += 1;
            for (k, &v) in r.as_ref().iter().enumerate().take(d) {
                let v = v as f64;
                min[k] = min[k].min(v);
                max[k] = max[k].max(v);
                sum[k] += v;
            }
        }
        let mean: Vec<f64> = sum.iter().map(|s| s / n as f64).collect();
        let mut var = vec![0.0; d];
        for r in rows.clone() {
            for (k, &v) in r.as_ref().iter().enumerate().take(d) {
                var[k] += (v as f64 - mean[k]).powi(2);
            }
        }
        let std = var.iter().map(|v| (v / n as f64).sqrt()).collect();
        let mut qs: Vec<Vec<f64>> = vec![Vec::with_capacity(d); QUANTILES.len()];
        for k in 0..d {
            let mut col: Vec<f64> =
                rows.clone().into_iter().map(|r| r.as_ref().get(k).copied().unwrap_or(0.0) as f64).collect();
            col.sort_by(f64::total_cmp);
            for (j, (_, q)) in QUANTILES.iter().enumerate() {
                qs[j].push(quantile_linear(&col, *q));
            }
        }
        let mut qs = qs.into_iter();
        let mut next = || qs.next().unwrap_or_default();
        Some(Self {
            min,
            max,
            mean,
            std,
            count: vec![n],
            q01: next(),
            q10: next(),
            q50: next(),
            q90: next(),
            q99: next(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_known_rows() {
        let rows = vec![vec![1.0f32, 10.0], vec![3.0, 10.0]];
        let s = FeatureStats::compute(&rows).unwrap();
        assert_eq!(s.min, vec![1.0, 10.0]);
        assert_eq!(s.max, vec![3.0, 10.0]);
        assert_eq!(s.mean, vec![2.0, 10.0]);
        assert_eq!(s.std, vec![1.0, 0.0]);
        assert_eq!(s.count, vec![2]);
        assert_eq!(s.q50, vec![2.0, 10.0]);
        assert!((s.q01[0] - 1.02).abs() < 1e-12 && (s.q99[0] - 2.98).abs() < 1e-12, "{:?} {:?}", s.q01, s.q99);
    }
}
