//! The joint-position error of a segment under a candidate schedule,
//! computed without building whole motions: each segment is interpolated on
//! the window of keys it depends on (its two keys and the scheme's reach
//! either side, which gives exactly the values of the whole curve), posed by
//! forward kinematics from rotation matrices, and compared with the input's
//! joint positions. Per-thread buffers ([`Scratch`]) keep a segment's
//! evaluation free of allocations of its own.
//!
//! For exact selection's bound search this module also owns a fast kernel
//! (linear Euler and SLERP on ASF skeletons, [`Problem::fast_check`]): the
//! same interpolation, posed in the joints' axis frames
//! ([`crate::kinematics::AxisChain`]) with sines and cosines stepped from
//! frame to frame. It rounds differently from the reference, so it only
//! answers what is clear by [`FAST_MARGIN_CM`].

mod drift;
mod pair;
mod strided;

use std::cell::Cell;

use glam::{DMat3, DQuat, DVec3};

use crate::interpolation::euler::{LinearCurve, lerp};
use crate::interpolation::quaternion::SlerpCurve;
use crate::interpolation::{
    ChannelCurve, ChannelRule, KeySpacing, QuaternionRule, RotationCurve, RotationRule, Scheme,
    SchemeInfo, SegmentPoint,
};
use crate::kinematics::{AxisChain, BonePlacement, Kinematics};
use crate::motion::Motion;
use crate::rotation::{Axis, AxisOrder, SlerpArc, same_hemisphere};
use crate::skeleton::{ROOT, Skeleton};

/// A frame's joint-position error: every point (each ASF bone's end point,
/// the root's being the root position; each BVH joint and End Site) against
/// the input's, in centimetres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameError {
    /// Sum over the joints of the squared distance, cm².
    pub squared: f64,
    /// The largest distance, cm.
    pub max: f64,
}

/// Buffers one thread reuses from segment to segment ([`Problem::scratch`]):
/// the frames last interpolated, their translations and rotation matrices,
/// and room for forward kinematics.
#[derive(Default)]
pub struct Scratch {
    points: Vec<SegmentPoint>,
    keys: Vec<f64>,
    values: Vec<f64>,
    eulers: Vec<DVec3>,
    quaternion_keys: Vec<DQuat>,
    quaternions: Vec<DQuat>,
    /// Translations, point-major over slots.
    translations: Vec<DVec3>,
    /// Rotation matrices `M_b`, point-major over the moving bones.
    rotations: Vec<DMat3>,
    /// `M_b` of the bones without dofs: the identity.
    local: Vec<DMat3>,
    placements: Cell<Vec<BonePlacement>>,
    /// The fast kernel's segment: root translation keys, per moving bone
    /// its angles' keys (radians, in its axis order) or its arc, and room
    /// for a pose.
    fast_translation: [DVec3; 2],
    fast_angles: Vec<[AngleKeys; 3]>,
    fast_arcs: Vec<ArcKeys>,
    /// Per Euler angle (three a bone) or per arc, its turn at this frame
    /// and its step per frame, radians (set up once the middle frame passes).
    fast_rotors: Vec<Rotor>,
    fast_steps: Vec<f64>,
    fast_frames: Vec<DMat3>,
    fast_ends: Vec<DVec3>,
    /// For the strided evaluation, every turn at the middle frame and its
    /// steps of 1, 2, 4, … frames ([`strided`]).
    strided: strided::Turns,
    /// The exact search's frames still to visit, as intervals in bisection
    /// order, and the batch it interpolates next.
    pub(super) bisection: std::collections::VecDeque<(usize, usize)>,
    pub(super) batch: Vec<usize>,
    /// The error distance of each frame of that segment visited in this
    /// evaluation, cm (0 where not).
    pub(super) norms: Vec<f64>,
    /// Each point's distance at the middle frame, where the last exact
    /// evaluation began there (empty otherwise), cm.
    pub(super) middle: Vec<f64>,
    /// The keys of the segment last interpolated by the prepared path.
    pair: pair::PairKeys,
}

impl Scratch {
    /// `frames` as the points of segment `segment` from key `start` to key
    /// `end`.
    fn set_points(&mut self, frames: &[usize], segment: usize, (start, end): (usize, usize)) {
        let span = (end - start) as f64;
        self.points.clear();
        self.points.extend(frames.iter().map(|&frame| SegmentPoint {
            frame,
            segment,
            t: (frame - start) as f64 / span,
        }));
    }

    /// Zero translations for `slots` translated joints at every point, ready
    /// to be filled point-major.
    fn reset_translations(&mut self, slots: usize) {
        self.translations.clear();
        self.translations
            .resize(self.points.len() * slots, DVec3::ZERO);
    }

    /// `len` identity rotations, ready to be filled point-major.
    fn reset_rotations(&mut self, len: usize) {
        self.rotations.clear();
        self.rotations.resize(len, DMat3::IDENTITY);
    }
}

/// One Euler angle's keys on a segment, radians; `None` where both are 0
/// (no turn at all).
#[derive(Clone, Copy, Debug)]
struct AngleKeys {
    axis: Axis,
    keys: Option<(f64, f64)>,
}

/// One axis's rotation ([`Axis::rotation`]), kept for the last angle asked.
struct AxisTurn {
    axis: Axis,
    degrees: Option<f64>,
    matrix: DMat3,
}

impl AxisTurn {
    fn new(axis: Axis) -> AxisTurn {
        AxisTurn {
            axis,
            degrees: None,
            matrix: DMat3::IDENTITY,
        }
    }

