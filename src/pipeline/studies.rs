//! The keyframe studies: each study's results (reused when up to date) and
//! its rate–distortion figure, `<out>/graphs/<name>.{png,svg,csv}`.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};

use crate::adaptive::{StudyResult, StudyWatch, keyframe_study_with_progress};
use crate::output::write_bytes_atomically;
use crate::plot::RateDistortion;
use crate::reuse::{OutputKind, Reuse};
use crate::spec::Spec;
use crate::stage::{GraphFiles, Made, Output, StudyOutput};

/// Runs every keyframe study of the spec (each in parallel inside), but
/// for those whose results `reuse` holds up to date; `bars` holds one bar
/// per study (see [`crate::pipeline::Progress::stage_bar`]), and the studies
/// end early, with an error, once `stop` is raised.
pub fn run_studies(
    spec: &Spec,
    reuse: &Reuse,
    bars: &[indicatif::ProgressBar],
    stop: &AtomicBool,
) -> Result<Vec<StudyOutput>> {
    let mut outputs = Vec::new();
    for (study, progress) in spec.studies.iter().zip(bars) {
        let kind = OutputKind::StudyResults;
        let key = reuse.study_key(spec, study, kind);
        let reused = reuse.reuse_results::<StudyResult>(kind, &study.name, key.as_ref());
        let output = |result, reused| StudyOutput {
            name: study.name.clone(),
            motion: study.motion,
            result,
            reused,
        };
        if let Some(result) = reused {
            progress.finish_and_clear();
            outputs.push(output(result, true));
            continue;
        }
        let motion = &spec.motions[study.motion];
        let result = keyframe_study_with_progress(
            &motion.skeleton,
            &motion.motion,
            &study.schemes,
            &study.key_counts,
            &study.bounds_cm,
            StudyWatch { progress, stop },
        )
        .with_context(|| format!("keyframe study '{}'", study.name));
        progress.finish_and_clear();
        let result = result?;
        let kept = serde_json::to_value(&result).ok();
        reuse.record(kind, &study.name, key, &[], &[], kept);
        outputs.push(output(result, false));
    }
    reuse.save()?;
    Ok(outputs)
}

/// [`run_studies`] in a thread pool of its own whose threads run at the
/// lowest CPU priority (nice 19, Linux), for a run that makes the videos
/// meanwhile. The video pipeline leaves part of the cores idle while it
/// waits on the renderer; the studies take that part, and all of the cores
/// once the videos are done, without slowing the videos down. The pool
/// keeps the studies off rayon's global pool, which other stages use.
pub fn run_studies_beside(
    spec: &Spec,
    reuse: &Reuse,
    bars: &[indicatif::ProgressBar],
    stop: &AtomicBool,
) -> Result<Vec<StudyOutput>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .thread_name(|index| format!("study-{index}"))
        .start_handler(|_| lowest_cpu_priority())
        .build()
        .context("starting the keyframe studies' threads")?;
    pool.install(|| run_studies(spec, reuse, bars, stop))
}

/// Lowers the calling thread's CPU priority to the least (on Linux the
/// nice value is a thread's own). A thread left at its priority only
/// competes harder for the cores, so a refusal is not an error.
#[cfg(target_os = "linux")]
fn lowest_cpu_priority() {
    // SAFETY: setpriority reads its three integers and nothing else; with
    // PRIO_PROCESS and 0 it changes the calling thread alone.
    let _ = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 19) };
}

#[cfg(not(target_os = "linux"))]
fn lowest_cpu_priority() {}

/// Writes each study's rate–distortion figure into `<out>/graphs/`, but
/// for those `reuse` finds up to date.
pub fn write_studies(
    spec: &Spec,
    studies: &[StudyOutput],
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Output<GraphFiles>>> {
    let mut made = Vec::new();
    for (study, output) in spec.studies.iter().zip(studies) {
        let files = GraphFiles::of(out, &study.name);
        let key = reuse.study_key(spec, study, OutputKind::StudyFigure);
        if reuse.reuse(OutputKind::StudyFigure, &study.name, key.as_ref()) {
            made.push(Output {
                made: Made::Reused,
                files,
            });
            continue;
        }
        write_study(spec, output, &files)
            .with_context(|| format!("keyframe study '{}'", study.name))?;
        let paths = files.paths().map(Path::to_path_buf);
        reuse.record(OutputKind::StudyFigure, &study.name, key, &paths, &[], None);
        made.push(Output {
            made: Made::Now,
            files,
        });
    }
    reuse.save()?;
    Ok(made)
}

/// Writes one study's figure as its PNG, SVG and CSV.
fn write_study(spec: &Spec, study: &StudyOutput, files: &GraphFiles) -> Result<()> {
    let motion = &spec.motions[study.motion];
    let title = format!("Keys against error, {}", motion.name);
    let figure = RateDistortion {
        title: &title,
        study: &study.result,
    };
    let contents = [
        figure.png()?,
        figure.svg()?.into_bytes(),
        figure.csv().into_bytes(),
    ];
    for (path, bytes) in files.paths().into_iter().zip(contents) {
        write_bytes_atomically(path, &bytes)?;
    }
    Ok(())
}

/// The study figures an earlier run left (the graphs stage not running now).
pub fn earlier_figures(spec: &Spec, out: &Path, reuse: &Reuse) -> Vec<Output<GraphFiles>> {
    spec.studies
        .iter()
        .filter(|study| {
            reuse
                .earlier_files(OutputKind::StudyFigure, &study.name)
                .is_some()
        })
        .map(|study| Output {
            made: Made::Earlier,
            files: GraphFiles::of(out, &study.name),
        })
        .collect()
}
