//! What the renderer draws into: the single-sample frame texture, the empty
//! scene it starts each frame from, the readback buffers the frames are
//! copied to, and the MSAA targets of the skeletons' tile.

use super::pipelines::Pipelines;
use super::readback::RowLayout;
use super::uniforms::Uniforms;
use super::{COLOUR_FORMAT, DEPTH_FORMAT, FRAMES_IN_FLIGHT, SAMPLES};

/// The whole-frame textures and the readback buffers, one per frame in flight.
pub(super) struct FrameTargets {
    /// The frame (single-sample), copied to the readback buffers.
    pub frame: wgpu::Texture,
    pub frame_view: wgpu::TextureView,
    /// The empty scene: white sky and the checkered ground.
    pub ground: wgpu::Texture,
    pub readback: Vec<wgpu::Buffer>,
}

impl FrameTargets {
    /// Targets for frames of `layout`'s size, the ground drawn once.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: RowLayout,
        pipelines: &Pipelines,
        uniforms: &Uniforms,
    ) -> FrameTargets {
        let frame_texture = |label: &str| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: layout.width,
                    height: layout.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: COLOUR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        };
        let frame = frame_texture("frame");
        let ground = frame_texture("ground");
        draw_ground(device, queue, &ground, pipelines, uniforms);
        let readback = (0..FRAMES_IN_FLIGHT)
            .map(|_| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("readback"),
                    size: layout.buffer_size(),
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                })
            })
            .collect();
        FrameTargets {
            frame_view: frame.create_view(&wgpu::TextureViewDescriptor::default()),
            frame,
            ground,
            readback,
        }
    }
}

/// Draws the empty scene (sky and ground) into `ground`, once.
fn draw_ground(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    ground: &wgpu::Texture,
    pipelines: &Pipelines,
    uniforms: &Uniforms,
) {
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("ground"),
    });
    {
        let ground_view = ground.create_view(&wgpu::TextureViewDescriptor::default());
        let mut pass = super::frame::frame_pass(
            &mut encoder,
            &ground_view,
            wgpu::LoadOp::Clear(wgpu::Color::WHITE),
        );
        pass.set_bind_group(0, &uniforms.frame_scene, &[]);
        pass.set_pipeline(&pipelines.ground);
        pass.draw(0..6, 0..1);
    }
    queue.submit(Some(encoder.finish()));
}

/// The MSAA targets of a skeleton tile, and the tile's resolved pixels.
pub(super) struct TileTargets {
    pub size: (u32, u32),
    pub colour: wgpu::TextureView,
    pub depth: wgpu::TextureView,
    pub resolved: wgpu::TextureView,
    /// The composite pass's bind group for `resolved`.
    pub composite: wgpu::BindGroup,
}

impl TileTargets {
    pub fn new(device: &wgpu::Device, size: (u32, u32), uniforms: &Uniforms) -> TileTargets {
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, samples, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let resolved = texture(
            "tile",
            COLOUR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        TileTargets {
            size,
            colour: texture(
                "tile colour",
                COLOUR_FORMAT,
                SAMPLES,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            ),
            depth: texture(
                "tile depth",
                DEPTH_FORMAT,
                SAMPLES,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            ),
            composite: uniforms.composite_group(device, &resolved),
            resolved,
        }
    }
}
