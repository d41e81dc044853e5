//! The data behind a joint-angle graph: one rotation channel of the input
//! over a frame range and the same channel of each scheme's result, plus the
//! keyframes in the range (each scheme's own: adaptive keys differ by scheme). Computing only; [`crate::plot`] draws it.

use std::ops::RangeInclusive;

use crate::candidate::Candidate;
use crate::interpolation::Keyframes;
use crate::motion::Motion;
use crate::plot::csv_text::csv_text;
use crate::rotation::Axis;

/// One curve's values, one per frame of the range.
#[derive(Clone, Debug, PartialEq)]
pub struct SchemeSeries {
    /// The scheme, or the motion file, this curve shows.
    pub scheme: Candidate,
    pub values: Vec<f64>,
    /// The scheme's keyframes within the range.
    pub keyframes: Vec<usize>,
}

/// Everything a joint-angle graph shows.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphSeries {
    /// The frames of the range, 0-based.
    pub frames: Vec<usize>,
    /// The input's angle (degrees) at each frame, exactly as the AMC gives it.
    pub input: Vec<f64>,
    /// Each scheme's angle at each frame. Quaternion results (and motion
    /// files) are shown as the Euler triple equivalent to the rotation that is nearest the
    /// input's triple at that frame, so curves overlay instead of jumping by
    /// 360° (or to the flipped triple). Euler results are their channel values.
    pub schemes: Vec<SchemeSeries>,
}

/// One scheme's result on its keyframes.
#[derive(Clone, Debug)]
pub struct SchemeResult<'a> {
    pub scheme: Candidate,
    pub motion: &'a Motion,
    pub keys: &'a Keyframes,
}

/// Extracts one rotation channel (`bone`, `axis`) of the input and of each
/// interpolated motion over `frames`.
///
/// # Panics
/// If a motion is shorter than the range or has fewer bones.
pub fn graph_series(
    input: &Motion,
    bone: usize,
    axis: Axis,
    frames: RangeInclusive<usize>,
    results: &[SchemeResult<'_>],
) -> GraphSeries {
    let frame_list: Vec<usize> = frames.clone().collect();
    let input_values = frame_list
        .iter()
        .map(|&frame| input.pose(frame).rotation(bone)[axis.index()])
        .collect();
    let schemes = results
        .iter()
        .map(|result| SchemeSeries {
            scheme: result.scheme.clone(),
            keyframes: result
                .keys
                .frames()
                .iter()
                .copied()
                .filter(|frame| frames.contains(frame))
                .collect(),
            values: frame_list
                .iter()
                .map(|&frame| {
                    let euler = result.motion.pose(frame).rotation(bone);
                    let shown = if result.scheme.shows_nearest_equivalent() {
                        let order = input.layout().joint(bone).order;
                        order.nearest_equivalent(euler, input.pose(frame).rotation(bone))
                    } else {
                        euler
                    };
                    shown[axis.index()]
                })
                .collect(),
        })
        .collect();
    GraphSeries {
        frames: frame_list,
        input: input_values,
        schemes,
    }
}

impl GraphSeries {
    /// The keyframes in the range when every scheme has the same ones (a
    /// uniform schedule), `None` when they differ (adaptive keys).
    pub fn shared_keyframes(&self) -> Option<&[usize]> {
        let (first, rest) = self.schemes.split_first()?;
        rest.iter()
            .all(|series| series.keyframes == first.keyframes)
            .then_some(first.keyframes.as_slice())
    }

    /// The plotted series as CSV: `frame,input,<scheme>,<scheme>…`, one row a
    /// frame, numbers in shortest round-trip form.
    pub fn to_csv(&self) -> String {
        let mut header = vec!["frame", "input"];
        header.extend(self.schemes.iter().map(|series| series.scheme.name()));
        let rows = self.frames.iter().enumerate().map(|(row, frame)| {
            let values = self.schemes.iter().map(|series| series.values[row]);
            let numbers = std::iter::once(self.input[row]).chain(values);
            std::iter::once(frame.to_string())
                .chain(numbers.map(crate::formats::format_number))
                .collect()
        });
        csv_text(&header, rows)
    }
}