    /// `axis.rotation(degrees)`, computed again only for another angle
    /// (bit for bit).
    #[inline]
    fn matrix(&mut self, degrees: f64) -> DMat3 {
        if self.degrees.map(f64::to_bits) != Some(degrees.to_bits()) {
            self.matrix = self.axis.rotation(degrees);
            self.degrees = Some(degrees);
        }
        self.matrix
    }
}

/// What every segment evaluation reads: the input, posed once.
pub struct Problem<'a> {
    pub skeleton: &'a Skeleton,
    pub motion: &'a Motion,
    pub scheme: Scheme,
    info: &'static SchemeInfo,
    kinematics: Kinematics,
    centimetres: f64,
    /// Bones that have dofs (the others never turn).
    moving: Vec<usize>,
    /// Each bone's index in `moving`, if it has dofs.
    slot_of: Vec<Option<usize>>,
    /// Input point positions, frame-major (`frame * points + point`).
    input_positions: Vec<DVec3>,
    /// Input rotations as quaternions, frame-major over `moving` (quaternion
    /// schemes only).
    input_rotations: Vec<DQuat>,
    /// The fast kernel, where the scheme and skeleton allow it.
    fast: Option<Fast>,
    /// The prepared path of [`Problem::interpolate_pair`], where the scheme
    /// has one.
    pair_rule: Option<pair::PairRule>,
    /// How fast a segment's frame error can change, where the scheme and
    /// skeleton allow a bound (`drift`).
    drift: Option<drift::Drift>,
    /// The most work, `frames² / keys`, for which a K-key search is run
    /// exactly ([`super::WORK_LIMIT`] unless set); past it the local
    /// search's keys stand, labelled heuristic.
    pub work_limit: usize,
    /// Where the exact search counts the first keys it has done, if anywhere.
    pub progress: Option<indicatif::ProgressBar>,
    /// [`Problem::input_fingerprint`], once made.
    fingerprint: std::sync::OnceLock<u64>,
}

