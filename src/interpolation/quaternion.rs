//! Rotation curves through unit-quaternion keys: SLERP, and Shoemake's
//! Bezier SLERP with control points pulled to 1/3 (MOCAP.md, schemes 3–4).
//! Every slerp takes the shorter arc.

use glam::DQuat;

use crate::rotation::{SlerpArc, bisect, double, same_hemisphere, slerp};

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

    pub fn evaluate(&self, segment: usize, t: f64) -> DQuat {
        self.arcs[segment].at(t)
    }
}

/// The spherical cubic Bezier through quaternion keys (Shoemake 1985 §4.2–4.4).
pub struct BezierSlerpCurve {
    /// Per segment, the first De Casteljau level's three fixed arcs:
    /// `q_n → a_n`, `a_n → b_{n+1}`, `b_{n+1} → q_{n+1}`.
    arcs: Vec<[SlerpArc; 3]>,
}

impl BezierSlerpCurve {
    /// Builds the curve; `keys` are made sign-consistent first.
    pub fn new(keys: &[DQuat]) -> Self {
        let controls = Self::control_points(keys);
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
    pub fn control_points(keys: &[DQuat]) -> Vec<[DQuat; 4]> {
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
                after[n] = slerp(q[n], a_bar, third);
                before[n] = slerp(q[n], a_bar, -third);
            }
            after[0] = slerp(q[0], double(q[2], q[1]), third);
            before[m] = slerp(q[m], double(q[m - 2], q[m - 1]), third);
        }
        (0..m)
            .map(|n| [q[n], after[n], before[n + 1], q[n + 1]])
            .collect()
    }

    pub fn evaluate(&self, segment: usize, t: f64) -> DQuat {
        let [first, middle, last] = &self.arcs[segment];
        let (p0a, ab, bp1) = (first.at(t), middle.at(t), last.at(t));
        let (left, right) = (SlerpArc::new(p0a, ab).at(t), SlerpArc::new(ab, bp1).at(t));
        SlerpArc::new(left, right).at(t)
    }
}
