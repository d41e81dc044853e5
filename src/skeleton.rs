//! The skeleton: bones, their rest geometry, degrees of freedom and hierarchy,
//! as an ASF file declares them. Index 0 is always the root.

use std::collections::HashMap;

use glam::{DMat3, DVec3};

use crate::rotation::AxisOrder;

/// One rotational degree of freedom of a bone (AMC values are in degrees).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dof {
    Rx,
    Ry,
    Rz,
}

impl Dof {
    /// The rotation dof about an axis.
    pub fn of_axis(axis: crate::rotation::Axis) -> Dof {
        Dof::ALL[axis.index()]
    }

    /// Index of this axis in an `(rx, ry, rz)` triple.
    pub fn axis_index(self) -> usize {
        match self {
            Dof::Rx => 0,
            Dof::Ry => 1,
            Dof::Rz => 2,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Dof::Rx => "rx",
            Dof::Ry => "ry",
            Dof::Rz => "rz",
        }
    }

    pub const ALL: [Dof; 3] = [Dof::Rx, Dof::Ry, Dof::Rz];
}

/// One of the six root channels, as the ASF `:root order` line lists them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RootChannel {
    Tx,
    Ty,
    Tz,
    Rx,
    Ry,
    Rz,
}

impl RootChannel {
    /// Index of this channel in a motion frame's channel layout:
    /// translation x, y, z at 0..3, root rotation x, y, z at 3..6.
    pub fn channel_index(self) -> usize {
        match self {
            RootChannel::Tx => 0,
            RootChannel::Ty => 1,
            RootChannel::Tz => 2,
            RootChannel::Rx => 3,
            RootChannel::Ry => 4,
            RootChannel::Rz => 5,
        }
    }
}

/// Units declared by the ASF `:units` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Units {
    /// `length` factor: one file length unit is `1 / length` inches (CMU: 0.45).
    pub length: f64,
    /// `mass` factor (unused by the tool, kept for completeness).
    pub mass: f64,
}

impl Default for Units {
    fn default() -> Self {
        Units {
            length: 1.0,
            mass: 1.0,
        }
    }
}

impl Units {
    /// Centimetres in one ASF/AMC length unit (CMU files: 2.54 / 0.45 ≈ 5.644).
    pub fn centimetres_per_unit(&self) -> f64 {
        2.54 / self.length
    }
}

/// A bone with its rest-pose geometry (in the skeleton's world frame).
#[derive(Clone, Debug)]
pub struct Bone {
    pub name: String,
    /// The ASF `id`, if given (the root has none).
    pub id: Option<i64>,
    /// Unit direction of the bone in the rest pose, world frame.
    pub direction: DVec3,
    /// Length in ASF length units.
    pub length: f64,
    /// `axis` angles in degrees, indexed x, y, z.
    pub axis: DVec3,
    /// The order in which the `axis` rotations are applied.
    pub axis_order: AxisOrder,
    /// Rotational degrees of freedom in the order the AMC lists their values.
    pub dofs: Vec<Dof>,
    /// `(min, max)` limits in degrees, one per dof (empty if not given).
    pub limits: Vec<(f64, f64)>,
    /// Parent bone index (`None` only for the root).
    pub parent: Option<usize>,
    /// Child bone indices, in hierarchy order.
    pub children: Vec<usize>,
}

impl Bone {
    /// The bone's local frame C relative to the world: `C = R(axis)` in `axis_order`.
    pub fn axis_matrix(&self) -> DMat3 {
        self.axis_order.matrix(self.axis)
    }

    /// The bone's dofs as the ASF writes them, e.g. "rx rz" ("" if none).
    pub fn dof_names(&self) -> String {
        self.dofs
            .iter()
            .map(|dof| dof.name())
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Whether the AMC holds a line for this bone.
    pub fn has_dofs(&self) -> bool {
        !self.dofs.is_empty()
    }

    /// The dof order the course's `:FORCE-ALL-JOINTS-BE-3DOF` files use: the
    /// bone's own dofs, then the missing ones in the order rx, ry, rz.
    pub fn forced_3dof_order(&self) -> [Dof; 3] {
        let mut order = [Dof::Rx; 3];
        let mut used = 0;
        for &dof in self.dofs.iter().chain(Dof::ALL.iter()) {
            if !order[..used].contains(&dof) {
                order[used] = dof;
                used += 1;
                if used == 3 {
                    break;
                }
            }
        }
        order
    }
}

/// The root's declaration (`:root` section).
#[derive(Clone, Debug, PartialEq)]
pub struct Root {
    /// The order of the six values on the AMC `root` line.
    pub order: [RootChannel; 6],
    /// The order of the root's `orientation` rotations.
    pub axis_order: AxisOrder,
    /// `position` (unused by motion: the AMC gives the root translation).
    pub position: DVec3,
    /// `orientation` angles in degrees, indexed x, y, z.
    pub orientation: DVec3,
}

impl Default for Root {
    fn default() -> Self {
        Root {
            order: [
                RootChannel::Tx,
                RootChannel::Ty,
                RootChannel::Tz,
                RootChannel::Rx,
                RootChannel::Ry,
                RootChannel::Rz,
            ],
            axis_order: AxisOrder::XYZ,
            position: DVec3::ZERO,
            orientation: DVec3::ZERO,
        }
    }
}

/// A parsed skeleton. Bone 0 is the root; other bones follow ASF file order.
#[derive(Clone, Debug)]
pub struct Skeleton {
    /// The ASF `:name`, if any.
    pub name: Option<String>,
    pub units: Units,
    pub root: Root,
    bones: Vec<Bone>,
    by_name: HashMap<String, usize>,
    /// Bones ordered so that every parent comes before its children.
    parents_first: Vec<usize>,
}

/// Index of the root bone in every skeleton.
pub const ROOT: usize = 0;

impl Skeleton {
    /// Builds a skeleton from bones whose `parent`/`children` are already set
    /// and form a tree rooted at bone 0 (the ASF parser guarantees this).
    pub(crate) fn from_bones(
        name: Option<String>,
        units: Units,
        root: Root,
        bones: Vec<Bone>,
    ) -> Self {
        let by_name = bones
            .iter()
            .enumerate()
            .map(|(index, bone)| (bone.name.clone(), index))
            .collect();
        let mut parents_first = Vec::with_capacity(bones.len());
        let mut stack = vec![ROOT];
        while let Some(bone) = stack.pop() {
            parents_first.push(bone);
            stack.extend(bones[bone].children.iter().rev());
        }
        Skeleton {
            name,
            units,
            root,
            bones,
            by_name,
            parents_first,
        }
    }

    pub fn bones(&self) -> &[Bone] {
        &self.bones
    }

    pub fn bone(&self, index: usize) -> &Bone {
        &self.bones[index]
    }

    pub fn bone_count(&self) -> usize {
        self.bones.len()
    }

    /// Index of the bone with this name.
    pub fn bone_index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Bone indices with every parent before its children (root first).
    pub fn parents_first(&self) -> &[usize] {
        &self.parents_first
    }

    /// Names of all bones, in index order.
    pub fn bone_names(&self) -> impl Iterator<Item = &str> {
        self.bones.iter().map(|bone| bone.name.as_str())
    }

    /// Total number of values one AMC frame carries (root 6 + each bone's dofs).
    pub fn dof_count(&self) -> usize {
        6 + self.bones[1..]
            .iter()
            .map(|bone| bone.dofs.len())
            .sum::<usize>()
    }
}
