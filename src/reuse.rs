//! Reusing the outputs of an earlier `report` run: what each output is made
//! from (its [`Key`]), the manifest that records what was made
//! ([`crate::layout::manifest_path`]), and the check that an output on disk
//! is still exactly what was recorded.
//!
//! - **Key.** A SHA-256 over the tool version ([`tool_version`]: the
//!   package version and a SHA-256 of the running executable, so that any
//!   change of code or dependencies changes it), the name and bytes of each
//!   input file (the motion's ASF and AMC), and the output's settings as
//!   checked (the spec entry's `Debug` form, so every setting, a future one
//!   included, is in it) with whatever else changes the bytes written
//!   (the frames rendered after `--preview-stride`, render size, camera,
//!   encoder settings).
//! - **Manifest.** JSON: per output (`graph:<name>`, `video:<name>`,
//!   `study:<name>` for a keyframe study's results, `study-figure:<name>`
//!   for its figure), the key, each file written (path relative to the
//!   output folder, size, SHA-256), the folders whose files those are
//!   exactly (a video's frames), and a study's results. It is written
//!   atomically through [`crate::output`] after each stage that makes
//!   outputs, keeping the entries of outputs this run did not make.
//! - **Reuse** happens only when the key matches and every recorded file is
//!   there with its size and hash (and a recorded folder holds no other
//!   file); anything else makes the output anew. A manifest that cannot be
//!   read or parsed is ignored (everything is made anew, never an error);
//!   `--force` makes everything anew.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::adaptive::Budget;
use crate::camera::Camera;
use crate::candidate::Candidate;
use crate::interpolation::Scheme;
use crate::layout::manifest_path;
use crate::output::{OutputError, hash_file, write_bytes_atomically};
use crate::skeleton::LengthUnit;
use crate::spec::{AnalysisCase, GraphSpec, Spec, StudySpec, VideoSpec};
use crate::video::mp4::EncoderOptions;
use crate::video::mp4_frames_per_second;

/// The manifest format this version reads and writes.
const MANIFEST_FORMAT: u32 = 1;

/// The kinds of output the manifest records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// A graph's PNG, SVG and CSV.
    Graph,
    /// A video's frame folder and MP4.
    Video,
    /// A keyframe study's results (no files; the numbers are in the manifest).
    StudyResults,
    /// A keyframe study's figure: PNG, SVG and CSV.
    StudyFigure,
    /// A scheme's worst-frame thumbnail (one rendered frame).
    Thumbnail,
    /// An analysis case's adaptive keys (no files; the frames are in the
    /// manifest).
    AdaptiveKeys,
    /// A video's strip for the report (close-ups of a few frames).
    Strip,
}

impl OutputKind {
    fn label(self) -> &'static str {
        match self {
            OutputKind::Graph => "graph",
            OutputKind::Video => "video",
            OutputKind::StudyResults => "study",
            OutputKind::StudyFigure => "study-figure",
            OutputKind::Thumbnail => "thumbnail",
            OutputKind::AdaptiveKeys => "keys",
            OutputKind::Strip => "strip",
        }
    }

    /// The manifest's name of an output: `graph:graph1`.
    fn entry(self, name: &str) -> String {
        format!("{}:{name}", self.label())
    }
}

/// What an output is made from, hashed (SHA-256, hex).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Key(String);

/// The manifest file as written.
#[derive(Serialize, Deserialize)]
struct ManifestFile {
    format: u32,
    /// The tool version of the run that wrote it (for people; keys hold it).
    tool: String,
    outputs: BTreeMap<String, Entry>,
}

/// One output as recorded.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Entry {
    key: String,
    files: Vec<FileRecord>,
    /// Folders (relative) that hold exactly the recorded files under them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    folders: Vec<String>,
    /// Results kept for reuse (a keyframe study's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    results: Option<serde_json::Value>,
}

/// A file as written: path relative to the output folder, size, SHA-256.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct FileRecord {
    path: String,
    bytes: u64,
    sha256: String,
}

/// The outputs a run reused from an earlier one.
#[derive(Clone, Debug, Default)]
pub struct ReusedOutputs(BTreeSet<String>);

impl ReusedOutputs {
    pub fn contains(&self, kind: OutputKind, name: &str) -> bool {
        self.0.contains(&kind.entry(name))
    }
}

