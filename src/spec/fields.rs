//! The checks of single fields shared by every table: names, titles,
//! frame ranges, schedules (`n`, `keys`, `max_error`), schemes and motion
//! files standing in for schemes (with their labels).

#[allow(unused_imports)]
use super::*;

/// A new `what` name: valid for the files `<name><suffix>` it names (see
/// [`check_output_name`]) and not among `taken`, whose files it would
/// overwrite (names that differ only in case are the same file on a
/// case-insensitive file system).
pub(super) fn check_new_name<'n>(
    locator: &Locator<'_>,
    name: &Spanned<String>,
    what: &str,
    suffix: &str,
    mut taken: impl Iterator<Item = &'n str>,
) -> Result<(), SpecError> {
    let text = name.get_ref();
    check_output_name(text, suffix)
        .map_err(|problem| locator.at(name, format_args!("{what} name {problem}")))?;
    match taken.find(|existing| existing.eq_ignore_ascii_case(text)) {
        Some(existing) if existing == text => {
            Err(locator.at(name, format_args!("{what} '{text}' is declared twice")))
        }
        Some(existing) => Err(locator.at(
            name,
            format_args!(
                "{what} '{text}' differs from {what} '{existing}' only in case: on a case-insensitive file system their files are the same"
            ),
        )),
        None => Ok(()),
    }
}

/// A video whose folder name is another video's MP4 name (`v` and `v.mp4`).
pub(super) fn check_mp4_clash(
    locator: &Locator<'_>,
    name: &Spanned<String>,
    videos: &[VideoSpec],
) -> Result<(), SpecError> {
    let text = name.get_ref();
    let same = |a: &str, b: &str| a.eq_ignore_ascii_case(b);
    for video in videos {
        let (theirs, ours) = (format!("{}.mp4", video.name), format!("{text}.mp4"));
        if same(&theirs, text) || same(&ours, &video.name) {
            return Err(locator.at(
                name,
                format_args!(
                    "video '{text}' and video '{}' collide: videos/{} is both a frame folder and an MP4",
                    video.name,
                    if same(&theirs, text) { theirs.as_str() } else { ours.as_str() }
                ),
            ));
        }
    }
    Ok(())
}

/// A title is drawn into PNG and SVG: no control characters (XML forbids them).
pub(super) fn check_title(
    locator: &Locator<'_>,
    title: &Spanned<String>,
) -> Result<String, SpecError> {
    match title.get_ref().chars().find(|c| c.is_control()) {
        Some(c) => Err(locator.at(
            title,
            format_args!(
                "the title holds the control character {}; a title is plain text",
                c.escape_default()
            ),
        )),
        None => Ok(title.get_ref().clone()),
    }
}

pub(super) fn names_of<T>(items: &[T], name: impl Fn(&T) -> &str) -> String {
    items.iter().map(name).collect::<Vec<_>>().join(", ")
}

pub(super) fn find_motion(
    locator: &Locator<'_>,
    motions: &[SpecMotion],
    name: &Spanned<String>,
) -> Result<usize, SpecError> {
    motions
        .iter()
        .position(|motion| motion.name == *name.get_ref())
        .ok_or_else(|| {
            let known = if motions.is_empty() {
                "none is declared: add a [[motion]] table".to_string()
            } else {
                format!("declared: {}", names_of(motions, |motion| &motion.name))
            };
            locator.at(
                name,
                format_args!("unknown motion '{}' ({known})", name.get_ref()),
            )
        })
}

pub(super) fn check_frames(
    locator: &Locator<'_>,
    frames: &Spanned<Vec<usize>>,
    motion: &SpecMotion,
) -> Result<RangeInclusive<usize>, SpecError> {
    let &[first, last] = frames.get_ref().as_slice() else {
        return Err(locator.at(
            frames,
            format_args!(
                "frames must be two numbers [first, last], found {} number(s)",
                frames.get_ref().len()
            ),
        ));
    };
    let frame_count = motion.motion.frame_count();
    if first > last {
        return Err(locator.at(
            frames,
            format_args!("frame range [{first}, {last}] runs backwards"),
        ));
    }
    if last >= frame_count {
        return Err(locator.at(
            frames,
            format_args!(
                "frame range [{first}, {last}] is outside motion '{}' (frames 0 to {}, 0-based)",
                motion.name,
                frame_count - 1
            ),
        ));
    }
    Ok(first..=last)
}