impl<'a> Problem<'a> {
    pub fn new(skeleton: &'a Skeleton, motion: &'a Motion, scheme: Scheme) -> Problem<'a> {
        let kinematics = Kinematics::new(skeleton);
        let bones = motion.bone_count();
        let mut input_positions =
            Vec::with_capacity(motion.frame_count() * kinematics.point_count());
        let mut placements = Vec::new();
        for frame in 0..motion.frame_count() {
            kinematics.solve_into(motion.pose(frame), &mut placements);
            input_positions.extend(placements.iter().map(|placement| placement.end));
        }
        let moving: Vec<usize> = (0..bones)
            .filter(|&bone| skeleton.bone(bone).has_dofs())
            .collect();
        let mut slot_of = vec![None; bones];
        for (slot, &bone) in moving.iter().enumerate() {
            slot_of[bone] = Some(slot);
        }
        let input_rotations = if scheme.uses_quaternions() {
            (0..motion.frame_count())
                .flat_map(|frame| {
                    moving
                        .iter()
                        .map(move |&bone| motion.pose(frame).rotation_quat(bone))
                })
                .collect()
        } else {
            Vec::new()
        };
        let fast = Fast::new(&kinematics, scheme.info());
        let centimetres = skeleton.units.centimetres_per_unit();
        let drift = drift::Drift::new(
            &kinematics,
            scheme.info(),
            &slot_of,
            &input_positions,
            centimetres,
        );
        Problem {
            drift,
            fast,
            pair_rule: pair::PairRule::of(scheme.info()),
            skeleton,
            motion,
            scheme,
            info: scheme.info(),
            kinematics,
            centimetres,
            moving,
            slot_of,
            input_positions,
            input_rotations,
            work_limit: super::WORK_LIMIT,
            progress: None,
            fingerprint: std::sync::OnceLock::new(),
        }
    }

    pub fn frame_count(&self) -> usize {
        self.motion.frame_count()
    }

    /// A fingerprint of what a search reads: every input point's position
    /// and every channel value, bit for bit, and the length unit (made once
    /// per problem).
    pub(super) fn input_fingerprint(&self) -> u64 {
        *self.fingerprint.get_or_init(|| {
            let positions = self.input_positions.iter().flat_map(|p| p.to_array());
            let channels = self
                .motion
                .poses()
                .flat_map(|pose| pose.channels().iter().copied());
            let counts = [
                self.frame_count(),
                self.input_positions.len(),
                self.motion.channels_per_frame(),
            ];
            let values = positions.chain(channels).chain([self.centimetres]);
            super::shared::fingerprint(values, &counts)
        })
    }

    /// The errors of the frames strictly inside segment `segment` of `keys`
    /// (increasing key frames), in frame order.
    pub fn segment_errors(&self, keys: &[usize], segment: usize) -> Vec<FrameError> {
        let (start, end) = (keys[segment], keys[segment + 1]);
        if end - start < 2 {
            return Vec::new();
        }
        let frames: Vec<usize> = (start + 1..end).collect();
        self.frame_errors(keys, segment, &frames)
    }

    /// The errors of `frames`, strictly inside segment `segment` of `keys`
    /// (increasing key frames): each the same as [`Problem::segment_errors`]
    /// gives it.
    pub fn frame_errors(
        &self,
        keys: &[usize],
        segment: usize,
        frames: &[usize],
    ) -> Vec<FrameError> {
        let reach = self.scheme.reach();
        let first = segment.saturating_sub(reach);
        let last = (segment + 1 + reach).min(keys.len() - 1);
        self.window_errors(&keys[first..=last], segment - first, frames)
    }

    /// The errors of `frames` (strictly between `start` and `end`) when
    /// `start` and `end` are consecutive keys and the scheme's segments depend
    /// on their two keys alone (reach 0, see [`Scheme::reach`]): what exact
    /// selection evaluates.
    pub fn pair_errors(&self, start: usize, end: usize, frames: &[usize]) -> Vec<FrameError> {
        let mut scratch = self.scratch();
        self.interpolate_pair(start, end, frames, &mut scratch);
        (0..frames.len())
            .map(|index| self.interpolated_error(index, &scratch))
            .collect()
    }

    /// The root point's position at `frame` in centimetres (the root is one
    /// of the joints every frame's error measures).
    pub fn root_point_cm(&self, frame: usize) -> DVec3 {
        let points = self.input_positions.len() / self.motion.frame_count();
        self.input_positions[frame * points + ROOT] * self.centimetres
    }

    /// Whether the root point is the root translation (a BVH root, or an ASF
    /// root of no length) and that is interpolated linearly between keys.
    pub fn linear_root(&self) -> bool {
        let at_translation = self.skeleton.is_bvh() || self.skeleton.bone(ROOT).length == 0.0;
        self.info.translation.curve == LinearCurve::NAME && at_translation
    }

    /// The errors of `frames` inside segment `segment` of the key `window`
    /// (the segment's two keys and the scheme's reach either side).
    fn window_errors(&self, window: &[usize], segment: usize, frames: &[usize]) -> Vec<FrameError> {
        let mut scratch = self.scratch();
        self.interpolate_window(window, segment, frames, &mut scratch);
        (0..frames.len())
            .map(|index| self.interpolated_error(index, &scratch))
            .collect()
    }

    /// Buffers for [`Problem::interpolate_pair`], sized for this problem.
    pub fn scratch(&self) -> Scratch {
        Scratch {
            local: vec![DMat3::IDENTITY; self.motion.bone_count()],
            ..Scratch::default()
        }
    }

    /// Interpolates `frames` (strictly between `start` and `end`) into
    /// `scratch` when `start` and `end` are consecutive keys and the scheme's
    /// segments depend on their two keys alone (reach 0): what exact
    /// selection evaluates. [`Problem::interpolated_error`] then poses them.
    /// The segment's keys are prepared once (`pair`), so a `scratch` belongs
    /// to the problem that made it.
    pub fn interpolate_pair(
        &self,
        start: usize,
        end: usize,
        frames: &[usize],
        scratch: &mut Scratch,
    ) {
        debug_assert_eq!(self.scheme.reach(), 0);
        match self.pair_rule {
            Some(rule) => self.interpolate_prepared_pair(rule, start, end, frames, scratch),
            None => self.interpolate_window(&[start, end], 0, frames, scratch),
        }
    }

    /// Interpolates `frames` inside segment `segment` of the key `window`
    /// into `scratch`: every translation and moving bone's rotation matrix.
    fn interpolate_window(
        &self,
        window: &[usize],
        segment: usize,
        frames: &[usize],
        scratch: &mut Scratch,
    ) {
        let spacing = KeySpacing::at_frames(window);
        scratch.set_points(frames, segment, (window[segment], window[segment + 1]));
        self.translations(window, &spacing, scratch);
        match self.info.rotations {
            RotationRule::EulerChannels(rule) => {
                self.euler_rotations(rule, window, &spacing, scratch)
            }
            RotationRule::Quaternions(rule) => {
                self.quaternion_rotations(rule, window, &spacing, scratch)
            }
        }
    }

    /// The error of the `index`-th frame of the last interpolation into
    /// `scratch`, posed by forward kinematics.
    pub fn interpolated_error(&self, index: usize, scratch: &Scratch) -> FrameError {
        let mut placements = scratch.placements.take();
        self.pose_interpolated(index, scratch, &mut placements);
        let error = self.compare(scratch.points[index].frame, &placements);
        scratch.placements.set(placements);
        error
    }

    /// The `index`-th frame of the last interpolation into `scratch`, posed
    /// by forward kinematics into `placements`.
    fn pose_interpolated(
        &self,
        index: usize,
        scratch: &Scratch,
        placements: &mut Vec<BonePlacement>,
    ) {
        let moving_count = self.moving.len();
        let rotations = &scratch.rotations[index * moving_count..(index + 1) * moving_count];
        let translated = &scratch.translations[index * self.motion.translation_count()..];
        self.kinematics.solve_rotations_into(
            |slot| translated[slot],
            |bone| match self.slot_of[bone] {
                Some(slot) => rotations[slot],
                None => scratch.local[bone],
            },
            placements,
        );
    }

    /// Each point's distance from the input at `frame`, cm, in the pose the
    /// last [`Problem::interpolated_error`] into `scratch` solved (which
    /// must be that frame's).
    pub(super) fn last_distances(&self, frame: usize, scratch: &Scratch, distances: &mut Vec<f64>) {
        let placements = scratch.placements.take();
        let ends = placements.iter().map(|placement| placement.end);
        self.point_distances(frame, ends, distances);
        scratch.placements.set(placements);
    }

    /// Each point's distance from the input at `frame`, cm, the points at
    /// `ends` (every point, in order).
    fn point_distances(
        &self,
        frame: usize,
        ends: impl ExactSizeIterator<Item = DVec3>,
        distances: &mut Vec<f64>,
    ) {
        let points = ends.len();
        let input = &self.input_positions[frame * points..(frame + 1) * points];
        distances.clear();
        distances.extend(
            (ends.zip(input)).map(|(end, expected)| (end - *expected).length() * self.centimetres),
        );
    }

    /// Every translated joint's translation at each point, point-major.
    fn translations(&self, window: &[usize], spacing: &KeySpacing, scratch: &mut Scratch) {
        let slots = self.motion.translation_count();
        scratch.reset_translations(slots);
        let points = &scratch.points;
        for channel in 0..self.motion.translation_channels() {
            let keys = self.channel_keys(window, channel, &mut scratch.keys);
            self.info
                .translation
                .evaluate(keys, spacing, points, &mut scratch.values);
            for (index, &value) in scratch.values.iter().enumerate() {
                scratch.translations[index * slots + channel / 3][channel % 3] = value;
            }
        }
    }

    /// Each moving bone's rotation matrix `M_b` at each point, point-major,
    /// for Euler channels: [`AxisOrder::matrix`], each axis's rotation
    /// reused while its angle stays the same (a channel without a dof).
    fn euler_rotations(
        &self,
        rule: ChannelRule,
        window: &[usize],
        spacing: &KeySpacing,
        scratch: &mut Scratch,
    ) {
        let (moving_count, count) = (self.moving.len(), scratch.points.len());
        scratch.reset_rotations(count * moving_count);
        scratch.eulers.resize(count, DVec3::ZERO);
        for (slot, &bone) in self.moving.iter().enumerate() {
            for axis in 0..3 {
                let channel = self.motion.rotation_channel(bone) + axis;
                let keys = self.channel_keys(window, channel, &mut scratch.keys);
                rule.evaluate(keys, spacing, &scratch.points, &mut scratch.values);
                for (euler, &value) in scratch.eulers.iter_mut().zip(&scratch.values) {
                    euler[axis] = value;
                }
            }
            let AxisOrder([first, second, third]) = self.motion.layout().joint(bone).order;
            let mut turns = [first, second, third].map(AxisTurn::new);
            for (index, euler) in scratch.eulers[..count].iter().enumerate() {
                let matrix = turns[2].matrix(euler[third.index()])
                    * turns[1].matrix(euler[second.index()])
                    * turns[0].matrix(euler[first.index()]);
                scratch.rotations[index * moving_count + slot] = matrix;
            }
        }
    }

    /// Each moving bone's rotation matrix at each point, point-major, for a
    /// quaternion curve.
    fn quaternion_rotations(
        &self,
        rule: QuaternionRule,
        window: &[usize],
        spacing: &KeySpacing,
        scratch: &mut Scratch,
    ) {
        let (moving_count, count) = (self.moving.len(), scratch.points.len());
        scratch.reset_rotations(count * moving_count);
        for slot in 0..moving_count {
            scratch.quaternion_keys.clear();
            scratch.quaternion_keys.extend(
                window
                    .iter()
                    .map(|&frame| self.input_rotations[frame * moving_count + slot]),
            );
            rule.evaluate(
                &scratch.quaternion_keys,
                spacing,
                &scratch.points,
                &mut scratch.quaternions,
            );
            for (index, quaternion) in scratch.quaternions.iter().enumerate() {
                scratch.rotations[index * moving_count + slot] = DMat3::from_quat(*quaternion);
            }
        }
    }

    /// One channel's values at the `window` keys, in `keys`.
    fn channel_keys<'k>(
        &self,
        window: &[usize],
        channel: usize,
        keys: &'k mut Vec<f64>,
    ) -> &'k [f64] {
        keys.clear();
        keys.extend(
            window
                .iter()
                .map(|&frame| self.motion.channel(frame, channel)),
        );
        keys
    }

    /// The frame's error, from its interpolated placements.
    fn compare(&self, frame: usize, placements: &[BonePlacement]) -> FrameError {
        let points = placements.len();
        let input = &self.input_positions[frame * points..(frame + 1) * points];
        let mut error = FrameError::default();
        for (placement, expected) in placements.iter().zip(input) {
            let distance = (placement.end - *expected).length() * self.centimetres;
            error.squared += distance * distance;
            error.max = error.max.max(distance);
        }
        error
    }

    /// Points per frame (for RMS over points and frames).
    pub fn joints_per_frame(&self) -> usize {
        self.kinematics.point_count()
    }
}

