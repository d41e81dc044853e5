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
//! <out>/videos/<name>/frame-00000.png …   (see crate::video::frame_file_name)
//! <out>/videos/<name>.mp4                 (see crate::video::mp4_path)
//! <out>/report.html, report.md, summary.json
//! <out>/.mocap-interp-manifest.json       (see crate::reuse)
//! ```

use std::path::{Path, PathBuf};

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

/// Where a video's BVH goes when the spec asks for one (`bvh = true`):
/// `<out>/videos/<name>.bvh`, beside its MP4.
pub fn video_bvh_path(out: &Path, name: &str) -> PathBuf {
    out.join("videos").join(format!("{name}.bvh"))
}

/// Where a video's AMC goes when the spec asks for one (`amc = true`):
/// `<out>/videos/<name>.amc`, beside its MP4.
pub fn video_amc_path(out: &Path, name: &str) -> PathBuf {
    out.join("videos").join(format!("{name}.amc"))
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
/// (a frame folder, see [`crate::video::frame_file_name`]).
pub fn thumbnail_folder(out: &Path, name: &str) -> PathBuf {
    out.join("thumbnails").join(name)
}

/// The folder of a video's strip for the report: close-ups of the frames
/// around its worst moment.
pub fn strip_folder(out: &Path, video: &str) -> PathBuf {
    out.join("strips").join(video)
}
