//! Forward kinematics: the world rotation and segment of every joint for a
//! pose, for any skeleton ([`crate::skeleton`]'s one model).
//!
//! - Rotation: `W_j = W_p · C_j · M_j · C_j⁻¹` (`W_root = C · M · C⁻¹`), M_j
//!   from the joint's angles in its rotation order, C_j its ASF axis frame
//!   (the identity for BVH, where it is skipped).
//! - Segment: it starts at the parent's segment end (the root at its
//!   translation) and ends at `start + W · v`, where v is the ASF bone's
//!   `direction · length` turned by the bone's own `W_j` (docs/MOCAP.md "Rotations"), or the BVH
//!   joint's OFFSET (position channels replacing its components) turned by
//!   the parent's `W_p` (docs/MOCAP.md "BVH input"), so that a BVH segment runs
//!   from the parent joint to the joint.
//! - End Sites: a segment from their joint to `p_j + W_j · offset`.
//!
//! The points every error figure compares are the segments' ends: every ASF
//! bone's end (the root's is the root position); every BVH joint, then
//! every End Site. Positions are in the skeleton's length units;
//! [`crate::skeleton::Units::centimetres_per_unit`] converts.

use glam::{DMat3, DQuat, DVec3};

use crate::motion::Pose;
use crate::rotation::AxisOrder;
use crate::skeleton::{SegmentFrame, Skeleton};

/// The parts of a skeleton forward kinematics needs, precomputed.
#[derive(Clone, Debug)]
pub struct Kinematics {
    parents_first: Vec<usize>,
    parent: Vec<Option<usize>>,
    /// `(C, C⁻¹)` of each joint, `None` where C is the identity (BVH).
    axis: Vec<Option<(DMat3, DMat3)>>,
    order: Vec<AxisOrder>,
    /// Each joint's rest segment vector (ASF `direction · length`, BVH OFFSET).
    rest_vector: Vec<DVec3>,
    /// Each joint's translation slot in the pose (root: slot 0).
    translation_slot: Vec<Option<usize>>,
    segment_frame: SegmentFrame,
    end_sites: Vec<(usize, DVec3)>,
}

/// Where a segment is in one pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BonePlacement {
    /// World rotation `W` of the joint it belongs to.
    pub rotation: DMat3,
    /// Where the segment starts (its parent's end; the root translation for the root).
    pub start: DVec3,
    /// Where the segment ends: the point error figures compare.
    pub end: DVec3,
}

impl Kinematics {
    pub fn new(skeleton: &Skeleton) -> Kinematics {
        let bones = skeleton.bones();
        let bvh = skeleton.segment_frame == SegmentFrame::Parent;
        Kinematics {
            parents_first: skeleton.parents_first().to_vec(),
            parent: bones.iter().map(|bone| bone.parent).collect(),
            axis: bones
                .iter()
                .map(|bone| {
                    (!bvh).then(|| {
                        let axis = bone.axis_matrix();
                        (axis, axis.transpose())
                    })
                })
                .collect(),
            order: bones.iter().map(|bone| bone.rotation_order).collect(),
            rest_vector: bones
                .iter()
                .map(|bone| match bvh {
                    true => bone.offset,
                    false => bone.direction * bone.length,
                })
                .collect(),
            translation_slot: (0..bones.len())
                .map(|bone| skeleton.translation_slot(bone))
                .collect(),
            segment_frame: skeleton.segment_frame,
            end_sites: skeleton
                .end_sites
                .iter()
                .map(|site| (site.joint, site.offset))
                .collect(),
        }
    }

    pub fn bone_count(&self) -> usize {
        self.parent.len()
    }

    /// How many placements a pose gives: one per joint, then one per End Site.
    pub fn point_count(&self) -> usize {
        self.parent.len() + self.end_sites.len()
    }

    /// Places every segment for `pose` into `placements` (joints by index,
    /// then End Sites).
    pub fn solve_into(&self, pose: Pose<'_>, placements: &mut Vec<BonePlacement>) {
        self.solve_rotations_into(
            |slot| pose.translation(slot),
            |bone| self.order[bone].matrix(pose.rotation(bone)),
            placements,
        );
    }

    /// Places every segment for a pose given as each translated joint's
    /// translation (by slot) and each joint's rotation matrix `M_j` (as
    /// [`AxisOrder::matrix`] makes it from its angles).
    pub fn solve_rotations_into(
        &self,
        translation_of: impl Fn(usize) -> DVec3,
        rotation_of: impl Fn(usize) -> DMat3,
        placements: &mut Vec<BonePlacement>,
    ) {
        placements.clear();
        placements.resize(self.point_count(), BonePlacement::default());
        for &bone in &self.parents_first {
            let local = match &self.axis[bone] {
                Some((axis, inverse)) => *axis * rotation_of(bone) * *inverse,
                None => rotation_of(bone),
            };
            let vector = match (self.segment_frame, self.translation_slot[bone]) {
                (SegmentFrame::Parent, Some(slot)) if self.parent[bone].is_some() => {
                    translation_of(slot)
                }
                _ => self.rest_vector[bone],
            };
            placements[bone] = match self.parent[bone] {
                Some(parent) => {
                    let parent = placements[parent];
                    let rotation = parent.rotation * local;
                    let turn = match self.segment_frame {
                        SegmentFrame::Own => rotation,
                        SegmentFrame::Parent => parent.rotation,
                    };
                    BonePlacement {
                        rotation,
                        start: parent.end,
                        end: parent.end + turn * vector,
                    }
                }
                None => self.place_root(local, translation_of(0), vector),
            };
        }
        let joints = self.parent.len();
        for (site, &(joint, offset)) in self.end_sites.iter().enumerate() {
            let at = placements[joint];
            placements[joints + site] = BonePlacement {
                rotation: at.rotation,
                start: at.end,
                end: at.end + at.rotation * offset,
            };
        }
    }