/// N, checked to leave something to interpolate.
pub(super) fn check_dropped(
    locator: &Locator<'_>,
    n: &Spanned<usize>,
    frame_count: usize,
) -> Result<Schedule, SpecError> {
    let dropped = *n.get_ref();
    let too_large = || {
        locator.at(
            n,
            format_args!(
                "n = {dropped} leaves only keyframe 0 in {frame_count} frames, so nothing is interpolated (n must be below {})",
                frame_count.saturating_sub(1)
            ),
        )
    };
    if dropped >= frame_count.saturating_sub(1) {
        return Err(too_large());
    }
    Keyframes::uniform(frame_count, dropped).map_err(|_| too_large())?;
    Ok(Schedule::Uniform(dropped))
}

/// An adaptive key count: both ends, and a frame left to interpolate.
pub(super) fn check_key_count(
    locator: &Locator<'_>,
    keys: &Spanned<usize>,
    frame_count: usize,
) -> Result<Schedule, SpecError> {
    let count = *keys.get_ref();
    if count < 2 || count >= frame_count {
        return Err(locator.at(
            keys,
            format_args!(
                "keys = {count}: adaptive keys need at least 2 (the first and the last frame) and fewer than the motion's {frame_count} frames, so that something is interpolated"
            ),
        ));
    }
    Ok(Schedule::Adaptive(Budget::Keys(count)))
}

/// An error bound for adaptive keys: a positive number of centimetres.
pub(super) fn check_max_error(
    locator: &Locator<'_>,
    bound: &Spanned<Number>,
) -> Result<Schedule, SpecError> {
    let Number(cm) = *bound.get_ref();
    if !(cm.is_finite() && cm > 0.0) {
        return Err(locator.at(
            bound,
            format_args!("max_error must be a positive number of centimetres, found {cm}"),
        ));
    }
    Ok(Schedule::Adaptive(Budget::MaxErrorCm(cm)))
}

/// The three ways a graph or a video gives its keys.
pub(super) struct ScheduleFields<'e> {
    pub(super) n: &'e Option<Spanned<usize>>,
    pub(super) keys: &'e Option<Spanned<usize>>,
    pub(super) max_error: &'e Option<Spanned<Number>>,
}

/// What [`ScheduleFields`] asks for, in words, for messages.
pub(super) const SCHEDULE_FIELDS: &str = "n (frames dropped between keyframes), keys (adaptive keys) or max_error (adaptive keys within that many cm)";

impl ScheduleFields<'_> {
    /// Where the first field given is, if any.
    pub(super) fn first_span(&self) -> Option<std::ops::Range<usize>> {
        let spans = [
            self.n.as_ref().map(Spanned::span),
            self.keys.as_ref().map(Spanned::span),
            self.max_error.as_ref().map(Spanned::span),
        ];
        spans.into_iter().flatten().min_by_key(|span| span.start)
    }

    /// The schedule given, checked (`None` when no field is given); two
    /// fields given is an error at the second.
    pub(super) fn check(
        &self,
        locator: &Locator<'_>,
        frame_count: usize,
    ) -> Result<Option<Schedule>, SpecError> {
        let mut given = Vec::new();
        if let Some(n) = self.n {
            given.push((n.span(), check_dropped(locator, n, frame_count)?));
        }
        if let Some(keys) = self.keys {
            given.push((keys.span(), check_key_count(locator, keys, frame_count)?));
        }
        if let Some(bound) = self.max_error {
            given.push((bound.span(), check_max_error(locator, bound)?));
        }
        given.sort_by_key(|(span, _)| span.start);
        match given.as_slice() {
            [] => Ok(None),
            [(_, schedule)] => Ok(Some(*schedule)),
            [_, (second, _), ..] => Err(locator.at_offset(
                second.start,
                "give one of n, keys and max_error, not several",
            )),
        }
    }
}

/// A scheme name, parsed by the registry. (Scheme names stay strings until
/// here, rather than being deserialized by serde, so that an unknown name in
/// a list is reported at its own column: toml places errors inside arrays at
/// the array.)
pub(super) fn check_scheme(
    locator: &Locator<'_>,
    name: &Spanned<String>,
) -> Result<Scheme, SpecError> {
    name.get_ref()
        .parse()
        .map_err(|error| locator.at(name, error))
}

