//! ASF skeleton parser (the subset of the Acclaim format the CMU files use,
//! plus any axis order string).

use std::path::Path;

use glam::DVec3;

use super::{FormatError, LineReader, SourceLine, quote};
use crate::rotation::AxisOrder;
use crate::skeleton::{Bone, Dof, ROOT, Root, RootChannel, Skeleton, Units};

/// Reads and parses an ASF file.
pub fn read_asf(path: impl AsRef<Path>) -> Result<Skeleton, FormatError> {
    let mut lines = LineReader::open(path.as_ref())?;
    let skeleton = read_asf_lines(&mut lines).map_err(|error| lines.explain(error))?;
    lines.finish();
    Ok(skeleton)
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Section {
    Preamble,
    Units,
    Documentation,
    Root,
    BoneData,
    Hierarchy,
    /// `:version` and `:name` take their value on the keyword line itself.
    SingleLine,
}

/// The smallest unit factor (and 1 / the largest) a skeleton may state.
const LEAST_UNIT: f64 = 1e-6;

const SECTIONS: &str = ":version, :name, :units, :documentation, :root, :bonedata or :hierarchy";
/// The fields a bone may give once each.
const BONE_KEYS: [&str; 7] = ["id", "name", "direction", "length", "axis", "dof", "limits"];
const BONE_FIELDS: &str = "id, name, direction, length, axis, dof, limits or end";

/// A bone being read between `begin` and `end`.
#[derive(Default)]
struct BoneDraft {
    begin_line: usize,
    id: Option<i64>,
    name: Option<String>,
    direction: Option<DVec3>,
    length: Option<f64>,
    axis: Option<(DVec3, AxisOrder)>,
    dofs: Vec<Dof>,
    limits: Vec<(f64, f64)>,
    /// Tokens of an unfinished `(min max)` pair that began on an earlier line.
    pending_limit: Vec<f64>,
    /// The line that unfinished pair began on.
    pending_limit_line: usize,
    in_limits: bool,
    /// The fields given so far, with their lines.
    given: Vec<(&'static str, usize)>,
}

impl BoneDraft {
    /// Notes that `field` is given on `line`; an error if it was before.
    fn give(&mut self, field: &'static str, line: &SourceLine<'_>) -> Result<(), FormatError> {
        if let Some((_, first)) = self.given.iter().find(|(given, _)| *given == field) {
            return Err(line.error(format_args!(
                "'{field}' is given twice in this bone (first on line {first})"
            )));
        }
        self.given.push((field, line.number));
        Ok(())
    }
}

struct Parser<'a> {
    path: &'a Path,
    name: Option<String>,
    units: Units,
    root: Root,
    seen_root: bool,
    bones: Vec<Bone>,
    draft: Option<BoneDraft>,
    hierarchy_open: Option<bool>,
    seen_hierarchy: bool,
    /// Sections and the keys of `:units` and `:root` given so far, with
    /// their lines: each may be given once.
    given: Vec<(String, usize)>,
}

/// Parses ASF text; `path` is used in error messages only.
pub fn parse_asf(path: &Path, text: &str) -> Result<Skeleton, FormatError> {
    read_asf_lines(&mut LineReader::from_text(path, text))
}

/// Parses the ASF text `lines` give, one line at a time.
pub fn read_asf_lines(lines: &mut LineReader<'_>) -> Result<Skeleton, FormatError> {
    let path = &lines.path().to_path_buf();
    let mut parser = Parser {
        path,
        name: None,
        units: Units::default(),
        root: Root::default(),
        seen_root: false,
        bones: vec![root_bone(&Root::default())],
        draft: None,
        hierarchy_open: None,
        seen_hierarchy: false,
        given: Vec::new(),
    };
    let mut section = Section::Preamble;
    let mut last_line = 0;
    while let Some(line) = lines.next_content_line()? {
        last_line = line.number;
        if line.text.starts_with(':') {
            parser.close_section(section, &line)?;
            section = parser.open_section(&line)?;
            continue;
        }
        match section {
            Section::Preamble | Section::SingleLine => {
                return Err(line.error(format_args!(
                    "expected a section keyword ({SECTIONS}), found '{}'",
                    quote(line.text)
                )));
            }
            Section::Documentation => {}
            Section::Units => parser.units_line(&line)?,
            Section::Root => parser.root_line(&line)?,
            Section::BoneData => parser.bone_line(&line)?,
            Section::Hierarchy => parser.hierarchy_line(&line)?,
        }
    }
    let end = SourceLine {
        path,
        number: last_line.max(1),
        text: "",
    };
    parser.close_section(section, &end)?;
    parser.finish()
}

fn root_bone(root: &Root) -> Bone {
    Bone {
        name: "root".to_string(),
        id: None,
        direction: DVec3::ZERO,
        length: 0.0,
        axis: root.orientation,
        axis_order: root.axis_order,
        dofs: Dof::ALL.to_vec(),
        limits: Vec::new(),
        parent: None,
        children: Vec::new(),
        rotation_order: AxisOrder::XYZ,
        offset: DVec3::ZERO,
        channels: Vec::new(),
    }
}

fn expect_values<'t>(
    line: &SourceLine<'_>,
    tokens: &'t [&'t str],
    count: usize,
    what: &str,
) -> Result<&'t [&'t str], FormatError> {
    if tokens.len() == count + 1 {
        Ok(&tokens[1..])
    } else {
        Err(line.error(format_args!(
            "'{}' needs {count} {what}, found {}",
            tokens[0],
            tokens.len() - 1
        )))
    }
}

