//! The spec file as written: the serde tables of `report.toml`, before
//! anything is checked against the data.

#[allow(unused_imports)]
use super::*;

/// The file as written, before it is checked against the data.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct SpecFile {
    /// The data folder, relative to the spec file's folder (default `data`);
    /// `--data` overrides it.
    #[serde(default = "default_data")]
    pub(super) data: String,
    /// The motions graphs refer to, by name.
    #[serde(default, rename = "motion")]
    pub(super) motions: Vec<Spanned<MotionEntry>>,
    /// The graphs to draw, in order.
    #[serde(default, rename = "graph")]
    pub(super) graphs: Vec<Spanned<GraphEntry>>,
    /// The overlay videos to render, in order.
    #[serde(default, rename = "video")]
    pub(super) videos: Vec<Spanned<VideoEntry>>,
    /// Extra error analyses for the report (beyond what graphs and videos use).
    #[serde(default, rename = "analysis")]
    pub(super) analyses: Vec<Spanned<AnalysisEntry>>,
    /// Keyframe studies: error against key count, uniform and adaptive.
    #[serde(default, rename = "keyframe_study")]
    pub(super) studies: Vec<Spanned<StudyEntry>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct StudyEntry {
    /// Output file stem: `out/graphs/<name>.{png,svg,csv}`.
    pub(super) name: Spanned<String>,
    /// A `[[motion]]` name.
    pub(super) motion: Spanned<String>,
    /// The schemes (default: every scheme).
    #[serde(default)]
    pub(super) schemes: Option<Spanned<Vec<Spanned<String>>>>,
    /// Key counts to compare uniform and adaptive keys at.
    pub(super) keys: Spanned<Vec<Spanned<usize>>>,
    /// Error bounds (cm) for the table of keys needed (default 1, 2, 5).
    #[serde(default)]
    pub(super) bounds: Option<Spanned<Vec<Spanned<Number>>>>,
}

/// A number written as an integer or a float (`2` or `2.5`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Number(pub(super) f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Number;
            fn expecting(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
                formatter.write_str("a number")
            }
            fn visit_i64<E>(self, value: i64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_u64<E>(self, value: u64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_f64<E>(self, value: f64) -> Result<Number, E> {
                Ok(Number(value))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct AnalysisEntry {
    /// A `[[motion]]` name.
    pub(super) motion: Spanned<String>,
    /// The values of N to analyse (uniform keys).
    #[serde(default)]
    pub(super) n: Option<Spanned<Vec<Spanned<usize>>>>,
    /// Key counts to analyse (adaptive keys).
    #[serde(default)]
    pub(super) keys: Option<Spanned<Vec<Spanned<usize>>>>,
    /// Error bounds in cm to analyse (the fewest adaptive keys within each).
    #[serde(default, rename = "max_error")]
    pub(super) max_error: Option<Spanned<Vec<Spanned<Number>>>>,
    /// The schemes (default: every scheme).
    #[serde(default)]
    pub(super) schemes: Option<Spanned<Vec<Spanned<toml::Value>>>>,
}

pub(super) fn default_data() -> String {
    "data".to_string()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct MotionEntry {
    /// How graphs (and later videos) refer to this motion.
    pub(super) name: Spanned<String>,
    /// The ASF file, relative to the data folder.
    pub(super) skeleton: Option<Spanned<String>>,
    /// The AMC file, relative to the data folder.
    pub(super) motion: Option<Spanned<String>>,
    /// A BVH file (skeleton and motion in one), instead of the two.
    pub(super) file: Option<Spanned<String>>,
    /// The BVH file's length unit: "m", "cm" (the default), "mm" or "in".
    pub(super) unit: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct GraphEntry {
    /// Output file stem: `out/graphs/<name>.{png,svg,csv}`.
    pub(super) name: Spanned<String>,
    /// A `[[motion]]` name.
    pub(super) motion: Spanned<String>,
    /// A bone of the motion's skeleton (`root` included).
    pub(super) joint: Spanned<String>,
    /// `x`, `y` or `z`: the rotation axis, which must be a dof of the joint.
    pub(super) axis: Spanned<Axis>,
    /// Inclusive 0-based frame range `[first, last]`.
    pub(super) frames: Spanned<Vec<usize>>,
    /// N, the frames dropped between keyframes (or `keys`, or `max_error`).
    #[serde(default)]
    pub(super) n: Option<Spanned<usize>>,
    /// Adaptive keys: this many, chosen for each scheme from the error.
    #[serde(default)]
    pub(super) keys: Option<Spanned<usize>>,
    /// Adaptive keys: the fewest that keep every joint within this many cm.
    #[serde(default, rename = "max_error")]
    pub(super) max_error: Option<Spanned<Number>>,
    /// The schemes to compare with the input (the input is always drawn);
    /// `{ file = "…", label = "…" }` for a motion file instead of a scheme.
    pub(super) schemes: Spanned<Vec<Spanned<toml::Value>>>,
    /// A title to use instead of the generated one.
    #[serde(default)]
    pub(super) title: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct VideoEntry {
    /// Output names: `out/videos/<name>/frame-00000.png` … and `out/videos/<name>.mp4`.
    pub(super) name: Spanned<String>,
    /// A `[[motion]]` name: the input, drawn red.
    pub(super) motion: Spanned<String>,
    /// The scheme whose result is drawn green over the input; without it
    /// the input is rendered alone.
    #[serde(default)]
    pub(super) scheme: Option<Spanned<toml::Value>>,
    /// N for the scheme (with `scheme`: one of `n`, `keys`, `max_error`).
    #[serde(default)]
    pub(super) n: Option<Spanned<usize>>,
    /// Adaptive keys for the scheme: this many.
    #[serde(default)]
    pub(super) keys: Option<Spanned<usize>>,
    /// Adaptive keys for the scheme: the fewest within this many cm.
    #[serde(default, rename = "max_error")]
    pub(super) max_error: Option<Spanned<Number>>,
    /// Inclusive 0-based frame range (default: the whole motion).
    #[serde(default)]
    pub(super) frames: Option<Spanned<Vec<usize>>>,
    /// Render every `stride`-th frame of the range (default 1: all).
    #[serde(default)]
    pub(super) stride: Option<Spanned<usize>>,
    /// Whether to write `out/videos/<name>.mp4` (default true).
    #[serde(default)]
    pub(super) mp4: Option<bool>,
    /// The formats the video's motion (the green one, or the input without
    /// a scheme) is written in beside its MP4, every frame:
    /// `out/videos/<name>.<format>` for each of `"bvh"`, `"amc"`, `"glb"`,
    /// `"gltf"` listed (default none).
    #[serde(default)]
    pub(super) exports: Option<Spanned<Vec<Spanned<String>>>>,
    /// The older spelling of `exports = ["bvh"]`.
    #[serde(default)]
    pub(super) bvh: Option<bool>,
    /// The older spelling of `exports = ["amc"]`.
    #[serde(default)]
    pub(super) amc: Option<bool>,
    /// The AMC's channels: `"3"` (the course's 3-dof files, the default) or
    /// `"asf"` (each bone's own ASF dofs, standard AMC).
    #[serde(default)]
    pub(super) dofs: Option<Spanned<String>>,
    /// `"course"` (the course player's fixed camera, the default) or
    /// `"follow"` (its angles, tracking the root).
    #[serde(default)]
    pub(super) camera: Option<Spanned<String>>,
}
