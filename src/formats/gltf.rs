//! glTF 2.0 output (MOCAP.md "glTF export", docs/bvh-gltf.md): a motion as
//! a node hierarchy and one animation that engines and web players play as
//! it is.
//!
//! - **Nodes** are the joints, named after them, each at its rest
//!   translation in its parent's frame ([`crate::kinematics::LocalTransform`]:
//!   ASF bones at their start, BVH joints at their OFFSET), then one node per
//!   tip (each ASF leaf bone's end, each BVH End Site, named `JOINT/end`).
//!   Metres, Y up, right-handed: the CMU and BVH axes carry over unchanged.
//! - **Animation.** One, with a rotation and a translation channel per
//!   joint, sampled at every frame (times `frame × Frame Time`), LINEAR.
//!   Given a SLERP schedule's keyframes, only the keys (and any copied
//!   frames outside them) are written: glTF's LINEAR rotation is slerp, so a
//!   player rebuilds the frames between them as mocap-interp's SLERP does.
//!   Consecutive key quaternions are made sign-consistent (q_k · q_{k+1} ≥ 0)
//!   so that players that do and do not flip agree.
//! - **Files.** `.glb`: the binary container (JSON chunk, BIN chunk);
//!   `.gltf`: JSON with the buffer embedded as a base64 data URI. The JSON is
//!   built with serde_json. Values are f32, as glTF requires.

use std::path::Path;

use glam::{DQuat, DVec3};
use serde_json::{Value, json};

use super::FormatError;
use crate::Kinematics;
use crate::kinematics::{LocalTransform, tips};
use crate::motion::Motion;
use crate::output::write_bytes_atomically;
use crate::skeleton::{SegmentFrame, Skeleton};

/// Metres per centimetre.
const METRES_PER_CENTIMETRE: f64 = 0.01;

/// The two glTF containers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GltfContainer {
    /// `.glb`: binary.
    Binary,
    /// `.gltf`: JSON with an embedded buffer.
    Json,
}

impl GltfContainer {
    /// The container a file name asks for (`.glb`, `.gltf`, any case).
    pub fn of_path(path: &Path) -> Option<GltfContainer> {
        let extension = path.extension()?.to_string_lossy().to_ascii_lowercase();
        match extension.as_str() {
            "glb" => Some(GltfContainer::Binary),
            "gltf" => Some(GltfContainer::Json),
            _ => None,
        }
    }
}

/// Writes `motion` on `skeleton` as glTF to `path`, atomically. `slerp_keys`:
/// the keyframes of a SLERP result, to write only them (see the module docs);
/// `None` samples every frame.
pub fn write_gltf(
    path: &Path,
    container: GltfContainer,
    skeleton: &Skeleton,
    motion: &Motion,
    slerp_keys: Option<&[usize]>,
) -> Result<(), FormatError> {
    let bytes = gltf_bytes(container, skeleton, motion, slerp_keys);
    write_bytes_atomically(path, &bytes).map_err(FormatError::from)
}

/// The frames an animation samples: every frame, or a SLERP schedule's keys
/// with the frames outside them (which the schemes copy).
pub fn sampled_frames(frame_count: usize, slerp_keys: Option<&[usize]>) -> Vec<usize> {
    match slerp_keys {
        Some(keys) if keys.len() >= 2 => {
            let (first, last) = (keys[0], keys[keys.len() - 1]);
            (0..first)
                .chain(keys.iter().copied())
                .chain(last + 1..frame_count)
                .collect()
        }
        _ => (0..frame_count).collect(),
    }
}

/// The file's bytes.
pub fn gltf_bytes(
    container: GltfContainer,
    skeleton: &Skeleton,
    motion: &Motion,
    slerp_keys: Option<&[usize]>,
) -> Vec<u8> {
    let frames = sampled_frames(motion.frame_count(), slerp_keys);
    let (document, buffer) = document(skeleton, motion, &frames);
    match container {
        GltfContainer::Binary => glb(document, buffer),
        GltfContainer::Json => {
            let mut document = document;
            document["buffers"][0]["uri"] = Value::String(format!(
                "data:application/octet-stream;base64,{}",
                base64(&buffer)
            ));
            serde_json::to_vec_pretty(&document).expect("a JSON value always serializes")
        }
    }
}