/// The largest distance (ASF length units) a skeleton may state: far more
/// than any capture volume, far less than what overflows when squared.
pub const LARGEST_DISTANCE: f64 = 1e6;
/// The largest angle (degrees) a skeleton may state: ten turns.
pub const LARGEST_ANGLE: f64 = 3600.0;

/// A number of this line within ±`largest`; `what` names it in the error.
fn plausible(
    line: &SourceLine<'_>,
    token: &str,
    what: impl std::fmt::Display,
    largest: f64,
) -> Result<f64, FormatError> {
    let value = line.number(token, &what)?;
    if value.abs() > largest {
        return Err(line.error(format_args!(
            "{what} must be within ±{largest}, found '{token}'"
        )));
    }
    Ok(value)
}

/// Three numbers, each within ±`largest`.
fn vector(line: &SourceLine<'_>, tokens: &[&str], largest: f64) -> Result<DVec3, FormatError> {
    let values = expect_values(line, tokens, 3, "numbers")?;
    let mut v = [0.0; 3];
    for (slot, (index, token)) in v.iter_mut().zip(values.iter().enumerate()) {
        let what = format!("'{}' value {}", tokens[0], index + 1);
        *slot = plausible(line, token, what, largest)?;
    }
    Ok(DVec3::from_array(v))
}

fn axis_order(line: &SourceLine<'_>, token: &str) -> Result<AxisOrder, FormatError> {
    AxisOrder::parse(token).ok_or_else(|| {
        line.error(format_args!(
            "expected an axis order such as XYZ (each of X, Y, Z once), found '{token}'"
        ))
    })
}

