//! What the shaders read besides vertices: the scene uniform (view
//! projection, eye, key light) for the whole frame and for the skeletons'
//! tile, where the tile sits in the frame, and the bind group layouts and
//! bind groups that hand them over.

use glam::{DMat4, Vec3};
use wgpu::util::DeviceExt;

use super::tile::PixelRect;
use crate::camera::Camera;

/// `Scene` in `shaders/scene.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct SceneUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
}

impl SceneUniform {
    /// The scene seen through `view_proj` from `eye`, lit from `towards_light`.
    pub fn new(view_proj: DMat4, eye: Vec3, towards_light: Vec3) -> SceneUniform {
        SceneUniform {
            view_proj: view_proj.as_mat4().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light: towards_light.extend(0.0).to_array(),
        }
    }
}

/// `Tile` in `shaders/scene.wgsl`: the tile's rectangle in frame pixels.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CompositeUniform {
    origin: [f32; 2],
    size: [f32; 2],
    frame: [f32; 2],
    unused: [f32; 2],
}

/// The key light: from above, behind the camera's right shoulder. Returns
/// the unit vector towards it.
pub(super) fn key_light(camera: &Camera) -> Vec3 {
    let eye = camera.eye().as_vec3();
    let right = camera
        .view
        .inverse()
        .transform_vector3(glam::DVec3::X)
        .as_vec3();
    (eye.normalize() + Vec3::Y * 1.6 + right * 0.6).normalize()
}

/// The uniform buffers, their layouts and bind groups.
pub(super) struct Uniforms {
    /// Group 0 of the ground, shadow and mesh pipelines: one scene uniform.
    pub scene_layout: wgpu::BindGroupLayout,
    /// Group 0 of the composite pipeline: the resolved tile and its place.
    pub composite_layout: wgpu::BindGroupLayout,
    /// The full-frame scene (ground and shadows).
    pub frame_scene: wgpu::BindGroup,
    /// The scene with the projection cropped to this frame's tile.
    pub tile_scene: wgpu::BindGroup,
    frame_buffer: wgpu::Buffer,
    tile_buffer: wgpu::Buffer,
    composite_buffer: wgpu::Buffer,
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Uniforms {
    /// Buffers and bind groups for `frame_scene`, the uniform of the whole
    /// frame (the tile's starts out the same).
    pub fn new(device: &wgpu::Device, frame_scene: &SceneUniform) -> Uniforms {
        let frame_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame scene"),
            contents: bytemuck::bytes_of(frame_scene),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let tile_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("tile scene"),
            contents: bytemuck::bytes_of(frame_scene),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let composite_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("composite"),
            size: std::mem::size_of::<CompositeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let scene_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[uniform_entry(0)],
        });
        let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                uniform_entry(1),
            ],
        });
        let scene_group = |buffer: &wgpu::Buffer| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scene"),
                layout: &scene_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffer.as_entire_binding(),
                }],
            })
        };
        Uniforms {
            frame_scene: scene_group(&frame_buffer),
            tile_scene: scene_group(&tile_buffer),
            scene_layout,
            composite_layout,
            frame_buffer,
            tile_buffer,
            composite_buffer,
        }
    }

    /// Sets the whole frame's scene uniform (before this frame's submission).
    pub fn write_frame(&self, queue: &wgpu::Queue, scene: &SceneUniform) {
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(scene));
    }

    /// Sets the tile's scene uniform (before this frame's submission).
    pub fn write_tile(&self, queue: &wgpu::Queue, scene: &SceneUniform) {
        queue.write_buffer(&self.tile_buffer, 0, bytemuck::bytes_of(scene));
    }

    /// Sets where the tile `rect` sits in a `frame`-sized image.
    pub fn write_composite(&self, queue: &wgpu::Queue, rect: PixelRect, frame: (u32, u32)) {
        let composite = CompositeUniform {
            origin: [rect.x as f32, rect.y as f32],
            size: [rect.width as f32, rect.height as f32],
            frame: [frame.0 as f32, frame.1 as f32],
            unused: [0.0; 2],
        };
        queue.write_buffer(&self.composite_buffer, 0, bytemuck::bytes_of(&composite));
    }

    /// The composite pass's bind group for a tile's resolved pixels.
    pub fn composite_group(
        &self,
        device: &wgpu::Device,
        resolved: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("composite"),
            layout: &self.composite_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(resolved),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.composite_buffer.as_entire_binding(),
                },
            ],
        })
    }
}
