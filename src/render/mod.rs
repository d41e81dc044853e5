//! Offscreen rendering with wgpu (any adapter; Mesa lavapipe in CI): the
//! course player's default camera, a checkered ground with soft shadows,
//! skeletons as lit cylinders and spheres with 4× MSAA. No window or surface:
//! frames are rendered to a texture and read back as RGBA8 pixels.
//!
//! The empty scene (sky and checkered ground) is drawn once. Each frame
//! copies it, draws the shadows over it at one sample per pixel (neither
//! can alias: the checker is filtered in the shader, the shadows are soft),
//! draws the skeletons with MSAA into a tile just large enough for them
//! (the projection cropped to it), and composites the resolved tile
//! (premultiplied by coverage) over the ground. Nothing on the ground can
//! occlude a skeleton, so the picture is the one MSAA over the whole image
//! gives; on lavapipe it costs a third as much.
//!
//! "GPU fills a buffer" lives here; encoding PNG or video is elsewhere.
//!
//! [`Renderer::new`] puts together what the submodules build, each in one
//! place: the device (`gpu`, on the `offscreen` instance), the uniforms and
//! bind groups (`uniforms`), the pipelines (`pipelines`), the frame, ground,
//! readback and tile targets (`targets`) and the vertex buffers (`geometry`).
//! `tile` places the skeletons' tile and crops the projection to it; `frame`
//! encodes, submits and reads back one frame.

mod frame;
mod geometry;
mod gpu;
pub mod mesh;
mod offscreen;
mod pipelines;
pub mod readback;
pub mod scene;
mod targets;
mod tile;
mod uniforms;

use glam::Vec3;

use crate::camera::Camera;
use frame::InFlight;
use geometry::Geometry;
use gpu::Gpu;
use pipelines::Pipelines;
pub use readback::RowLayout;
pub use scene::{
    FrameInstances, INPUT_STYLE, INTERPOLATED_STYLE, PosedSkeleton, SharedFrame, SkeletonStyle,
};
use targets::{FrameTargets, TileTargets};
pub use tile::{PixelRect, close_up};
use uniforms::{SceneUniform, Uniforms};

/// Multisample count of the colour and depth targets.
pub const SAMPLES: u32 = 4;
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Frames in flight between submitting a frame and reading it back.
const FRAMES_IN_FLIGHT: usize = 3;

