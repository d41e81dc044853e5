//! The cameras videos are seen through. The course player's default camera
//! (docs/MOCAP.md): 640×480, 45° vertical field of view, near 0.01, far 200, view
//! = translate(0, 0, −5) · Rx(+15°) · Ry(−25°), world Y up, skeleton lengths
//! scaled by 0.06. The renderer and the tests that check where joints land
//! on screen share this one camera.
//!
//! Two more look the same way with the same lens, aimed elsewhere:
//! - [`follow_cameras`]: one camera per frame that tracks the root smoothly
//!   and keeps given points (both skeletons' joints) in view;
//! - [`fit_motion`]: one camera that keeps a whole motion in view, with the
//!   factor by which joint and bone sizes follow the skeleton's size.
//!
//! All take world points in player units (what the renderer draws), so they
//! serve any skeleton, not only an ASF one.

use glam::{DMat4, DVec3, DVec4};

/// The course player scales every length and translation by this.
pub const PLAYER_SCALE: f64 = 0.06;

/// The course camera's distance from the point it looks at (the origin).
pub const COURSE_DISTANCE: f64 = 5.0;

/// The height, in player units, of the skeletons the course's joint and
/// bone sizes are made for: a CMU subject (about 1.7 m, ASF lengths in
/// 1/0.45 inch) scaled by [`PLAYER_SCALE`].
pub const COURSE_SKELETON_HEIGHT: f64 = 1.8;

/// How a video's camera is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CameraMode {
    /// The course player's fixed default camera.
    #[default]
    Course,
    /// [`follow_cameras`]: the course camera's angles, tracking the root.
    Follow,
}

