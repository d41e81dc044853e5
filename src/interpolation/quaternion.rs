//! Rotation curves through unit-quaternion keys: SLERP, Shoemake's Bezier
//! SLERP with control points pulled to 1/3, and SQUAD (docs/MOCAP.md, schemes
//! 3–5). SLERP and Bezier SLERP take the shorter arc everywhere; SQUAD's
//! slerps are plain, on sign-consistent keys.

use glam::DQuat;

use super::curve::{Curve, KeySpacing, RotationCurve};
use crate::rotation::{SlerpArc, bisect, double, quat_exp, quat_log, same_hemisphere, slerp};

/// Makes each key lie in the same hemisphere as the one before it.
pub fn sign_consistent(keys: &mut [DQuat]) {
    for n in 1..keys.len() {
        keys[n] = same_hemisphere(keys[n], keys[n - 1]);
    }
}

/// SLERP through the keys: on segment `n`, the shorter arc from `q_n` to `q_{n+1}`.
pub struct SlerpCurve {
    arcs: Vec<SlerpArc>,
}

impl SlerpCurve {
    pub fn new(keys: &[DQuat]) -> Self {
        SlerpCurve {
            arcs: keys
                .windows(2)
                .map(|pair| SlerpArc::new(pair[0], pair[1]))
                .collect(),
        }
    }
}

impl Curve for SlerpCurve {
    type Value = DQuat;

    fn evaluate(&self, segment: usize, t: f64) -> DQuat {
        self.arcs[segment].at(t)
    }
}

impl RotationCurve for SlerpCurve {
    const NAME: &'static str = "slerp";
    const REACH: usize = 0;

    fn through(keys: &[DQuat], _spacing: &KeySpacing) -> Self {
        SlerpCurve::new(keys)
    }
}

/// The spherical cubic Bezier through quaternion keys (Shoemake 1985 §4.2–4.4).
pub struct BezierSlerpCurve {
    /// Per segment, the first De Casteljau level's three fixed arcs:
    /// `q_n → a_n`, `a_n → b_{n+1}`, `b_{n+1} → q_{n+1}`.
    arcs: Vec<[SlerpArc; 3]>,
}

impl BezierSlerpCurve {
    /// Builds the curve through keys one time unit apart; `keys` are made
    /// sign-consistent first.
    pub fn new(keys: &[DQuat]) -> Self {
        BezierSlerpCurve::timed(keys, &KeySpacing::uniform(keys.len()))
    }

    /// The curve through keys at the times `spacing` gives (the tangents
    /// stretched by the interval lengths, [`KeySpacing`]).
    pub fn timed(keys: &[DQuat], spacing: &KeySpacing) -> Self {
        let controls = Self::control_points(keys, spacing);
        let arcs = controls
            .iter()
            .map(|[q0, a, b, q1]| {
                [
                    SlerpArc::new(*q0, *a),
                    SlerpArc::new(*a, *b),
                    SlerpArc::new(*b, *q1),
                ]
            })
            .collect();
        BezierSlerpCurve { arcs }
    }

    /// The control points of every segment, `[q_n, a_n, b_{n+1}, q_{n+1}]`.
    pub fn control_points(keys: &[DQuat], spacing: &KeySpacing) -> Vec<[DQuat; 4]> {
        let key_count = keys.len();
        if key_count < 2 {
            return Vec::new();
        }
        let mut q = keys.to_vec();
        sign_consistent(&mut q);
        let m = key_count - 1;
        let third = 1.0 / 3.0;
        let mut after = vec![DQuat::IDENTITY; key_count];
        let mut before = vec![DQuat::IDENTITY; key_count];
        if key_count == 2 {
            // Two keys: the control points sit on the arc at 1/3 and 2/3.
            after[0] = slerp(q[0], q[1], third);
            before[1] = slerp(q[1], q[0], third);
        } else {
            for n in 1..m {
                let a_bar = bisect(double(q[n - 1], q[n]), q[n + 1]);
                let (stretch_before, stretch_after) = spacing.tangent_stretch(n);
                after[n] = slerp(q[n], a_bar, third * stretch_after);
                before[n] = slerp(q[n], a_bar, -third * stretch_before);
            }
            let first = reflected_through(q[2], q[1], spacing.first_ratio());
            let last = reflected_through(q[m - 2], q[m - 1], spacing.last_ratio());
            after[0] = slerp(q[0], first, third);
            before[m] = slerp(q[m], last, third);
        }
        (0..m)
            .map(|n| [q[n], after[n], before[n + 1], q[n + 1]])
            .collect()
    }
}

/// `p` reflected through `q` (Shoemake's Double), then walked back from `q`
/// to the fraction `ratio` of the way (1 on uniform keys: the reflection).
fn reflected_through(p: DQuat, q: DQuat, ratio: f64) -> DQuat {
    let reflected = double(p, q);
    if ratio == 1.0 {
        reflected
    } else {
        slerp(q, reflected, ratio)
    }
}