/// What this run has recorded so far.
#[derive(Default)]
struct State {
    /// Entries made or reused now; `None`: made without a key (dropped).
    now: BTreeMap<String, Option<Entry>>,
    reused: BTreeSet<String>,
    /// SHA-256 of each input file read for a key (`None`: unreadable).
    inputs: HashMap<PathBuf, Option<String>>,
}

/// Reuse of one output folder's earlier outputs, for one run.
pub struct Reuse {
    out: PathBuf,
    /// Where the manifest is written; `None` when nothing is recorded.
    manifest: Option<PathBuf>,
    /// The tool version keys are made with; `None`: no output is reused.
    version: Option<&'static str>,
    force: bool,
    earlier: BTreeMap<String, Entry>,
    notes: Vec<String>,
    state: Mutex<State>,
}

impl Reuse {
    /// Reads the manifest of `out` (if any). `force`: reuse nothing, but keep
    /// the entries of outputs this run does not make. Never fails: what
    /// cannot be read is said in [`Reuse::notes`] and everything is made.
    pub fn load(out: &Path, force: bool) -> Reuse {
        crate::output::record_written_hashes();
        let path = manifest_path(out);
        let mut notes = Vec::new();
        // A manifest path that is not a file (a FIFO) is neither read nor
        // written (writing would wait for a reader).
        let writable = std::fs::metadata(&path)
            .map(|meta| meta.is_file())
            .unwrap_or(true);
        let earlier = read_manifest(&path).unwrap_or_else(|problem| {
            notes.extend(problem);
            BTreeMap::new()
        });
        let version = match tool_version() {
            Ok(version) => Some(version),
            Err(problem) => {
                notes.push(format!(
                    "cannot hash the running executable ({problem}); every output is made anew"
                ));
                None
            }
        };
        if !writable {
            notes.push(format!(
                "{}: is not a regular file, so nothing is recorded for reuse in this run",
                path.display()
            ));
        }
        Reuse {
            out: out.to_path_buf(),
            manifest: writable.then_some(path),
            version,
            force,
            earlier,
            notes,
            state: Mutex::default(),
        }
    }

    /// No reuse and no manifest: every output is made, nothing is recorded.
    pub fn disabled() -> Reuse {
        Reuse {
            out: PathBuf::new(),
            manifest: None,
            version: None,
            force: true,
            earlier: BTreeMap::new(),
            notes: Vec::new(),
            state: Mutex::default(),
        }
    }

    /// Why the earlier manifest was ignored, or keys cannot be made.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    fn state(&self) -> MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The key of an output made from `inputs` with `settings`; `None` when
    /// nothing is recorded, or an input cannot be read.
    fn key(&self, kind: OutputKind, inputs: &[&Path], settings: &[&dyn fmt::Debug]) -> Option<Key> {
        let version = self.version?;
        self.manifest.as_ref()?;
        let mut hasher = Sha256::new();
        let mut part = |bytes: &[u8]| {
            hasher.update((bytes.len() as u64).to_le_bytes());
            hasher.update(bytes);
        };
        part(version.as_bytes());
        part(kind.label().as_bytes());
        for input in inputs {
            let name = input.file_name().unwrap_or_default();
            part(name.as_encoded_bytes());
            part(self.input_hash(input)?.as_bytes());
        }
        for setting in settings {
            part(format!("{setting:?}").as_bytes());
        }
        Some(Key(format!("{:x}", hasher.finalize())))
    }

    /// The SHA-256 of an input: of the bytes the run read and parsed
    /// ([`crate::formats::input::input_hash`]); a regular file the run has
    /// not read is hashed now, anything else (a FIFO) has none.
    fn input_hash(&self, path: &Path) -> Option<String> {
        if let Some(hash) = crate::formats::input::input_hash(path) {
            return Some(hash);
        }
        let mut state = self.state();
        state
            .inputs
            .entry(path.to_path_buf())
            .or_insert_with(|| {
                let regular = std::fs::metadata(path).is_ok_and(|meta| meta.is_file());
                regular
                    .then(|| hash_file(path).ok().map(|(_, hash)| hash))
                    .flatten()
            })
            .clone()
    }

