//! Forward kinematics: the world rotation and end points of every bone for a
//! pose (docs/MOCAP.md): `G_b = G_p · C_b · M_b · C_b⁻¹`, `G_root = C_root · M_root · C_root⁻¹`;
//! a bone starts where its parent ends and ends at `start + G_b · (direction · length)`;
//! the root sits at the AMC root translation. Positions are in ASF/AMC length
//! units; [`crate::skeleton::Units::centimetres_per_unit`] converts.

use glam::{DMat3, DVec3};

use crate::motion::Pose;
use crate::rotation::euler_to_matrix;
use crate::skeleton::Skeleton;

/// The parts of a skeleton forward kinematics needs, precomputed.
#[derive(Clone, Debug)]
pub struct Kinematics {
    parents_first: Vec<usize>,
    parent: Vec<Option<usize>>,
    axis: Vec<DMat3>,
    axis_inverse: Vec<DMat3>,
    /// `direction · length` of each bone, world frame of the rest pose.
    rest_vector: Vec<DVec3>,
}

/// Where a bone is in one pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BonePlacement {
    /// World rotation `G_b`.
    pub rotation: DMat3,
    /// Where the bone starts (its parent's end; the root translation for the root).
    pub start: DVec3,
    /// Where the bone ends: `start + G_b · (direction · length)`.
    pub end: DVec3,
}

impl Kinematics {
    pub fn new(skeleton: &Skeleton) -> Kinematics {
        let bones = skeleton.bones();
        Kinematics {
            parents_first: skeleton.parents_first().to_vec(),
            parent: bones.iter().map(|bone| bone.parent).collect(),
            axis: bones.iter().map(|bone| bone.axis_matrix()).collect(),
            axis_inverse: bones
                .iter()
                .map(|bone| bone.axis_matrix().transpose())
                .collect(),
            rest_vector: bones
                .iter()
                .map(|bone| bone.direction * bone.length)
                .collect(),
        }
    }

    pub fn bone_count(&self) -> usize {
        self.parent.len()
    }

    /// Places every bone for `pose` into `placements` (indexed by bone).
    pub fn solve_into(&self, pose: Pose<'_>, placements: &mut Vec<BonePlacement>) {
        self.solve_rotations_into(
            pose.root_translation(),
            |bone| euler_to_matrix(pose.rotation(bone)),
            placements,
        );
    }

    /// Places every bone for a pose given as the root translation and each
    /// bone's AMC rotation matrix `M_b` (as [`euler_to_matrix`] makes it).
    pub fn solve_rotations_into(
        &self,
        root_translation: DVec3,
        rotation_of: impl Fn(usize) -> DMat3,
        placements: &mut Vec<BonePlacement>,
    ) {
        placements.clear();
        placements.resize(self.bone_count(), BonePlacement::default());
        for &bone in &self.parents_first {
            let local = self.axis[bone] * rotation_of(bone) * self.axis_inverse[bone];
            let (rotation, start) = match self.parent[bone] {
                Some(parent) => (placements[parent].rotation * local, placements[parent].end),
                None => (local, root_translation),
            };
            placements[bone] = BonePlacement {
                rotation,
                start,
                end: start + rotation * self.rest_vector[bone],
            };
        }
    }

    /// Every bone's placement for `pose`, indexed by bone.
    pub fn solve(&self, pose: Pose<'_>) -> Vec<BonePlacement> {
        let mut placements = Vec::with_capacity(self.bone_count());
        self.solve_into(pose, &mut placements);
        placements
    }

    /// The world position of every joint (each bone's end; the root's is the
    /// root translation), indexed by bone, in ASF/AMC length units.
    pub fn joint_positions(&self, pose: Pose<'_>) -> Vec<DVec3> {
        self.solve(pose)
            .iter()
            .map(|placement| placement.end)
            .collect()
    }
}
