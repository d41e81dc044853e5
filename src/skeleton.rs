//! The skeleton: one joint tree for every format. Each joint (a [`Bone`]) has
//! a name, a parent, a local rotation (`C · M · C⁻¹`, M from its angles in
//! its [`Bone::rotation_order`]; C is the ASF `axis` frame, the identity for
//! BVH) and a segment: the vector from its start to its end point. ASF and
//! BVH differ only in where that vector lives ([`SegmentFrame`]): an ASF bone
//! turns with its own rotation (start = its parent's end, end = start +
//! G_b · direction·length); a BVH joint's OFFSET turns with its parent's
//! (start = the parent joint, end = the joint itself, = parent +
//! W_parent · OFFSET). BVH End Sites are extra points ([`EndSite`]); joints
//! with position channels are listed in [`Skeleton::translated`]. Index 0 is
//! always the root.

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
    /// Centimetres per unit where the file states it directly (BVH, by its
    /// unit); `None` for ASF, which derives it from `length`.
    pub centimetres: Option<f64>,
}

impl Default for Units {
    fn default() -> Self {
        Units {
            length: 1.0,
            mass: 1.0,
            centimetres: None,
        }
    }
}

impl Units {
    /// Centimetres in one length unit of the file (ASF/AMC: 2.54 / `length`,
    /// CMU files ≈ 5.644; BVH: as its unit says).
    pub fn centimetres_per_unit(&self) -> f64 {
        match self.centimetres {
            Some(centimetres) => centimetres,
            None => 2.54 / self.length,
        }
    }

    /// The units of a file whose lengths are in a unit of `centimetres` cm.
    pub fn in_centimetres(centimetres: f64) -> Units {
        Units {
            length: 2.54 / centimetres,
            mass: 1.0,
            centimetres: Some(centimetres),
        }
    }
}

/// The length unit of a BVH file (`--unit`, spec `unit`): metres,
/// centimetres (the default), millimetres or inches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    M,
    #[default]
    Cm,
    Mm,
    In,
}

impl LengthUnit {
    pub const ALL: [LengthUnit; 4] = [
        LengthUnit::M,
        LengthUnit::Cm,
        LengthUnit::Mm,
        LengthUnit::In,
    ];

    /// Centimetres in one unit.
    pub fn centimetres(self) -> f64 {
        match self {
            LengthUnit::M => 100.0,
            LengthUnit::Cm => 1.0,
            LengthUnit::Mm => 0.1,
            LengthUnit::In => 2.54,
        }
    }

    /// `m`, `cm`, `mm` or `in`.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::M => "m",
            LengthUnit::Cm => "cm",
            LengthUnit::Mm => "mm",
            LengthUnit::In => "in",
        }
    }

    /// The unit in words, for messages.
    pub fn words(self) -> &'static str {
        match self {
            LengthUnit::M => "metres",
            LengthUnit::Cm => "centimetres",
            LengthUnit::Mm => "millimetres",
            LengthUnit::In => "inches",
        }
    }

    /// The [`Units`] of a file in this unit.
    pub fn units(self) -> Units {
        Units::in_centimetres(self.centimetres())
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
    /// The order the rotation about each axis applies in (first applied
    /// first): `M = R_3 · R_2 · R_1`. ASF/AMC: `XYZ` (M = Rz·Ry·Rx); BVH: the
    /// joint's rotation channels read right to left (`Zrotation Xrotation
    /// Yrotation` is `YXZ`, M = Rz·Rx·Ry), missing axes first.
    pub rotation_order: AxisOrder,
    /// BVH: the joint's `OFFSET` (from its parent joint, in the parent's
    /// frame, file units); ASF: the parent bone's vector (zero for the root
    /// and its children), the offset an export writes.
    pub offset: DVec3,
    /// BVH: the joint's channels, in file order (empty for ASF bones, whose
    /// AMC line follows `dofs`).
    pub channels: Vec<Channel>,
}

/// One BVH channel: a position or rotation about an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    Position(crate::rotation::Axis),
    Rotation(crate::rotation::Axis),
}

