//! Drawing charts with plotters: PNG (encoded with the `image` crate) and
//! SVG, with an embedded DejaVu font so no system font library is needed.
//! Plot functions take where/how ([`FigureLayout`]) and what ([`LineChart`]);
//! colours and sizes live here, in one place. The plot layer:
//!
//! - [`series`]: a graph's series (the input's and each scheme's angles);
//! - this module: the joint-angle figure and the keyframe study's figure;
//! - [`writer`]: the one PNG/SVG writer every figure draws through;
//! - [`charts`]: the report's summary charts;
//! - [`csv_text`](mod@csv_text): the one CSV writer.

pub mod charts;
pub mod csv_text;
pub mod series;
pub mod writer;

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::candidate::Candidate;
use crate::interpolation::Scheme;
use crate::schedule::Schedule;
use csv_text::csv_text;
use series::GraphSeries;
pub use writer::{Figure, png_of, svg_of};

/// PNG size of a graph: reads well in a report and on a slide.
pub const GRAPH_SIZE: (u32, u32) = (1600, 900);

/// The input's curve: a neutral dark grey.
pub const INPUT_COLOUR: RGBColor = RGBColor(0x33, 0x33, 0x33);

/// Each scheme's colour (the registry's, from the Okabe–Ito colour-blind-safe
/// palette; the assignment's pairs, graphs 1–4, get clearly different hues).
pub fn scheme_colour(scheme: Scheme) -> RGBColor {
    candidate_colour(&Candidate::Scheme(scheme))
}

/// A scheme's (or a motion file's) plot colour.
pub fn candidate_colour(candidate: &Candidate) -> RGBColor {
    let [red, green, blue] = candidate.colour();
    RGBColor(red, green, blue)
}

pub(crate) const FONT: &str = "sans-serif";
pub(crate) const TITLE_FONT_SIZE: u32 = 34;
pub(crate) const LABEL_FONT_SIZE: u32 = 24;
pub(crate) const TICK_FONT_SIZE: u32 = 20;
const CAPTION_FONT_SIZE: u32 = 20;
const CAPTION_HEIGHT: u32 = 44;

/// A charting failure (plotters' backend errors, as text).
#[derive(Debug, thiserror::Error)]
#[error("drawing a chart failed: {0}")]
pub struct PlotError(String);

pub(crate) fn plot_error(error: impl std::fmt::Display) -> PlotError {
    PlotError(error.to_string())
}

/// Where and how a figure is drawn.
#[derive(Clone, Debug)]
pub struct FigureLayout {
    pub title: String,
    /// A line under the chart (what the marks mean, how values are shown).
    pub caption: String,
    pub x_label: String,
    pub y_label: String,
    pub size: (u32, u32),
}

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub colour: RGBColor,
    pub stroke_width: u32,
    pub points: Vec<(f64, f64)>,
}

/// Point marks drawn over the curves (e.g. keyframes).
#[derive(Clone, Debug)]
pub struct Marks {
    pub label: String,
    pub colour: RGBColor,
    pub points: Vec<(f64, f64)>,
}

/// What a line chart shows.
#[derive(Clone, Debug)]
pub struct LineChart {
    pub curves: Vec<Curve>,
    /// Sets of marks, each with its legend entry.
    pub marks: Vec<Marks>,
}

pub(crate) fn register_fonts() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is valid"));
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans Bold font is valid"));
    });
}