/// Builds the binary buffer and the JSON that describes it.
fn document(skeleton: &Skeleton, motion: &Motion, frames: &[usize]) -> (Value, Vec<u8>) {
    let kinematics = Kinematics::new(skeleton);
    let metres = skeleton.units.centimetres_per_unit() * METRES_PER_CENTIMETRE;
    let joints = skeleton.bone_count();
    let transforms: Vec<Vec<LocalTransform>> = frames
        .iter()
        .map(|&frame| kinematics.local_transforms(motion.pose(frame)))
        .collect();
    let rest = rest_transforms(skeleton, &kinematics, motion);
    let tips = tips(skeleton);
    let mut buffer = Buffer::default();
    let times: Vec<f32> = frames
        .iter()
        .map(|&frame| (frame as f64 * skeleton.frame_time) as f32)
        .collect();
    let time_accessor = buffer.times(&times);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for joint in 0..joints {
        let rotations = sign_consistent(transforms.iter().map(|pose| pose[joint].rotation));
        let rotation_values: Vec<[f32; 4]> = rotations
            .iter()
            .map(|q| [q.x as f32, q.y as f32, q.z as f32, q.w as f32])
            .collect();
        let translation_values: Vec<[f32; 3]> = transforms
            .iter()
            .map(|pose| scaled(pose[joint].translation, metres))
            .collect();
        let rotation_accessor = buffer.vectors(&rotation_values, "VEC4");
        let translation_accessor = buffer.vectors(&translation_values, "VEC3");
        for (path, output) in [
            ("rotation", rotation_accessor),
            ("translation", translation_accessor),
        ] {
            channels.push(json!({
                "sampler": samplers.len(),
                "target": { "node": joint, "path": path },
            }));
            samplers.push(json!({
                "input": time_accessor,
                "output": output,
                "interpolation": "LINEAR",
            }));
        }
    }
    let mut nodes: Vec<Value> = (0..joints)
        .map(|joint| {
            let bone = skeleton.bone(joint);
            let mut children: Vec<usize> = bone.children.clone();
            children.extend(
                tips.iter()
                    .enumerate()
                    .filter(|(_, (tip_joint, _, _))| *tip_joint == joint)
                    .map(|(index, _)| joints + index),
            );
            let mut node = json!({
                "name": bone.name,
                "translation": scaled(rest[joint], metres),
            });
            if !children.is_empty() {
                node["children"] = json!(children);
            }
            node
        })
        .collect();
    nodes.extend(
        tips.iter().map(
            |(_, offset, name)| json!({ "name": name, "translation": scaled(*offset, metres) }),
        ),
    );
    let (accessors, views, bytes) = buffer.finish();
    let document = json!({
        "asset": { "version": "2.0", "generator": concat!("mocap-interp ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": nodes,
        "animations": [{ "name": "motion", "channels": channels, "samplers": samplers }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bytes.len() }],
    });
    (document, bytes)
}

/// Each joint's rest translation: the root at the motion's first frame,
/// every other joint at its offset (ASF: its parent's vector; BVH: OFFSET).
fn rest_transforms(skeleton: &Skeleton, kinematics: &Kinematics, motion: &Motion) -> Vec<DVec3> {
    let root = match motion.frame_count() {
        0 => DVec3::ZERO,
        _ => kinematics.local_transforms(motion.pose(0))[0].translation,
    };
    (0..skeleton.bone_count())
        .map(|joint| match joint {
            0 => root,
            _ => skeleton.bone(joint).offset,
        })
        .collect()
}

fn scaled(vector: DVec3, factor: f64) -> [f32; 3] {
    (vector * factor).as_vec3().to_array()
}

/// Each quaternion negated where needed so that consecutive ones have a
/// non-negative dot product.
fn sign_consistent(rotations: impl Iterator<Item = DQuat>) -> Vec<DQuat> {
    let mut result: Vec<DQuat> = Vec::new();
    for rotation in rotations {
        let rotation = rotation.normalize();
        let rotation = match result.last() {
            Some(previous) if previous.dot(rotation) < 0.0 => -rotation,
            _ => rotation,
        };
        result.push(rotation);
    }
    result
}

/// The binary buffer under construction, with its accessors and views.
#[derive(Default)]
struct Buffer {
    bytes: Vec<u8>,
    accessors: Vec<Value>,
    views: Vec<Value>,
}

impl Buffer {
    /// A view over `floats` (4-byte aligned), returning its index.
    fn view(&mut self, floats: impl Iterator<Item = f32>) -> (usize, usize) {
        let offset = self.bytes.len();
        for value in floats {
            self.bytes.extend_from_slice(&value.to_le_bytes());
        }
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": self.bytes.len() - offset,
        }));
        (self.views.len() - 1, offset)
    }

    /// The animation's input accessor (with the min and max glTF requires).
    fn times(&mut self, times: &[f32]) -> usize {
        let (view, _) = self.view(times.iter().copied());
        let min = times.iter().copied().fold(f32::INFINITY, f32::min);
        let max = times.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": 5126,
            "count": times.len(),
            "type": "SCALAR",
            "min": [min],
            "max": [max],
        }));
        self.accessors.len() - 1
    }

    /// An output accessor of vectors (`VEC3` or `VEC4`).
    fn vectors<const N: usize>(&mut self, values: &[[f32; N]], kind: &str) -> usize {
        let (view, _) = self.view(values.iter().flat_map(|value| value.iter().copied()));
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": 5126,
            "count": values.len(),
            "type": kind,
        }));
        self.accessors.len() - 1
    }

    fn finish(self) -> (Vec<Value>, Vec<Value>, Vec<u8>) {
        (self.accessors, self.views, self.bytes)
    }
}