/// How far the fast kernel's point distances may be from the reference's,
/// cm. The two differ only by rounding (a reassociated matrix chain, about
/// 1e-12 cm on a human skeleton); a decision clear by this much is the
/// reference's decision.
pub const FAST_MARGIN_CM: f64 = 1e-6;

/// What the fast kernel says of a segment against a bound on every joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FastCheck {
    /// Some frame is over the bound by more than [`FAST_MARGIN_CM`].
    Over,
    /// Every frame is within the bound by more than the margin; the summed
    /// squared error is within `margin` cm² of the reference's.
    Within { squared: f64, margin: f64 },
    /// The frames visited already sum to more than the limit asked, by more
    /// than their margin (the reference's sum is over it too).
    OverLimit,
    /// Too near the bound to tell: ask the reference.
    Near,
}

/// The fast kernel for linear Euler and SLERP on ASF skeletons: the same
/// interpolated rotations, posed by [`AxisChain`] with each Euler axis
/// applied as its own rotation.
struct Fast {
    chain: AxisChain,
    slerp: bool,
}

impl Fast {
    fn new(kinematics: &Kinematics, info: &SchemeInfo) -> Option<Fast> {
        if info.translation.curve != LinearCurve::NAME {
            return None;
        }
        let slerp = match info.rotations {
            RotationRule::EulerChannels(rule) if rule.curve == LinearCurve::NAME => false,
            RotationRule::Quaternions(rule) if rule.curve == SlerpCurve::NAME => true,
            _ => return None,
        };
        Some(Fast {
            chain: kinematics.axis_chain()?,
            slerp,
        })
    }
}