    /// The earlier entry of an output, if its key is `key` and its files are
    /// all there unchanged.
    fn intact(&self, kind: OutputKind, name: &str, key: Option<&Key>) -> Option<&Entry> {
        let key = key?;
        if self.force {
            return None;
        }
        let entry = self.earlier.get(&kind.entry(name))?;
        let files_intact = entry.key == key.0
            && entry
                .files
                .par_iter()
                .all(|file| file_intact(&self.out, file))
            && entry
                .folders
                .iter()
                .all(|folder| folder_holds_only(&self.out, folder, &entry.files));
        files_intact.then_some(entry)
    }

    fn mark_reused(&self, kind: OutputKind, entry: &Entry, name: &str) {
        let mut state = self.state();
        state.now.insert(kind.entry(name), Some(entry.clone()));
        state.reused.insert(kind.entry(name));
    }

    /// The files of an output this run reused (see [`Reuse::reuse`]).
    pub fn reused_files(&self, kind: OutputKind, name: &str) -> Option<Vec<PathBuf>> {
        let state = self.state();
        let entry = state.now.get(&kind.entry(name))?.as_ref()?;
        state
            .reused
            .contains(&kind.entry(name))
            .then(|| self.paths(entry))
    }

    /// The files an earlier run recorded for an output, when they are all
    /// still there as recorded (whatever its key: for the outputs of a
    /// stage that does not run now, so that the report can show them).
    pub fn earlier_files(&self, kind: OutputKind, name: &str) -> Option<Vec<PathBuf>> {
        let entry = self.earlier.get(&kind.entry(name))?;
        let intact = entry
            .files
            .par_iter()
            .all(|file| file_intact(&self.out, file))
            && entry
                .folders
                .iter()
                .all(|folder| folder_holds_only(&self.out, folder, &entry.files));
        intact.then(|| self.paths(entry))
    }

    /// An entry's files, as paths under the output folder.
    fn paths(&self, entry: &Entry) -> Vec<PathBuf> {
        entry
            .files
            .iter()
            .map(|file| self.out.join(&file.path))
            .collect()
    }

    /// Whether the output can be reused as it is (then it counts as reused).
    pub fn reuse(&self, kind: OutputKind, name: &str, key: Option<&Key>) -> bool {
        match self.intact(kind, name, key) {
            Some(entry) => {
                self.mark_reused(kind, entry, name);
                true
            }
            None => false,
        }
    }

    /// The recorded results of an output that can be reused as it is.
    pub fn reuse_results<T: DeserializeOwned>(
        &self,
        kind: OutputKind,
        name: &str,
        key: Option<&Key>,
    ) -> Option<T> {
        let entry = self.intact(kind, name, key)?;
        let results = serde_json::from_value(entry.results.clone()?).ok()?;
        self.mark_reused(kind, entry, name);
        Some(results)
    }

    /// Records an output just made: its key, its files (as hashed before
    /// they were committed, [`crate::output::written_hash`]), the folders
    /// they fill exactly, and results to keep. Without a key, or with a file
    /// this run did not write, the output is recorded as not reusable.
    pub fn record(
        &self,
        kind: OutputKind,
        name: &str,
        key: Option<Key>,
        files: &[PathBuf],
        folders: &[&Path],
        results: Option<serde_json::Value>,
    ) {
        if self.manifest.is_none() {
            return;
        }
        let entry = key.and_then(|key| {
            let files = files
                .par_iter()
                .map(|path| self.file_record(path))
                .collect::<Option<Vec<_>>>()?;
            let folders = folders
                .iter()
                .map(|folder| relative(&self.out, folder))
                .collect::<Option<Vec<_>>>()?;
            Some(Entry {
                key: key.0,
                files,
                folders,
                results,
            })
        });
        self.state().now.insert(kind.entry(name), entry);
    }

    fn file_record(&self, path: &Path) -> Option<FileRecord> {
        let (bytes, sha256) = crate::output::written_hash(path)?;
        Some(FileRecord {
            path: relative(&self.out, path)?,
            bytes,
            sha256,
        })
    }