/// The value range all curves and marks span, padded by 5% (1 unit if flat).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), value| {
        (low.min(value), high.max(value))
    });
    if !low.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((high - low) * 0.05).max(1.0);
    (low - pad, high + pad)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    layout: &FigureLayout,
    chart: &LineChart,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_error)?;
    let height = layout.size.1;
    let (plot_area, caption_area) = root.split_vertically(height - CAPTION_HEIGHT);
    let all_points = || {
        chart
            .curves
            .iter()
            .flat_map(|curve| curve.points.iter())
            .chain(chart.marks.iter().flat_map(|marks| marks.points.iter()))
    };
    let (x_low, x_high) = all_points()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), point| {
            (low.min(point.0), high.max(point.0))
        });
    let (x_low, x_high) = if x_low < x_high {
        (x_low, x_high)
    } else {
        (x_low - 1.0, x_low + 1.0)
    };
    let (y_low, y_high) = padded_range(all_points().map(|point| point.1));
    // Whole numbers on the value axis unless the range is small.
    let decimals = if y_high - y_low < 10.0 { 1 } else { 0 };

    let title_size = title_font_size(&plot_area, &layout.title)?;
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .caption(
            &layout.title,
            (FONT, title_size).into_font().style(FontStyle::Bold),
        )
        .margin(24)
        .x_label_area_size(70)
        .y_label_area_size(100);
    let mut context = builder
        .build_cartesian_2d(x_low..x_high, y_low..y_high)
        .map_err(plot_error)?;
    context
        .configure_mesh()
        .x_desc(&layout.x_label)
        .y_desc(&layout.y_label)
        .axis_desc_style((FONT, LABEL_FONT_SIZE))
        .label_style((FONT, TICK_FONT_SIZE))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.decimals$}"))
        .light_line_style(RGBColor(0xEE, 0xEE, 0xEE))
        .bold_line_style(RGBColor(0xD8, 0xD8, 0xD8))
        .draw()
        .map_err(plot_error)?;

    for curve in &chart.curves {
        let style = ShapeStyle {
            color: curve.colour.to_rgba(),
            filled: false,
            stroke_width: curve.stroke_width,
        };
        context
            .draw_series(LineSeries::new(curve.points.iter().copied(), style))
            .map_err(plot_error)?
            .label(&curve.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 36, y)], style));
    }
    for marks in &chart.marks {
        let colour = marks.colour;
        context
            .draw_series(marks.points.iter().map(|&point| {
                EmptyElement::at(point)
                    + Circle::new((0, 0), 7, WHITE.filled())
                    + Circle::new((0, 0), 5, colour.filled())
            }))
            .map_err(plot_error)?
            .label(&marks.label)
            .legend(move |(x, y)| Circle::new((x + 18, y), 5, colour.filled()));
    }
    context
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(16)
        .legend_area_size(44)
        .label_font((FONT, LABEL_FONT_SIZE))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(0xBB, 0xBB, 0xBB))
        .draw()
        .map_err(plot_error)?;

    let caption_style =
        TextStyle::from((FONT, CAPTION_FONT_SIZE).into_font()).color(&RGBColor(0x55, 0x55, 0x55));
    caption_area
        .draw_text(&layout.caption, &caption_style, (24, 6))
        .map_err(plot_error)?;
    Ok(())
}

/// A line chart with its layout: a [`Figure`] for [`png_of`] and [`svg_of`].
pub struct LineFigure<'a> {
    pub layout: &'a FigureLayout,
    pub chart: &'a LineChart,
}

impl Figure for LineFigure<'_> {
    fn size(&self) -> (u32, u32) {
        self.layout.size
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw(root.clone(), self.layout, self.chart)
    }
}

/// Labels of a joint-angle graph.
#[derive(Clone, Debug)]
pub struct GraphLabels<'a> {
    pub motion: &'a str,
    pub joint: &'a str,
    pub axis: &'a str,
    /// The key schedule ("N = 20", "52 adaptive keys").
    pub schedule: &'a Schedule,
    pub title: Option<&'a str>,
}