impl Problem<'_> {
    /// The fast kernel's verdict on segment (`start`, `end`) against
    /// `bound` cm (the middle frame first, then the others in order), or
    /// `None` where the scheme or skeleton has no fast kernel.
    pub fn fast_check(
        &self,
        start: usize,
        end: usize,
        bound: f64,
        scratch: &mut Scratch,
    ) -> Option<FastCheck> {
        self.fast_check_under(start, end, bound, f64::INFINITY, scratch)
    }

    /// [`Problem::fast_check`], stopping as soon as the frames visited sum
    /// surely to more than `limit` cm² ([`FastCheck::OverLimit`]).
    pub fn fast_check_under(
        &self,
        start: usize,
        end: usize,
        bound: f64,
        limit: f64,
        scratch: &mut Scratch,
    ) -> Option<FastCheck> {
        let fast = self.fast.as_ref()?;
        self.fast_prepare(fast, start, end, scratch);
        let middle = (start + end) / 2;
        self.fast_seed(fast, start, end, middle, scratch);
        let mut total = self.fast_error(fast, start, end, middle, scratch);
        let per_point = 2.0 * bound * FAST_MARGIN_CM + FAST_MARGIN_CM * FAST_MARGIN_CM;
        let joints = self.joints_per_frame() as f64;
        // |d² − d'²| ≤ 2·d·δ + δ² per point, and the sums' own rounding.
        let margin =
            |frames: f64, squared: f64| frames * joints * per_point + 1e-12 * (1.0 + squared);
        let mut visited = 1.0;
        let over_limit = |visited: f64, squared: f64| squared - margin(visited, squared) > limit;
        let mut verdict = if total.max > bound + FAST_MARGIN_CM {
            Some(FastCheck::Over)
        } else if over_limit(visited, total.squared) {
            Some(FastCheck::OverLimit)
        } else {
            None
        };
        if verdict.is_none() {
            self.fast_sweep(fast, start, end, scratch, |frame, error| {
                if frame != middle {
                    total.squared += error.squared;
                    total.max = total.max.max(error.max);
                    visited += 1.0;
                }
                if total.max > bound + FAST_MARGIN_CM {
                    verdict = Some(FastCheck::Over);
                } else if over_limit(visited, total.squared) {
                    verdict = Some(FastCheck::OverLimit);
                }
                verdict.is_none()
            });
        }
        if verdict.is_some() {
            return verdict;
        }
        if total.max > bound - FAST_MARGIN_CM {
            return Some(FastCheck::Near);
        }
        let frames = (end - start - 1) as f64;
        Some(FastCheck::Within {
            squared: total.squared,
            margin: margin(frames, total.squared),
        })
    }

    /// Every frame inside the segment in order, posed by the fast kernel
    /// (its turns stepped from frame to frame, seeded afresh every
    /// [`RESEED`] frames), until `visit` says stop.
    fn fast_sweep(
        &self,
        fast: &Fast,
        start: usize,
        end: usize,
        scratch: &mut Scratch,
        mut visit: impl FnMut(usize, FrameError) -> bool,
    ) {
        for (rotor, &step) in scratch.fast_rotors.iter_mut().zip(&scratch.fast_steps) {
            rotor.set_step(step);
        }
        for frame in start + 1..end {
            if (frame - start - 1).is_multiple_of(RESEED) {
                self.fast_seed(fast, start, end, frame, scratch);
            } else {
                scratch.fast_rotors.iter_mut().for_each(Rotor::step);
            }
            if !visit(frame, self.fast_error(fast, start, end, frame, scratch)) {
                return;
            }
        }
    }

    /// The fast kernel's keys for segment (`start`, `end`).
    fn fast_prepare(&self, fast: &Fast, start: usize, end: usize, scratch: &mut Scratch) {
        let pose = |frame: usize| self.motion.pose(frame);
        scratch.fast_translation = [pose(start).translation(0), pose(end).translation(0)];
        let span = (end - start) as f64;
        scratch.fast_rotors.clear();
        scratch.fast_steps.clear();
        if fast.slerp {
            let moving_count = self.moving.len();
            scratch.fast_arcs.clear();
            scratch.fast_arcs.extend((0..moving_count).map(|slot| {
                let key = |frame: usize| self.input_rotations[frame * moving_count + slot];
                ArcKeys::new(key(start), key(end))
            }));
            let steps = scratch
                .fast_arcs
                .iter()
                .map(|arc| arc.theta.unwrap_or(0.0) / span);
            scratch.fast_steps.extend(steps);
            scratch.fast_rotors.resize(moving_count, Rotor::default());
            return;
        }
        scratch.fast_angles.clear();
        scratch.fast_angles.extend(self.moving.iter().map(|&bone| {
            let (from, to) = (pose(start).rotation(bone), pose(end).rotation(bone));
            let AxisOrder(axes) = self.motion.layout().joint(bone).order;
            axes.map(|axis| {
                let (a, b) = (from[axis.index()], to[axis.index()]);
                AngleKeys {
                    axis,
                    keys: (a != 0.0 || b != 0.0).then_some((a, b)),
                }
            })
        }));
        let steps = scratch
            .fast_angles
            .iter()
            .flatten()
            .map(|angle| match angle.keys {
                Some((a, b)) => (b - a).to_radians() / span,
                None => 0.0,
            });
        scratch.fast_steps.extend(steps);
        let rotors = scratch.fast_steps.len();
        scratch.fast_rotors.resize(rotors, Rotor::default());
    }

    /// Sets every turn to its value at `frame` (sine and cosine of the
    /// interpolated angle).
    fn fast_seed(
        &self,
        fast: &Fast,
        start: usize,
        end: usize,
        frame: usize,
        scratch: &mut Scratch,
    ) {
        let t = (frame - start) as f64 / (end - start) as f64;
        if fast.slerp {
            for (rotor, arc) in scratch.fast_rotors.iter_mut().zip(&scratch.fast_arcs) {
                rotor.seed(t * arc.theta.unwrap_or(0.0));
            }
            return;
        }
        let angles = scratch.fast_angles.iter().flatten();
        for (rotor, angle) in scratch.fast_rotors.iter_mut().zip(angles) {
            if let Some((a, b)) = angle.keys {
                rotor.seed(lerp(a, b, t).to_radians());
            }
        }
    }

    /// Frame `frame`'s error by the fast kernel, from its turns as they are.
    fn fast_error(
        &self,
        fast: &Fast,
        start: usize,
        end: usize,
        frame: usize,
        scratch: &mut Scratch,
    ) -> FrameError {
        let t = (frame - start) as f64 / (end - start) as f64;
        let [from, to] = scratch.fast_translation;
        let translation = from + (to - from) * t;
        let mut frames = std::mem::take(&mut scratch.fast_frames);
        let mut ends = std::mem::take(&mut scratch.fast_ends);
        let rotors = &scratch.fast_rotors;
        if fast.slerp {
            let arcs = &scratch.fast_arcs;
            let turn =
                |slot: usize, m: DMat3| m * DMat3::from_quat(arcs[slot].at(t, &rotors[slot]));
            fast.chain
                .solve(translation, self.fast_turn(turn), &mut frames, &mut ends);
        } else {
            let angles = &scratch.fast_angles;
            let turn = |slot: usize, m: DMat3| {
                euler_turn(m, &angles[slot], &rotors[3 * slot..3 * slot + 3])
            };
            fast.chain
                .solve(translation, self.fast_turn(turn), &mut frames, &mut ends);
        }
        let error = self.compare_points(frame, &ends);
        scratch.fast_frames = frames;
        scratch.fast_ends = ends;
        error
    }

    /// `turn` by moving slot, as [`AxisChain::solve`] asks it by bone.
    fn fast_turn(&self, turn: impl Fn(usize, DMat3) -> DMat3) -> impl FnMut(usize, DMat3) -> DMat3 {
        move |bone, m| match self.slot_of[bone] {
            Some(slot) => turn(slot, m),
            None => m,
        }
    }

    /// The frame's error from its points' positions.
    fn compare_points(&self, frame: usize, ends: &[DVec3]) -> FrameError {
        let points = ends.len();
        let input = &self.input_positions[frame * points..(frame + 1) * points];
        let mut error = FrameError::default();
        for (end, expected) in ends.iter().zip(input) {
            let distance = (*end - *expected).length() * self.centimetres;
            error.squared += distance * distance;
            error.max = error.max.max(distance);
        }
        error
    }
}