/// How a file candidate is written, for messages.
pub(super) const FILE_CANDIDATE_EXAMPLE: &str = "{ file = \"mine.amc\", label = \"mine\" }";

/// A scheme name, or a `{ file, label }` table: a motion file read as that
/// scheme's output.
pub(super) fn check_candidate(
    locator: &Locator<'_>,
    value: &Spanned<toml::Value>,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Candidate, SpecError> {
    match value.get_ref() {
        toml::Value::String(name) => name
            .parse::<Scheme>()
            .map(Candidate::Scheme)
            .map_err(|error| locator.at(value, error)),
        toml::Value::Table(table) => files.check(locator, value, table, motion),
        other => Err(locator.at(
            value,
            format_args!(
                "expected a scheme name ({}) or a motion file {FILE_CANDIDATE_EXAMPLE}, found {}",
                Scheme::names_in_words(),
                other.type_str()
            ),
        )),
    }
}

/// The spec's `{ file, label }` candidates, read as they are met.
pub(super) struct FileCandidates<'d> {
    pub(super) data_dir: &'d Path,
    pub(super) read: Vec<CandidateMotion>,
}

impl FileCandidates<'_> {
    /// A `{ file, label }` table, checked, its file read on `motion`'s
    /// skeleton (once per motion) and matched frame for frame.
    pub(super) fn check(
        &mut self,
        locator: &Locator<'_>,
        value: &Spanned<toml::Value>,
        table: &toml::Table,
        (motion_index, motion): (usize, &SpecMotion),
    ) -> Result<Candidate, SpecError> {
        if let Some(key) = table
            .keys()
            .find(|key| !matches!(key.as_str(), "file" | "label"))
        {
            return Err(locator.at(
                value,
                format_args!(
                    "unknown key `{key}` in a motion file: expected file and label, as in {FILE_CANDIDATE_EXAMPLE}"
                ),
            ));
        }
        let text = |key: &str| match table.get(key) {
            Some(toml::Value::String(text)) => Ok(text.clone()),
            Some(other) => Err(locator.at(
                value,
                format_args!("{key} must be a string, found {}", other.type_str()),
            )),
            None => Err(locator.at(
                value,
                format_args!("a motion file needs {key}, as in {FILE_CANDIDATE_EXAMPLE}"),
            )),
        };
        let (file, label) = (text("file")?, text("label")?);
        check_label(locator, value, &label)?;
        let slot = match self
            .read
            .iter()
            .find(|known| known.candidate.label == label)
        {
            Some(known) if known.candidate.file != file => {
                return Err(locator.at(
                    value,
                    format_args!(
                        "label '{label}' already names {}: give each file its own label",
                        known.candidate.file
                    ),
                ));
            }
            Some(known) => known.candidate.slot,
            None => self.label_count(),
        };
        let candidate = FileCandidate { label, file, slot };
        let known = self
            .read
            .iter()
            .any(|read| read.motion == motion_index && read.candidate == candidate);
        if !known {
            let read = self.read_file(locator, value, &candidate, (motion_index, motion))?;
            self.read.push(read);
        }
        Ok(Candidate::File(candidate))
    }

    /// How many different labels have been met.
    pub(super) fn label_count(&self) -> usize {
        let mut labels: Vec<&str> = self
            .read
            .iter()
            .map(|read| read.candidate.label.as_str())
            .collect();
        labels.sort_unstable();
        labels.dedup();
        labels.len()
    }

    pub(super) fn read_file(
        &self,
        locator: &Locator<'_>,
        value: &Spanned<toml::Value>,
        candidate: &FileCandidate,
        (motion_index, motion): (usize, &SpecMotion),
    ) -> Result<CandidateMotion, SpecError> {
        let path = self.data_dir.join(&candidate.file);
        let result = read_motion_for(&path, &motion.skeleton, motion.unit)
            .map_err(|error| data_file_error(locator, value, error, self.data_dir))?;
        let (found, expected) = (result.frame_count(), motion.motion.frame_count());
        if found != expected {
            return Err(locator.at(
                value,
                format_args!(
                    "{} has {found} frames, but motion '{}' ({}) has {expected}: a motion file must be the same motion, frame for frame",
                    path.display(),
                    motion.name,
                    motion.motion_path.display()
                ),
            ));
        }
        Ok(CandidateMotion {
            motion: motion_index,
            candidate: candidate.clone(),
            path,
            result,
        })
    }
}

