//! One frame's work on the GPU: the passes that draw its pictures (ground
//! and shadows, skeletons in their tile, composite), their copies into
//! readback buffers, and reading the pixels back once the GPU is done.
//!
//! A frame of one picture draws every skeleton in one tile pass. A frame of
//! several pictures that share a base layer (the input skeleton of several
//! videos of one motion) draws the base once: its shadows over the ground
//! into the base texture and its skeletons into the base tile (MSAA colour
//! and depth kept); each picture then starts from copies of both and draws
//! only its overlay, so the picture is the one a single pass would give.

use std::sync::mpsc;

use super::geometry::LayerRanges;
use super::scene::SharedFrame;
use super::targets::TileTargets;
use super::tile::{PixelRect, crop};
use super::uniforms::SceneUniform;
use super::{ReadbackError, RenderError, Renderer};

/// A frame submitted to the GPU whose pixels are not read yet.
pub(super) struct InFlight {
    slot: usize,
    submission: wgpu::SubmissionIndex,
    /// One per picture.
    mapped: Vec<mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>>,
}

/// A single-sample pass over a frame-sized texture.
pub(super) fn frame_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("frame"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The tile pass into MSAA `targets`: cleared, or loaded from what they
/// hold; resolved into `resolve` if given, else kept.
fn tile_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    targets: &super::targets::MsaaTargets,
    resolve: Option<&wgpu::TextureView>,
    clear: bool,
) -> wgpu::RenderPass<'e> {
    let store = match resolve {
        Some(_) => wgpu::StoreOp::Discard,
        None => wgpu::StoreOp::Store,
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("skeletons"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &targets.colour_view,
            depth_slice: None,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load: match clear {
                    true => wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    false => wgpu::LoadOp::Load,
                },
                store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &targets.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: match clear {
                    true => wgpu::LoadOp::Clear(1.0),
                    false => wgpu::LoadOp::Load,
                },
                store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Draws `mesh` once for each of these ranges of `instances`.
fn draw_mesh(
    pass: &mut wgpu::RenderPass<'_>,
    mesh: &super::geometry::MeshBuffers,
    instances: &super::geometry::InstanceBuffer,
    ranges: impl Iterator<Item = std::ops::Range<u32>>,
) {
    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
    pass.set_vertex_buffer(1, instances.buffer.slice(..));
    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint16);
    for range in ranges.filter(|range| !range.is_empty()) {
        pass.draw_indexed(0..mesh.index_count, 0, range);
    }
}

fn whole(texture: &wgpu::Texture) -> wgpu::Extent3d {
    texture.size()
}

impl Renderer {
    /// Encodes and submits `frame`'s pictures into readback slot `slot`,
    /// and asks for the buffers to be mapped once the GPU is done.
    pub(super) fn submit(&mut self, frame: &SharedFrame, slot: usize) -> InFlight {
        if let Some(camera) = frame.camera {
            self.camera = camera;
        }
        let pictures = frame.pictures();
        self.targets.readback_for(&self.gpu.device, pictures);
        let ranges = self
            .geometry
            .upload(&self.gpu.device, &self.gpu.queue, frame.layers());
        let rect = self.rect_of(frame.layers());
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        if self.ground_camera != self.camera {
            self.redraw_ground(&mut encoder);
        }
        if let Some(rect) = rect {
            self.prepare_tile(rect, pictures > 1);
        }
        if pictures == 1 {
            // 1. The ground (drawn once), then the shadows, one sample per
            //    pixel; 2. the skeletons with MSAA into their tile,
            //    3. composited over the ground.
            self.copy_whole(&mut encoder, &self.targets.ground, &self.targets.frame);
            self.draw_shadows(&mut encoder, &self.targets.frame_view, &ranges);
            if rect.is_some() {
                self.draw_tile(&mut encoder, &ranges, true);
            }
            self.copy_to_readback(&mut encoder, slot, 0);
        } else {
            let (base, overlays) = ranges.split_first().expect("the base layer");
            self.copy_whole(&mut encoder, &self.targets.ground, &self.targets.base);
            self.draw_shadows(
                &mut encoder,
                &self.targets.base_view,
                std::slice::from_ref(base),
            );
            if rect.is_some() {
                self.draw_base_tile(&mut encoder, base);
            }
            for (picture, overlay) in overlays.iter().enumerate() {
                self.copy_whole(&mut encoder, &self.targets.base, &self.targets.frame);
                let overlay = std::slice::from_ref(overlay);
                self.draw_shadows(&mut encoder, &self.targets.frame_view, overlay);
                if rect.is_some() {
                    self.copy_base_tile(&mut encoder);
                    self.draw_tile(&mut encoder, overlay, false);
                }
                self.copy_to_readback(&mut encoder, slot, picture);
            }
        }
        let submission = self.gpu.queue.submit(Some(encoder.finish()));
        let mapped = self.targets.readback[slot][..pictures]
            .iter()
            .map(|buffer| {
                let (sender, mapped) = mpsc::channel();
                buffer.map_async(wgpu::MapMode::Read, .., move |result| {
                    let _ = sender.send(result);
                });
                mapped
            })
            .collect();
        InFlight {
            slot,
            submission,
            mapped,
        }
    }

    /// Draws the empty scene anew for this renderer's camera (a follow
    /// camera moves every frame).
    fn redraw_ground(&mut self, encoder: &mut wgpu::CommandEncoder) {
        let scene = SceneUniform::new(
            self.camera.view_projection(),
            self.camera.eye().as_vec3(),
            self.towards_light,
        );
        self.uniforms.write_frame(&self.gpu.queue, &scene);
        super::targets::encode_ground(
            encoder,
            &self.targets.ground_view,
            &self.pipelines,
            &self.uniforms,
        );
        self.ground_camera = self.camera;
    }

    fn copy_whole(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        from: &wgpu::Texture,
        to: &wgpu::Texture,
    ) {
        encoder.copy_texture_to_texture(from.as_image_copy(), to.as_image_copy(), whole(from));
    }

    /// Draws the layers' shadows over what `view` holds.
    fn draw_shadows(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        layers: &[LayerRanges],
    ) {
        let mut pass = frame_pass(encoder, view, wgpu::LoadOp::Load);
        pass.set_bind_group(0, &self.uniforms.frame_scene, &[]);
        pass.set_pipeline(&self.pipelines.shadow);
        pass.set_vertex_buffer(0, self.geometry.shadows.buffer.slice(..));
        for layer in layers.iter().filter(|layer| !layer.shadows.is_empty()) {
            pass.draw(0..6, layer.shadows.clone());
        }
    }

    /// Sets the tile's projection (cropped to `rect`) and place, and makes
    /// its targets (with the base layer's if `shared`).
    fn prepare_tile(&mut self, rect: PixelRect, shared: bool) {
        let frame_size = self.size();
        let cropped = crop(self.camera.projection(), frame_size, rect) * self.camera.view;
        let scene = SceneUniform::new(cropped, self.camera.eye().as_vec3(), self.towards_light);
        self.uniforms.write_tile(&self.gpu.queue, &scene);
        self.uniforms
            .write_composite(&self.gpu.queue, rect, frame_size);
        let size = (rect.width, rect.height);
        if self
            .tile
            .as_ref()
            .is_none_or(|tile| tile.size != size || (shared && tile.base.is_none()))
        {
            self.tile = Some(TileTargets::new(
                &self.gpu.device,
                size,
                &self.uniforms,
                shared,
            ));
        }
    }

    fn tile(&self) -> &TileTargets {
        self.tile.as_ref().expect("the tile was prepared")
    }

    /// Draws the layers' skeletons into the work tile with MSAA (cleared
    /// first, or over the base copied in), resolves it and composites it
    /// over the frame.
    fn draw_tile(&self, encoder: &mut wgpu::CommandEncoder, layers: &[LayerRanges], clear: bool) {
        let tile = self.tile();
        {
            let mut pass = tile_pass(encoder, &tile.work, Some(&tile.resolved), clear);
            self.draw_skeletons(&mut pass, layers);
        }
        let mut pass = frame_pass(encoder, &self.targets.frame_view, wgpu::LoadOp::Load);
        pass.set_bind_group(0, &tile.composite, &[]);
        pass.set_pipeline(&self.pipelines.composite);
        pass.draw(0..6, 0..1);
    }

    /// Draws the base layer's skeletons into the base tile, kept.
    fn draw_base_tile(&self, encoder: &mut wgpu::CommandEncoder, base: &LayerRanges) {
        let targets = self.tile().base.as_ref().expect("a shared tile");
        let mut pass = tile_pass(encoder, targets, None, true);
        self.draw_skeletons(&mut pass, std::slice::from_ref(base));
    }

    /// Starts the work tile from the base layer's (colour and depth).
    fn copy_base_tile(&self, encoder: &mut wgpu::CommandEncoder) {
        let tile = self.tile();
        let base = tile.base.as_ref().expect("a shared tile");
        self.copy_whole(encoder, &base.colour, &tile.work.colour);
        self.copy_whole(encoder, &base.depth, &tile.work.depth);
    }

    fn draw_skeletons(&self, pass: &mut wgpu::RenderPass<'_>, layers: &[LayerRanges]) {
        pass.set_bind_group(0, &self.uniforms.tile_scene, &[]);
        pass.set_pipeline(&self.pipelines.mesh);
        let geometry = &self.geometry;
        let bones = layers.iter().map(|layer| layer.bones.clone());
        draw_mesh(pass, &geometry.cylinder, &geometry.bones, bones);
        let joints = layers.iter().map(|layer| layer.joints.clone());
        draw_mesh(pass, &geometry.sphere, &geometry.joints, joints);
    }

    fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder, slot: usize, picture: usize) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.targets.frame,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.targets.readback[slot][picture],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.layout.padded_bytes_per_row()),
                    rows_per_image: Some(self.layout.height),
                },
            },
            whole(&self.targets.frame),
        );
    }

    /// Waits for a submitted frame and returns its pictures' RGBA8 pixels
    /// (row-major, no padding).
    pub(super) fn read(&self, frame: InFlight) -> Result<Vec<Vec<u8>>, RenderError> {
        let failed = RenderError::Readback;
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.submission),
                timeout: None,
            })
            .map_err(|error| failed(ReadbackError::Wait(error)))?;
        let mut pictures = Vec::with_capacity(frame.mapped.len());
        for (buffer, mapped) in self.targets.readback[frame.slot].iter().zip(frame.mapped) {
            mapped
                .recv()
                .map_err(|_| failed(ReadbackError::CallbackDropped))?
                .map_err(|error| failed(ReadbackError::Map(error)))?;
            let pixels = {
                let view = buffer.get_mapped_range(..);
                self.layout.strip_padding(&view)
            };
            buffer.unmap();
            pictures.push(pixels);
        }
        Ok(pictures)
    }
}