/// How many frames the fast kernel steps its turns before computing them
/// afresh: the drift of stepping stays a few dozen roundings.
const RESEED: usize = 32;

/// The sine and cosine of an angle that grows by a fixed step per frame,
/// stepped by the angle-sum formulas (no `sin_cos` per frame).
#[derive(Clone, Copy, Debug, Default)]
struct Rotor {
    sin: f64,
    cos: f64,
    step_sin: f64,
    step_cos: f64,
}

impl Rotor {
    fn set_step(&mut self, step: f64) {
        (self.step_sin, self.step_cos) = step.sin_cos();
    }

    fn seed(&mut self, angle: f64) {
        (self.sin, self.cos) = angle.sin_cos();
    }

    fn step(&mut self) {
        let (sin, cos) = (self.sin, self.cos);
        self.sin = sin * self.step_cos + cos * self.step_sin;
        self.cos = cos * self.step_cos - sin * self.step_sin;
    }
}

/// One bone's arc on a segment: the reference [`SlerpArc`], and where the
/// arc is neither tiny nor a half turn, its angle θ and what
/// `sin((1−u)θ)/sin θ · from + sin(uθ)/sin θ · to` needs besides `uθ`.
struct ArcKeys {
    arc: SlerpArc,
    from: DQuat,
    to: DQuat,
    theta: Option<f64>,
    cos_theta: f64,
    inverse_sin: f64,
}

impl ArcKeys {
    fn new(from: DQuat, to: DQuat) -> ArcKeys {
        let arc = SlerpArc::new(from, to);
        let to = same_hemisphere(to, from);
        let half_cos = (from + to).length();
        let (theta, sin_theta, cos_theta) = arc.angle().unwrap_or((0.0, 0.0, 1.0));
        // Far from SlerpArc's own special cases (nlerp, opposite keys).
        let regular = half_cos > 1e-6 && theta > 1e-6;
        ArcKeys {
            arc,
            from,
            to,
            theta: regular.then_some(theta),
            cos_theta,
            inverse_sin: 1.0 / sin_theta,
        }
    }

    /// The rotation at `t`, `rotor` holding the sine and cosine of `tθ`.
    fn at(&self, t: f64, rotor: &Rotor) -> DQuat {
        if self.theta.is_none() {
            return self.arc.at(t);
        }
        let to_weight = rotor.sin * self.inverse_sin;
        let from_weight = rotor.cos - self.cos_theta * to_weight;
        self.from * from_weight + self.to * to_weight
    }
}

