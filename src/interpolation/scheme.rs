//! The scheme registry: every interpolation scheme is declared once, here,
//! with everything the rest of the program asks of it — its name (command
//! line, spec, files), title, the course driver's flags if it has any, how it
//! treats rotations and the root translation, its one-line method, its plot
//! colour. Names are parsed here for clap, serde and `FromStr` alike.
//!
//! Adding a scheme: write its curve type (a [`super::curve::RotationCurve`]
//! or [`super::curve::ChannelCurve`]), then add one entry below.

use std::fmt;
use std::str::FromStr;

use super::curve::{ChannelCurve, ChannelRule, QuaternionRule, RotationRule};
use super::euler::{BezierCurve, LinearCurve};
use super::quaternion::{BezierSlerpCurve, SlerpCurve, SquadCurve};

/// What the registry knows about a scheme.
#[derive(Debug)]
pub struct SchemeInfo {
    /// The name in files, specs and on the command line, e.g. `bezier-slerp`.
    pub name: &'static str,
    /// A human title, e.g. "Bezier SLERP".
    pub title: &'static str,
    /// How it computes a frame, in one line (the report quotes it).
    pub method: &'static str,
    /// The course driver's `<l|b> <e|q>` flags, for the schemes it knows.
    pub course_flags: Option<(&'static str, &'static str)>,
    /// How bone rotations (the root's included) are interpolated.
    pub rotations: RotationRule,
    /// How each root-translation channel is interpolated.
    pub translation: ChannelRule,
    /// The colour of its curves in plots (the Okabe–Ito palette, which
    /// colour-blind readers can tell apart), as RGB.
    pub colour: [u8; 3],
}

