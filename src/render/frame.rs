//! One frame's work on the GPU: the passes that draw it (ground and
//! shadows, skeletons in their tile, composite), its copy into a readback
//! buffer, and reading the pixels back once the GPU is done.

use std::sync::mpsc;

use super::scene::FrameInstances;
use super::targets::TileTargets;
use super::tile::{PixelRect, crop};
use super::uniforms::SceneUniform;
use super::{ReadbackError, RenderError, Renderer};

/// A frame submitted to the GPU whose pixels are not read yet.
pub(super) struct InFlight {
    slot: usize,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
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

impl Renderer {
    /// Encodes and submits `frame` into readback buffer `slot`, and asks
    /// for the buffer to be mapped once the GPU is done.
    pub(super) fn submit(&mut self, frame: &FrameInstances, slot: usize) -> InFlight {
        self.geometry
            .upload(&self.gpu.device, &self.gpu.queue, frame);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        // 1. The ground (the same every frame, drawn once), then the shadows,
        //    one sample per pixel.
        self.draw_ground_and_shadows(&mut encoder, frame);
        // 2. Skeletons with MSAA into their tile, 3. composited over the ground.
        if let Some(rect) = self.skeleton_rect(frame) {
            self.draw_skeletons(&mut encoder, frame, rect);
        }
        self.copy_to_readback(&mut encoder, slot);
        let submission = self.gpu.queue.submit(Some(encoder.finish()));
        let (sender, mapped) = mpsc::channel();
        self.targets.readback[slot].map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = sender.send(result);
        });
        InFlight {
            slot,
            submission,
            mapped,
        }
    }

    fn draw_ground_and_shadows(&self, encoder: &mut wgpu::CommandEncoder, frame: &FrameInstances) {
        encoder.copy_texture_to_texture(
            self.targets.ground.as_image_copy(),
            self.targets.frame.as_image_copy(),
            self.whole_frame(),
        );
        let mut pass = frame_pass(encoder, &self.targets.frame_view, wgpu::LoadOp::Load);
        pass.set_bind_group(0, &self.uniforms.frame_scene, &[]);
        if !frame.shadows.is_empty() {
            pass.set_pipeline(&self.pipelines.shadow);
            pass.set_vertex_buffer(0, self.geometry.shadows.buffer.slice(..));
            pass.draw(0..6, 0..frame.shadows.len() as u32);
        }
    }

    /// Draws the skeletons with MSAA into the tile `rect` (the projection
    /// cropped to it) and composites the resolved tile over the frame.
    fn draw_skeletons(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameInstances,
        rect: PixelRect,
    ) {
        let frame_size = self.size();
        let cropped = crop(self.camera.projection(), frame_size, rect) * self.camera.view;
        let scene = SceneUniform::new(cropped, self.camera.eye().as_vec3(), self.towards_light);
        self.uniforms.write_tile(&self.gpu.queue, &scene);
        self.uniforms
            .write_composite(&self.gpu.queue, rect, frame_size);
        self.tile_targets((rect.width, rect.height));
        let tile = self.tile.as_ref().expect("tile targets exist");
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("skeletons"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &tile.colour,
                    depth_slice: None,
                    resolve_target: Some(&tile.resolved),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &tile.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.uniforms.tile_scene, &[]);
            pass.set_pipeline(&self.pipelines.mesh);
            let geometry = &self.geometry;
            for (mesh, instances, count) in [
                (&geometry.cylinder, &geometry.bones, frame.bones.len()),
                (&geometry.sphere, &geometry.joints, frame.joints.len()),
            ] {
                if count == 0 {
                    continue;
                }
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_vertex_buffer(1, instances.buffer.slice(..));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint16);
                pass.draw_indexed(0..mesh.index_count, 0, 0..count as u32);
            }
        }
        let mut pass = frame_pass(encoder, &self.targets.frame_view, wgpu::LoadOp::Load);
        pass.set_bind_group(0, &tile.composite, &[]);
        pass.set_pipeline(&self.pipelines.composite);
        pass.draw(0..6, 0..1);
    }

    /// The tile's targets for a tile of `size`, made anew only when the size
    /// changes.
    fn tile_targets(&mut self, size: (u32, u32)) -> &TileTargets {
        if self.tile.as_ref().is_none_or(|tile| tile.size != size) {
            self.tile = Some(TileTargets::new(&self.gpu.device, size, &self.uniforms));
        }
        self.tile.as_ref().expect("the tile was just made")
    }

    fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.targets.frame,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.targets.readback[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.layout.padded_bytes_per_row()),
                    rows_per_image: Some(self.layout.height),
                },
            },
            self.whole_frame(),
        );
    }

    fn whole_frame(&self) -> wgpu::Extent3d {
        wgpu::Extent3d {
            width: self.layout.width,
            height: self.layout.height,
            depth_or_array_layers: 1,
        }
    }

    /// Waits for a submitted frame and returns its RGBA8 pixels (row-major,
    /// no padding).
    pub(super) fn read(&self, frame: InFlight) -> Result<Vec<u8>, RenderError> {
        let failed = RenderError::Readback;
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.submission),
                timeout: None,
            })
            .map_err(|error| failed(ReadbackError::Wait(error)))?;
        frame
            .mapped
            .recv()
            .map_err(|_| failed(ReadbackError::CallbackDropped))?
            .map_err(|error| failed(ReadbackError::Map(error)))?;
        let buffer = &self.targets.readback[frame.slot];
        let pixels = {
            let view = buffer.get_mapped_range(..);
            self.layout.strip_padding(&view)
        };
        buffer.unmap();
        Ok(pixels)
    }
}
