//! What the tests share: the shipped data and tiny hand-built motions
//! ([`fixtures`]), a temporary folder to write into ([`Dir`]), running the
//! binary ([`TestCommand`], [`mocap_interp`], on one motion
//! [`TestCommand::on_motion`], within a time limit [`output_within`]) and a
//! whole report ([`ReportRun`]), reading what it printed ([`stderr`],
//! [`stdout`]), other programs ([`program_succeeds`]) and the independent
//! readers' answers ([`reference_joints`], [`bvhio_positions`]), and the one
//! rule for a missing tool ([`ci_requires`]): under `CI=true` it fails the
//! test, elsewhere the test says so and skips.

pub mod fixtures;
pub mod mp4;
mod report_run;

use std::ffi::OsStr;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub use fixtures::*;
pub use report_run::ReportRun;

/// A Vulkan driver list that names no driver: the loader then finds no
/// graphics adapter (`VK_ICD_FILENAMES`, `VK_DRIVER_FILES`).
pub const NO_VULKAN_DRIVER: &str = "/nonexistent/icd.json";

/// Whether this run is CI (`CI=true`), where no test may skip.
pub fn in_ci() -> bool {
    std::env::var("CI").as_deref() == Ok("true")
}

/// `what` is missing (a tool, an adapter, a browser) for `why`: under
/// `CI=true` that fails the test; elsewhere it prints a line saying so, and
/// the caller skips (returns).
pub fn ci_requires(what: &str, why: impl Display) {
    if in_ci() {
        panic!("CI=true and {what} is missing: {why} (scripts/install-deps installs it)");
    }
    eprintln!("skipping: {what} is missing here ({why})");
}

/// What a run printed on stderr, as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// What a run printed on stdout, as text.
pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A path as the `&str` a command line takes (the tests' paths are UTF-8).
pub fn path_str(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 path")
}

/// The arguments `COMMAND ASF AMC REST…` of a command on one motion.
pub fn motion_args<'a>(
    command: &'a str,
    asf: &'a Path,
    amc: &'a Path,
    rest: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![command, path_str(asf), path_str(amc)];
    args.extend_from_slice(rest);
    args
}

/// A temporary folder, removed when dropped, with helpers to write into it.
pub struct Dir {
    inner: tempfile::TempDir,
}

impl Dir {
    pub fn new() -> Self {
        Dir {
            inner: tempfile::tempdir().expect("a temporary folder"),
        }
    }

    pub fn path(&self) -> &Path {
        self.inner.path()
    }

    /// `name` inside the folder (not created).
    pub fn join(&self, name: impl AsRef<Path>) -> PathBuf {
        self.inner.path().join(name)
    }

    /// Writes `contents` to `name` inside the folder (making its parent
    /// folders) and returns the file's path.
    pub fn write(&self, name: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&path, contents).unwrap();
        path
    }
}

/// The `mocap-interp` binary with its arguments (and environment), run and
/// checked: [`TestCommand::succeeds`] fails the test with the run's stderr.
pub struct TestCommand {
    command: Command,
}

impl TestCommand {
    pub fn new<I, S>(args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let mut command = Command::new(env!("CARGO_BIN_EXE_mocap-interp"));
        command.args(args);
        TestCommand { command }
    }

    /// `mocap-interp COMMAND ASF AMC REST…`: a command on one motion.
    pub fn on_motion(command: &str, asf: &Path, amc: &Path, rest: &[&str]) -> Self {
        TestCommand::new(motion_args(command, asf, amc, rest))
    }

    /// One more argument.
    pub fn arg(mut self, arg: impl AsRef<OsStr>) -> Self {
        self.command.arg(arg);
        self
    }

    pub fn env(mut self, key: &str, value: impl AsRef<OsStr>) -> Self {
        self.command.env(key, value);
        self
    }

    /// Runs it with the Vulkan loader pointed at no driver at all.
    pub fn without_an_adapter(self) -> Self {
        self.env("VK_ICD_FILENAMES", NO_VULKAN_DRIVER)
            .env("VK_DRIVER_FILES", NO_VULKAN_DRIVER)
    }

    pub fn current_dir(mut self, dir: &Path) -> Self {
        self.command.current_dir(dir);
        self
    }

    /// Runs it, whatever its exit status.
    pub fn output(mut self) -> Output {
        self.command.output().expect("the binary runs")
    }