impl Parser<'_> {
    /// Notes that `key` (a section, or a key of `section`) is given on
    /// `line`; an error naming both lines if it was given before.
    fn give(&mut self, key: &str, section: &str, line: &SourceLine<'_>) -> Result<(), FormatError> {
        let full = format!("{section} {key}");
        if let Some((_, first)) = self.given.iter().find(|(given, _)| *given == full) {
            let place = match section {
                "" => String::new(),
                _ => format!(" in {section}"),
            };
            return Err(line.error(format_args!(
                "'{}' is given twice{place}: on line {first} and on line {}",
                quote(key),
                line.number
            )));
        }
        self.given.push((full, line.number));
        Ok(())
    }

    fn open_section(&mut self, line: &SourceLine<'_>) -> Result<Section, FormatError> {
        let mut tokens = line.text.split_whitespace();
        let keyword = tokens.next().unwrap_or("");
        let known = [
            ":version",
            ":name",
            ":units",
            ":documentation",
            ":root",
            ":bonedata",
            ":hierarchy",
        ];
        let lower = keyword.to_ascii_lowercase();
        if known.contains(&lower.as_str()) {
            self.give(&lower, "", line)?;
        }
        let rest: Vec<&str> = tokens.collect();
        let section = match keyword.to_ascii_lowercase().as_str() {
            ":version" => Section::SingleLine,
            ":name" => {
                self.name = (!rest.is_empty()).then(|| rest.join(" "));
                Section::SingleLine
            }
            ":units" => Section::Units,
            ":documentation" => Section::Documentation,
            ":root" => {
                self.seen_root = true;
                Section::Root
            }
            ":bonedata" => Section::BoneData,
            ":hierarchy" => {
                self.seen_hierarchy = true;
                Section::Hierarchy
            }
            _ => {
                return Err(line.error(format_args!(
                    "unknown section '{}' (expected {SECTIONS})",
                    quote(keyword)
                )));
            }
        };
        if section != Section::SingleLine && section != Section::Documentation && !rest.is_empty() {
            return Err(line.error(format_args!(
                "'{keyword}' takes nothing on its line, found '{}'",
                quote(&rest.join(" "))
            )));
        }
        Ok(section)
    }

    /// Checks that a section did not end half-way (a bone or the hierarchy
    /// still open) when the next section or the end of the file arrives.
    fn close_section(&mut self, section: Section, at: &SourceLine<'_>) -> Result<(), FormatError> {
        match section {
            Section::BoneData => {
                if let Some(draft) = &self.draft {
                    let name = draft.name.as_deref().unwrap_or("?");
                    return Err(at.error(format_args!(
                        "bone '{name}' (begun on line {}) has no 'end'",
                        draft.begin_line
                    )));
                }
            }
            Section::Hierarchy if self.hierarchy_open != Some(false) => {
                return Err(at.error(":hierarchy needs 'begin' ... 'end'; the 'end' is missing"));
            }
            Section::Root => {
                // Keep the root bone in step with the :root section.
                let order = self.root.axis_order;
                let orientation = self.root.orientation;
                let root = &mut self.bones[ROOT];
                root.axis_order = order;
                root.axis = orientation;
            }
            _ => {}
        }
        Ok(())
    }

    fn units_line(&mut self, line: &SourceLine<'_>) -> Result<(), FormatError> {
        let tokens: Vec<&str> = line.text.split_whitespace().collect();
        if matches!(tokens[0], "mass" | "length" | "angle") {
            self.give(tokens[0], ":units", line)?;
        }
        match tokens[0] {
            "mass" | "length" => {
                let value = expect_values(line, &tokens, 1, "number")?;
                let value = line.number(value[0], format_args!("units '{}'", tokens[0]))?;
                if value <= 0.0 {
                    return Err(line.error(format_args!(
                        "units '{}' must be positive, found {value}",
                        tokens[0]
                    )));
                }
                if !(LEAST_UNIT..=1.0 / LEAST_UNIT).contains(&value) {
                    return Err(line.error(format_args!(
                        "units '{}' must be between {LEAST_UNIT} and {}, found {value}",
                        tokens[0],
                        1.0 / LEAST_UNIT
                    )));
                }
                if tokens[0] == "mass" {
                    self.units.mass = value;
                } else {
                    self.units.length = value;
                }
            }
            "angle" => {
                let value = expect_values(line, &tokens, 1, "word")?;
                if !value[0].eq_ignore_ascii_case("deg") {
                    return Err(line.error(format_args!(
                        "angle unit '{}' is not supported (expected deg)",
                        value[0]
                    )));
                }
            }
            other => {
                return Err(line.error(format_args!(
                    "unknown unit '{}' (expected mass, length or angle)",
                    quote(other)
                )));
            }
        }
        Ok(())
    }

    fn root_line(&mut self, line: &SourceLine<'_>) -> Result<(), FormatError> {
        let tokens: Vec<&str> = line.text.split_whitespace().collect();
        if matches!(tokens[0], "order" | "axis" | "position" | "orientation") {
            self.give(tokens[0], ":root", line)?;
        }
        match tokens[0] {
            "order" => {
                let names = expect_values(line, &tokens, 6, "channels")?;
                let mut order = Root::default().order;
                for (slot, name) in order.iter_mut().zip(names) {
                    *slot = match name.to_ascii_uppercase().as_str() {
                        "TX" => RootChannel::Tx,
                        "TY" => RootChannel::Ty,
                        "TZ" => RootChannel::Tz,
                        "RX" => RootChannel::Rx,
                        "RY" => RootChannel::Ry,
                        "RZ" => RootChannel::Rz,
                        _ => {
                            return Err(line.error(format_args!(
                                "root order lists TX, TY, TZ, RX, RY, RZ; found '{}'",
                                quote(name)
                            )));
                        }
                    };
                }
                for (index, channel) in order.iter().enumerate() {
                    if order[..index].contains(channel) {
                        return Err(
                            line.error(format_args!("root order names '{}' twice", names[index]))
                        );
                    }
                }
                self.root.order = order;
            }
            "axis" => {
                let value = expect_values(line, &tokens, 1, "axis order")?;
                self.root.axis_order = axis_order(line, value[0])?;
            }
            "position" => self.root.position = vector(line, &tokens, LARGEST_DISTANCE)?,
            "orientation" => self.root.orientation = vector(line, &tokens, LARGEST_ANGLE)?,
            other => {
                return Err(line.error(format_args!(
                    "unknown root field '{}' (expected order, axis, position or orientation)",
                    quote(other)
                )));
            }
        }
        Ok(())
    }

    fn bone_line(&mut self, line: &SourceLine<'_>) -> Result<(), FormatError> {
        let tokens: Vec<&str> = line.text.split_whitespace().collect();
        let Some(draft) = self.draft.as_mut() else {
            if tokens == ["begin"] {
                self.draft = Some(BoneDraft {
                    begin_line: line.number,
                    ..BoneDraft::default()
                });
                return Ok(());
            }
            return Err(line.error(format_args!(
                "expected 'begin' to start a bone, found '{}'",
                quote(line.text)
            )));
        };
        if draft.in_limits && line.text.starts_with('(') {
            return limit_tokens(line, line.text, draft);
        }
        if draft.in_limits {
            finish_limits(line, draft)?;
        }
        if let Some(field) = BONE_KEYS.iter().find(|field| **field == tokens[0]) {
            draft.give(field, line)?;
        }
        match tokens[0] {
            "begin" => {
                return Err(line.error(format_args!(
                    "'begin' inside a bone (the bone begun on line {} has no 'end')",
                    draft.begin_line
                )));
            }
            "id" => {
                let value = expect_values(line, &tokens, 1, "number")?;
                let id = value[0].parse::<i64>().map_err(|_| {
                    line.error(format_args!(
                        "bone id must be a whole number, found '{}'",
                        value[0]
                    ))
                })?;
                draft.id = Some(id);
            }
            "name" => {
                let value = expect_values(line, &tokens, 1, "word")?;
                draft.name = Some(value[0].to_string());
            }
            "direction" => {
                let direction = vector(line, &tokens, LARGEST_DISTANCE)?;
                if direction == DVec3::ZERO {
                    return Err(line.error("a bone's direction must not be 0 0 0"));
                }
                draft.direction = Some(direction);
            }
            "length" => {
                let value = expect_values(line, &tokens, 1, "number")?;
                let length = plausible(line, value[0], "bone length", LARGEST_DISTANCE)?;
                if length < 0.0 {
                    return Err(line.error(format_args!(
                        "bone length must not be negative, found {length}"
                    )));
                }
                draft.length = Some(length);
            }
            "axis" => {
                let values = expect_values(line, &tokens, 4, "values (three angles and an order)")?;
                let angles = vector(line, &tokens[..4], LARGEST_ANGLE)?;
                draft.axis = Some((angles, axis_order(line, values[3])?));
            }
            "dof" => draft.dofs = dof_list(line, &tokens)?,
            "limits" => {
                draft.in_limits = true;
                let rest = line.text["limits".len()..].trim_start();
                if !rest.is_empty() {
                    return limit_tokens(line, rest, draft);
                }
            }
            "end" => {
                if tokens.len() != 1 {
                    return Err(line.error("'end' takes nothing on its line"));
                }
                let draft = self.draft.take().expect("a bone is open");
                let bone = self.finish_bone(line, draft)?;
                self.bones.push(bone);
            }
            other => {
                return Err(line.error(format_args!(
                    "unknown bone field '{}' (expected {BONE_FIELDS})",
                    quote(other)
                )));
            }
        }
        Ok(())
    }

    fn finish_bone(&self, line: &SourceLine<'_>, draft: BoneDraft) -> Result<Bone, FormatError> {
        let begin = draft.begin_line;
        let Some(name) = draft.name else {
            return Err(line.error(format_args!("the bone begun on line {begin} has no 'name'")));
        };
        let missing = |field: &str| {
            line.error(format_args!(
                "bone '{name}' (begun on line {begin}) has no '{field}'"
            ))
        };
        let direction = draft.direction.ok_or_else(|| missing("direction"))?;
        let length = draft.length.ok_or_else(|| missing("length"))?;
        let (axis, axis_order) = draft.axis.ok_or_else(|| missing("axis"))?;
        if name == "root" {
            return Err(
                line.error("a bone may not be named 'root' (the root is declared by :root)")
            );
        }
        if self.bones.iter().any(|bone| bone.name == name) {
            return Err(line.error(format_args!("bone '{name}' is declared twice")));
        }
        if !draft.limits.is_empty() && draft.limits.len() != draft.dofs.len() {
            return Err(line.error(format_args!(
                "bone '{name}' has {} dofs but {} limits",
                draft.dofs.len(),
                draft.limits.len()
            )));
        }
        Ok(Bone {
            name,
            id: draft.id,
            direction,
            length,
            axis,
            axis_order,
            dofs: draft.dofs,
            limits: draft.limits,
            parent: None,
            children: Vec::new(),
            rotation_order: AxisOrder::XYZ,
            offset: DVec3::ZERO,
            channels: Vec::new(),
        })
    }

    fn hierarchy_line(&mut self, line: &SourceLine<'_>) -> Result<(), FormatError> {
        match (self.hierarchy_open, line.text) {
            (None, "begin") => {
                self.hierarchy_open = Some(true);
                return Ok(());
            }
            (None, _) => {
                return Err(line.error(format_args!(
                    "expected 'begin' to open :hierarchy, found '{}'",
                    quote(line.text)
                )));
            }
            (Some(true), "end") => {
                self.hierarchy_open = Some(false);
                return Ok(());
            }
            (Some(false), _) => {
                return Err(line.error(format_args!(
                    "expected a section keyword after the hierarchy's 'end', found '{}'",
                    quote(line.text)
                )));
            }
            (Some(true), _) => {}
        }
        let mut names = line.text.split_whitespace();
        let parent_name = names.next().expect("content lines are not empty");
        let parent = self.known_bone(line, parent_name)?;
        let mut any_child = false;
        for child_name in names {
            any_child = true;
            let child = self.known_bone(line, child_name)?;
            if child == ROOT {
                return Err(line.error("'root' cannot be a child"));
            }
            if let Some(existing) = self.bones[child].parent {
                return Err(line.error(format_args!(
                    "bone '{child_name}' already has parent '{}'",
                    self.bones[existing].name
                )));
            }
            if child == parent {
                return Err(line.error(format_args!("bone '{child_name}' cannot be its own child")));
            }
            self.bones[child].parent = Some(parent);
            self.bones[parent].children.push(child);
        }
        if !any_child {
            return Err(line.error(format_args!(
                "hierarchy line for '{parent_name}' lists no children"
            )));
        }
        Ok(())
    }

    fn known_bone(&self, line: &SourceLine<'_>, name: &str) -> Result<usize, FormatError> {
        self.bones
            .iter()
            .position(|bone| bone.name == name)
            .ok_or_else(|| {
                line.error(format_args!(
                    "unknown bone '{}' in :hierarchy (not declared in :bonedata)",
                    quote(name)
                ))
            })
    }

    fn finish(mut self) -> Result<Skeleton, FormatError> {
        let file_error = |message: String| FormatError::File {
            path: self.path.to_path_buf(),
            message,
        };
        if !self.seen_root {
            return Err(file_error("no :root section".to_string()));
        }
        if self.bones.len() > 1 && !self.seen_hierarchy {
            return Err(file_error("no :hierarchy section".to_string()));
        }
        let orphans: Vec<&str> = self.bones[1..]
            .iter()
            .filter(|bone| bone.parent.is_none())
            .map(|bone| bone.name.as_str())
            .collect();
        if !orphans.is_empty() {
            return Err(file_error(format!(
                "bones not attached by :hierarchy: {}",
                orphans.join(", ")
            )));
        }
        for index in 1..self.bones.len() {
            if let Some(parent) = self.bones[index].parent {
                let parent = &self.bones[parent];
                self.bones[index].offset = parent.direction * parent.length;
            }
        }
        let skeleton = Skeleton::from_bones(self.name, self.units, self.root, self.bones);
        if skeleton.parents_first().len() != skeleton.bone_count() {
            let reached = skeleton.parents_first();
            let cut_off: Vec<&str> = (0..skeleton.bone_count())
                .filter(|index| !reached.contains(index))
                .map(|index| skeleton.bone(index).name.as_str())
                .collect();
            return Err(file_error(format!(
                ":hierarchy has a cycle; not reachable from root: {}",
                cut_off.join(", ")
            )));
        }
        Ok(skeleton)
    }
}

