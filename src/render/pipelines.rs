//! The render pipelines of `shaders/scene.wgsl`: the ground (drawn once),
//! the soft shadows (one sample per pixel, darkest wins), the lit meshes
//! (MSAA with depth) and the composite of the skeletons' tile over the frame.

use super::scene::{MeshInstance, ShadowInstance};
use super::uniforms::Uniforms;
use super::{COLOUR_FORMAT, DEPTH_FORMAT, SAMPLES, mesh};

pub(super) struct Pipelines {
    pub ground: wgpu::RenderPipeline,
    pub shadow: wgpu::RenderPipeline,
    pub mesh: wgpu::RenderPipeline,
    pub composite: wgpu::RenderPipeline,
}

/// What differs between the pipelines.
struct PipelineSpec<'a> {
    label: &'a str,
    layout: &'a wgpu::PipelineLayout,
    vertex: &'a str,
    fragment: &'a str,
    buffers: &'a [wgpu::VertexBufferLayout<'a>],
    blend: Option<wgpu::BlendState>,
    /// Multisampled with a depth test and back faces culled (the meshes);
    /// otherwise one sample per pixel, no depth, no culling.
    msaa_with_depth: bool,
}

/// Keeps the smaller value of each channel: overlapping shadows do not
/// darken each other twice.
const MIN_BLEND: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::One,
    dst_factor: wgpu::BlendFactor::One,
    operation: wgpu::BlendOperation::Min,
};

/// Premultiplied "over".
const OVER_BLEND: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::One,
    dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
    operation: wgpu::BlendOperation::Add,
};

impl Pipelines {
    pub fn new(device: &wgpu::Device, uniforms: &Uniforms) -> Pipelines {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let layout_of = |group: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("scene"),
                bind_group_layouts: &[Some(group)],
                immediate_size: 0,
            })
        };
        let scene_layout = layout_of(&uniforms.scene_layout);
        let composite_layout = layout_of(&uniforms.composite_layout);

        let mesh_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let shadow_attributes = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let mesh_buffers = [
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
        let shadow_buffers = [wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ShadowInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &shadow_attributes,
        }];

        let pipeline = |spec: PipelineSpec<'_>| create(device, &shader, spec);
        Pipelines {
            ground: pipeline(PipelineSpec {
                label: "ground",
                layout: &scene_layout,
                vertex: "vs_ground",
                fragment: "fs_ground",
                buffers: &[],
                blend: None,
                msaa_with_depth: false,
            }),
            shadow: pipeline(PipelineSpec {
                label: "shadows",
                layout: &scene_layout,
                vertex: "vs_shadow",
                fragment: "fs_shadow",
                buffers: &shadow_buffers,
                blend: Some(wgpu::BlendState {
                    color: MIN_BLEND,
                    alpha: MIN_BLEND,
                }),
                msaa_with_depth: false,
            }),
            mesh: pipeline(PipelineSpec {
                label: "meshes",
                layout: &scene_layout,
                vertex: "vs_mesh",
                fragment: "fs_mesh",
                buffers: &mesh_buffers,
                blend: None,
                msaa_with_depth: true,
            }),
            composite: pipeline(PipelineSpec {
                label: "composite",
                layout: &composite_layout,
                vertex: "vs_composite",
                fragment: "fs_composite",
                buffers: &[],
                blend: Some(wgpu::BlendState {
                    color: OVER_BLEND,
                    alpha: OVER_BLEND,
                }),
                msaa_with_depth: false,
            }),
        }
    }
}

fn create(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    spec: PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(spec.layout),
        vertex: wgpu::VertexState {
            module: shader,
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
            module: shader,
            entry_point: Some(spec.fragment),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOUR_FORMAT,
                blend: spec.blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