    /// Runs it as [`output_within`] does: killed, and the test failed, if it
    /// runs past `limit`.
    pub fn output_within(mut self, limit: Duration) -> Output {
        output_within(&mut self.command, limit)
    }

    /// Runs it and requires success; the failure shows stderr and stdout.
    pub fn succeeds(self) -> Output {
        let output = self.output();
        assert!(
            output.status.success(),
            "mocap-interp failed ({}): {}\n{}",
            output.status,
            stderr(&output),
            stdout(&output)
        );
        output
    }

    /// Runs it and requires exit status 1 (an error); returns its stderr.
    pub fn fails(self) -> String {
        let output = self.output();
        assert_eq!(
            output.status.code(),
            Some(1),
            "expected an error: {}\n{}",
            stderr(&output),
            stdout(&output)
        );
        stderr(&output)
    }
}

/// Runs `command` with nothing on stdin and its stdout and stderr kept,
/// whatever it returns; killed after `limit`, which fails the test (a hang
/// fails it instead of stopping the suite).
pub fn output_within(command: &mut Command, limit: Duration) -> Output {
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            child.kill().unwrap();
            let output = child.wait_with_output().unwrap();
            panic!(
                "{command:?} ran past {limit:?}; stderr: {}",
                stderr(&output)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Runs the `mocap-interp` binary with these arguments, whatever it returns.
pub fn mocap_interp(args: &[&str]) -> Output {
    TestCommand::new(args).output()
}

/// Runs the `mocap-interp` binary with these arguments and requires success.
pub fn mocap_interp_ok(args: &[&str]) -> Output {
    TestCommand::new(args).succeeds()
}

/// Runs a program of the test's own choosing (not `mocap-interp`) and
/// requires success: the failure shows its stderr; `needs` says what must be
/// installed when it cannot start.
pub fn program_succeeds(command: &mut Command, needs: &str) -> Output {
    let output = command
        .output()
        .unwrap_or_else(|error| panic!("{needs} ({error})"));
    assert!(
        output.status.success(),
        "{command:?} failed: {}",
        stderr(&output)
    );
    output
}

/// One bone's end in one frame, as `tests/reference/asf_fk.py` (an
/// independent ASF/AMC reader and forward kinematics) gives it, in cm.
pub struct ReferenceJoint {
    pub frame: usize,
    pub bone: String,
    pub position: [f64; 3],
}

/// `asf_fk.py`'s joints of a motion: every bone's end in every frame, frame
/// by frame in the order it prints them.
pub fn reference_joints(asf: &Path, amc: &Path) -> Vec<ReferenceJoint> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/asf_fk.py");
    let output = program_succeeds(
        Command::new("python3").arg(&script).args([asf, amc]),
        "python3 (with numpy) is needed for the reference reader asf_fk.py",
    );
    let text = String::from_utf8(output.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("frame,bone,x,y,z"));
    lines
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            let number = |index: usize| fields[index].parse::<f64>().unwrap();
            ReferenceJoint {
                frame: fields[0].parse().unwrap(),
                bone: fields[1].to_string(),
                position: [number(2), number(3), number(4)],
            }
        })
        .collect()
}

/// bvhio's reading of a BVH file: the names of its points and, per frame,
/// their positions (cm); `None` where bvhio is missing outside CI.
pub fn bvhio_positions(bvh: &Path) -> Option<(Vec<String>, Vec<Vec<f64>>)> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/bvh_positions.py");
    let output = Command::new("python3")
        .arg(&script)
        .arg(bvh)
        .output()
        .expect("python3 is needed for the BVH check (scripts/install-deps)");
    match output.status.code() {
        Some(0) => {}
        Some(3) => {
            ci_requires("bvhio", stderr(&output).trim());
            return None;
        }
        _ => panic!(
            "bvh_positions.py failed on {}: {}",
            bvh.display(),
            stderr(&output)
        ),
    }
    let text = String::from_utf8(output.stdout).unwrap();
    let mut lines = text.lines();
    let header = lines.next().expect("a header line");
    let names: Vec<String> = header
        .strip_prefix("joints ")
        .expect("the header names the joints")
        .split(' ')
        .map(str::to_string)
        .collect();
    let frames = lines
        .map(|line| line.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect();
    Some((names, frames))
}