/// Reads `(min max)` pairs from `text` (part of a `limits` line or a
/// continuation line) into the draft.
/// A bone's `dof` line: at least one of rx, ry, rz, none twice.
fn dof_list(line: &SourceLine<'_>, tokens: &[&str]) -> Result<Vec<Dof>, FormatError> {
    if tokens.len() == 1 {
        return Err(line.error("'dof' needs at least one of rx, ry, rz"));
    }
    let mut dofs = Vec::new();
    for name in &tokens[1..] {
        let dof = match name.to_ascii_lowercase().as_str() {
            "rx" => Dof::Rx,
            "ry" => Dof::Ry,
            "rz" => Dof::Rz,
            _ => {
                return Err(line.error(format_args!(
                    "dof '{}' is not supported (expected rx, ry or rz)",
                    quote(name)
                )));
            }
        };
        if dofs.contains(&dof) {
            return Err(line.error(format_args!("dof '{name}' is listed twice")));
        }
        dofs.push(dof);
    }
    Ok(dofs)
}

fn limit_tokens(
    line: &SourceLine<'_>,
    text: &str,
    draft: &mut BoneDraft,
) -> Result<(), FormatError> {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    for token in spaced.split_whitespace() {
        match token {
            "(" if draft.pending_limit.is_empty() => {
                draft.pending_limit.push(f64::NAN);
                draft.pending_limit_line = line.number;
            }
            ")" if draft.pending_limit.len() == 3 => {
                let (min, max) = (draft.pending_limit[1], draft.pending_limit[2]);
                if min > max {
                    return Err(line.error(format_args!(
                        "limit ({min} {max}) runs backwards: the smaller number comes first"
                    )));
                }
                draft.limits.push((min, max));
                draft.pending_limit.clear();
            }
            "(" | ")" => {
                return Err(line.error("limits must be written as (min max) pairs"));
            }
            number if !draft.pending_limit.is_empty() && draft.pending_limit.len() < 3 => {
                let value = plausible(line, number, "limit", LARGEST_ANGLE)?;
                draft.pending_limit.push(value);
            }
            other => {
                return Err(line.error(format_args!(
                    "limits must be written as (min max) pairs, found '{}'",
                    quote(other)
                )));
            }
        }
    }
    Ok(())
}

fn finish_limits(line: &SourceLine<'_>, draft: &mut BoneDraft) -> Result<(), FormatError> {
    draft.in_limits = false;
    if draft.pending_limit.is_empty() {
        Ok(())
    } else {
        let begun = SourceLine {
            number: draft.pending_limit_line,
            ..*line
        };
        Err(begun.error("a '(min max)' limit pair is not closed"))
    }
}
