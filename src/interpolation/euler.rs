//! Per-channel curves through scalar keys (Euler angles, root translation):
//! linear, and the cubic Bezier of docs/MOCAP.md with control points pulled to 1/3.

use super::curve::{ChannelCurve, Curve, KeySpacing};

/// `from + (to − from)·t`: exact at t = 0.
pub fn lerp(from: f64, to: f64, t: f64) -> f64 {
    from + (to - from) * t
}

/// Linear interpolation through the keys `p`: on segment `n`, from `p[n]` to `p[n+1]`.
pub struct LinearCurve {
    keys: Vec<f64>,
}

impl Curve for LinearCurve {
    type Value = f64;

    fn evaluate(&self, segment: usize, t: f64) -> f64 {
        lerp(self.keys[segment], self.keys[segment + 1], t)
    }
}

impl ChannelCurve for LinearCurve {
    const NAME: &'static str = "linear";
    const REACH: usize = 0;

    fn through(keys: &[f64], _spacing: &KeySpacing) -> Self {
        LinearCurve {
            keys: keys.to_vec(),
        }
    }
}

/// A cubic Bezier segment `[p_n, a_n, b_{n+1}, p_{n+1}]`.
pub type BezierSegment = [f64; 4];

/// De Casteljau evaluation of one cubic Bezier segment.
pub fn de_casteljau(control: &BezierSegment, t: f64) -> f64 {
    let [p0, a, b, p1] = *control;
    let (p0a, ab, bp1) = (lerp(p0, a, t), lerp(a, b, t), lerp(b, p1, t));
    let (left, right) = (lerp(p0a, ab, t), lerp(ab, bp1, t));
    lerp(left, right, t)
}

/// The piecewise cubic Bezier through scalar keys `p_0 … p_m` (docs/MOCAP.md,
/// scheme 2): interior control points from `ā_n = ((2p_n − p_{n−1}) + p_{n+1})/2`,
/// `a_n = p_n + (ā_n − p_n)/3`, `b_n = p_n − (ā_n − p_n)/3`; the end keys
/// reflect their neighbour; with two keys the segment is a straight line.
pub struct BezierCurve {
    segments: Vec<BezierSegment>,
}

impl ChannelCurve for BezierCurve {
    const NAME: &'static str = "cubic Bezier";
    const REACH: usize = 1;

    fn through(keys: &[f64], spacing: &KeySpacing) -> Self {
        BezierCurve::timed(keys, spacing)
    }
}

impl Curve for BezierCurve {
    type Value = f64;

    fn evaluate(&self, segment: usize, t: f64) -> f64 {
        de_casteljau(&self.segments[segment], t)
    }
}

impl BezierCurve {
    /// The curve through keys one time unit apart (docs/MOCAP.md's formulas).
    pub fn new(p: &[f64]) -> Self {
        BezierCurve::timed(p, &KeySpacing::uniform(p.len()))
    }

    /// The curve through keys at the times `spacing` gives: the tangents are
    /// stretched by the interval lengths ([`KeySpacing`]), which leaves the
    /// uniform formulas unchanged on uniform keys.
    pub fn timed(p: &[f64], spacing: &KeySpacing) -> Self {
        let key_count = p.len();
        if key_count < 2 {
            return BezierCurve {
                segments: Vec::new(),
            };
        }
        let m = key_count - 1;
        // after[n] = a_n (n in 0..m), before[n] = b_n (n in 1..=m).
        let mut after = vec![0.0; key_count];
        let mut before = vec![0.0; key_count];
        if key_count == 2 {
            after[0] = p[0] + (p[1] - p[0]) / 3.0;
            before[1] = p[1] - (p[1] - p[0]) / 3.0;
        } else {
            for n in 1..m {
                let a_bar = ((2.0 * p[n] - p[n - 1]) + p[n + 1]) / 2.0;
                let (stretch_before, stretch_after) = spacing.tangent_stretch(n);
                after[n] = p[n] + (a_bar - p[n]) * stretch_after / 3.0;
                before[n] = p[n] - (a_bar - p[n]) * stretch_before / 3.0;
            }
            // p_2 reflected through p_1, scaled to the first interval.
            let first = (2.0 * p[1] - p[2]) + (p[1] - p[2]) * (spacing.first_ratio() - 1.0);
            let last =
                (2.0 * p[m - 1] - p[m - 2]) + (p[m - 1] - p[m - 2]) * (spacing.last_ratio() - 1.0);
            after[0] = p[0] + (first - p[0]) / 3.0;
            before[m] = p[m] + (last - p[m]) / 3.0;
        }
        let segments = (0..m)
            .map(|n| [p[n], after[n], before[n + 1], p[n + 1]])
            .collect();
        BezierCurve { segments }
    }

    /// The control points of segment `n`: `[p_n, a_n, b_{n+1}, p_{n+1}]`.
    pub fn segment(&self, n: usize) -> &BezierSegment {
        &self.segments[n]
    }
}
