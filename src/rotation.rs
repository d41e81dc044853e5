//! Rotation math in f64: Euler triples (degrees) ↔ matrices ↔ unit
//! quaternions, the equivalent Euler triple nearest another, shorter-arc
//! slerp, and the geodesic angle between two rotations.
//!
//! Conventions (docs/MOCAP.md): an AMC triple `(rx, ry, rz)` is the matrix
//! `M = Rz(rz) · Ry(ry) · Rx(rx)` acting on column vectors (Rx applied first).

use glam::{DMat3, DQuat, DVec3, DVec4};

/// Below this `cos(ry)` (docs/MOCAP.md: 16 machine epsilons) the matrix → Euler
/// conversion treats the rotation as gimbal-locked and sets `rz = 0`.
pub const GIMBAL_LOCK_COS: f64 = 16.0 * f64::EPSILON;

/// Below this half-angle (radians) slerp falls back to normalized lerp; the
/// two differ there by far less than an ulp of the result.
pub const SLERP_NLERP_HALF_ANGLE: f64 = 1e-9;

/// A coordinate axis: `x`, `y` or `z` in specs and on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }

    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Rotation by `degrees` about this axis.
    pub fn rotation(self, degrees: f64) -> DMat3 {
        let radians = degrees.to_radians();
        match self {
            Axis::X => DMat3::from_rotation_x(radians),
            Axis::Y => DMat3::from_rotation_y(radians),
            Axis::Z => DMat3::from_rotation_z(radians),
        }
    }

    fn quat(self, degrees: f64) -> DQuat {
        let radians = degrees.to_radians();
        match self {
            Axis::X => DQuat::from_rotation_x(radians),
            Axis::Y => DQuat::from_rotation_y(radians),
            Axis::Z => DQuat::from_rotation_z(radians),
        }
    }
}

/// The order in which three axis rotations are applied, as an ASF `axis` line
/// writes it: `XYZ` applies X first, so its matrix is `Rz · Ry · Rx`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AxisOrder(pub [Axis; 3]);

impl AxisOrder {
    pub const XYZ: AxisOrder = AxisOrder([Axis::X, Axis::Y, Axis::Z]);

    /// Parses an order string such as `XYZ` or `zyx` (each axis once).
    pub fn parse(text: &str) -> Option<AxisOrder> {
        let mut axes = [Axis::X; 3];
        let mut chars = text.chars();
        for slot in &mut axes {
            *slot = match chars.next()?.to_ascii_uppercase() {
                'X' => Axis::X,
                'Y' => Axis::Y,
                'Z' => Axis::Z,
                _ => return None,
            };
        }
        let distinct = axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
        (chars.next().is_none() && distinct).then_some(AxisOrder(axes))
    }

    /// The unit quaternion for angles (degrees) indexed x, y, z, applied in
    /// this order (`q_3 · q_2 · q_1`; for `XYZ` exactly [`euler_to_quat`]).
    pub fn quat(self, angles: DVec3) -> DQuat {
        let [first, second, third] = self.0;
        third.quat(angles[third.index()])
            * second.quat(angles[second.index()])
            * first.quat(angles[first.index()])
    }

    /// The angles (degrees, indexed x, y, z, each in (−180°, 180°]) that give
    /// `m` in this order. `XYZ` is MOCAP.md's formula ([`matrix_to_euler`]);
    /// any other order is solved by it after relabelling the axes: with P the
    /// permutation taking this order's axes to X, Y, Z,
    /// `P · R_a(θ) · Pᵀ = R_{Pa}(det P · θ)`, so `P m Pᵀ = Rz·Ry·Rx` of the
    /// angles times `det P`.
    pub fn angles_of(self, m: DMat3) -> DVec3 {
        if self == AxisOrder::XYZ {
            return matrix_to_euler(m);
        }
        let (permutation, sign) = self.to_xyz();
        let solved = matrix_to_euler(permutation * m * permutation.transpose());
        self.angles_from_ordered(solved * sign)
    }

    /// [`Self::angles_of`] for a unit quaternion.
    pub fn angles_of_quat(self, q: DQuat) -> DVec3 {
        if self == AxisOrder::XYZ {
            return quat_to_euler(q);
        }
        self.angles_of(DMat3::from_quat(q.normalize()))
    }

