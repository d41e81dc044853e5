//! What the renderer draws into: the single-sample frame texture, the empty
//! scene it starts each frame from, the readback buffers the frames are
//! copied to, and the MSAA targets of the skeletons' tile.

use super::pipelines::Pipelines;
use super::readback::RowLayout;
use super::uniforms::Uniforms;
use super::{COLOUR_FORMAT, DEPTH_FORMAT, FRAMES_IN_FLIGHT, SAMPLES};

/// The whole-frame textures and the readback buffers: for each frame in
/// flight, one per picture of the frame.
pub(super) struct FrameTargets {
    /// The frame (single-sample), copied to the readback buffers.
    pub frame: wgpu::Texture,
    pub frame_view: wgpu::TextureView,
    /// The ground with the shared layer's shadows, for frames of several
    /// pictures.
    pub base: wgpu::Texture,
    pub base_view: wgpu::TextureView,
    /// The empty scene: white sky and the checkered ground.
    pub ground: wgpu::Texture,
    pub ground_view: wgpu::TextureView,
    /// `readback[slot][picture]`.
    pub readback: Vec<Vec<wgpu::Buffer>>,
    size: u64,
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
        let base = frame_texture("base");
        let mut targets = FrameTargets {
            frame_view: frame.create_view(&wgpu::TextureViewDescriptor::default()),
            frame,
            base_view: base.create_view(&wgpu::TextureViewDescriptor::default()),
            base,
            ground_view: ground.create_view(&wgpu::TextureViewDescriptor::default()),
            ground,
            readback: (0..FRAMES_IN_FLIGHT).map(|_| Vec::new()).collect(),
            size: layout.buffer_size(),
        };
        targets.readback_for(device, 1);
        targets
    }

    /// Makes sure each slot has a readback buffer for `pictures` pictures.
    pub fn readback_for(&mut self, device: &wgpu::Device, pictures: usize) {
        for slot in &mut self.readback {
            while slot.len() < pictures {
                slot.push(device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("readback"),
                    size: self.size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }));
            }
        }
    }
}

/// Draws the empty scene (sky and ground) into `ground`.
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
    let ground_view = ground.create_view(&wgpu::TextureViewDescriptor::default());
    encode_ground(&mut encoder, &ground_view, pipelines, uniforms);
    queue.submit(Some(encoder.finish()));
}

/// Encodes the pass that draws the empty scene into `ground_view`, as the
/// frame's scene uniform sees it.
pub(super) fn encode_ground(
    encoder: &mut wgpu::CommandEncoder,
    ground_view: &wgpu::TextureView,
    pipelines: &Pipelines,
    uniforms: &Uniforms,
) {
    let mut pass = super::frame::frame_pass(
        encoder,
        ground_view,
        wgpu::LoadOp::Clear(wgpu::Color::WHITE),
    );
    pass.set_bind_group(0, &uniforms.frame_scene, &[]);
    pass.set_pipeline(&pipelines.ground);
    pass.draw(0..6, 0..1);
}

/// A multisampled colour and depth pair of a tile.
pub(super) struct MsaaTargets {
    pub colour: wgpu::Texture,
    pub colour_view: wgpu::TextureView,
    pub depth: wgpu::Texture,
    pub depth_view: wgpu::TextureView,
}

/// The MSAA targets of a skeleton tile, the tile's resolved pixels and,
/// for pictures that share a base layer, that layer's MSAA targets.
pub(super) struct TileTargets {
    pub size: (u32, u32),
    pub work: MsaaTargets,
    /// The base layer's skeletons, drawn once and copied into `work` for
    /// each picture (made when a frame has several pictures).
    pub base: Option<MsaaTargets>,
    pub resolved: wgpu::TextureView,
    /// The composite pass's bind group for `resolved`.
    pub composite: wgpu::BindGroup,
}

fn tile_texture(
    device: &wgpu::Device,
    size: (u32, u32),
    label: &str,
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

impl MsaaTargets {
    fn new(device: &wgpu::Device, size: (u32, u32), label: &str) -> MsaaTargets {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST;
        let colour = tile_texture(device, size, label, COLOUR_FORMAT, SAMPLES, usage);
        let depth = tile_texture(device, size, label, DEPTH_FORMAT, SAMPLES, usage);
        MsaaTargets {
            colour_view: colour.create_view(&wgpu::TextureViewDescriptor::default()),
            depth_view: depth.create_view(&wgpu::TextureViewDescriptor::default()),
            colour,
            depth,
        }
    }
}

impl TileTargets {
    /// A tile of `size`, with the base layer's targets if `shared`.
    pub fn new(
        device: &wgpu::Device,
        size: (u32, u32),
        uniforms: &Uniforms,
        shared: bool,
    ) -> TileTargets {
        let resolved = tile_texture(
            device,
            size,
            "tile",
            COLOUR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        TileTargets {
            size,
            work: MsaaTargets::new(device, size, "tile"),
            base: shared.then(|| MsaaTargets::new(device, size, "tile base")),
            composite: uniforms.composite_group(device, &resolved),
            resolved,
        }
    }
}