    /// The root's segment: ASF from the root translation along its own
    /// vector; BVH at its translation (OFFSET with position channels applied).
    fn place_root(&self, rotation: DMat3, translation: DVec3, vector: DVec3) -> BonePlacement {
        match self.segment_frame {
            SegmentFrame::Own => BonePlacement {
                rotation,
                start: translation,
                end: translation + rotation * vector,
            },
            SegmentFrame::Parent => BonePlacement {
                rotation,
                start: translation,
                end: translation,
            },
        }
    }

    /// For each point (joints by index, then End Sites), the joints whose
    /// rotation moves it, each with the most the point can be from that
    /// joint's centre of rotation in any pose (the lengths of the segments
    /// between, summed), in skeleton units: a turn of the joint by `δ`
    /// radians moves the point by at most `δ` times that. `None` where a
    /// joint other than the root is translated (its translation would move
    /// points too).
    pub fn levers(&self) -> Option<Vec<Vec<(usize, f64)>>> {
        let translated_below_root = (0..self.bone_count())
            .any(|bone| self.parent[bone].is_some() && self.translation_slot[bone].is_some());
        if translated_below_root {
            return None;
        }
        let mut levers: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.point_count()];
        let reach = |levers: &[(usize, f64)], length: f64| -> Vec<(usize, f64)> {
            levers
                .iter()
                .map(|&(joint, r)| (joint, r + length))
                .collect()
        };
        for &bone in &self.parents_first {
            let length = self.rest_vector[bone].length();
            // ASF: a bone's own turn swings its end about its start; BVH: a
            // joint's position moves with its parent's turn only.
            let (inherited, turning) = match (self.parent[bone], self.segment_frame) {
                (Some(parent), SegmentFrame::Own) => (reach(&levers[parent], length), bone),
                (Some(parent), SegmentFrame::Parent) => (reach(&levers[parent], length), parent),
                (None, SegmentFrame::Own) => (Vec::new(), bone),
                (None, SegmentFrame::Parent) => {
                    continue;
                }
            };
            let mut own = inherited;
            own.push((turning, length));
            levers[bone] = own;
        }
        let joints = self.bone_count();
        for (site, &(joint, offset)) in self.end_sites.iter().enumerate() {
            let length = offset.length();
            let mut own = reach(&levers[joint], length);
            own.push((joint, length));
            levers[joints + site] = own;
        }
        Some(levers)
    }

    /// Every placement for `pose` (joints by index, then End Sites).
    pub fn solve(&self, pose: Pose<'_>) -> Vec<BonePlacement> {
        let mut placements = Vec::with_capacity(self.point_count());
        self.solve_into(pose, &mut placements);
        placements
    }

    /// The world position of every point (each segment's end: for ASF each
    /// bone's end, the root's being the root translation; for BVH each
    /// joint, then each End Site), in the skeleton's length units.
    pub fn joint_positions(&self, pose: Pose<'_>) -> Vec<DVec3> {
        self.solve(pose)
            .iter()
            .map(|placement| placement.end)
            .collect()
    }
}

/// A joint's transform relative to its parent joint, as a scene graph (glTF)
/// holds it: the joint sits at `translation` in its parent's frame and turns
/// by `rotation` (ASF: `C · M · C⁻¹` at the bone's start; BVH: `M` at the
/// joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalTransform {
    pub rotation: DQuat,
    pub translation: DVec3,
}

/// The fixed points a scene graph hangs below the joints: each ASF leaf
/// bone's end, each BVH End Site, as (joint, offset in its frame, name).
pub fn tips(skeleton: &Skeleton) -> Vec<(usize, DVec3, String)> {
    let mut tips: Vec<(usize, DVec3, String)> = match skeleton.segment_frame {
        SegmentFrame::Own => skeleton
            .bones()
            .iter()
            .enumerate()
            .filter(|(_, bone)| bone.children.is_empty())
            .map(|(index, bone)| (index, bone.direction * bone.length, String::new()))
            .collect(),
        SegmentFrame::Parent => skeleton
            .end_sites
            .iter()
            .map(|site| (site.joint, site.offset, String::new()))
            .collect(),
    };
    let mut named: std::collections::HashMap<usize, usize> = Default::default();
    for (joint, _, name) in &mut tips {
        let seen = named.entry(*joint).or_default();
        *name = match *seen {
            0 => format!("{}/end", skeleton.bone(*joint).name),
            n => format!("{}/end.{n}", skeleton.bone(*joint).name),
        };
        *seen += 1;
    }
    tips
}