/// A file candidate's label: printable text (a CSV column's name, quoted as
/// CSV quotes it, and table rows'), and no scheme's name.
pub(super) fn check_label(
    locator: &Locator<'_>,
    value: &Spanned<toml::Value>,
    label: &str,
) -> Result<(), SpecError> {
    let problem = if label.trim().is_empty() {
        Some("is empty".to_string())
    } else if label.chars().count() > 40 {
        Some("is longer than 40 characters".to_string())
    } else if let Some(c) = label.chars().find(|c| c.is_control()) {
        Some(format!("holds {}, a control character", c.escape_default()))
    } else if label.parse::<Scheme>().is_ok()
        || Scheme::ALL
            .iter()
            .any(|scheme| scheme.title().eq_ignore_ascii_case(label))
        || matches!(label, "input" | "frame")
    {
        Some("is taken by a built-in column or scheme".to_string())
    } else {
        None
    };
    match problem {
        Some(problem) => Err(locator.at(value, format_args!("label '{label}' {problem}"))),
        None => Ok(()),
    }
}

/// An optional list of schemes: every scheme when left out.
pub(super) fn schemes_or_all(
    locator: &Locator<'_>,
    list: &Option<Spanned<Vec<Spanned<String>>>>,
) -> Result<Vec<Scheme>, SpecError> {
    match list {
        None => Ok(Scheme::ALL.to_vec()),
        Some(list) => check_schemes(
            locator,
            list,
            "schemes lists no scheme (leave it out for every scheme)",
        ),
    }
}

/// A list of schemes and motion files: not empty, none twice.
pub(super) fn check_candidates(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<toml::Value>>>,
    empty: &str,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Vec<Candidate>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, empty));
    }
    let mut candidates = Vec::new();
    for value in list.get_ref() {
        let candidate = check_candidate(locator, value, motion, files)?;
        if candidates.contains(&candidate) {
            return Err(locator.at(value, format_args!("scheme '{candidate}' is listed twice")));
        }
        candidates.push(candidate);
    }
    Ok(candidates)
}

/// An optional list of schemes and motion files: every scheme when left out.
pub(super) fn candidates_or_all(
    locator: &Locator<'_>,
    list: &Option<Spanned<Vec<Spanned<toml::Value>>>>,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Vec<Candidate>, SpecError> {
    match list {
        None => Ok(Scheme::ALL.map(Candidate::Scheme).to_vec()),
        Some(list) => check_candidates(
            locator,
            list,
            "schemes lists no scheme (leave it out for every scheme)",
            motion,
            files,
        ),
    }
}

/// Motion files go with uniform keys only: adaptive keys are chosen for a
/// scheme, and a file's maker is unknown.
pub(super) fn check_files_are_uniform(
    locator: &Locator<'_>,
    values: &[Spanned<toml::Value>],
    candidates: &[Candidate],
    schedule: Schedule,
) -> Result<(), SpecError> {
    if !schedule.is_adaptive() {
        return Ok(());
    }
    match candidates
        .iter()
        .zip(values)
        .find(|(candidate, _)| candidate.scheme().is_none())
    {
        Some((candidate, value)) => Err(locator.at(
            value,
            format_args!(
                "motion file '{candidate}' needs n (its keys, every N+1 frames): adaptive keys ({}) are chosen for a scheme",
                schedule.label()
            ),
        )),
        None => Ok(()),
    }
}

/// A list of schemes: not empty, none twice.
pub(super) fn check_schemes(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<String>>>,
    empty: &str,
) -> Result<Vec<Scheme>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, empty));
    }
    let mut schemes = Vec::new();
    for scheme in list.get_ref() {
        let value = check_scheme(locator, scheme)?;
        if schemes.contains(&value) {
            return Err(locator.at(scheme, format_args!("scheme '{value}' is listed twice")));
        }
        schemes.push(value);
    }
    Ok(schemes)
}