/// Declares the [`Scheme`] enum, its list and its registry entries at once.
macro_rules! declare_schemes {
    ($( $(#[$doc:meta])* $variant:ident => $info:expr ),+ $(,)?) => {
        /// An interpolation scheme (see [`SchemeInfo`] for what each one is).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Scheme {
            $( $(#[$doc])* $variant, )+
        }

        impl Scheme {
            /// How many schemes there are.
            pub const COUNT: usize = [$( stringify!($variant) ),+].len();

            /// Every scheme, in the order the report lists them.
            pub const ALL: [Scheme; Scheme::COUNT] = [$( Scheme::$variant ),+];

            /// The scheme's registry entry.
            pub fn info(self) -> &'static SchemeInfo {
                match self {
                    $( Scheme::$variant => {
                        const INFO: SchemeInfo = $info;
                        &INFO
                    } )+
                }
            }
        }
    };
}

declare_schemes! {
    /// Every channel (root translation and each Euler angle) lerped.
    LinearEuler => SchemeInfo {
        name: "linear-euler",
        title: "linear Euler",
        method: "each channel (root translation and every Euler angle) interpolated linearly between keys",
        course_flags: Some(("l", "e")),
        rotations: RotationRule::EulerChannels(ChannelRule::of::<LinearCurve>()),
        translation: ChannelRule::of::<LinearCurve>(),
        colour: [0xE6, 0x9F, 0x00], // orange
    },
    /// Every channel on a cubic Bezier (control points at 1/3).
    BezierEuler => SchemeInfo {
        name: "bezier-euler",
        title: "Bezier Euler",
        method: "each channel on a cubic Bezier curve through the keys, control points at 1/3 towards the reflected neighbours",
        course_flags: Some(("b", "e")),
        rotations: RotationRule::EulerChannels(ChannelRule::of::<BezierCurve>()),
        translation: ChannelRule::of::<BezierCurve>(),
        colour: [0x00, 0x72, 0xB2], // blue
    },
    /// Rotations slerped as quaternions; root translation linear.
    Slerp => SchemeInfo {
        name: "slerp",
        title: "SLERP",
        method: "each bone's rotation slerped as a unit quaternion along the shorter arc; root translation linear",
        course_flags: Some(("l", "q")),
        rotations: RotationRule::Quaternions(QuaternionRule::of::<SlerpCurve>()),
        translation: ChannelRule::of::<LinearCurve>(),
        colour: [0x00, 0x9E, 0x73], // bluish green
    },
    /// Rotations on Shoemake's spherical Bezier; root translation Bezier.
    BezierSlerp => SchemeInfo {
        name: "bezier-slerp",
        title: "Bezier SLERP",
        method: "each bone's rotation on Shoemake's spherical cubic Bezier (De Casteljau with slerps); root translation Bezier",
        course_flags: Some(("b", "q")),
        rotations: RotationRule::Quaternions(QuaternionRule::of::<BezierSlerpCurve>()),
        translation: ChannelRule::of::<BezierCurve>(),
        colour: [0xCC, 0x79, 0xA7], // reddish purple
    },
    /// Rotations by Shoemake's SQUAD; root translation Bezier.
    Squad => SchemeInfo {
        name: "squad",
        title: "SQUAD",
        method: "each bone's rotation by spherical quadrangle interpolation (three slerps per frame, inner points from quaternion logarithms); root translation Bezier",
        course_flags: None,
        rotations: RotationRule::Quaternions(QuaternionRule::of::<SquadCurve>()),
        translation: ChannelRule::of::<BezierCurve>(),
        colour: [0xD5, 0x5E, 0x00], // vermillion
    },
}

impl Scheme {
    /// The scheme's name in files, specs and on the command line.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// A human title, e.g. "Bezier SLERP".
    pub fn title(self) -> &'static str {
        self.info().title
    }

    /// The scheme the course driver's two flags name: `l|b` (linear or
    /// Bezier), `e|q` (Euler or quaternion).
    pub fn from_course_flags(kind: &str, representation: &str) -> Option<Scheme> {
        Scheme::ALL
            .into_iter()
            .find(|scheme| scheme.course_flags() == Some((kind, representation)))
    }

    /// The course driver's flags for this scheme, e.g. `("b", "q")`; `None`
    /// for schemes beyond the course's four.
    pub fn course_flags(self) -> Option<(&'static str, &'static str)> {
        self.info().course_flags
    }

    /// How many keys beyond its own two a segment depends on, each side (0
    /// for the linear schemes, 1 for the Bezier ones and SQUAD): moving a key
    /// changes the segments within this reach of it.
    pub fn reach(self) -> usize {
        self.info()
            .rotations
            .reach()
            .max(self.info().translation.reach)
    }

    /// Whether rotations are interpolated as quaternions.
    pub fn uses_quaternions(self) -> bool {
        matches!(self.info().rotations, RotationRule::Quaternions(_))
    }

    /// The name of the curve its rotations follow ("slerp", "cubic Bezier", …).
    pub fn rotation_curve(self) -> &'static str {
        self.info().rotations.curve()
    }

    /// For an Euler scheme, the quaternion scheme that treats the root
    /// translation the same way (the first in the registry): what changes
    /// when only the rotation representation does.
    pub fn quaternion_counterpart(self) -> Option<Scheme> {
        if self.uses_quaternions() {
            return None;
        }
        Scheme::ALL.into_iter().find(|other| {
            other.uses_quaternions()
                && other.info().translation.curve == self.info().translation.curve
        })
    }

    /// For a smooth scheme, the linear one of the same rotation
    /// representation (linear Euler for Bezier Euler, SLERP for the smooth
    /// quaternion schemes); `None` for the linear schemes themselves.
    pub fn linear_counterpart(self) -> Option<Scheme> {
        if self.info().translation.curve == LinearCurve::NAME {
            return None;
        }
        Scheme::ALL.into_iter().find(|other| {
            other.uses_quaternions() == self.uses_quaternions()
                && other.info().translation.curve == LinearCurve::NAME
        })
    }

    /// The earlier scheme (in registry order) that differs from this one only
    /// in its rotation curve, e.g. Bezier SLERP for SQUAD.
    pub fn rotation_alternative_of(self) -> Option<Scheme> {
        Scheme::ALL
            .into_iter()
            .take_while(|&other| other != self)
            .find(|other| {
                other.uses_quaternions() == self.uses_quaternions()
                    && other.info().translation.curve == self.info().translation.curve
                    && other.rotation_curve() != self.rotation_curve()
            })
    }

    /// Every scheme's name, for messages: "a, b, c or d".
    pub fn names_in_words() -> String {
        let names: Vec<&str> = Scheme::ALL.iter().map(|scheme| scheme.name()).collect();
        match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A scheme name that is not in the registry.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scheme '{0}' (expected {names})", names = Scheme::names_in_words())]
pub struct UnknownScheme(pub String);

impl FromStr for Scheme {
    type Err = UnknownScheme;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Scheme::ALL
            .into_iter()
            .find(|scheme| scheme.name() == text)
            .ok_or_else(|| UnknownScheme(text.to_string()))
    }
}

impl serde::Serialize for Scheme {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Scheme {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl clap::ValueEnum for Scheme {
    fn value_variants<'a>() -> &'a [Self] {
        &Scheme::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.title()))
    }
}