impl Channel {
    /// The name a BVH `CHANNELS` line gives it, e.g. `Zrotation`.
    pub fn name(self) -> &'static str {
        use crate::rotation::Axis;
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// The channel a BVH name stands for (case as files write it, any case).
    pub fn parse(name: &str) -> Option<Channel> {
        use crate::rotation::Axis;
        let lower = name.to_ascii_lowercase();
        let (axis, kind) = lower.split_at_checked(1)?;
        let axis = match axis {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        match kind {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// In which frame a joint's segment vector turns (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentFrame {
    /// ASF: a bone's vector turns with its own rotation.
    Own,
    /// BVH: a joint's OFFSET turns with its parent's rotation.
    Parent,
}

/// A BVH `End Site`: a point at `offset` from its joint, in the joint's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct EndSite {
    pub joint: usize,
    pub offset: DVec3,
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

    /// The local rotation M as a quaternion, for angles indexed x, y, z.
    pub fn rotation_quat(&self, angles: DVec3) -> glam::DQuat {
        self.rotation_order.quat(angles)
    }

    /// Whether the joint's motion may turn about `axis` (ASF: any, since AMC
    /// files carry three angles per bone; BVH: only its rotation channels).
    pub fn turns_about(&self, axis: crate::rotation::Axis) -> bool {
        self.channels.is_empty() || self.channels.contains(&Channel::Rotation(axis))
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
    /// Where segment vectors turn: ASF bones with their own rotation, BVH
    /// offsets with their parent's.
    pub segment_frame: SegmentFrame,
    /// BVH End Sites (none for ASF, whose bones' ends are their points).
    pub end_sites: Vec<EndSite>,
    /// Joints whose translation the motion carries, root first: ASF the root
    /// (the AMC root translation); BVH the root and every joint with
    /// position channels.
    pub translated: Vec<usize>,
    /// Seconds per frame of motions on this skeleton (BVH `Frame Time`;
    /// 1/120 for CMU ASF/AMC).
    pub frame_time: f64,
    /// Decimals a BVH output writes: the input BVH's own (its first frame
    /// line's most), so an output diffs cleanly against it; 6 for ASF.
    pub decimals: usize,
    by_name: HashMap<String, usize>,
    /// Bones ordered so that every parent comes before its children.
    parents_first: Vec<usize>,
}

/// Index of the root bone in every skeleton.
pub const ROOT: usize = 0;

/// Seconds per frame of the CMU captures (120 fps).
pub const CMU_FRAME_TIME: f64 = 1.0 / 120.0;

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
            segment_frame: SegmentFrame::Own,
            end_sites: Vec::new(),
            translated: vec![ROOT],
            frame_time: CMU_FRAME_TIME,
            decimals: 6,
            by_name,
            parents_first,
        }
    }

    /// A BVH skeleton: joints with offsets and channels (parents before
    /// children, children set), End Sites, and the joints with position
    /// channels (the root first, always).
    pub(crate) fn from_joints(
        name: Option<String>,
        units: Units,
        joints: Vec<Bone>,
        end_sites: Vec<EndSite>,
        frame_time: f64,
    ) -> Self {
        let mut skeleton = Skeleton::from_bones(name, units, Root::default(), joints);
        let mut translated = vec![ROOT];
        translated.extend((1..skeleton.bones.len()).filter(|&joint| {
            skeleton.bones[joint]
                .channels
                .iter()
                .any(|channel| matches!(channel, Channel::Position(_)))
        }));
        skeleton.segment_frame = SegmentFrame::Parent;
        skeleton.end_sites = end_sites;
        skeleton.translated = translated;
        skeleton.frame_time = frame_time;
        skeleton
    }

    /// Whether this skeleton came from BVH (joints with offsets and channels).
    pub fn is_bvh(&self) -> bool {
        self.segment_frame == SegmentFrame::Parent
    }

    /// How many points forward kinematics places: one per bone (its end),
    /// then one per End Site.
    pub fn point_count(&self) -> usize {
        self.bones.len() + self.end_sites.len()
    }

    /// The name of point `point` (a bone's, or `JOINT/end` for an End Site).
    pub fn point_name(&self, point: usize) -> String {
        match point.checked_sub(self.bones.len()) {
            None => self.bones[point].name.clone(),
            Some(site) => format!("{}/end", self.bones[self.end_sites[site].joint].name),
        }
    }

    /// The translation slot of a joint whose translation the motion carries.
    pub fn translation_slot(&self, joint: usize) -> Option<usize> {
        self.translated.iter().position(|&other| other == joint)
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
