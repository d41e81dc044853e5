//! The course player's default camera (docs/MOCAP.md): 640×480, 45° vertical
//! field of view, near 0.01, far 200, view = translate(0, 0, −5) · Rx(+15°) ·
//! Ry(−25°), world Y up, skeleton lengths scaled by 0.06. The renderer and
//! the tests that check where joints land on screen share this one camera.

use glam::{DMat4, DVec3, DVec4};

/// The course player scales every length and translation by this.
pub const PLAYER_SCALE: f64 = 0.06;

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