/// The binary container: a 12-byte header, the JSON chunk padded with
/// spaces, the BIN chunk padded with zeros (both to 4 bytes).
fn glb(document: Value, buffer: Vec<u8>) -> Vec<u8> {
    let mut json = serde_json::to_vec(&document).expect("a JSON value always serializes");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = buffer;
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut bytes = Vec::with_capacity(total);
    bytes.extend_from_slice(b"glTF");
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&(total as u32).to_le_bytes());
    bytes.extend_from_slice(&(json.len() as u32).to_le_bytes());
    bytes.extend_from_slice(b"JSON");
    bytes.extend_from_slice(&json);
    bytes.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    bytes.extend_from_slice(b"BIN\0");
    bytes.extend_from_slice(&bin);
    bytes
}

/// Standard base64 (RFC 4648, with padding), for the `.gltf` data URI.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut text = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let word = (u32::from(chunk[0]) << 16)
            | (u32::from(*chunk.get(1).unwrap_or(&0)) << 8)
            | u32::from(*chunk.get(2).unwrap_or(&0));
        for index in 0..4 {
            match index <= chunk.len() {
                true => text.push(char::from(
                    ALPHABET[(word >> (18 - 6 * index)) as usize & 63],
                )),
                false => text.push('='),
            }
        }
    }
    text
}

/// Where our forward kinematics puts every glTF node at `frame`, in
/// centimetres, in node order (joints, then tips): what a player must
/// reproduce.
pub fn node_positions_cm(skeleton: &Skeleton, motion: &Motion, frame: usize) -> Vec<DVec3> {
    let kinematics = Kinematics::new(skeleton);
    let placements = kinematics.solve(motion.pose(frame));
    let centimetres = skeleton.units.centimetres_per_unit();
    let joints = skeleton.bone_count();
    let mut positions: Vec<DVec3> = (0..joints)
        .map(|joint| match skeleton.segment_frame {
            SegmentFrame::Own => placements[joint].start,
            SegmentFrame::Parent => placements[joint].end,
        })
        .collect();
    positions.extend(
        tips(skeleton)
            .iter()
            .enumerate()
            .map(|(index, (joint, _, _))| match skeleton.segment_frame {
                SegmentFrame::Own => placements[*joint].end,
                SegmentFrame::Parent => placements[joints + index].end,
            }),
    );
    positions.iter().map(|p| *p * centimetres).collect()
}

/// The node names, in node order (joints, then tips).
pub fn node_names(skeleton: &Skeleton) -> Vec<String> {
    let mut names: Vec<String> = skeleton.bone_names().map(str::to_string).collect();
    names.extend(tips(skeleton).into_iter().map(|(_, _, name)| name));
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_examples() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn slerp_keys_keep_the_copied_frames_outside_them() {
        assert_eq!(sampled_frames(10, Some(&[2, 5, 8])), vec![0, 1, 2, 5, 8, 9]);
        assert_eq!(sampled_frames(3, None), vec![0, 1, 2]);
    }
}
