//! mocap-interp: motion-capture keyframe interpolation for CMU ASF/AMC data.
//!
//! Data flows one way: files ([`formats`]) → [`Skeleton`] and [`Motion`] →
//! [`interpolation`] with a [`Keyframes`] schedule and a [`Scheme`] →
//! interpolated motions → [`kinematics`] for positions. [`rotation`] holds
//! the f64 rotation math every stage shares.

pub mod adaptive;
pub mod analysis;
pub mod camera;
pub mod candidate;
pub mod dofs;
pub mod formats;
pub mod headline;
pub mod interpolation;
pub mod kinematics;
pub mod layout;
pub mod motion;
pub mod output;
pub mod pipeline;
pub mod plot;
pub mod render;
pub mod report;
pub mod reuse;
pub mod rotation;
pub mod schedule;
pub mod skeleton;
pub mod spec;
pub mod stage;
pub mod timing;
pub mod video;

pub use formats::FormatError;
pub use interpolation::{Keyframes, Scheme, interpolate};
pub use kinematics::Kinematics;
pub use motion::{Motion, Pose};
pub use skeleton::{Bone, Dof, Skeleton};

/// Frame rate of the CMU captures.
pub const FRAMES_PER_SECOND: f64 = 120.0;