/// Why rendering could not happen. Each variant says what failed and keeps
/// wgpu's error as its source, so a report of the whole chain (anyhow's
/// `{:#}`) names every cause once, after the message.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found; install Mesa's software Vulkan driver (lavapipe): \
         `apt-get install -y mesa-vulkan-drivers libvulkan1`"
    )]
    NoAdapter(#[source] AdapterError),
    #[error("the graphics device could not be opened")]
    Device(#[source] wgpu::RequestDeviceError),
    #[error("reading a frame back from the GPU failed")]
    Readback(#[source] ReadbackError),
}

/// Why no adapter could be had: wgpu's own error, as it says it.
#[derive(Debug, thiserror::Error)]
pub enum AdapterError {
    /// The Vulkan instance could not be created (no loader, no driver).
    #[error(transparent)]
    Instance(wgpu::hal::InstanceError),
    /// The instance offers no adapter.
    #[error(transparent)]
    Request(wgpu::RequestAdapterError),
}

/// Why a frame's pixels could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    #[error("waiting for the GPU failed")]
    Wait(#[source] wgpu::PollError),
    #[error("the readback buffer could not be mapped")]
    Map(#[source] wgpu::BufferAsyncError),
    #[error("the GPU dropped the readback buffer's mapping callback")]
    CallbackDropped,
}

/// An offscreen renderer of posed skeletons with the course's default camera.
pub struct Renderer {
    gpu: Gpu,
    camera: Camera,
    towards_light: Vec3,
    layout: RowLayout,
    uniforms: Uniforms,
    pipelines: Pipelines,
    geometry: Geometry,
    targets: FrameTargets,
    /// The skeletons' tile of the last frame, reused while its size holds.
    tile: Option<TileTargets>,
    /// The camera the ground texture (and the frame uniform) was drawn for.
    ground_camera: Camera,
}

impl Renderer {
    /// Opens any adapter (lavapipe where there is no GPU) and prepares a
    /// renderer for `width` × `height` frames with the course's default camera.
    pub fn new(width: u32, height: u32) -> Result<Renderer, RenderError> {
        let gpu = Gpu::open()?;
        let camera = Camera::course_default(width, height);
        let towards_light = uniforms::key_light(&camera);
        let frame_scene = SceneUniform::new(
            camera.view_projection(),
            camera.eye().as_vec3(),
            towards_light,
        );
        let uniforms = Uniforms::new(&gpu.device, &frame_scene);
        let pipelines = Pipelines::new(&gpu.device, &uniforms);
        let layout = RowLayout::new(width, height, 4);
        let targets = FrameTargets::new(&gpu.device, &gpu.queue, layout, &pipelines, &uniforms);
        Ok(Renderer {
            geometry: Geometry::new(&gpu.device),
            gpu,
            camera,
            towards_light,
            layout,
            uniforms,
            pipelines,
            targets,
            tile: None,
            ground_camera: camera,
        })
    }

    /// Sees the frames rendered from now on through `camera` (of this
    /// renderer's size); the key light stays where it is in the world.
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// The pixel rectangle that holds every joint sphere (and so every bone)
    /// of the frame, grown to whole tile steps; `None` if nothing is in view.
    pub fn skeleton_rect(&self, frame: &FrameInstances) -> Option<PixelRect> {
        tile::skeleton_rect(&self.camera, self.size(), [frame])
    }

    /// The adapter in use, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)".
    pub fn adapter(&self) -> &str {
        &self.gpu.adapter
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn size(&self) -> (u32, u32) {
        (self.layout.width, self.layout.height)
    }

    /// Unit vector towards the key light (shadows are cast away from it).
    pub fn towards_light(&self) -> Vec3 {
        self.towards_light
    }

    /// Instances for skeletons in this renderer's lighting.
    pub fn instances(&self, skeletons: &[PosedSkeleton<'_>]) -> FrameInstances {
        FrameInstances::build(skeletons, self.towards_light)
    }

    /// The tile rectangle that holds every skeleton of these layers.
    fn rect_of<'a>(&self, layers: impl Iterator<Item = &'a FrameInstances>) -> Option<PixelRect> {
        tile::skeleton_rect(&self.camera, self.size(), layers)
    }

    /// Renders one frame and returns its RGBA8 pixels (row-major, no padding).
    pub fn render(&mut self, frame: &FrameInstances) -> Result<Vec<u8>, RenderError> {
        let mut pixels = None;
        self.render_all(std::iter::once(frame.clone()), |_, rgba| {
            pixels = Some(rgba);
            Ok(())
        })?;
        Ok(pixels.expect("one frame was rendered"))
    }

    /// Renders frames in order, keeping a few in flight, and hands each
    /// one's RGBA8 pixels to `sink` with its index as soon as it is read back.
    /// A sink error stops rendering and is returned.
    pub fn render_all<E>(
        &mut self,
        frames: impl IntoIterator<Item = FrameInstances>,
        mut sink: impl FnMut(usize, Vec<u8>) -> Result<(), E>,
    ) -> Result<(), E>
    where
        E: From<RenderError>,
    {
        let shared = frames.into_iter().map(|base| SharedFrame {
            base,
            overlays: Vec::new(),
            camera: None,
        });
        self.render_shared(shared, |index, mut pictures| {
            sink(index, pictures.pop().expect("one picture a frame"))
        })
    }

    /// Renders frames of several pictures that share a base layer (see
    /// [`SharedFrame`]), keeping a few in flight, and hands each frame's
    /// pictures (RGBA8, in overlay order) to `sink` with the frame's index.
    /// A sink error stops rendering and is returned.
    pub fn render_shared<E>(
        &mut self,
        frames: impl IntoIterator<Item = SharedFrame>,
        mut sink: impl FnMut(usize, Vec<Vec<u8>>) -> Result<(), E>,
    ) -> Result<(), E>
    where
        E: From<RenderError>,
    {
        let mut in_flight: std::collections::VecDeque<InFlight> = std::collections::VecDeque::new();
        let mut next_to_read = 0usize;
        for (index, frame) in frames.into_iter().enumerate() {
            if in_flight.len() == FRAMES_IN_FLIGHT {
                let oldest = in_flight.pop_front().expect("frames are in flight");
                sink(next_to_read, self.read(oldest)?)?;
                next_to_read += 1;
            }
            let slot = index % FRAMES_IN_FLIGHT;
            in_flight.push_back(self.submit(&frame, slot));
        }
        while let Some(oldest) = in_flight.pop_front() {
            sink(next_to_read, self.read(oldest)?)?;
            next_to_read += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The whole chain as the command line prints it (`error: {error:#}`).
    fn chain(error: RenderError) -> String {
        format!("{:#}", anyhow::Error::from(error))
    }

    #[test]
    fn each_cause_is_said_once_after_the_message() {
        let no_adapter =
            RenderError::NoAdapter(AdapterError::Request(wgpu::RequestAdapterError::EnvNotSet));
        let cause = wgpu::RequestAdapterError::EnvNotSet.to_string();
        assert_eq!(
            chain(no_adapter),
            format!(
                "no graphics adapter found; install Mesa's software Vulkan driver (lavapipe): \
                 `apt-get install -y mesa-vulkan-drivers libvulkan1`: {cause}"
            )
        );
        let timeout = RenderError::Readback(ReadbackError::Wait(wgpu::PollError::Timeout));
        assert_eq!(
            chain(timeout),
            format!(
                "reading a frame back from the GPU failed: waiting for the GPU failed: {}",
                wgpu::PollError::Timeout
            )
        );
        let unmapped = RenderError::Readback(ReadbackError::Map(wgpu::BufferAsyncError));
        assert_eq!(
            chain(unmapped),
            format!(
                "reading a frame back from the GPU failed: the readback buffer could not be mapped: {}",
                wgpu::BufferAsyncError
            )
        );
    }
}
