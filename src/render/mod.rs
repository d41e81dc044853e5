//! Offscreen rendering with wgpu (any adapter; Mesa lavapipe in CI): the
//! course player's default camera, MSAA, a checkered ground with soft
//! shadows, skeletons as lit cylinders and spheres. No window or surface:
//! frames are rendered to a texture and read back as RGBA8 pixels.
//!
//! "GPU fills a buffer" lives here; encoding PNG or video is elsewhere.

pub mod mesh;
pub mod readback;
pub mod scene;

use std::sync::mpsc;

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::camera::Camera;
pub use readback::RowLayout;
pub use scene::{FrameInstances, INPUT_STYLE, INTERPOLATED_STYLE, PosedSkeleton, SkeletonStyle};
use scene::{MeshInstance, ShadowInstance};

/// Multisample count of the colour and depth targets.
pub const SAMPLES: u32 = 4;
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Frames in flight between submitting a frame and reading it back.
const FRAMES_IN_FLIGHT: usize = 3;
/// Instances per frame the buffers hold before they grow.
const INITIAL_INSTANCES: usize = 256;

/// Why rendering could not happen.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found ({0}). Install Mesa's software Vulkan driver (lavapipe): \
         `apt-get install -y mesa-vulkan-drivers libvulkan1`"
    )]
    NoAdapter(String),
    #[error("the graphics device could not be opened: {0}")]
    Device(String),
    #[error("reading a frame back from the GPU failed: {0}")]
    Readback(String),
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct SceneUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
}