    /// Among the angle triples that give the same rotation in this order as
    /// `angles` (each modulo 360°, and the flipped solution), the one nearest
    /// `reference`: [`nearest_equivalent_euler`] in the relabelled axes.
    pub fn nearest_equivalent(self, angles: DVec3, reference: DVec3) -> DVec3 {
        if self == AxisOrder::XYZ {
            return nearest_equivalent_euler(angles, reference);
        }
        let (_, sign) = self.to_xyz();
        let near = nearest_equivalent_euler(
            self.ordered_angles(angles) * sign,
            self.ordered_angles(reference) * sign,
        );
        self.angles_from_ordered(near * sign)
    }

    /// The permutation matrix P with `P·e_{order[k]} = e_k`, and det P.
    fn to_xyz(self) -> (DMat3, f64) {
        let mut columns = [DVec3::ZERO; 3];
        for (k, axis) in self.0.into_iter().enumerate() {
            columns[axis.index()] = DVec3::AXES[k];
        }
        let permutation = DMat3::from_cols(columns[0], columns[1], columns[2]);
        (permutation, permutation.determinant())
    }

    /// Angles indexed x, y, z → indexed by position in this order.
    fn ordered_angles(self, angles: DVec3) -> DVec3 {
        let [a, b, c] = self.0;
        DVec3::new(angles[a.index()], angles[b.index()], angles[c.index()])
    }

    /// Angles indexed by position in this order → indexed x, y, z.
    fn angles_from_ordered(self, ordered: DVec3) -> DVec3 {
        let mut angles = DVec3::ZERO;
        for (k, axis) in self.0.into_iter().enumerate() {
            angles[axis.index()] = ordered[k] + 0.0;
        }
        angles
    }

    /// The rotation for angles (degrees) indexed x, y, z, applied in this order.
    pub fn matrix(self, angles: DVec3) -> DMat3 {
        let [first, second, third] = self.0;
        third.rotation(angles[third.index()])
            * second.rotation(angles[second.index()])
            * first.rotation(angles[first.index()])
    }
}

impl std::fmt::Display for AxisOrder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for axis in self.0 {
            let letter = match axis {
                Axis::X => 'X',
                Axis::Y => 'Y',
                Axis::Z => 'Z',
            };
            write!(f, "{letter}")?;
        }
        Ok(())
    }
}

/// `Rz(rz) · Ry(ry) · Rx(rx)` for an AMC triple in degrees.
pub fn euler_to_matrix(euler_degrees: DVec3) -> DMat3 {
    AxisOrder::XYZ.matrix(euler_degrees)
}

/// The unit quaternion of an AMC triple in degrees (`qz · qy · qx`).
pub fn euler_to_quat(euler_degrees: DVec3) -> DQuat {
    Axis::Z.quat(euler_degrees.z) * Axis::Y.quat(euler_degrees.y) * Axis::X.quat(euler_degrees.x)
}

/// The AMC triple (degrees, each in (−180°, 180°]) of a rotation matrix,
/// by docs/MOCAP.md's formula for `M = Rz · Ry · Rx`.
pub fn matrix_to_euler(m: DMat3) -> DVec3 {
    // glam is column-major: m.col(c)[r] is R(r, c).
    let r = |row: usize, col: usize| m.col(col)[row];
    let cy = r(0, 0).hypot(r(1, 0));
    let (rx, ry, rz) = if cy > GIMBAL_LOCK_COS {
        (
            r(2, 1).atan2(r(2, 2)),
            (-r(2, 0)).atan2(cy),
            r(1, 0).atan2(r(0, 0)),
        )
    } else {
        ((-r(1, 2)).atan2(r(1, 1)), (-r(2, 0)).atan2(cy), 0.0)
    };
    DVec3::new(
        principal_degrees(rx.to_degrees()),
        principal_degrees(ry.to_degrees()),
        principal_degrees(rz.to_degrees()),
    )
}

/// The AMC triple (degrees) of a unit quaternion.
pub fn quat_to_euler(q: DQuat) -> DVec3 {
    matrix_to_euler(DMat3::from_quat(q.normalize()))
}

/// Maps an angle in degrees to (−180°, 180°]; also turns −0 into 0.
fn principal_degrees(degrees: f64) -> f64 {
    let wrapped = if degrees <= -180.0 {
        degrees + 360.0
    } else if degrees > 180.0 {
        degrees - 360.0
    } else {
        degrees
    };
    wrapped + 0.0
}

