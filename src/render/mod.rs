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

pub mod mesh;
mod offscreen;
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
    /// The full-frame scene uniform (ground and shadows).
    frame_scene: wgpu::BindGroup,
    /// The scene uniform with the projection cropped to this frame's tile.
    tile_uniform: wgpu::Buffer,
    tile_scene: wgpu::BindGroup,
    /// Where the tile sits in the frame (for the composite pass).
    composite_uniform: wgpu::Buffer,
    composite_layout: wgpu::BindGroupLayout,
    mesh_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    composite_pipeline: wgpu::RenderPipeline,
    cylinder: MeshBuffers,
    sphere: MeshBuffers,
    bone_instances: InstanceBuffer,
    joint_instances: InstanceBuffer,
    shadow_instances: InstanceBuffer,
    /// The empty scene: white sky and the checkered ground.
    ground: wgpu::Texture,
    /// The frame (single-sample), copied to the readback buffers.
    frame_texture: wgpu::Texture,
    frame_view: wgpu::TextureView,
    tile: Option<TileTargets>,
    readback: Vec<wgpu::Buffer>,
}

/// The MSAA targets of a skeleton tile, and the tile's resolved pixels.
struct TileTargets {
    size: (u32, u32),
    colour: wgpu::TextureView,
    depth: wgpu::TextureView,
    resolved: wgpu::TextureView,
    composite: wgpu::BindGroup,
}

/// Tile sides are rounded up to this many pixels, so that the tile's
/// textures are reused from frame to frame as the skeleton moves.
const TILE_STEP: u32 = 64;
/// Extra pixels around the skeletons' projected extent.
const TILE_MARGIN: f64 = 4.0;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CompositeUniform {
    origin: [f32; 2],
    size: [f32; 2],
    frame: [f32; 2],
    unused: [f32; 2],
}

/// A pixel rectangle of the frame: x, y of the top-left corner, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// The projection that maps `rect` of a `frame`-sized image onto a whole
/// target: clip x' = x · W/w + w_c · (W − 2x0)/w − w_c, likewise for y.
fn crop(projection: glam::DMat4, frame: (u32, u32), rect: PixelRect) -> glam::DMat4 {
    let (width, height) = (frame.0 as f64, frame.1 as f64);
    let (w, h) = (rect.width as f64, rect.height as f64);
    let scale_x = width / w;
    let scale_y = height / h;
    let offset_x = (width - 2.0 * rect.x as f64) / w - 1.0;
    let offset_y = 1.0 - (height - 2.0 * rect.y as f64) / h;
    let crop = glam::DMat4::from_cols(
        glam::DVec4::new(scale_x, 0.0, 0.0, 0.0),
        glam::DVec4::new(0.0, scale_y, 0.0, 0.0),
        glam::DVec4::new(0.0, 0.0, 1.0, 0.0),
        glam::DVec4::new(offset_x, offset_y, 0.0, 1.0),
    );
    crop * projection
}