impl Kinematics {
    /// Every joint's [`LocalTransform`] for `pose`, by joint index.
    pub fn local_transforms(&self, pose: Pose<'_>) -> Vec<LocalTransform> {
        (0..self.bone_count())
            .map(|joint| {
                let angles = self.order[joint].quat(pose.rotation(joint));
                let rotation = match &self.axis[joint] {
                    Some((axis, _)) => {
                        let axis = DQuat::from_mat3(axis);
                        axis * angles * axis.conjugate()
                    }
                    None => angles,
                };
                let translation = match (self.parent[joint], self.translation_slot[joint]) {
                    (None, _) => pose.translation(0),
                    (Some(_), Some(slot)) if self.segment_frame == SegmentFrame::Parent => {
                        pose.translation(slot)
                    }
                    (Some(parent), _) => match self.segment_frame {
                        SegmentFrame::Own => self.rest_vector[parent],
                        SegmentFrame::Parent => self.rest_vector[joint],
                    },
                };
                LocalTransform {
                    rotation,
                    translation,
                }
            })
            .collect()
    }
}

/// Forward kinematics of an ASF skeleton in each joint's own axis frame, for
/// evaluating many poses fast: with `V_j = W_j · C_j`,
/// `V_j = V_p · (C_p⁻¹ · C_j) · M_j` (`V_root = C · M`) and the segment's end
/// `p_j = p_p + V_j · (C_j⁻¹ · v_j)`. In exact arithmetic these are
/// [`Kinematics::solve_rotations_into`]'s positions, with one matrix product
/// fewer per joint and `M_j` applied axis by axis by the caller; they round
/// differently (by about 1e-15 of the skeleton's size).
#[derive(Clone, Debug)]
pub struct AxisChain {
    /// Parents first.
    joints: Vec<ChainJoint>,
    /// Each End Site's joint and its offset in the joint's axis frame.
    end_sites: Vec<(usize, DVec3)>,
    bones: usize,
}

#[derive(Clone, Copy, Debug)]
struct ChainJoint {
    bone: usize,
    parent: Option<usize>,
    /// `C_p⁻¹ · C_j` (the root: `C`); `None` for the identity, where the
    /// joint's axis frame is its parent's.
    relative: Option<DMat3>,
    /// `C_j⁻¹ · v_j`.
    segment: DVec3,
}

impl Kinematics {
    /// The [`AxisChain`] of an ASF skeleton; `None` for BVH, whose segments
    /// turn with the parent's frame.
    pub fn axis_chain(&self) -> Option<AxisChain> {
        if self.segment_frame != SegmentFrame::Own {
            return None;
        }
        let joints = self
            .parents_first
            .iter()
            .map(|&bone| {
                let (axis, inverse) = self.axis[bone]?;
                let relative = match self.parent[bone] {
                    Some(parent) => {
                        let (parent_axis, parent_inverse) = self.axis[parent]?;
                        (parent_axis != axis).then_some(parent_inverse * axis)
                    }
                    None => Some(axis),
                };
                Some(ChainJoint {
                    bone,
                    parent: self.parent[bone],
                    relative,
                    segment: inverse * self.rest_vector[bone],
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let end_sites = self
            .end_sites
            .iter()
            .map(|&(joint, offset)| Some((joint, self.axis[joint]?.1 * offset)))
            .collect::<Option<Vec<_>>>()?;
        Some(AxisChain {
            joints,
            end_sites,
            bones: self.parent.len(),
        })
    }
}

impl AxisChain {
    /// Every point's position (joints by index, then End Sites) into `ends`
    /// for the root translation `translation`, where `turn(bone, m)` is
    /// `m · M_bone`; `frames` holds each joint's `V`.
    pub fn solve(
        &self,
        translation: DVec3,
        mut turn: impl FnMut(usize, DMat3) -> DMat3,
        frames: &mut Vec<DMat3>,
        ends: &mut Vec<DVec3>,
    ) {
        frames.resize(self.bones, DMat3::IDENTITY);
        ends.resize(self.bones + self.end_sites.len(), DVec3::ZERO);
        for joint in &self.joints {
            let (parent_frame, start) = match joint.parent {
                Some(parent) => (frames[parent], ends[parent]),
                None => (DMat3::IDENTITY, translation),
            };
            let base = match joint.relative {
                Some(relative) if joint.parent.is_some() => parent_frame * relative,
                Some(relative) => relative,
                None => parent_frame,
            };
            let frame = turn(joint.bone, base);
            frames[joint.bone] = frame;
            ends[joint.bone] = start + frame * joint.segment;
        }
        for (site, &(joint, offset)) in self.end_sites.iter().enumerate() {
            ends[self.bones + site] = ends[joint] + frames[joint] * offset;
        }
    }
}
