//! The vertex data on the GPU: the cylinder and sphere meshes (uploaded
//! once) and the per-frame instance buffers of bones, joints and shadows
//! (rewritten each frame, grown when a frame has more instances).

use wgpu::util::DeviceExt;

use super::mesh::{self, Mesh};
use super::scene::{FrameInstances, MeshInstance, ShadowInstance};

/// Instances per frame the buffers hold before they grow.
const INITIAL_INSTANCES: usize = 256;

/// A mesh's vertex and index buffers.
pub(super) struct MeshBuffers {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
}

impl MeshBuffers {
    fn new(device: &wgpu::Device, mesh: &Mesh, label: &str) -> MeshBuffers {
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
}

/// A vertex buffer of per-instance data that grows to fit.
pub(super) struct InstanceBuffer {
    pub buffer: wgpu::Buffer,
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

/// Everything the shadow and mesh pipelines read from vertex buffers.
pub(super) struct Geometry {
    pub cylinder: MeshBuffers,
    pub sphere: MeshBuffers,
    pub bones: InstanceBuffer,
    pub joints: InstanceBuffer,
    pub shadows: InstanceBuffer,
}

impl Geometry {
    pub fn new(device: &wgpu::Device) -> Geometry {
        let mesh_instance = std::mem::size_of::<MeshInstance>();
        Geometry {
            cylinder: MeshBuffers::new(device, &mesh::cylinder(), "cylinder"),
            sphere: MeshBuffers::new(device, &mesh::sphere(), "sphere"),
            bones: InstanceBuffer::new(device, "bones", mesh_instance),
            joints: InstanceBuffer::new(device, "joints", mesh_instance),
            shadows: InstanceBuffer::new(device, "shadows", std::mem::size_of::<ShadowInstance>()),
        }
    }

    /// Writes the instances of a frame's layers one after the other (before
    /// its submission), and returns where each layer's instances are.
    pub fn upload<'a>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layers: impl Iterator<Item = &'a FrameInstances> + Clone,
    ) -> Vec<LayerRanges> {
        let bones: Vec<MeshInstance> = layers.clone().flat_map(|l| l.bones.clone()).collect();
        let joints: Vec<MeshInstance> = layers.clone().flat_map(|l| l.joints.clone()).collect();
        let shadows: Vec<ShadowInstance> = layers.clone().flat_map(|l| l.shadows.clone()).collect();
        self.bones
            .upload(device, queue, bytemuck::cast_slice(&bones));
        self.joints
            .upload(device, queue, bytemuck::cast_slice(&joints));
        self.shadows
            .upload(device, queue, bytemuck::cast_slice(&shadows));
        let mut next = [0u32; 3];
        layers
            .map(|layer| {
                let counts = [layer.bones.len(), layer.joints.len(), layer.shadows.len()];
                let [bones, joints, shadows] = std::array::from_fn(|kind| {
                    let start = next[kind];
                    next[kind] += counts[kind] as u32;
                    start..next[kind]
                });
                LayerRanges {
                    bones,
                    joints,
                    shadows,
                }
            })
            .collect()
    }
}

/// Where one layer's instances are in the instance buffers.
#[derive(Clone, Debug)]
pub(super) struct LayerRanges {
    pub bones: std::ops::Range<u32>,
    pub joints: std::ops::Range<u32>,
    pub shadows: std::ops::Range<u32>,
}