/// A single-sample pass over the frame texture.
fn frame_pass<'e>(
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
        let instance = offscreen::offscreen_instance()
            .map_err(|error| RenderError::NoAdapter(error.to_string()))?;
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
        let scene_uniform = |view_proj: glam::DMat4| SceneUniform {
            view_proj: view_proj.as_mat4().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light: towards_light.extend(0.0).to_array(),
        };
        let frame_uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame scene"),
            contents: bytemuck::bytes_of(&scene_uniform(camera.view_projection())),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let tile_uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("tile scene"),
            contents: bytemuck::bytes_of(&scene_uniform(camera.view_projection())),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let composite_uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("composite"),
            size: std::mem::size_of::<CompositeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_entry = |binding: u32| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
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
        let frame_scene = scene_group(&frame_uniform);
        let tile_scene = scene_group(&tile_uniform);
        let layout_of = |groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("scene"),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let scene_pipeline_layout = layout_of(&[Some(&scene_layout)]);
        let composite_pipeline_layout = layout_of(&[Some(&composite_layout)]);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });

        let target = |blend: Option<wgpu::BlendState>| {
            [Some(wgpu::ColorTargetState {
                format: COLOUR_FORMAT,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })]
        };
        let min_blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Min,
        };
        let over_blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
            operation: wgpu::BlendOperation::Add,
        };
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
        struct PipelineSpec<'a> {
            label: &'a str,
            layout: &'a wgpu::PipelineLayout,
            vertex: &'a str,
            fragment: &'a str,
            buffers: &'a [wgpu::VertexBufferLayout<'a>],
            targets: &'a [Option<wgpu::ColorTargetState>],
            msaa_with_depth: bool,
        }
        let pipeline = |spec: PipelineSpec<'_>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.label),
                layout: Some(spec.layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(spec.vertex),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: spec.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: spec.msaa_with_depth.then_some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: spec.msaa_with_depth.then(|| wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: if spec.msaa_with_depth { SAMPLES } else { 1 },
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(spec.fragment),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: spec.targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_pipeline = pipeline(PipelineSpec {
            label: "meshes",
            layout: &scene_pipeline_layout,
            vertex: "vs_mesh",
            fragment: "fs_mesh",
            buffers: &mesh_buffers_layout,
            targets: &target(None),
            msaa_with_depth: true,
        });
        let ground_pipeline = pipeline(PipelineSpec {
            label: "ground",
            layout: &scene_pipeline_layout,
            vertex: "vs_ground",
            fragment: "fs_ground",
            buffers: &[],
            targets: &target(None),
            msaa_with_depth: false,
        });
        let shadow_pipeline = pipeline(PipelineSpec {
            label: "shadows",
            layout: &scene_pipeline_layout,
            vertex: "vs_shadow",
            fragment: "fs_shadow",
            buffers: &shadow_buffers_layout,
            targets: &target(Some(wgpu::BlendState {
                color: min_blend,
                alpha: min_blend,
            })),
            msaa_with_depth: false,
        });
        let composite_pipeline = pipeline(PipelineSpec {
            label: "composite",
            layout: &composite_pipeline_layout,
            vertex: "vs_composite",
            fragment: "fs_composite",
            buffers: &[],
            targets: &target(Some(wgpu::BlendState {
                color: over_blend,
                alpha: over_blend,
            })),
            msaa_with_depth: false,
        });

        let frame_texture_of = |label: &str| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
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
        let frame_texture = frame_texture_of("frame");
        let ground = frame_texture_of("ground");
        {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("ground"),
            });
            {
                let ground_view = ground.create_view(&wgpu::TextureViewDescriptor::default());
                let mut pass = frame_pass(
                    &mut encoder,
                    &ground_view,
                    wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                );
                pass.set_bind_group(0, &frame_scene, &[]);
                pass.set_pipeline(&ground_pipeline);
                pass.draw(0..6, 0..1);
            }
            queue.submit(Some(encoder.finish()));
        }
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
            frame_view: frame_texture.create_view(&wgpu::TextureViewDescriptor::default()),
            frame_texture,
            ground,
            tile: None,
            readback,
            device,
            queue,
            adapter: adapter_name,
            camera,
            towards_light,
            layout,
            frame_scene,
            tile_uniform,
            tile_scene,
            composite_uniform,
            composite_layout,
            mesh_pipeline,
            shadow_pipeline,
            composite_pipeline,
        })
    }

    /// The pixel rectangle that holds every joint sphere (and so every bone)
    /// of the frame, grown to whole tile steps; `None` if nothing is in view.
    pub fn skeleton_rect(&self, frame: &FrameInstances) -> Option<PixelRect> {
        let (width, height) = (self.layout.width as f64, self.layout.height as f64);
        let view_projection = self.camera.view_projection();
        let focal = self.camera.projection().y_axis.y * height / 2.0;
        let (mut low, mut high) = (
            glam::DVec2::splat(f64::INFINITY),
            glam::DVec2::splat(f64::NEG_INFINITY),
        );
        for joint in &frame.joints {
            let centre = glam::DVec3::new(
                joint.model[3][0] as f64,
                joint.model[3][1] as f64,
                joint.model[3][2] as f64,
            );
            let radius = joint.model[0][0] as f64;
            let clip = view_projection * centre.extend(1.0);
            if clip.w <= self.camera.near {
                // Behind the camera: fall back to the whole frame.
                low = glam::DVec2::ZERO;
                high = glam::DVec2::new(width, height);
                break;
            }
            let pixel = glam::DVec2::new(
                (clip.x / clip.w + 1.0) * 0.5 * width,
                (1.0 - clip.y / clip.w) * 0.5 * height,
            );
            let reach = radius * focal / clip.w + TILE_MARGIN;
            low = low.min(pixel - reach);
            high = high.max(pixel + reach);
        }
        let fit = |low: f64, high: f64, limit: u32| -> Option<(u32, u32)> {
            let low = low.max(0.0).floor() as u32;
            let high = (high.min(limit as f64).ceil() as u32).min(limit);
            if high <= low {
                return None;
            }
            let size = (high - low)
                .div_ceil(TILE_STEP)
                .saturating_mul(TILE_STEP)
                .min(limit);
            let start = low
                .saturating_sub((size - (high - low)) / 2)
                .min(limit - size);
            Some((start, size))
        };
        let (x, rect_width) = fit(low.x, high.x, self.layout.width)?;
        let (y, rect_height) = fit(low.y, high.y, self.layout.height)?;
        Some(PixelRect {
            x,
            y,
            width: rect_width,
            height: rect_height,
        })
    }

    fn tile_targets(&mut self, size: (u32, u32)) -> &TileTargets {
        if self.tile.as_ref().is_none_or(|tile| tile.size != size) {
            let extent = wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            };
            let texture = |label: &str, format, samples, usage| {
                self.device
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
            let composite = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("composite"),
                layout: &self.composite_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&resolved),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.composite_uniform.as_entire_binding(),
                    },
                ],
            });
            self.tile = Some(TileTargets {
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
                resolved,
                composite,
            });
        }
        self.tile.as_ref().expect("the tile was just made")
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
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        // 1. The ground (the same every frame, drawn once), then the shadows,
        //    one sample per pixel.
        let whole_frame = wgpu::Extent3d {
            width: self.layout.width,
            height: self.layout.height,
            depth_or_array_layers: 1,
        };
        encoder.copy_texture_to_texture(
            self.ground.as_image_copy(),
            self.frame_texture.as_image_copy(),
            whole_frame,
        );
        {
            let mut pass = frame_pass(&mut encoder, &self.frame_view, wgpu::LoadOp::Load);
            pass.set_bind_group(0, &self.frame_scene, &[]);
            if !frame.shadows.is_empty() {
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_vertex_buffer(0, self.shadow_instances.buffer.slice(..));
                pass.draw(0..6, 0..frame.shadows.len() as u32);
            }
        }
        // 2. Skeletons with MSAA into their tile, 3. composited over the ground.
        if let Some(rect) = self.skeleton_rect(frame) {
            let frame_size = (self.layout.width, self.layout.height);
            let cropped = crop(self.camera.projection(), frame_size, rect) * self.camera.view;
            let uniform = SceneUniform {
                view_proj: cropped.as_mat4().to_cols_array_2d(),
                eye: self.camera.eye().as_vec3().extend(1.0).to_array(),
                light: self.towards_light.extend(0.0).to_array(),
            };
            self.queue
                .write_buffer(&self.tile_uniform, 0, bytemuck::bytes_of(&uniform));
            let composite = CompositeUniform {
                origin: [rect.x as f32, rect.y as f32],
                size: [rect.width as f32, rect.height as f32],
                frame: [frame_size.0 as f32, frame_size.1 as f32],
                unused: [0.0; 2],
            };
            self.queue
                .write_buffer(&self.composite_uniform, 0, bytemuck::bytes_of(&composite));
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
                pass.set_bind_group(0, &self.tile_scene, &[]);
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
            let mut pass = frame_pass(&mut encoder, &self.frame_view, wgpu::LoadOp::Load);
            pass.set_bind_group(0, &tile.composite, &[]);
            pass.set_pipeline(&self.composite_pipeline);
            pass.draw(0..6, 0..1);
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.frame_texture,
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
