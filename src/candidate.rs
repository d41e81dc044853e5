//! What a graph curve, a video's green skeleton or a row of error figures
//! shows: a built-in scheme's result, or a motion file someone else
//! interpolated (a student's own `interpolate` output, another tool's),
//! read on the motion's skeleton and measured the same way. The spec writes
//! a file as `{ file = "mine.amc", label = "mine" }` wherever a scheme name
//! goes.

use std::fmt;

use serde::Serialize;
use serde::ser::SerializeMap;

use crate::interpolation::Scheme;

/// A scheme, or an interpolated motion from a file.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Candidate {
    Scheme(Scheme),
    File(FileCandidate),
}

/// A motion file standing in for a scheme's result.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileCandidate {
    /// What the report calls it (CSV column, legend, tables).
    pub label: String,
    /// The file as the spec names it (relative to the data folder).
    pub file: String,
    /// Which of the spec's file candidates it is (0, 1, …): picks its colour.
    pub slot: usize,
}

/// Plot colours of file candidates, in turn: the Okabe–Ito colours the
/// schemes leave (sky blue, yellow is too faint on white, so then two
/// darker ones).
const FILE_COLOURS: [[u8; 3]; 3] = [[0x56, 0xB4, 0xE9], [0x6A, 0x3D, 0x9A], [0x8C, 0x56, 0x4B]];

impl Candidate {
    /// The scheme, for a built-in scheme.
    pub fn scheme(&self) -> Option<Scheme> {
        match self {
            Candidate::Scheme(scheme) => Some(*scheme),
            Candidate::File(_) => None,
        }
    }

    /// A short name (CSV column, table cell): the scheme's name or the label.
    pub fn name(&self) -> &str {
        match self {
            Candidate::Scheme(scheme) => scheme.name(),
            Candidate::File(file) => &file.label,
        }
    }

    /// A human title (legends, captions): "Bezier SLERP", "mine".
    pub fn title(&self) -> &str {
        match self {
            Candidate::Scheme(scheme) => scheme.title(),
            Candidate::File(file) => &file.label,
        }
    }

    /// How its frames were made, in one line.
    pub fn method(&self) -> String {
        match self {
            Candidate::Scheme(scheme) => scheme.info().method.to_string(),
            Candidate::File(file) => format!("read from {}", file.file),
        }
    }

    /// Its plot colour, as RGB.
    pub fn colour(&self) -> [u8; 3] {
        match self {
            Candidate::Scheme(scheme) => scheme.info().colour,
            Candidate::File(file) => FILE_COLOURS[file.slot % FILE_COLOURS.len()],
        }
    }

    /// Whether its Euler triples may be any equivalent of the rotation
    /// (quaternion schemes, and files, whose writer is unknown), so a plot
    /// shows the equivalent triple nearest the input's.
    pub fn shows_nearest_equivalent(&self) -> bool {
        match self {
            Candidate::Scheme(scheme) => scheme.uses_quaternions(),
            Candidate::File(_) => true,
        }
    }
}

impl From<Scheme> for Candidate {
    fn from(scheme: Scheme) -> Candidate {
        Candidate::Scheme(scheme)
    }
}

impl fmt::Display for Candidate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// In `summary.json`, flattened into its record: `"scheme"` (the scheme's
/// name, or null for a file), `"label"` (the scheme's name or the file's
/// label) and `"file"` (null for a scheme).
impl Serialize for Candidate {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(3))?;
        match self {
            Candidate::Scheme(scheme) => {
                map.serialize_entry("scheme", scheme.name())?;
                map.serialize_entry("label", scheme.name())?;
                map.serialize_entry("file", &None::<String>)?;
            }
            Candidate::File(file) => {
                map.serialize_entry("scheme", &None::<String>)?;
                map.serialize_entry("label", &file.label)?;
                map.serialize_entry("file", &file.file)?;
            }
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_named_by_its_label_and_serialized_with_its_path() {
        let file = Candidate::File(FileCandidate {
            label: "mine".to_string(),
            file: "mine.amc".to_string(),
            slot: 0,
        });
        assert_eq!(file.name(), "mine");
        assert_eq!(file.scheme(), None);
        assert_eq!(
            serde_json::to_string(&file).unwrap(),
            r#"{"scheme":null,"label":"mine","file":"mine.amc"}"#
        );
        let scheme = Candidate::from(Scheme::Slerp);
        assert_eq!(
            serde_json::to_string(&scheme).unwrap(),
            r#"{"scheme":"slerp","label":"slerp","file":null}"#
        );
    }
}