impl Curve for BezierSlerpCurve {
    type Value = DQuat;

    fn evaluate(&self, segment: usize, t: f64) -> DQuat {
        let [first, middle, last] = &self.arcs[segment];
        let (p0a, ab, bp1) = (first.at(t), middle.at(t), last.at(t));
        let (left, right) = (SlerpArc::new(p0a, ab).at(t), SlerpArc::new(ab, bp1).at(t));
        SlerpArc::new(left, right).at(t)
    }
}

impl RotationCurve for BezierSlerpCurve {
    const NAME: &'static str = "spherical Bezier";
    const REACH: usize = 1;

    fn through(keys: &[DQuat], spacing: &KeySpacing) -> Self {
        BezierSlerpCurve::timed(keys, spacing)
    }
}

/// Shoemake's spherical quadrangle interpolation (SIGGRAPH 1987 course
/// notes; docs/MOCAP.md scheme 5): on segment `n`,
/// `Squad = Slerp(Slerp(q_n, q_{n+1}, t), Slerp(s_n, s_{n+1}, t), 2t(1−t))`
/// with inner points `s_n = q_n · exp(−(log(q_n⁻¹q_{n+1}) + log(q_n⁻¹q_{n−1}))/4)`
/// (`s_0 = q_0`, `s_m = q_m`). C¹ at interior keys; one frame costs three
/// slerps where Bezier SLERP's De Casteljau costs six.
pub struct SquadCurve {
    /// Per segment, the two fixed arcs `q_n → q_{n+1}` and `s_n → s_{n+1}`.
    arcs: Vec<[SlerpArc; 2]>,
}

impl SquadCurve {
    /// Builds the curve through keys one time unit apart; `keys` are made
    /// sign-consistent first.
    pub fn new(keys: &[DQuat]) -> Self {
        SquadCurve::timed(keys, &KeySpacing::uniform(keys.len()))
    }

    /// The curve through keys at the times `spacing` gives: each inner point
    /// is moved so that the velocity in time is the same on both sides of
    /// its key ([`SquadCurve::inner_points`]).
    pub fn timed(keys: &[DQuat], spacing: &KeySpacing) -> Self {
        let mut q = keys.to_vec();
        sign_consistent(&mut q);
        let inner = Self::inner_points(&q, spacing);
        let arcs = (0..q.len().saturating_sub(1))
            .map(|n| {
                [
                    SlerpArc::plain(q[n], q[n + 1]),
                    SlerpArc::plain(inner[n], inner[n + 1]),
                ]
            })
            .collect();
        SquadCurve { arcs }
    }

    /// The inner points `s_n` of sign-consistent keys `q`. With
    /// `L⁺ = log(q_n⁻¹q_{n+1})`, `L⁻ = log(q_n⁻¹q_{n−1})`:
    /// `s_n = q_n · exp(−(L⁺ + L⁻)/4 + (L⁺ − L⁻)·c_n/2)`, where `c_n` is how
    /// far key n sits off the middle of its neighbours in time
    /// ([`KeySpacing::off_centre`], 0 on uniform keys). Equivalently
    /// `s_n = q_n · exp(−(h_{n−1}L⁺ + h_nL⁻)/(2(h_{n−1} + h_n)))`: the
    /// tangents are then `h_n·ω_n` and `h_{n−1}·ω_n` with
    /// `ω_n = (L⁺ − L⁻)/(h_{n−1} + h_n)`, the same velocity in time on both
    /// sides.
    pub fn inner_points(q: &[DQuat], spacing: &KeySpacing) -> Vec<DQuat> {
        let last = q.len().saturating_sub(1);
        (0..q.len())
            .map(|n| {
                if n == 0 || n == last {
                    return q[n];
                }
                let inverse = q[n].conjugate();
                let (towards_next, towards_previous) =
                    (quat_log(inverse * q[n + 1]), quat_log(inverse * q[n - 1]));
                let tangent = towards_next + towards_previous;
                let uneven = (towards_next - towards_previous) * (spacing.off_centre(n) / 2.0);
                (q[n] * quat_exp(-tangent / 4.0 + uneven)).normalize()
            })
            .collect()
    }
}

impl Curve for SquadCurve {
    type Value = DQuat;

    fn evaluate(&self, segment: usize, t: f64) -> DQuat {
        let [keys, inner] = &self.arcs[segment];
        SlerpArc::plain(keys.at(t), inner.at(t)).at(2.0 * t * (1.0 - t))
    }
}

impl RotationCurve for SquadCurve {
    const NAME: &'static str = "squad";
    const REACH: usize = 1;

    fn through(keys: &[DQuat], spacing: &KeySpacing) -> Self {
        SquadCurve::timed(keys, spacing)
    }
}
