//! The output layout of `mocap-interp report`, named once: where the graphs,
//! the videos and the report's own files go under the output folder. The
//! pipeline writes there and the report links there, both through these
//! functions.
//!
//! ```text
//! <out>/graphs/<name>.{png,svg,csv}
//! <out>/graphs/error-against-n-<motion>.{png,svg,csv}   (summary charts)
//! <out>/graphs/bone-error-<motion>.{png,svg,csv}
//! <out>/thumbnails/<scheme>/frame-00000.png   (each scheme's worst frame)
//! <out>/videos/<name>/frame-00000.png …   (frame_file_name)
//! <out>/videos/<name>.mp4                 (mp4_path)
//! <out>/videos/<name>.bvh, .amc, .glb, .gltf (the exports)
//! <out>/report.html, report.md, summary.json
//! <out>/.mocap-interp-manifest.json       (see crate::reuse)
//! ```

use std::path::{Path, PathBuf};

use crate::interpolation::Scheme;

/// The folder of the spec's graphs: `<out>/graphs`.
pub fn graphs_folder(out: &Path) -> PathBuf {
    out.join("graphs")
}

/// The files of a graph: `<name>.png`, `<name>.svg`, `<name>.csv`.
pub const GRAPH_EXTENSIONS: [&str; 3] = ["png", "svg", "csv"];

/// Where a graph's files go: `<out>/graphs/<name>.<extension>`.
pub fn graph_path(out: &Path, name: &str, extension: &str) -> PathBuf {
    graphs_folder(out).join(format!("{name}.{extension}"))
}

/// Where a video's frames go: `<out>/videos/<name>/` (the MP4 beside it).
pub fn video_folder(out: &Path, name: &str) -> PathBuf {
    out.join("videos").join(name)
}

/// The MP4 path that goes with a frame folder: `out/videos/x` → `out/videos/x.mp4`.
pub fn mp4_path(folder: &Path) -> PathBuf {
    let mut name = folder
        .file_name()
        .map(|name| name.to_os_string())
        .unwrap_or_default();
    name.push(".mp4");
    folder.with_file_name(name)
}

/// The file name of a frame's PNG in a frame folder: `frame-00042.png`
/// (the 0-based motion frame).
pub fn frame_file_name(frame: usize) -> String {
    format!("frame-{frame:05}.png")
}

/// A frame's PNG in a frame folder.
pub fn frame_path(folder: &Path, frame: usize) -> PathBuf {
    folder.join(frame_file_name(frame))
}

/// Whether a file name is a frame PNG's, as [`frame_file_name`] writes it.
pub fn is_frame_file(name: &str) -> bool {
    name.strip_prefix("frame-")
        .and_then(|rest| rest.strip_suffix(".png"))
        .is_some_and(|digits| !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// The motion frame of a frame PNG's file name; `None` for any other name.
pub fn frame_of_file(name: &str) -> Option<usize> {
    match is_frame_file(name) {
        true => name["frame-".len()..name.len() - ".png".len()].parse().ok(),
        false => None,
    }
}

/// Where a video's motion goes in a format its `exports` lists:
/// `<out>/videos/<name>.<extension>` (`bvh`, `amc`, `glb`, `gltf`), beside
/// its MP4.
pub fn video_export_path(out: &Path, name: &str, extension: &str) -> PathBuf {
    out.join("videos").join(format!("{name}.{extension}"))
}

/// The report's own files in the output folder: HTML, Markdown, JSON.
pub const REPORT_FILES: [&str; 3] = ["report.html", "report.md", "summary.json"];

/// The manifest of reusable outputs (see [`crate::reuse`]), in the output
/// folder: `<out>/.mocap-interp-manifest.json`.
pub fn manifest_path(out: &Path) -> PathBuf {
    out.join(".mocap-interp-manifest.json")
}

/// The name of a motion's error-against-N chart (under [`graphs_folder`]).
pub fn error_growth_chart_name(motion: &str) -> String {
    format!("error-against-n-{motion}")
}

/// The name of a motion's per-bone error chart (under [`graphs_folder`]).
pub fn bone_error_chart_name(motion: &str) -> String {
    format!("bone-error-{motion}")
}

/// Where a scheme's worst-frame thumbnail goes: `<out>/thumbnails/<name>/`
/// (a frame folder, see [`frame_file_name`]).
pub fn thumbnail_folder(out: &Path, name: &str) -> PathBuf {
    out.join("thumbnails").join(name)
}

/// The thumbnail folder name (under [`thumbnail_folder`]) of a scheme: its
/// name; or (`None`) of a motion file labelled `label`: `file-` and the label
/// folded to lower-case ASCII letters, digits and `-`. Where folding changed
/// the label (`Mine`, `a b`, `日本`), the first 8 hex digits of the label's
/// SHA-256 follow (`file-mine-1b2c3d4e`), so two labels never share a folder.
pub fn thumbnail_name(label: &str, scheme: Option<Scheme>) -> String {
    match scheme {
        Some(scheme) => scheme.name().to_string(),
        None => {
            let folded: String = label
                .chars()
                .map(|c| match c.is_ascii_alphanumeric() {
                    true => c.to_ascii_lowercase(),
                    false => '-',
                })
                .collect();
            if folded == label {
                return format!("file-{folded}");
            }
            use sha2::Digest;
            let hash = format!("{:x}", sha2::Sha256::digest(label.as_bytes()));
            format!("file-{folded}-{}", &hash[..8])
        }
    }
}

/// The folder of a video's strip for the report: close-ups of the frames
/// around its worst moment.
pub fn strip_folder(out: &Path, video: &str) -> PathBuf {
    out.join("strips").join(video)
}