/// The angle equal to `degrees` modulo 360° that is nearest `reference`.
pub fn nearest_equivalent_angle(degrees: f64, reference: f64) -> f64 {
    let turns = ((reference - degrees) / 360.0).round();
    degrees + 360.0 * turns
}

/// Among the Euler triples that give the same rotation as `euler` (angles
/// modulo 360°, and the flipped solution `(rx+180°, 180°−ry, rz+180°)`), the
/// one nearest `reference` (squared distance summed over the three angles).
///
/// At gimbal lock (ry = ±90°) a continuum of triples exists; this function
/// only considers the two families above.
pub fn nearest_equivalent_euler(euler: DVec3, reference: DVec3) -> DVec3 {
    let fit = |candidate: DVec3| {
        DVec3::new(
            nearest_equivalent_angle(candidate.x, reference.x),
            nearest_equivalent_angle(candidate.y, reference.y),
            nearest_equivalent_angle(candidate.z, reference.z),
        )
    };
    let direct = fit(euler);
    let flipped = fit(DVec3::new(
        euler.x + 180.0,
        180.0 - euler.y,
        euler.z + 180.0,
    ));
    if (flipped - reference).length_squared() < (direct - reference).length_squared() {
        flipped
    } else {
        direct
    }
}

fn as_vec4(q: DQuat) -> DVec4 {
    DVec4::from(q)
}

fn from_vec4(v: DVec4) -> DQuat {
    DQuat::from_vec4(v)
}

/// `q` or `−q`, whichever lies on the same side as `reference` (dot ≥ 0).
pub fn same_hemisphere(q: DQuat, reference: DQuat) -> DQuat {
    if reference.dot(q) < 0.0 { -q } else { q }
}

/// The angle in radians between two unit 4-vectors, accurate for all angles
/// (`2·atan2(|a−b|, |a+b|)`: no `acos` of a dot product that rounds past 1).
fn angle_between_unit(a: DVec4, b: DVec4) -> f64 {
    2.0 * (a - b).length().atan2((a + b).length())
}

/// Spherical linear interpolation from `from` (u = 0) to `to` (u = 1) along
/// the shorter arc; `u` outside [0, 1] extrapolates along the same great
/// circle. Falls back to normalized lerp when the arc is tiny.
pub fn slerp(from: DQuat, to: DQuat, u: f64) -> DQuat {
    SlerpArc::new(from, to).at(u)
}

/// A great-circle arc from one unit quaternion to another, with its angle
/// precomputed so that each point along it costs one `sin_cos`.
#[derive(Clone, Copy, Debug)]
pub struct SlerpArc {
    from: DVec4,
    to: DVec4,
    /// Angle between the two 4-vectors (half the rotation angle).
    theta: f64,
    sin_theta: f64,
    cos_theta: f64,
    /// How many times `from → to` fits in the arc: 1, or 2 for a half turn
    /// (from → −from), which is walked as twice the quarter turn to a
    /// perpendicular point.
    laps: f64,
}

/// Below this chord |a + b| two unit 4-vectors count as opposite: no unique
/// great circle joins them.
const OPPOSITE_CHORD: f64 = 1e-12;

impl SlerpArc {
    /// How fast the rotation turns along the arc: radians per unit of `t`
    /// (twice the 4-vector angle, as many laps as it takes).
    pub fn turn_rate(&self) -> f64 {
        2.0 * self.theta * self.laps
    }

    /// The arc's angle θ between the two 4-vectors with its sine and
    /// cosine, where it is one lap (not a half turn walked as two).
    pub fn angle(&self) -> Option<(f64, f64, f64)> {
        (self.laps == 1.0).then_some((self.theta, self.sin_theta, self.cos_theta))
    }

    /// The shorter arc: `to` is negated first when `from·to < 0`.
    pub fn new(from: DQuat, to: DQuat) -> SlerpArc {
        SlerpArc::plain(from, same_hemisphere(to, from))
    }

