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
        for r in rows {
            for (k, &v) in r.as_ref().iter().enumerate().take(d) {
                var[k] += (v as f64 - mean[k]).powi(2);
            }
        }
        let std = var.iter().map(|v| (v / n as f64).sqrt()).collect();
        Some(Self { min, max, mean, std, count: vec![n] })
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
    }
}