struct MeshBuffers {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    stride: usize,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &str, stride: usize) -> InstanceBuffer {
        InstanceBuffer {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (stride * INITIAL_INSTANCES) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity: INITIAL_INSTANCES,
            stride,
        }
    }

    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let count = bytes.len() / self.stride;
        if count > self.capacity {
            self.capacity = count.next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("instances"),
                size: (self.stride * self.capacity) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// A frame submitted to the GPU whose pixels are not read yet.
struct InFlight {
    slot: usize,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// An offscreen renderer of posed skeletons with the course's default camera.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    camera: Camera,
    towards_light: Vec3,
    layout: RowLayout,
    bind_group: wgpu::BindGroup,
    mesh_pipeline: wgpu::RenderPipeline,
    ground_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    cylinder: MeshBuffers,
    sphere: MeshBuffers,
    bone_instances: InstanceBuffer,
    joint_instances: InstanceBuffer,
    shadow_instances: InstanceBuffer,
    colour_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    resolved: wgpu::Texture,
    readback: Vec<wgpu::Buffer>,
}

fn mesh_buffers(device: &wgpu::Device, mesh: &mesh::Mesh, label: &str) -> MeshBuffers {
    MeshBuffers {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        index_count: mesh.indices.len() as u32,
    }
}

impl Renderer {
    /// Opens any adapter (lavapipe where there is no GPU) and prepares a
    /// renderer for `width` × `height` frames with the course's default camera.
    pub fn new(width: u32, height: u32) -> Result<Renderer, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
        }))
        .map_err(|error| RenderError::NoAdapter(error.to_string()))?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("mocap-interp"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|error| RenderError::Device(error.to_string()))?;

        let camera = Camera::course_default(width, height);
        let eye = camera.eye().as_vec3();
        // The key light comes from above, behind the camera's right shoulder.
        let right = camera
            .view
            .inverse()
            .transform_vector3(glam::DVec3::X)
            .as_vec3();
        let towards_light = (eye.normalize() + Vec3::Y * 1.6 + right * 0.6).normalize();
        let uniform = SceneUniform {
            view_proj: camera.view_projection().as_mat4().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light: towards_light.extend(0.0).to_array(),
        };
        let uniform_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene"),
            contents: bytemuck::bytes_of(&uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform_buffer.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });

        let depth = |write: bool, compare: wgpu::CompareFunction| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let multisample = wgpu::MultisampleState {
            count: SAMPLES,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let primitive = wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            ..wgpu::PrimitiveState::default()
        };
        let opaque_target = [Some(wgpu::ColorTargetState {
            format: COLOUR_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let min_blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Min,
        };
        let shadow_target = [Some(wgpu::ColorTargetState {
            format: COLOUR_FORMAT,
            blend: Some(wgpu::BlendState {
                color: min_blend,
                alpha: min_blend,
            }),
            write_mask: wgpu::ColorWrites::ALL,
        })];

        let mesh_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let shadow_attributes = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let mesh_buffers_layout = [
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<mesh::Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_attributes,
            },
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<MeshInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &instance_attributes,
            },
        ];
        let shadow_buffers_layout = [wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ShadowInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &shadow_attributes,
        }];
        let pipeline = |label: &str,
                        cull_mode: Option<wgpu::Face>,
                        vertex: &str,
                        fragment: &str,
                        buffers: &[wgpu::VertexBufferLayout<'_>],
                        targets: &[Option<wgpu::ColorTargetState>],
                        depth_stencil: wgpu::DepthStencilState| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vertex),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode,
                    ..primitive
                },
                depth_stencil: Some(depth_stencil),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fragment),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_pipeline = pipeline(
            "meshes",
            Some(wgpu::Face::Back),
            "vs_mesh",
            "fs_mesh",
            &mesh_buffers_layout,
            &opaque_target,
            depth(true, wgpu::CompareFunction::Less),
        );
        let ground_pipeline = pipeline(
            "ground",
            None,
            "vs_ground",
            "fs_ground",
            &[],
            &opaque_target,
            depth(true, wgpu::CompareFunction::Less),
        );
        let shadow_pipeline = pipeline(
            "shadows",
            None,
            "vs_shadow",
            "fs_shadow",
            &shadow_buffers_layout,
            &shadow_target,
            depth(false, wgpu::CompareFunction::LessEqual),
        );

        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let target = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = target(
            "colour",
            COLOUR_FORMAT,
            SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_texture = target(
            "depth",
            DEPTH_FORMAT,
            SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let resolved = target(
            "resolved",
            COLOUR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let layout = RowLayout::new(width, height, 4);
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

        Ok(Renderer {
            bone_instances: InstanceBuffer::new(
                &device,
                "bones",
                std::mem::size_of::<MeshInstance>(),
            ),
            joint_instances: InstanceBuffer::new(
                &device,
                "joints",
                std::mem::size_of::<MeshInstance>(),
            ),
            shadow_instances: InstanceBuffer::new(
                &device,
                "shadows",
                std::mem::size_of::<ShadowInstance>(),
            ),
            cylinder: mesh_buffers(&device, &mesh::cylinder(), "cylinder"),
            sphere: mesh_buffers(&device, &mesh::sphere(), "sphere"),
            colour_view: colour.create_view(&wgpu::TextureViewDescriptor::default()),
            depth_view: depth_texture.create_view(&wgpu::TextureViewDescriptor::default()),
            resolved,
            readback,
            device,
            queue,
            adapter: adapter_name,
            camera,
            towards_light,
            layout,
            bind_group,
            mesh_pipeline,
            ground_pipeline,
            shadow_pipeline,
        })
    }

    /// The adapter in use, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)".
    pub fn adapter(&self) -> &str {
        &self.adapter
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
        let mut in_flight: std::collections::VecDeque<InFlight> = std::collections::VecDeque::new();
        let mut next_to_read = 0usize;
        for (index, frame) in frames.into_iter().enumerate() {
            if in_flight.len() == FRAMES_IN_FLIGHT {
                let oldest = in_flight.pop_front().expect("frames are in flight");
                let pixels = self.read(oldest)?;
                sink(next_to_read, pixels)?;
                next_to_read += 1;
            }
            let slot = index % FRAMES_IN_FLIGHT;
            in_flight.push_back(self.submit(&frame, slot));
        }
        while let Some(oldest) = in_flight.pop_front() {
            let pixels = self.read(oldest)?;
            sink(next_to_read, pixels)?;
            next_to_read += 1;
        }
        Ok(())
    }

    fn submit(&mut self, frame: &FrameInstances, slot: usize) -> InFlight {
        self.bone_instances.upload(
            &self.device,
            &self.queue,
            bytemuck::cast_slice(&frame.bones),
        );
        self.joint_instances.upload(
            &self.device,
            &self.queue,
            bytemuck::cast_slice(&frame.joints),
        );
        self.shadow_instances.upload(
            &self.device,
            &self.queue,
            bytemuck::cast_slice(&frame.shadows),
        );
        let resolved_view = self
            .resolved
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: if SAMPLES > 1 {
                        &self.colour_view
                    } else {
                        &resolved_view
                    },
                    depth_slice: None,
                    resolve_target: (SAMPLES > 1).then_some(&resolved_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: if SAMPLES > 1 {
                            wgpu::StoreOp::Discard
                        } else {
                            wgpu::StoreOp::Store
                        },
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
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
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_pipeline(&self.ground_pipeline);
            pass.draw(0..6, 0..1);
            if !frame.shadows.is_empty() {
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_vertex_buffer(0, self.shadow_instances.buffer.slice(..));
                pass.draw(0..6, 0..frame.shadows.len() as u32);
            }
            pass.set_pipeline(&self.mesh_pipeline);
            for (mesh, instances, count) in [
                (&self.cylinder, &self.bone_instances, frame.bones.len()),
                (&self.sphere, &self.joint_instances, frame.joints.len()),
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
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.layout.padded_bytes_per_row()),
                    rows_per_image: Some(self.layout.height),
                },
            },
            wgpu::Extent3d {
                width: self.layout.width,
                height: self.layout.height,
                depth_or_array_layers: 1,
            },
        );
        let submission = self.queue.submit(Some(encoder.finish()));
        let (sender, mapped) = mpsc::channel();
        self.readback[slot].map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = sender.send(result);
        });
        InFlight {
            slot,
            submission,
            mapped,
        }
    }

    fn read(&self, frame: InFlight) -> Result<Vec<u8>, RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.submission),
                timeout: None,
            })
            .map_err(|error| RenderError::Readback(error.to_string()))?;
        frame
            .mapped
            .recv()
            .map_err(|error| RenderError::Readback(error.to_string()))?
            .map_err(|error| RenderError::Readback(error.to_string()))?;
        let buffer = &self.readback[frame.slot];
        let pixels = {
            let view = buffer.get_mapped_range(..);
            self.layout.strip_padding(&view)
        };
        buffer.unmap();
        Ok(pixels)
    }
}