    /// The arc from `from` to `to` exactly as given (no sign flip), so it may
    /// be the longer way round (SQUAD's slerps are plain). Where the two are
    /// opposite (no unique arc) it follows the great circle through the
    /// perpendicular point (−y, x, −w, z) of `from`.
    pub fn plain(from: DQuat, to: DQuat) -> SlerpArc {
        let (from4, to4) = (as_vec4(from), as_vec4(to));
        // For unit vectors, |a+b|/2 = cos(θ/2) and |a−b|/2 = sin(θ/2): θ from
        // atan2 (no acos of a dot product that rounds past 1), and sin θ,
        // cos θ by the double-angle formulas.
        let half_cos = (from4 + to4).length();
        let half_sin = (from4 - to4).length();
        if half_cos < OPPOSITE_CHORD {
            let perpendicular = DVec4::new(-from4.y, from4.x, -from4.w, from4.z);
            return SlerpArc {
                from: from4,
                to: perpendicular,
                theta: std::f64::consts::FRAC_PI_2,
                sin_theta: 1.0,
                cos_theta: 0.0,
                laps: 2.0,
            };
        }
        let theta = 2.0 * half_sin.atan2(half_cos);
        let radius_squared = half_cos * half_cos + half_sin * half_sin;
        SlerpArc {
            from: from4,
            to: to4,
            theta,
            sin_theta: 2.0 * half_cos * half_sin / radius_squared,
            cos_theta: (half_cos * half_cos - half_sin * half_sin) / radius_squared,
            laps: 1.0,
        }
    }

    /// The point at fraction `u` (0 → from, 1 → to, beyond extrapolates):
    /// `sin((1−u)θ)/sin θ · from + sin(uθ)/sin θ · to`.
    pub fn at(&self, u: f64) -> DQuat {
        let u = u * self.laps;
        let blended = if self.theta < SLERP_NLERP_HALF_ANGLE {
            self.from + (self.to - self.from) * u
        } else {
            let (sin_u, cos_u) = (u * self.theta).sin_cos();
            let to_weight = sin_u / self.sin_theta;
            // sin((1−u)θ) = sin θ cos uθ − cos θ sin uθ.
            let from_weight = cos_u - self.cos_theta * to_weight;
            self.from * from_weight + self.to * to_weight
        };
        from_vec4(blended.normalize())
    }
}

/// The quaternion logarithm of a unit quaternion (w, v): `v/|v| · atan2(|v|, w)`,
/// zero when `|v| = 0`.
pub fn quat_log(q: DQuat) -> DVec3 {
    let v = q.xyz();
    let length = v.length();
    if length == 0.0 {
        return DVec3::ZERO;
    }
    v * (length.atan2(q.w) / length)
}

/// The quaternion exponential of a pure quaternion u: `(cos|u|, u/|u| · sin|u|)`.
pub fn quat_exp(u: DVec3) -> DQuat {
    let length = u.length();
    if length == 0.0 {
        return DQuat::IDENTITY;
    }
    let (sin, cos) = length.sin_cos();
    let v = u * (sin / length);
    DQuat::from_xyzw(v.x, v.y, v.z, cos)
}

/// Shoemake's `Double(p, q) = 2(p·q)q − p`: `p` reflected through `q`.
pub fn double(p: DQuat, q: DQuat) -> DQuat {
    let (p, q) = (as_vec4(p), as_vec4(q));
    from_vec4((q * (2.0 * p.dot(q)) - p).normalize())
}

/// Shoemake's `Bisect(p, q)`: the midpoint of the shorter arc from `p` to `q`.
pub fn bisect(p: DQuat, q: DQuat) -> DQuat {
    let sum = as_vec4(p) + as_vec4(same_hemisphere(q, p));
    from_vec4(sum.normalize())
}

/// The rotation angle in degrees that takes rotation `a` to rotation `b`
/// (`q` and `−q` are the same rotation; the result is in [0°, 180°]).
pub fn rotation_angle_between(a: DQuat, b: DQuat) -> f64 {
    let (a, b) = (as_vec4(a), as_vec4(same_hemisphere(b, a)));
    // Half of the rotation angle is the angle between the two 4-vectors.
    (2.0 * angle_between_unit(a, b)).to_degrees().min(180.0)
}

/// The rotation angle in degrees between two AMC Euler triples.
pub fn euler_angle_between(a: DVec3, b: DVec3) -> f64 {
    rotation_angle_between(euler_to_quat(a), euler_to_quat(b))
}