    /// Writes the manifest: the earlier entries, replaced by this run's.
    pub fn save(&self) -> Result<(), OutputError> {
        let Some(path) = &self.manifest else {
            return Ok(());
        };
        let mut outputs = self.earlier.clone();
        for (name, entry) in &self.state().now {
            match entry {
                Some(entry) => outputs.insert(name.clone(), entry.clone()),
                None => outputs.remove(name),
            };
        }
        let file = ManifestFile {
            format: MANIFEST_FORMAT,
            tool: self.version.unwrap_or("unknown").to_string(),
            outputs,
        };
        let text = serde_json::to_string_pretty(&file).expect("a manifest serialises") + "\n";
        write_bytes_atomically(path, text.as_bytes())
    }

    /// How many outputs of `kind` this run has reused so far.
    pub fn reused_count(&self, kind: OutputKind) -> usize {
        let prefix = kind.entry("");
        let state = self.state();
        state
            .reused
            .iter()
            .filter(|entry| entry.starts_with(&prefix))
            .count()
    }

    /// The outputs reused so far in this run.
    pub fn reused(&self) -> ReusedOutputs {
        ReusedOutputs(self.state().reused.clone())
    }
}

// ------------------------------------------------------- keys of outputs

impl Reuse {
    /// A motion's input files (with the motion files among `candidates`),
    /// and the name its outputs show with the length unit its files are
    /// read in (a BVH file's numbers mean other lengths in another unit).
    fn motion_identity<'s>(
        spec: &'s Spec,
        motion: usize,
        candidates: impl IntoIterator<Item = &'s Candidate>,
    ) -> (Vec<&'s Path>, (&'s str, LengthUnit)) {
        let entry = &spec.motions[motion];
        let mut inputs = vec![entry.skeleton_path.as_path(), entry.motion_path.as_path()];
        for candidate in candidates {
            if let Candidate::File(file) = candidate {
                let read = spec
                    .files
                    .iter()
                    .find(|read| read.motion == motion && read.candidate == *file);
                inputs.extend(read.map(|read| read.path.as_path()));
            }
        }
        (inputs, (entry.name.as_str(), entry.unit))
    }

    /// A graph's key: its motion's files and the graph as checked.
    pub fn graph_key(&self, spec: &Spec, graph: &GraphSpec) -> Option<Key> {
        let (inputs, motion) = Self::motion_identity(spec, graph.motion, &graph.schemes);
        self.key(OutputKind::Graph, &inputs, &[&motion, graph])
    }

    /// A video's key: its motion's files, the video as checked, the frames
    /// rendered (its stride times `--preview-stride`), the frame size, the
    /// camera and the MP4 encoder's settings.
    pub fn video_key(
        &self,
        spec: &Spec,
        video: &VideoSpec,
        frames: &[usize],
        size: (u32, u32),
    ) -> Option<Key> {
        let overlay = video.scheme.as_ref().map(|overlay| &overlay.scheme);
        let (inputs, motion) = Self::motion_identity(spec, video.motion, overlay);
        let camera = Camera::course_default(size.0, size.1);
        let motion_fps = 1.0 / spec.motions[video.motion].skeleton.frame_time;
        let fps = mp4_frames_per_second(frames, motion_fps);
        let encoder = video
            .mp4
            .then(|| (fps, EncoderOptions::default_for(size.0, size.1, fps)));
        let settings: [&dyn fmt::Debug; 6] = [&motion, video, &frames, &size, &camera, &encoder];
        self.key(OutputKind::Video, &inputs, &settings)
    }

    /// A worst-frame thumbnail's key: its motion's files, the case, the
    /// frame, the frame size and the camera.
    pub fn thumbnail_key(
        &self,
        spec: &Spec,
        case: &AnalysisCase,
        frame: usize,
        size: (u32, u32),
    ) -> Option<Key> {
        let (inputs, motion) = Self::motion_identity(spec, case.motion, [&case.scheme]);
        let camera = Camera::course_default(size.0, size.1);
        let settings: [&dyn fmt::Debug; 6] = [&motion, case, &frame, &size, &camera, &"close-up"];
        self.key(OutputKind::Thumbnail, &inputs, &settings)
    }

    /// A video's strip's key: the video's motion files, the video as
    /// checked, the strip's frames, the frame size and the camera.
    pub fn strip_key(
        &self,
        spec: &Spec,
        video: &VideoSpec,
        frames: &[usize],
        size: (u32, u32),
    ) -> Option<Key> {
        let overlay = video.scheme.as_ref().map(|overlay| &overlay.scheme);
        let (inputs, motion) = Self::motion_identity(spec, video.motion, overlay);
        let camera = Camera::course_default(size.0, size.1);
        let settings: [&dyn fmt::Debug; 6] = [&motion, video, &frames, &size, &camera, &"close-up"];
        self.key(OutputKind::Strip, &inputs, &settings)
    }

    /// An analysis case's adaptive keys' key: its motion's files, the
    /// scheme and the budget.
    pub fn adaptive_keys_key(
        &self,
        spec: &Spec,
        motion: usize,
        scheme: Scheme,
        budget: Budget,
    ) -> Option<Key> {
        let (inputs, motion) = Self::motion_identity(spec, motion, []);
        let settings: [&dyn fmt::Debug; 3] = [&motion, &scheme, &budget];
        self.key(OutputKind::AdaptiveKeys, &inputs, &settings)
    }

    /// A keyframe study's key (results and figure alike): its motion's
    /// files and the study as checked.
    pub fn study_key(&self, spec: &Spec, study: &StudySpec, kind: OutputKind) -> Option<Key> {
        let (inputs, motion) = Self::motion_identity(spec, study.motion, []);
        self.key(kind, &inputs, &[&motion, study])
    }
}

