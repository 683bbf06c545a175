//! The style axis a reasoner reasons on, and its monotone map to the policy's z.
//!
//! A reasoner places a style on the axis [z_min, z_max] as if the policy's behaviour changed
//! linearly along it ("medium" = the middle, "a bit firmer" = a small step). A trained policy's
//! z → behaviour map is rarely linear, so a [`Calibration`] — a strictly increasing
//! piecewise-linear map from the position along the axis (0 at z_min, 1 at z_max) to z, measured
//! on the trained model without style labels — turns the reasoner's equal steps into equal steps
//! of behaviour. Without one, axis value and z are the same (the paper's linear use of the range).

use serde::{Deserialize, Serialize};

use crate::ReasonError;

/// A strictly increasing map between the position along the style axis (`position`, from 0 to
/// 1) and the policy's z (`z`, from z_min to z_max), linear between the knots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Knots")]
pub struct Calibration {
    z: Vec<f64>,
    position: Vec<f64>,
}

/// A calibration as written, checked by [`Calibration::new`] when read.
#[derive(Deserialize)]
struct Knots {
    z: Vec<f64>,
    position: Vec<f64>,
}

impl TryFrom<Knots> for Calibration {
    type Error = ReasonError;
    fn try_from(k: Knots) -> Result<Self, ReasonError> {
        Calibration::new(k.z, k.position)
    }
}

fn strictly_increasing(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[1] > w[0])
}

/// Piecewise-linear interpolation of `ys` over strictly increasing `xs`, clamped at the ends.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let last = xs.len() - 1;
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[last] {
        return ys[last];
    }
    // xs is sorted: the first knot above x.
    let hi = xs.partition_point(|&v| v <= x).clamp(1, last);
    let lo = hi - 1;
    let w = (x - xs[lo]) / (xs[hi] - xs[lo]);
    ys[lo] + w * (ys[hi] - ys[lo])
}

impl Calibration {
    /// A map through the knots (z_k, position_k): at least two, both strictly increasing and
    /// finite; positions are rescaled to run from exactly 0 to exactly 1.
    pub fn new(z: Vec<f64>, position: Vec<f64>) -> Result<Self, ReasonError> {
        if z.len() != position.len() || z.len() < 2 {
            return Err(ReasonError::Context(format!(
                "a calibration needs at least two knots with one position each, got {} z and {} positions",
                z.len(),
                position.len()
            )));
        }
        if !strictly_increasing(&z) || !strictly_increasing(&position) {
            return Err(ReasonError::Context(
                "a calibration's z and positions must be finite and strictly increasing".into(),
            ));
        }
        let (p0, p1) = (position[0], position[position.len() - 1]);
        let mut position: Vec<f64> = position.iter().map(|p| (p - p0) / (p1 - p0)).collect();
        position[0] = 0.0;
        let last = position.len() - 1;
        position[last] = 1.0;
        Ok(Self { z, position })
    }

    pub fn z_min(&self) -> f64 {
        self.z[0]
    }

    pub fn z_max(&self) -> f64 {
        self.z[self.z.len() - 1]
    }

    pub fn knots(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.z.iter().copied().zip(self.position.iter().copied())
    }

    /// The policy's z at `position` along the axis (clamped into [0, 1]).
    pub fn z_at(&self, position: f64) -> f64 {
        interpolate(&self.position, &self.z, position)
    }

    /// The position along the axis of the policy's z (clamped into [z_min, z_max]).
    pub fn position_of(&self, z: f64) -> f64 {
        interpolate(&self.z, &self.position, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_and_its_inverse_agree_and_stay_in_range() {
        let c = Calibration::new(vec![-1.0, 0.0, 0.5, 2.0], vec![0.0, 0.5, 0.6, 1.2]).unwrap();
        assert_eq!(c.z_at(0.0), -1.0);
        assert_eq!(c.z_at(1.0), 2.0);
        assert_eq!(c.z_at(-3.0), -1.0);
        assert_eq!(c.z_at(7.0), 2.0);
        for k in 0..=20 {
            let p = k as f64 / 20.0;
            assert!((c.position_of(c.z_at(p)) - p).abs() < 1e-12);
        }
        // The middle of the axis is where the positions say, not the middle of z.
        assert!((c.z_at(0.5 / 1.2) - 0.0).abs() < 1e-12);
        let mut prev = f64::NEG_INFINITY;
        for k in 0..=100 {
            let z = c.z_at(k as f64 / 100.0);
            assert!(z > prev);
            prev = z;
        }
    }

    #[test]
    fn bad_knots_are_refused() {
        assert!(serde_json::from_str::<Calibration>(r#"{"z": [], "position": []}"#).is_err());
        let ok: Calibration = serde_json::from_str(r#"{"z": [0, 1], "position": [0, 2]}"#).unwrap();
        assert_eq!(ok.z_at(0.5), 0.5);
        assert!(Calibration::new(vec![0.0], vec![0.0]).is_err());
        assert!(Calibration::new(vec![0.0, 1.0], vec![0.0]).is_err());
        assert!(Calibration::new(vec![0.0, 0.0], vec![0.0, 1.0]).is_err());
        assert!(Calibration::new(vec![0.0, 1.0], vec![1.0, 0.0]).is_err());
        assert!(Calibration::new(vec![0.0, f64::NAN], vec![0.0, 1.0]).is_err());
    }
}