impl CameraMode {
    /// `"course"` or `"follow"`, as the spec and `--camera` spell it.
    pub fn parse(name: &str) -> Option<CameraMode> {
        match name {
            "course" => Some(CameraMode::Course),
            "follow" => Some(CameraMode::Follow),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub width: u32,
    pub height: u32,
    pub vertical_fov_degrees: f64,
    pub near: f64,
    pub far: f64,
    /// World (player units) to eye space.
    pub view: DMat4,
}

impl Camera {
    /// The course player's default camera for an image of this size.
    pub fn course_default(width: u32, height: u32) -> Camera {
        let view = DMat4::from_translation(DVec3::new(0.0, 0.0, -5.0))
            * DMat4::from_rotation_x(15f64.to_radians())
            * DMat4::from_rotation_y(-25f64.to_radians());
        Camera {
            width,
            height,
            vertical_fov_degrees: 45.0,
            near: 0.01,
            far: 200.0,
            view,
        }
    }

    /// The course camera's angles and lens, looking at `target` from
    /// `distance` (the course camera is `aimed(w, h, origin, 5)`).
    pub fn aimed(width: u32, height: u32, target: DVec3, distance: f64) -> Camera {
        let course = Camera::course_default(width, height);
        Camera {
            view: DMat4::from_translation(DVec3::new(0.0, 0.0, COURSE_DISTANCE - distance))
                * course.view
                * DMat4::from_translation(-target),
            ..course
        }
    }

    /// The smallest distance from which a camera with these angles and lens,
    /// aimed at `target`, sees every point inside the picture with `margin`
    /// (a fraction of the half-width and half-height) to spare.
    pub fn distance_to_see(
        width: u32,
        height: u32,
        target: DVec3,
        points: impl IntoIterator<Item = DVec3>,
        margin: f64,
    ) -> f64 {
        let course = Camera::course_default(width, height);
        let tan_y = (course.vertical_fov_degrees.to_radians() / 2.0).tan() * (1.0 - margin);
        let tan_x = tan_y * width as f64 / height as f64;
        points
            .into_iter()
            .map(|point| {
                // In eye space at distance d the point is at r − (0, 0, d);
                // it is in view when |r.x| ≤ tan_x (d − r.z), likewise y.
                let r = course.view.transform_vector3(point - target);
                (r.z + r.x.abs() / tan_x)
                    .max(r.z + r.y.abs() / tan_y)
                    .max(r.z + course.near * 10.0)
            })
            .fold(0.0, f64::max)
    }

    /// Perspective projection to wgpu clip space (depth 0 at near, 1 at far).
    pub fn projection(&self) -> DMat4 {
        DMat4::perspective_rh(
            self.vertical_fov_degrees.to_radians(),
            self.width as f64 / self.height as f64,
            self.near,
            self.far,
        )
    }

    pub fn view_projection(&self) -> DMat4 {
        self.projection() * self.view
    }

    /// The camera's position in the world.
    pub fn eye(&self) -> DVec3 {
        self.view.inverse().transform_point3(DVec3::ZERO)
    }

    /// Where a world point (player units) lands in the image, in pixels from
    /// the top-left corner, or `None` behind the camera.
    pub fn project(&self, world: DVec3) -> Option<(f64, f64)> {
        let clip = self.view_projection() * DVec4::new(world.x, world.y, world.z, 1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        let x = (ndc.x + 1.0) * 0.5 * self.width as f64;
        let y = (1.0 - ndc.y) * 0.5 * self.height as f64;
        Some((x, y))
    }
}

/// A position in ASF/AMC units as the player shows it.
pub fn player_position(amc_units: DVec3) -> DVec3 {
    amc_units * PLAYER_SCALE
}

/// Frames of smoothing either side for the follow camera: half a second at
/// the CMU's 120 frames/s.
pub const FOLLOW_SMOOTHING_FRAMES: usize = 60;

/// The part of the picture's half-size kept free around the points the
/// follow and fitted cameras keep in view.
pub const VIEW_MARGIN: f64 = 0.12;

/// A follow camera for each frame: the course camera's angles and lens,
/// aimed at the root's ground point smoothed over ±`smoothing` frames
/// ([`FOLLOW_SMOOTHING_FRAMES`] for every frame of a CMU motion; a centred
/// mean, so it does not lag), from
/// the course camera's distance, or farther where the frame's `points`
/// (each frame's joints of every skeleton shown, player units) would
/// otherwise leave the picture. The distance is smoothed the same way after
/// a running maximum over the same window, so it never falls short of what
/// a frame needs. `roots[i]` and `points[i]` belong to frame `i`.
pub fn follow_cameras(
    size: (u32, u32),
    roots: &[DVec3],
    points: &[Vec<DVec3>],
    smoothing: usize,
) -> Vec<Camera> {
    let window = smoothing;
    let ground: Vec<DVec3> = roots
        .iter()
        .map(|root| DVec3::new(root.x, 0.0, root.z))
        .collect();
    let targets = centred_mean(&ground, window, |sum, p| sum + *p, DVec3::ZERO);
    let needed: Vec<f64> = targets
        .iter()
        .zip(points)
        .map(|(&target, points)| {
            Camera::distance_to_see(size.0, size.1, target, points.iter().copied(), VIEW_MARGIN)
                .max(COURSE_DISTANCE)
        })
        .collect();
    let reach: Vec<f64> = (0..needed.len())
        .map(|frame| {
            let (low, high) = window_of(frame, window, needed.len());
            needed[low..high].iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let distances = centred_mean(&reach, window, |sum, d| sum + d, 0.0);
    targets
        .iter()
        .zip(distances)
        .map(|(&target, distance)| Camera::aimed(size.0, size.1, target, distance))
        .collect()
}

/// The frames `frame − window ..= frame + window` within `0..count`.
fn window_of(frame: usize, window: usize, count: usize) -> (usize, usize) {
    (
        frame.saturating_sub(window),
        (frame + window + 1).min(count),
    )
}

/// Each value's mean over its centred window (shorter at the ends).
fn centred_mean<T: Copy + std::ops::Div<f64, Output = T>>(
    values: &[T],
    window: usize,
    add: impl Fn(T, &T) -> T,
    zero: T,
) -> Vec<T> {
    (0..values.len())
        .map(|frame| {
            let (low, high) = window_of(frame, window, values.len());
            let sum = values[low..high].iter().fold(zero, &add);
            sum / (high - low) as f64
        })
        .collect()
}

/// A camera for a whole motion, and how its joints and bones are sized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionView {
    /// The course camera's angles and lens, aimed at the centre of the
    /// motion's bounding box from where every point of every frame is in
    /// view (never nearer than the course camera).
    pub camera: Camera,
    /// Joint and bone radii are the course's times this: the skeleton's
    /// height (its tallest frame) over [`COURSE_SKELETON_HEIGHT`].
    pub size_scale: f64,
}

/// A camera that keeps a whole motion in view, looking the way the course
/// camera looks, for a skeleton of any size and units: `frames` holds each
/// frame's joint positions in the renderer's world units (player units for
/// the course's ASF/AMC). Pass `size_scale` on to the renderer's joint and
/// bone sizes. `None` if there is no point at all.
pub fn fit_motion(size: (u32, u32), frames: &[Vec<DVec3>]) -> Option<MotionView> {
    let all = frames.iter().flatten().copied();
    let (low, high) = all
        .clone()
        .fold(None, |bounds: Option<(DVec3, DVec3)>, p| {
            Some(bounds.map_or((p, p), |(low, high)| (low.min(p), high.max(p))))
        })?;
    let target = (low + high) / 2.0;
    let distance = Camera::distance_to_see(size.0, size.1, target, all, VIEW_MARGIN);
    let height = frames
        .iter()
        .map(|points| {
            let ys = points.iter().map(|p| p.y);
            ys.clone().fold(f64::MIN, f64::max) - ys.fold(f64::MAX, f64::min)
        })
        .fold(0.0, f64::max);
    let size_scale = if height > 0.0 {
        height / COURSE_SKELETON_HEIGHT
    } else {
        1.0
    };
    // A skeleton the course's size is seen from at least the course's distance.
    let distance = distance.max(COURSE_DISTANCE * size_scale);
    let mut camera = Camera::aimed(size.0, size.1, target, distance);
    // A skeleton far larger than the course's (a file read in the wrong
    // unit) stays inside the clipping range, with the same depth precision.
    let depth_scale = (distance / COURSE_DISTANCE).max(1.0);
    camera.near *= depth_scale;
    camera.far *= depth_scale;
    Some(MotionView { camera, size_scale })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn in_view(camera: &Camera, point: DVec3) -> bool {
        camera.project(point).is_some_and(|(x, y)| {
            (0.0..=camera.width as f64).contains(&x) && (0.0..=camera.height as f64).contains(&y)
        })
    }

    #[test]
    fn aimed_at_the_origin_from_five_is_the_course_camera() {
        let aimed = Camera::aimed(640, 480, DVec3::ZERO, COURSE_DISTANCE);
        let course = Camera::course_default(640, 480);
        assert!(aimed.view.abs_diff_eq(course.view, 1e-12));
    }

    #[test]
    fn a_camera_at_the_distance_to_see_points_sees_them_on_its_margin() {
        let points = [
            DVec3::new(3.0, 0.0, -2.0),
            DVec3::new(-1.0, 2.5, 4.0),
            DVec3::ZERO,
        ];
        let target = DVec3::new(0.5, 0.5, 0.5);
        let distance = Camera::distance_to_see(640, 480, target, points, 0.0);
        let camera = Camera::aimed(640, 480, target, distance);
        for point in points {
            assert!(in_view(&camera, point), "{point}");
        }
        let nearer = Camera::aimed(640, 480, target, distance * 0.97);
        assert!(points.iter().any(|&point| !in_view(&nearer, point)));
    }

    #[test]
    fn the_follow_camera_keeps_its_angles_tracks_the_root_and_sees_every_point() {
        // A root walking 6 units along x over 600 frames, a skeleton 2 tall.
        let roots: Vec<DVec3> = (0..600)
            .map(|f| DVec3::new(f as f64 / 100.0, 1.0, 0.0))
            .collect();
        let points: Vec<Vec<DVec3>> = roots
            .iter()
            .map(|root| {
                vec![
                    *root + DVec3::Y,
                    DVec3::new(root.x, 0.0, root.z),
                    *root + DVec3::X * 0.5,
                ]
            })
            .collect();
        let cameras = follow_cameras((640, 480), &roots, &points, FOLLOW_SMOOTHING_FRAMES);
        let course = Camera::course_default(640, 480);
        for (frame, camera) in cameras.iter().enumerate() {
            let rotation = |view: DMat4| glam::DMat3::from_mat4(view);
            assert!(rotation(camera.view).abs_diff_eq(rotation(course.view), 1e-12));
            for &point in &points[frame] {
                assert!(in_view(camera, point), "frame {frame}: {point}");
            }
        }
        // Away from the ends the camera looks at the root's ground point,
        // from the course camera's distance or farther.
        let eye_offset = cameras[300].eye() - DVec3::new(roots[300].x, 0.0, 0.0);
        let course_offset = course.eye();
        assert!(
            eye_offset
                .normalize()
                .abs_diff_eq(course_offset.normalize(), 1e-9)
        );
        assert!(eye_offset.length() >= course_offset.length() - 1e-9);
        // Smooth: consecutive eyes move by about the root's step.
        for pair in cameras.windows(2) {
            assert!(pair[0].eye().distance(pair[1].eye()) < 0.02);
        }
    }

    #[test]
    fn a_fitted_camera_sees_the_whole_motion_and_scales_sizes_to_the_skeleton() {
        // A skeleton 180 units tall (centimetres) walking 500 units.
        let frames: Vec<Vec<DVec3>> = (0..100)
            .map(|f| {
                let x = f as f64 * 5.0;
                vec![
                    DVec3::new(x, 0.0, 0.0),
                    DVec3::new(x, 180.0, 0.0),
                    DVec3::new(x + 30.0, 100.0, 20.0),
                ]
            })
            .collect();
        let view = fit_motion((640, 480), &frames).unwrap();
        assert!((view.size_scale - 100.0).abs() < 1e-9);
        for point in frames.iter().flatten() {
            assert!(in_view(&view.camera, *point), "{point}");
        }
        assert_eq!(fit_motion((640, 480), &[]), None);
    }
}