// ------------------------------------------------------------ the files

/// The manifest's entries, or why they cannot be used (`None`: no manifest).
fn read_manifest(path: &Path) -> Result<BTreeMap<String, Entry>, Option<String>> {
    let ignored = |problem: String| {
        Some(format!(
            "{}: {problem}; it is ignored and every output is made anew",
            path.display()
        ))
    };
    let bytes = match read_regular_file(path) {
        Ok(bytes) => bytes,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Err(None),
        Err(error) => return Err(ignored(format!("cannot be read ({error})"))),
    };
    let file: ManifestFile = serde_json::from_slice(&bytes)
        .map_err(|error| ignored(format!("is not a manifest ({error})")))?;
    if file.format != MANIFEST_FORMAT {
        return Err(ignored(format!(
            "has format {}, this version reads {MANIFEST_FORMAT}",
            file.format
        )));
    }
    Ok(file.outputs)
}

/// A regular file's bytes; anything else (a FIFO, a device) is an error at
/// once: the file is opened without blocking and checked before it is read.
fn read_regular_file(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let mut file = options.open(path)?;
    if !file.metadata()?.is_file() {
        return Err(std::io::Error::other(
            "not a regular file (a FIFO or device), which is never read as a manifest",
        ));
    }
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Whether a recorded file is there with its size and hash.
fn file_intact(out: &Path, file: &FileRecord) -> bool {
    let path = out.join(&file.path);
    let size_matches =
        std::fs::metadata(&path).is_ok_and(|meta| meta.is_file() && meta.len() == file.bytes);
    size_matches
        && hash_file(&path).is_ok_and(|(bytes, hash)| bytes == file.bytes && hash == file.sha256)
}

/// Whether `folder` holds exactly the recorded files under it.
fn folder_holds_only(out: &Path, folder: &str, files: &[FileRecord]) -> bool {
    let prefix = format!("{folder}/");
    let recorded: BTreeSet<&str> = files
        .iter()
        .filter_map(|file| file.path.strip_prefix(&prefix))
        .collect();
    let Ok(entries) = std::fs::read_dir(out.join(folder)) else {
        return false;
    };
    let mut found = 0;
    for entry in entries {
        let Ok(entry) = entry else { return false };
        match entry.file_name().to_str() {
            Some(name) if recorded.contains(name) => found += 1,
            _ => return false,
        }
    }
    found == recorded.len()
}

/// `path` relative to `out`, with `/` between names.
fn relative(out: &Path, path: &Path) -> Option<String> {
    let parts: Option<Vec<&str>> = path
        .strip_prefix(out)
        .ok()?
        .components()
        .map(|part| part.as_os_str().to_str())
        .collect();
    Some(parts?.join("/"))
}

/// The tool version keys are made with: the package version and the
/// SHA-256 of the running executable (read once), so that a rebuild with
/// any change of code or dependencies makes everything anew.
pub fn tool_version() -> Result<&'static str, String> {
    static VERSION: OnceLock<Result<String, String>> = OnceLock::new();
    VERSION
        .get_or_init(|| {
            // On Linux, the file this process runs even if since replaced.
            let executable = if cfg!(target_os = "linux") {
                Ok(PathBuf::from("/proc/self/exe"))
            } else {
                std::env::current_exe()
            };
            let (_, hash) = executable
                .and_then(|path| hash_file(&path))
                .map_err(|error| error.to_string())?;
            Ok(format!(
                "{} {} (executable sha256 {hash})",
                env!("CARGO_PKG_NAME"),
                env!("CARGO_PKG_VERSION")
            ))
        })
        .as_ref()
        .map(String::as_str)
        .map_err(Clone::clone)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(path: &str, bytes: &[u8]) -> FileRecord {
        let digest = Sha256::digest(bytes);
        FileRecord {
            path: path.to_string(),
            bytes: bytes.len() as u64,
            sha256: format!("{digest:x}"),
        }
    }

    #[test]
    fn a_file_is_intact_only_with_its_size_and_hash() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.png"), b"frame").unwrap();
        assert!(file_intact(dir.path(), &record("a.png", b"frame")));
        assert!(!file_intact(dir.path(), &record("a.png", b"frams")));
        assert!(!file_intact(dir.path(), &record("a.png", b"frame!")));
        assert!(!file_intact(dir.path(), &record("b.png", b"frame")));
    }

    #[test]
    fn a_folder_must_hold_exactly_the_recorded_files() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("v")).unwrap();
        std::fs::write(dir.path().join("v/frame-00000.png"), b"0").unwrap();
        let files = [record("v/frame-00000.png", b"0"), record("v.mp4", b"m")];
        assert!(folder_holds_only(dir.path(), "v", &files));
        std::fs::write(dir.path().join("v/frame-00001.png"), b"1").unwrap();
        assert!(!folder_holds_only(dir.path(), "v", &files));
        assert!(!folder_holds_only(dir.path(), "w", &files));
    }

    #[test]
    fn outputs_are_recorded_as_written_before_commit_not_as_found_later() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        let reuse = Reuse::load(out, false);
        let key = reuse.key(OutputKind::Graph, &[], &[&1]);
        assert!(key.is_some());
        let ours = out.join("graphs/a.png");
        write_bytes_atomically(&ours, b"run A").unwrap();
        // Another writer, after this run committed its file.
        std::fs::write(&ours, b"run B").unwrap();
        let foreign = out.join("graphs/b.png");
        std::fs::write(&foreign, b"never written by this run").unwrap();
        reuse.record(OutputKind::Graph, "a", key.clone(), &[ours], &[], None);
        reuse.record(OutputKind::Graph, "b", key, &[foreign], &[], None);
        let state = reuse.state();
        let recorded = state.now["graph:a"].as_ref().expect("recorded");
        assert_eq!(recorded.files[0].sha256, record("a", b"run A").sha256);
        assert!(state.now["graph:b"].is_none(), "not this run's file");
    }

    #[test]
    fn a_corrupt_manifest_is_ignored_with_a_note() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        assert!(
            Reuse::load(out, false).notes().is_empty(),
            "no manifest yet"
        );
        std::fs::write(manifest_path(out), b"{ not json").unwrap();
        let reuse = Reuse::load(out, false);
        assert!(reuse.earlier.is_empty());
        assert!(
            reuse.notes()[0].contains("is not a manifest"),
            "{:?}",
            reuse.notes()
        );
    }

    #[test]
    fn keys_differ_with_any_setting_and_with_the_input_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("x.amc");
        std::fs::write(&input, b"1").unwrap();
        let reuse = Reuse::load(dir.path(), false);
        let key = |setting: &dyn fmt::Debug| reuse.key(OutputKind::Graph, &[&input], &[setting]);
        assert_eq!(key(&20), key(&20));
        assert_ne!(key(&20), key(&40));
        let again = Reuse::load(dir.path(), false);
        std::fs::write(&input, b"2").unwrap();
        let changed = again.key(OutputKind::Graph, &[&input], &[&20]);
        assert_ne!(key(&20), changed);
    }
}