/// The title's font size: [`TITLE_FONT_SIZE`], or smaller (down to two
/// thirds of it) so that a long title fits the figure's width.
fn title_font_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<u32, PlotError>
where
    DB::ErrorType: 'static,
{
    let room = area.dim_in_pixel().0.saturating_sub(48);
    let smallest = TITLE_FONT_SIZE * 2 / 3;
    for size in (smallest..=TITLE_FONT_SIZE).rev() {
        let font = (FONT, size).into_font().style(FontStyle::Bold);
        let (width, _) = area
            .estimate_text_size(title, &font.into())
            .map_err(plot_error)?;
        if width <= room {
            return Ok(size);
        }
    }
    Ok(smallest)
}

/// A graph's keyframes as marks on the input: one set when every scheme has
/// the same keys, else one set per scheme in its colour.
fn keyframe_marks(series: &GraphSeries, first: usize) -> Vec<Marks> {
    let on_input = |frames: &[usize]| -> Vec<(f64, f64)> {
        frames
            .iter()
            .map(|&frame| (frame as f64, series.input[frame - first]))
            .collect()
    };
    if let Some(frames) = series.shared_keyframes() {
        return vec![Marks {
            label: "keyframe".to_string(),
            colour: INPUT_COLOUR,
            points: on_input(frames),
        }];
    }
    series
        .schemes
        .iter()
        .map(|scheme_series| Marks {
            label: format!("{} keys", scheme_series.scheme.title()),
            colour: candidate_colour(&scheme_series.scheme),
            points: on_input(&scheme_series.keyframes),
        })
        .collect()
}

/// The figure for a joint-angle graph: input and schemes, keyframes marked.
pub fn joint_angle_figure(
    series: &GraphSeries,
    labels: &GraphLabels<'_>,
) -> (FigureLayout, LineChart) {
    let first = series.frames.first().copied().unwrap_or(0);
    let last = series.frames.last().copied().unwrap_or(0);
    let schemes: Vec<&str> = series
        .schemes
        .iter()
        .map(|series| series.scheme.title())
        .collect();
    let title = labels.title.map(str::to_string).unwrap_or_else(|| {
        format!(
            "{} rotation about {}: {} vs input ({}, {}, frames {first}–{last})",
            labels.joint,
            labels.axis.to_uppercase(),
            schemes.join(" vs "),
            labels.schedule.label(),
            labels.motion
        )
    });
    // Text from files (joint names, file names) may hold control
    // characters, which XML forbids: the SVG must stay well-formed.
    let title: String = title.chars().filter(|c| !c.is_control()).collect();
    let quaternion_note = if series
        .schemes
        .iter()
        .any(|series| series.scheme.shows_nearest_equivalent())
    {
        "; quaternion results shown as the equivalent angle nearest the input"
    } else {
        ""
    };
    let keys_note = match labels.schedule {
        Schedule::Uniform(dropped) => format!(
            "Dots: keyframes, one every {} frames from frame 0",
            dropped.saturating_add(1)
        ),
        Schedule::Adaptive(_) => format!(
            "Dots: each scheme's own keyframes, {}, in its colour",
            labels.schedule.label()
        ),
    };
    let caption = format!("{keys_note} (frames are 0-based){quaternion_note}.");
    let points = |values: &[f64]| -> Vec<(f64, f64)> {
        series
            .frames
            .iter()
            .zip(values)
            .map(|(&frame, &value)| (frame as f64, value))
            .collect()
    };
    let mut curves = vec![Curve {
        label: "input".to_string(),
        colour: INPUT_COLOUR,
        stroke_width: 4,
        points: points(&series.input),
    }];
    for scheme_series in &series.schemes {
        curves.push(Curve {
            label: scheme_series.scheme.title().to_string(),
            colour: candidate_colour(&scheme_series.scheme),
            stroke_width: 3,
            points: points(&scheme_series.values),
        });
    }
    let marks = keyframe_marks(series, first);
    let layout = FigureLayout {
        title,
        caption,
        x_label: "frame".to_string(),
        y_label: "angle (degrees)".to_string(),
        size: GRAPH_SIZE,
    };
    (layout, LineChart { curves, marks })
}

