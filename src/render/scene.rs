//! What the GPU draws for a set of posed skeletons: one instance per bone
//! (cylinder), per joint (sphere) and per bone shadow, built on the CPU from
//! forward-kinematics placements.

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Mat4, Vec3};

use crate::camera::player_position;
use crate::kinematics::BonePlacement;

/// Radii in player units (≈ metres).
pub const BONE_RADIUS: f32 = 0.022;
pub const JOINT_RADIUS: f32 = 0.032;
pub const HEAD_RADIUS: f32 = 0.075;

/// How one skeleton is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkeletonStyle {
    pub colour: [f32; 3],
    /// Depth bias towards the camera in NDC units: where two skeletons
    /// coincide, the one with the larger bias is seen.
    pub depth_bias: f32,
}

/// The input motion: red, drawn first.
pub const INPUT_STYLE: SkeletonStyle = SkeletonStyle {
    colour: [0.86, 0.13, 0.12],
    depth_bias: 0.0,
};

/// The interpolated motion: green, drawn after the input with a small depth
/// bias (≈ 1 cm at the camera's distance), so wherever it coincides with the
/// input it is green that shows, and red appears exactly where the
/// interpolated pose departs from the input.
pub const INTERPOLATED_STYLE: SkeletonStyle = SkeletonStyle {
    colour: [0.10, 0.66, 0.22],
    depth_bias: 4e-6,
};

/// A posed skeleton to draw.
#[derive(Clone, Copy, Debug)]
pub struct PosedSkeleton<'a> {
    /// Placements from [`crate::Kinematics`], ASF/AMC units.
    pub placements: &'a [BonePlacement],
    /// Which bone gets the larger head sphere, if any.
    pub head: Option<usize>,
    pub style: SkeletonStyle,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MeshInstance {
    pub model: [[f32; 4]; 4],
    /// rgb and the depth bias.
    pub colour: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ShadowInstance {
    /// start.xz, end.xz on the ground.
    pub segment: [f32; 4],
    /// radius, strength, unused, unused.
    pub shape: [f32; 4],
}

/// Instances for one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameInstances {
    pub bones: Vec<MeshInstance>,
    pub joints: Vec<MeshInstance>,
    pub shadows: Vec<ShadowInstance>,
}

/// One frame of several pictures that share a base layer: the input
/// skeleton (and its shadows) of several videos of one motion, drawn once
/// and seen in each picture under that picture's overlay.
#[derive(Clone, Debug, Default)]
pub struct SharedFrame {
    /// Drawn in every picture.
    pub base: FrameInstances,
    /// One picture per overlay, each drawn over the base; with none, the
    /// base alone is the one picture.
    pub overlays: Vec<FrameInstances>,
    /// The camera of this frame and those after it (`None`: the one before).
    pub camera: Option<crate::camera::Camera>,
}

impl SharedFrame {
    /// How many pictures the frame makes.
    pub fn pictures(&self) -> usize {
        self.overlays.len().max(1)
    }

    /// The base, then each overlay.
    pub fn layers(&self) -> impl Iterator<Item = &FrameInstances> + Clone {
        std::iter::once(&self.base).chain(&self.overlays)
    }
}

fn to_f32(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// A cylinder from `start` to `end` of `radius`: the unit cylinder's +Y
/// axis mapped onto the bone.
fn cylinder_model(start: Vec3, end: Vec3, radius: f32) -> Option<Mat4> {
    let along = end - start;
    let length = along.length();
    if length < 1e-6 {
        return None;
    }
    let y = along / length;
    let reference = if y.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
    let x = reference.cross(y).normalize();
    let z = x.cross(y);
    Some(Mat4::from_cols(
        (x * radius).extend(0.0),
        (y * length).extend(0.0),
        (z * radius).extend(0.0),
        start.extend(1.0),
    ))
}

fn sphere_model(centre: Vec3, radius: f32) -> Mat4 {
    Mat4::from_scale_rotation_translation(Vec3::splat(radius), glam::Quat::IDENTITY, centre)
}

/// Projects a point along the light direction onto the ground (y = 0).
fn on_ground(point: Vec3, towards_light: Vec3) -> [f32; 2] {
    let along = point.y.max(0.0) / towards_light.y.max(0.2);
    let p = point - towards_light * along;
    [p.x, p.z]
}

impl FrameInstances {
    /// Builds the instances for the skeletons, in order (later ones are
    /// drawn over earlier ones). `towards_light` is a unit vector.
    pub fn build(skeletons: &[PosedSkeleton<'_>], towards_light: Vec3) -> FrameInstances {
        FrameInstances::build_sized(skeletons, towards_light, 1.0)
    }

    /// [`FrameInstances::build`] with joint, bone and shadow sizes `size_scale`
    /// times the course's (see [`crate::camera::MotionView::size_scale`]).
    pub fn build_sized(
        skeletons: &[PosedSkeleton<'_>],
        towards_light: Vec3,
        size_scale: f64,
    ) -> FrameInstances {
        let scale = size_scale as f32;
        let mut frame = FrameInstances::default();
        for skeleton in skeletons {
            let colour = [
                skeleton.style.colour[0],
                skeleton.style.colour[1],
                skeleton.style.colour[2],
                skeleton.style.depth_bias,
            ];
            for (bone, placement) in skeleton.placements.iter().enumerate() {
                let start = to_f32(player_position(placement.start));
                let end = to_f32(player_position(placement.end));
                if let Some(model) = cylinder_model(start, end, BONE_RADIUS * scale) {
                    frame.bones.push(MeshInstance {
                        model: model.to_cols_array_2d(),
                        colour,
                    });
                }
                let radius = scale
                    * if Some(bone) == skeleton.head {
                        HEAD_RADIUS
                    } else {
                        JOINT_RADIUS
                    };
                frame.joints.push(MeshInstance {
                    model: sphere_model(end, radius).to_cols_array_2d(),
                    colour,
                });
                // Higher bones cast wider, fainter shadows.
                let height = 0.5 * (start.y + end.y).max(0.0) / scale;
                let [ax, az] = on_ground(start, towards_light);
                let [bx, bz] = on_ground(end, towards_light);
                let shadow_radius = scale * (radius / scale + 0.05 + 0.12 * height).min(0.4);
                let strength = 0.32 / (1.0 + 0.8 * height);
                frame.shadows.push(ShadowInstance {
                    segment: [ax, az, bx, bz],
                    shape: [shadow_radius, strength, 0.0, 0.0],
                });
            }
        }
        frame
    }
}