/// `m · M` for `M = R_third · R_second · R_first` (angles' sines and cosines
/// by position in the axis order), one axis at a time; an axis that never
/// turns is skipped.
#[inline(always)]
fn euler_turn(m: DMat3, angles: &[AngleKeys; 3], turns: &[Rotor]) -> DMat3 {
    let mut m = m;
    for k in (0..3).rev() {
        if angles[k].keys.is_some() {
            m = axis_turn(m, angles[k].axis, (turns[k].sin, turns[k].cos));
        }
    }
    m
}

/// `m · R_axis(θ)` from `(sin θ, cos θ)`: two columns mixed, one kept.
#[inline(always)]
fn axis_turn(m: DMat3, axis: Axis, (s, c): (f64, f64)) -> DMat3 {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    match axis {
        Axis::X => DMat3::from_cols(x, y * c + z * s, z * c - y * s),
        Axis::Y => DMat3::from_cols(x * c - z * s, y, x * s + z * c),
        Axis::Z => DMat3::from_cols(x * c + y * s, y * c - x * s, z),
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::formats::{read_amc, read_asf};

    /// The shipped dance (131_04), for the tests of segment evaluation and
    /// exact selection.
    pub(in crate::adaptive) fn dance() -> (Skeleton, Motion) {
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
        let skeleton = read_asf(data.join("131-dance.asf.gz")).unwrap();
        let motion = read_amc(data.join("131_04-dance.amc.gz"), &skeleton).unwrap();
        (skeleton, motion)
    }

    /// `frames` frames of the dance from `first`.
    pub(in crate::adaptive) fn dance_window(first: usize, frames: usize) -> (Skeleton, Motion) {
        let (skeleton, motion) = dance();
        let per_frame = motion.channels_per_frame();
        let channels: Vec<f64> = (first..first + frames)
            .flat_map(|frame| (0..per_frame).map(move |channel| (frame, channel)))
            .map(|(frame, channel)| motion.channel(frame, channel))
            .collect();
        let layout = motion.layout().clone();
        let window = Motion::from_channels_with(motion.bone_count(), layout, frames, channels);
        (skeleton, window)
    }

    /// The exact schemes, whose segments the tests evaluate as pairs.
    pub(in crate::adaptive) const EXACT: [Scheme; 2] = [Scheme::LinearEuler, Scheme::Slerp];

    /// Every point of segment (`start`, `end`) at each of its frames, keys
    /// included, as the exact searches interpolate it, cm.
    fn interpolated_points(problem: &Problem<'_>, start: usize, end: usize) -> Vec<Vec<DVec3>> {
        let points = problem.kinematics.point_count();
        let input = |frame: usize| -> Vec<DVec3> {
            let positions = &problem.input_positions[frame * points..(frame + 1) * points];
            positions.iter().map(|p| *p * problem.centimetres).collect()
        };
        let inside: Vec<usize> = (start + 1..end).collect();
        let mut scratch = problem.scratch();
        problem.interpolate_pair(start, end, &inside, &mut scratch);
        let mut frames = vec![input(start)];
        for index in 0..inside.len() {
            let mut placements = Vec::new();
            problem.pose_interpolated(index, &scratch, &mut placements);
            frames.push(
                placements
                    .iter()
                    .map(|p| p.end * problem.centimetres)
                    .collect(),
            );
        }
        frames.push(input(end));
        frames
    }

    /// The dance as read, and as the BVH the tool writes of it, read back.
    fn dance_as_asf_and_bvh() -> [(Skeleton, Motion); 2] {
        let (skeleton, motion) = dance();
        let text = crate::formats::bvh_text(&skeleton, &motion);
        let path = std::path::Path::new("dance.bvh");
        let units = crate::skeleton::Units::in_centimetres(1.0);
        let bvh = crate::formats::parse_bvh(path, &text, units).unwrap();
        [(skeleton, motion), bvh]
    }

    /// The middle frames of two segments from one key (linear Euler, the
    /// dance as ASF and as BVH) are no further apart, point by point, than
    /// [`Problem::middles_apart`] allows, and neither are the points' errors.
    #[test]
    fn two_middle_poses_from_one_key_are_no_further_apart_than_allowed() {
        let mut checked = 0;
        for (skeleton, motion) in &dance_as_asf_and_bvh() {
            let problem = Problem::new(skeleton, motion, Scheme::LinearEuler);
            for start in [0, 300, 700] {
                let ends = [start + 2, start + 9, start + 40, start + 41, start + 120];
                let middles: Vec<Vec<DVec3>> = ends
                    .iter()
                    .map(|&end| {
                        interpolated_points(&problem, start, end)[(end - start) / 2].clone()
                    })
                    .collect();
                let points = problem.kinematics.point_count();
                let input = |frame: usize, point: usize| {
                    problem.input_positions[frame * points + point] * problem.centimetres
                };
                for (a, &there) in ends.iter().enumerate() {
                    for (b, &here) in ends.iter().enumerate() {
                        let apart = problem.middles_apart(start, there, here).unwrap();
                        let (m_there, m_here) = ((start + there) / 2, (start + here) / 2);
                        for point in 0..points {
                            let (p, q) = (middles[a][point], middles[b][point]);
                            let error = |pose: DVec3, frame| (pose - input(frame, point)).length();
                            let errors = error(p, m_there) - error(q, m_here);
                            let case =
                                format!("start {start}, ends {there} and {here}, point {point}");
                            assert!((p - q).length() <= apart[point], "{case}");
                            assert!(errors.abs() <= apart[point], "{case}");
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 4_000, "{checked}");
        let (skeleton, motion) = dance();
        let slerp = Problem::new(&skeleton, &motion, Scheme::Slerp);
        assert!(slerp.middles_apart(0, 40, 50).is_none());
    }

    /// Where one joint alone turns, at a constant rate, the drift bound is
    /// nearly what the points move: the dance's first pose held for 101
    /// frames with the root turning through 90° about its first axis: the
    /// fastest frame moves the points more than half the drift (the levers
    /// run to the joint, not to its axis, and along the bones, not straight),
    /// so a rate off by a factor of two would show.
    #[test]
    fn the_drift_of_one_turning_joint_is_nearly_what_its_points_move() {
        let (skeleton, dance) = dance();
        let per_frame = dance.channels_per_frame();
        let turned = dance.rotation_channel(ROOT);
        let frames = 101;
        let held = &dance;
        let channels: Vec<f64> = (0..frames)
            .flat_map(|frame| {
                (0..per_frame).map(move |channel| match channel == turned {
                    true => 90.0 * frame as f64 / (frames - 1) as f64,
                    false => held.channel(0, channel),
                })
            })
            .collect();
        let layout = dance.layout().clone();
        let motion = Motion::from_channels_with(dance.bone_count(), layout, frames, channels);
        let problem = Problem::new(&skeleton, &motion, Scheme::LinearEuler);
        let drift = problem
            .interpolated_drift(0, frames - 1)
            .expect("drift data");
        let points = interpolated_points(&problem, 0, frames - 1);
        let fastest = points
            .windows(2)
            .map(|pair| {
                let moved: f64 = pair[0]
                    .iter()
                    .zip(&pair[1])
                    .map(|(p, q)| (*p - *q).length_squared())
                    .sum();
                moved.sqrt()
            })
            .fold(0.0, f64::max);
        assert!(fastest <= drift, "moved {fastest}, drift {drift}");
        assert!(fastest >= 0.5 * drift, "moved {fastest}, drift {drift}");
    }

    /// The drift bound holds on the reference's own poses and errors: on
    /// segments of the dance, as ASF and as the BVH the tool writes of it,
    /// for both exact schemes, the interpolated points (keys included) move
    /// from frame to frame no further than the drift allows, and so the
    /// error distances of any two frames are no further apart than the drift
    /// and the input's travel between them allow.
    #[test]
    fn a_segments_error_changes_no_faster_than_its_drift_allows() {
        let mut checked = 0;
        for (skeleton, motion) in &dance_as_asf_and_bvh() {
            for scheme in EXACT {
                let problem = Problem::new(skeleton, motion, scheme);
                for (start, end) in [(0, 40), (100, 107), (500, 700), (1000, 1085)] {
                    let inside: Vec<usize> = (start + 1..end).collect();
                    let mut norms = vec![0.0];
                    let errors = problem.pair_errors(start, end, &inside);
                    norms.extend(errors.iter().map(|error| error.squared.sqrt()));
                    norms.push(0.0);
                    let drift = problem.interpolated_drift(start, end).expect("drift data");
                    let points = interpolated_points(&problem, start, end);
                    for (a, first) in points.iter().enumerate() {
                        for (b, second) in points.iter().enumerate().skip(a + 1) {
                            let apart: f64 = first
                                .iter()
                                .zip(second)
                                .map(|(p, q)| (*p - *q).length_squared())
                                .sum();
                            let allowed = drift * (b - a) as f64;
                            assert!(
                                apart.sqrt() <= allowed,
                                "{scheme} ({start}, {end}), frames {a}, {b}: the points moved {}, allowed {allowed}",
                                apart.sqrt()
                            );
                        }
                    }
                    for (a, &first) in norms.iter().enumerate() {
                        for (b, &second) in norms.iter().enumerate().skip(a + 1) {
                            let travel = problem.input_travel(start + a, start + b).unwrap();
                            let allowed = drift * (b - a) as f64 + travel;
                            assert!(
                                (first - second).abs() <= allowed,
                                "{scheme} ({start}, {end}), frames {a}, {b}: {first} and {second}, allowed {allowed}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 80_000, "{checked}");
    }

    /// Every frame of a few segments of the dance, both exact schemes: the
    /// fast kernel's errors are the reference's to far within its margin.
    #[test]
    fn adaptive_fast_kernel_agrees_with_the_reference_far_within_its_margin() {
        let (skeleton, motion) = dance();
        for scheme in EXACT {
            let problem = Problem::new(&skeleton, &motion, scheme);
            let fast = problem.fast.as_ref().expect("a fast kernel for ASF");
            let mut scratch = problem.scratch();
            for (start, end) in [(0, 40), (100, 107), (500, 700), (1000, 1085)] {
                let frames: Vec<usize> = (start + 1..end).collect();
                let reference = problem.pair_errors(start, end, &frames);
                problem.fast_prepare(fast, start, end, &mut scratch);
                let mut checked = 0;
                problem.fast_sweep(fast, start, end, &mut scratch, |frame, error| {
                    let expected = reference[frame - start - 1];
                    let slack = 1e-3 * FAST_MARGIN_CM;
                    assert!((error.max - expected.max).abs() < slack, "{scheme} {frame}");
                    let squared = (error.squared - expected.squared).abs();
                    assert!(
                        squared < slack * (1.0 + expected.squared),
                        "{scheme} {frame}"
                    );
                    checked += 1;
                    true
                });
                assert_eq!(checked, frames.len());
            }
        }
    }
}
