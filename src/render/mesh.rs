//! The unit meshes the scene instances: a cylinder along +Y from 0 to 1 of
//! radius 1 (bones; its open ends are covered by joint spheres) and a unit
//! sphere (joints). Triangles wind counter-clockwise seen from outside, so
//! back faces can be culled. Joints are a few pixels wide at the default
//! camera, so low tessellation is enough (and lavapipe pays per triangle).

use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// An indexed triangle mesh.
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u16>,
}

/// Segments around the cylinder and the sphere.
const AROUND: u16 = 8;
/// Rings from pole to pole of the sphere.
const RINGS: u16 = 4;

pub fn cylinder() -> Mesh {
    let mut vertices = Vec::new();
    for i in 0..=AROUND {
        let angle = i as f32 / AROUND as f32 * std::f32::consts::TAU;
        let (sin, cos) = angle.sin_cos();
        for y in [0.0, 1.0] {
            vertices.push(Vertex {
                position: [cos, y, sin],
                normal: [cos, 0.0, sin],
            });
        }
    }
    let mut indices = Vec::new();
    for i in 0..AROUND {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        indices.extend_from_slice(&[a, b, c, b, d, c]);
    }
    Mesh { vertices, indices }
}

pub fn sphere() -> Mesh {
    let mut vertices = Vec::new();
    for ring in 0..=RINGS {
        let polar = ring as f32 / RINGS as f32 * std::f32::consts::PI;
        let (ring_radius, y) = polar.sin_cos();
        for i in 0..=AROUND {
            let angle = i as f32 / AROUND as f32 * std::f32::consts::TAU;
            let (sin, cos) = angle.sin_cos();
            let p = [ring_radius * cos, y, ring_radius * sin];
            vertices.push(Vertex {
                position: p,
                normal: p,
            });
        }
    }
    let mut indices = Vec::new();
    let row = AROUND + 1;
    for ring in 0..RINGS {
        for i in 0..AROUND {
            let a = ring * row + i;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            indices.extend_from_slice(&[a, b, c, b, d, c]);
        }
    }
    Mesh { vertices, indices }
}
