//! Where a video's skeletons stand and how they are seen: the one place
//! that turns a motion's frames into the renderer's world and picks the
//! camera and the joint and bone sizes for them.
//!
//! - A CMU ASF skeleton is drawn as the course player draws it: its
//!   placements as they are, the course camera, the course's sizes.
//! - Any other skeleton (BVH) is first put in CMU ASF length units, so a
//!   person of any file unit stands at the course's scale, and is then seen
//!   through [`crate::camera::fit_motion`]: the course camera's angles,
//!   aimed at the bounds of what the video shows, with sizes scaled to the
//!   skeleton.

use glam::DVec3;

use crate::camera::{Camera, fit_motion, player_position};
use crate::kinematics::{BonePlacement, Kinematics};
use crate::motion::Motion;
use crate::skeleton::Skeleton;

/// Centimetres in one CMU ASF/AMC length unit (`length 0.45`): the unit the
/// course camera frames.
const CMU_CENTIMETRES_PER_UNIT: f64 = 2.54 / 0.45;

/// Forward kinematics into the renderer's world (before the player scale).
pub struct Poser {
    kinematics: Kinematics,
    /// The factor that puts a BVH skeleton's lengths in CMU ASF units;
    /// `None` for ASF (drawn exactly as the course draws it).
    scale: Option<f64>,
}

impl Poser {
    pub fn new(skeleton: &Skeleton) -> Poser {
        Poser {
            kinematics: Kinematics::new(skeleton),
            scale: skeleton
                .is_bvh()
                .then(|| skeleton.units.centimetres_per_unit() / CMU_CENTIMETRES_PER_UNIT),
        }
    }

    /// Every segment of `motion` at `frame`, placed in the world.
    pub fn solve(&self, motion: &Motion, frame: usize) -> Vec<BonePlacement> {
        let mut placements = self.kinematics.solve(motion.pose(frame));
        if let Some(scale) = self.scale {
            for placement in &mut placements {
                placement.start *= scale;
                placement.end *= scale;
            }
        }
        placements
    }

    /// The joint centres (player units) of `motions` at `frames`: what a
    /// picture of them must hold.
    pub fn joint_points(&self, motions: &[&Motion], frames: &[usize]) -> Vec<DVec3> {
        frames
            .iter()
            .flat_map(|&frame| motions.iter().map(move |motion| (motion, frame)))
            .flat_map(|(motion, frame)| self.solve(motion, frame))
            .map(|bone| player_position(bone.end))
            .collect()
    }
}

/// How a video's skeletons are seen when it does not follow the root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneView {
    pub camera: Camera,
    /// Joint and bone radii are the course's times this.
    pub size_scale: f64,
}

/// The view of `motions` (on `skeleton`) at `frames` in a picture of `size`:
/// the course camera and sizes for a CMU ASF skeleton (the assignment's
/// videos), a camera fitted to what is shown for any other.
pub fn scene_view(
    skeleton: &Skeleton,
    motions: &[&Motion],
    frames: &[usize],
    size: (u32, u32),
) -> SceneView {
    let course = SceneView {
        camera: Camera::course_default(size.0, size.1),
        size_scale: 1.0,
    };
    if !skeleton.is_bvh() {
        return course;
    }
    let poser = Poser::new(skeleton);
    let points: Vec<Vec<DVec3>> = frames
        .iter()
        .map(|&frame| poser.joint_points(motions, &[frame]))
        .collect();
    fit_motion(size, &points).map_or(course, |view| SceneView {
        camera: view.camera,
        size_scale: view.size_scale,
    })
}

/// The joint drawn with the larger head sphere: `head` (for BVH any case,
/// after a namespace such as Mixamo's `mixamorig:`).
pub fn head_joint(skeleton: &Skeleton) -> Option<usize> {
    skeleton.bone_index("head").or_else(|| {
        skeleton
            .is_bvh()
            .then(|| {
                skeleton.bone_names().position(|name| {
                    name.rsplit(':')
                        .next()
                        .is_some_and(|n| n.eq_ignore_ascii_case("head"))
                })
            })
            .flatten()
    })
}
