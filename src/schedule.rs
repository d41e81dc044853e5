//! Key schedules as the spec and the report name them: the assignment's
//! uniform keys (a key every N+1 frames from frame 0), or adaptive keys
//! chosen from the error for a budget ([`crate::adaptive`]). A uniform
//! schedule gives the same keys to every scheme; an adaptive one gives each
//! scheme its own, so keys are resolved per scheme ([`Schedule::keys_for`]).

use std::hash::{Hash, Hasher};

use serde::Serialize;

use crate::adaptive::{Budget, SelectionError, select_keys};
use crate::interpolation::{KeyframeError, Keyframes, Scheme};
use crate::motion::Motion;
use crate::skeleton::Skeleton;

/// Which frames are keys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    /// N: every (N+1)-th frame from 0; frames after the last key are copied.
    Uniform(usize),
    /// Chosen from the joint-position error for the scheme.
    Adaptive(Budget),
}

/// Why a schedule gives no keys.
#[derive(Debug, thiserror::Error)]
pub enum ScheduleError {
    #[error(transparent)]
    Uniform(#[from] KeyframeError),
    #[error(transparent)]
    Adaptive(#[from] SelectionError),
}

impl Schedule {
    /// How the report names it: "N = 40", "80 adaptive keys",
    /// "adaptive keys within 2 cm".
    pub fn label(&self) -> String {
        match self {
            Schedule::Uniform(dropped) => format!("N = {dropped}"),
            Schedule::Adaptive(Budget::Keys(count)) => format!("{count} adaptive keys"),
            Schedule::Adaptive(Budget::MaxErrorCm(bound)) => {
                format!("adaptive keys within {bound} cm")
            }
        }
    }

    /// N, for a uniform schedule.
    pub fn uniform_n(&self) -> Option<usize> {
        match self {
            Schedule::Uniform(dropped) => Some(*dropped),
            Schedule::Adaptive(_) => None,
        }
    }

    pub fn is_adaptive(&self) -> bool {
        matches!(self, Schedule::Adaptive(_))
    }

    /// A total order for tables: uniform by N, then adaptive by key count,
    /// then adaptive by error bound.
    pub fn order(&self) -> (u8, f64) {
        match self {
            Schedule::Uniform(dropped) => (0, *dropped as f64),
            Schedule::Adaptive(Budget::Keys(count)) => (1, *count as f64),
            Schedule::Adaptive(Budget::MaxErrorCm(bound)) => (2, *bound),
        }
    }

    /// The keyframes this schedule gives `scheme` on `motion` (adaptive
    /// keys are selected here, which takes up to a second on a long clip).
    pub fn keys_for(
        &self,
        skeleton: &Skeleton,
        motion: &Motion,
        scheme: Scheme,
    ) -> Result<Keyframes, ScheduleError> {
        Ok(match self {
            Schedule::Uniform(dropped) => Keyframes::uniform(motion.frame_count(), *dropped)?,
            Schedule::Adaptive(budget) => select_keys(skeleton, motion, scheme, *budget)?.keys,
        })
    }
}

/// Schedules are equal when their numbers are (bounds compared bit for bit:
/// they come from the same spec text).
impl Eq for Schedule {}

impl Hash for Schedule {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Schedule::Uniform(dropped) => (0u8, *dropped as u64).hash(state),
            Schedule::Adaptive(Budget::Keys(count)) => (1u8, *count as u64).hash(state),
            Schedule::Adaptive(Budget::MaxErrorCm(bound)) => (2u8, bound.to_bits()).hash(state),
        }
    }
}

/// In `summary.json`: `{"n": 40}`, `{"keys": 80}` or `{"max_error_cm": 2.0}`.
impl Serialize for Schedule {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(1))?;
        match self {
            Schedule::Uniform(dropped) => map.serialize_entry("n", dropped)?,
            Schedule::Adaptive(Budget::Keys(count)) => map.serialize_entry("keys", count)?,
            Schedule::Adaptive(Budget::MaxErrorCm(bound)) => {
                map.serialize_entry("max_error_cm", bound)?
            }
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_name_the_schedule() {
        assert_eq!(Schedule::Uniform(40).label(), "N = 40");
        assert_eq!(
            Schedule::Adaptive(Budget::Keys(80)).label(),
            "80 adaptive keys"
        );
        assert_eq!(
            Schedule::Adaptive(Budget::MaxErrorCm(2.0)).label(),
            "adaptive keys within 2 cm"
        );
    }

    #[test]
    fn serializes_as_one_named_number() {
        let json = |schedule: Schedule| serde_json::to_string(&schedule).unwrap();
        assert_eq!(json(Schedule::Uniform(20)), r#"{"n":20}"#);
        assert_eq!(json(Schedule::Adaptive(Budget::Keys(52))), r#"{"keys":52}"#);
        assert_eq!(
            json(Schedule::Adaptive(Budget::MaxErrorCm(2.5))),
            r#"{"max_error_cm":2.5}"#
        );
    }
}
