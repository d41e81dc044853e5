//! [`ReportRun`]: a spec written into a temporary folder and `report` run
//! on it, the way every report test needs it.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Output;

use super::{Dir, NO_VULKAN_DRIVER, TestCommand, ci_requires, data_dir, stderr, stdout};

/// What `report` says when no graphics adapter can render the videos.
const NO_ADAPTER: &str = "no graphics adapter";

/// A `report` run on a spec of the test's own: the spec is written to
/// `spec.toml` in a temporary folder, the data folder is the shipped one
/// unless the spec or [`ReportRun::arg`] names another, and the outputs go
/// to `out/` beside the spec.
pub struct ReportRun {
    dir: Dir,
    spec: PathBuf,
    only: Option<String>,
    args: Vec<OsString>,
    env: Vec<(String, OsString)>,
}

impl ReportRun {
    /// A run of `spec` (TOML text).
    pub fn new(spec: &str) -> Self {
        let dir = Dir::new();
        let spec = dir.write("spec.toml", spec);
        ReportRun {
            dir,
            spec,
            only: None,
            args: Vec::new(),
            env: Vec::new(),
        }
    }

    /// `--only STAGES` (`graphs`, `videos`, `report`, comma-separated).
    pub fn only(mut self, stages: &str) -> Self {
        self.only = Some(stages.to_string());
        self
    }

    /// `--data FOLDER`: a data folder of the test's own instead of the
    /// shipped one.
    pub fn data(self, folder: &Path) -> Self {
        self.arg("--data").arg(folder)
    }

    /// `--preview-stride STRIDE`.
    pub fn preview_stride(self, stride: usize) -> Self {
        self.arg("--preview-stride").arg(stride.to_string())
    }

    /// One more argument for `report`.
    pub fn arg(mut self, arg: impl Into<OsString>) -> Self {
        self.args.push(arg.into());
        self
    }

    /// An environment variable for the run.
    pub fn env(mut self, key: &str, value: impl Into<OsString>) -> Self {
        self.env.push((key.to_string(), value.into()));
        self
    }

    /// Runs it with the Vulkan loader pointed at no driver at all.
    pub fn without_an_adapter(self) -> Self {
        self.env("VK_ICD_FILENAMES", NO_VULKAN_DRIVER)
            .env("VK_DRIVER_FILES", NO_VULKAN_DRIVER)
    }

    /// The temporary folder holding the spec and `out/`.
    pub fn dir(&self) -> &Dir {
        &self.dir
    }

    /// The spec file.
    pub fn spec(&self) -> &Path {
        &self.spec
    }

    /// The output folder, `out/` beside the spec.
    pub fn out(&self) -> PathBuf {
        self.dir.join("out")
    }

    /// The text of `file` under the output folder.
    pub fn read(&self, file: &str) -> String {
        let path = self.out().join(file);
        std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
    }

    /// `summary.json` of the last run, parsed.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::from_str(&self.read("summary.json")).expect("summary.json is JSON")
    }

    fn command(&self, extra: &[&str]) -> TestCommand {
        let mut args: Vec<OsString> = vec!["report".into(), self.spec.clone().into()];
        if !self.names_its_data() {
            args.extend(["--data".into(), data_dir().into()]);
        }
        args.extend(["--out".into(), self.out().into()]);
        if let Some(only) = &self.only {
            args.extend(["--only".into(), only.into()]);
        }
        args.extend(self.args.iter().cloned());
        args.extend(extra.iter().map(OsString::from));
        let mut command = TestCommand::new(args);
        for (key, value) in &self.env {
            command = command.env(key, value);
        }
        command
    }

    /// Whether the spec or the extra arguments name the data folder.
    fn names_its_data(&self) -> bool {
        let spec = std::fs::read_to_string(&self.spec).unwrap_or_default();
        spec.lines()
            .any(|line| line.trim_start().starts_with("data ="))
            || self.args.iter().any(|arg| arg == "--data")
    }

    /// Runs it and requires success (the failure shows stderr); returns
    /// what it printed.
    pub fn run(&self) -> Output {
        self.command(&[]).succeeds()
    }

    /// Runs it and requires success, except that without a graphics
    /// adapter it is `None` outside CI (a skip, said on stderr) and a
    /// failure under `CI=true`.
    pub fn run_rendered(&self) -> Option<Output> {
        self.run_rendered_with(&[])
    }

    /// [`ReportRun::run_rendered`] with more arguments for this run only.
    pub fn run_rendered_with(&self, extra: &[&str]) -> Option<Output> {
        let output = self.command(extra).output();
        if output.status.success() {
            return Some(output);
        }
        let stderr = stderr(&output);
        if stderr.contains(NO_ADAPTER) {
            ci_requires("a graphics adapter", &stderr);
            return None;
        }
        panic!("report failed: {stderr}\n{}", stdout(&output));
    }

    /// Runs it and requires exit status 1; returns its stderr.
    pub fn fails(&self) -> String {
        self.command(&[]).fails()
    }

    /// Runs it, whatever its exit status.
    pub fn output(&self) -> Output {
        self.command(&[]).output()
    }
}