/// The rate–distortion figure of a keyframe study: RMS (left) and largest
/// (right) joint-position error against the number of keys; per scheme a
/// thick line for adaptive keys and a thin one for uniform keys.
pub struct RateDistortion<'a> {
    pub title: &'a str,
    pub study: &'a crate::adaptive::StudyResult,
}

impl RateDistortion<'_> {
    fn charts(&self) -> [(FigureLayout, LineChart); 2] {
        use crate::adaptive::{Error, KeyCountResult};
        let half = (GRAPH_SIZE.0 / 2, GRAPH_SIZE.1);
        let chart = |value: fn(&Error) -> f64| {
            let mut schemes: Vec<Scheme> = self.study.points.iter().map(|p| p.scheme).collect();
            schemes.dedup();
            let mut curves = Vec::new();
            for scheme in schemes {
                let points = || self.study.points.iter().filter(move |p| p.scheme == scheme);
                let adaptive = |p: &KeyCountResult| (p.keys as f64, value(&p.adaptive));
                let uniform = |p: &KeyCountResult| (p.uniform_keys as f64, value(&p.uniform));
                // The exact curve where every point is proven optimal.
                let optimal = points().all(|p| p.proof == crate::adaptive::Proof::Optimal);
                let adaptive_kind = match optimal {
                    true => "adaptive (optimal)",
                    false => "adaptive (heuristic)",
                };
                for (kind, width, points) in [
                    (adaptive_kind, 4, points().map(adaptive).collect::<Vec<_>>()),
                    ("uniform", 1, points().map(uniform).collect()),
                ] {
                    curves.push(Curve {
                        label: format!("{} {kind}", scheme.title()),
                        colour: scheme_colour(scheme),
                        stroke_width: width,
                        points,
                    });
                }
            }
            LineChart {
                curves,
                marks: Vec::new(),
            }
        };
        let layout = |title: &str, y_label: &str| FigureLayout {
            title: format!("{}: {title}", self.title),
            caption: "Thick: adaptive keys; thin: uniform keys.".to_string(),
            x_label: "keyframes".to_string(),
            y_label: y_label.to_string(),
            size: half,
        };
        [
            (
                layout("RMS error", "RMS joint-position error (cm)"),
                chart(|e| e.rms_cm),
            ),
            (
                layout("largest error", "largest joint-position error (cm)"),
                chart(|e| e.max_cm),
            ),
        ]
    }

    /// The figure as PNG.
    pub fn png(&self) -> Result<Vec<u8>, PlotError> {
        png_of(self)
    }

    /// The figure as SVG text.
    pub fn svg(&self) -> Result<String, PlotError> {
        svg_of(self)
    }

    /// The points as CSV, one row per scheme and key count.
    pub fn csv(&self) -> String {
        let header = [
            "scheme",
            "adaptive_keys",
            "adaptive_rms_cm",
            "adaptive_max_cm",
            "uniform_n",
            "uniform_keys",
            "uniform_rms_cm",
            "uniform_max_cm",
        ];
        let rows = self.study.points.iter().map(|point| {
            vec![
                point.scheme.to_string(),
                point.keys.to_string(),
                point.adaptive.rms_cm.to_string(),
                point.adaptive.max_cm.to_string(),
                point.uniform_n.to_string(),
                point.uniform_keys.to_string(),
                point.uniform.rms_cm.to_string(),
                point.uniform.max_cm.to_string(),
            ]
        });
        csv_text(&header, rows)
    }
}

impl Figure for RateDistortion<'_> {
    fn size(&self) -> (u32, u32) {
        GRAPH_SIZE
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let (left, right) = root.split_horizontally(GRAPH_SIZE.0 / 2);
        let [(left_layout, left_chart), (right_layout, right_chart)] = self.charts();
        draw(left, &left_layout, &left_chart)?;
        draw(right, &right_layout, &right_chart)
    }
}
