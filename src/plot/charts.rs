//! The report's summary charts, drawn from the error figures with plotters
//! (PNG and SVG, the graphs' fonts and scheme colours, see [`crate::plot`]):
//! joint-position error against N per scheme ([`ErrorGrowth`], log–log), and
//! the joint-angle error of the worst bones per scheme at one N
//! ([`BoneErrors`]). Computing what to draw and drawing it; where the files go
//! is [`crate::layout`]'s.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::ErrorFigures;
use crate::headline::{figures_label, figures_n};
use crate::plot::csv_text::csv_text;
use crate::plot::{
    FONT, Figure, GRAPH_SIZE, LABEL_FONT_SIZE, PlotError, TICK_FONT_SIZE, TITLE_FONT_SIZE,
    candidate_colour, plot_error, png_of, svg_of,
};

/// How many bones the per-bone chart shows (those with the largest error).
pub const BONES_SHOWN: usize = 12;

/// RMS (left) and largest (right) joint-position error against N, one line
/// per scheme, both axes logarithmic: on one motion.
pub struct ErrorGrowth<'a> {
    pub motion: &'a str,
    /// Every scheme's figures on the motion at each N, by increasing N.
    series: Vec<(&'a ErrorFigures, Vec<&'a ErrorFigures>)>,
}

impl<'a> ErrorGrowth<'a> {
    /// The chart of `motion`'s figures over uniform schedules; `None` unless some scheme was
    /// measured at two N or more.
    pub fn of(motion: &'a str, errors: &'a [ErrorFigures]) -> Option<ErrorGrowth<'a>> {
        let mut series: Vec<(&ErrorFigures, Vec<&ErrorFigures>)> = Vec::new();
        let uniform = errors
            .iter()
            .filter(|figures| figures.motion == motion && figures_n(figures).is_some());
        for figures in uniform {
            match series
                .iter_mut()
                .find(|(first, _)| figures_label(first) == figures_label(figures))
            {
                Some((_, members)) => members.push(figures),
                None => series.push((figures, vec![figures])),
            }
        }
        for (_, members) in &mut series {
            members.sort_by_key(|figures| n_of(figures));
        }
        series.sort_by(|(a, _), (b, _)| a.scheme.cmp(&b.scheme));
        series
            .iter()
            .any(|(_, members)| members.len() > 1)
            .then_some(ErrorGrowth { motion, series })
    }

    pub fn png(&self) -> Result<Vec<u8>, PlotError> {
        png_of(self)
    }

    pub fn svg(&self) -> Result<String, PlotError> {
        svg_of(self)
    }

    /// The points as CSV: scheme, N, RMS and largest joint-position error.
    pub fn csv(&self) -> String {
        let header = ["scheme", "n", "position_rms_cm", "position_max_cm"];
        let rows = self.series.iter().flat_map(|(_, members)| members.iter());
        let rows = rows.map(|figures| {
            vec![
                figures_label(figures).to_string(),
                n_of(figures).to_string(),
                figures.joint_position_cm.rms.to_string(),
                figures.joint_position_cm.max.to_string(),
            ]
        });
        csv_text(&header, rows)
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        value: fn(&ErrorFigures) -> f64,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let all = || self.series.iter().flat_map(|(_, members)| members.iter());
        let ns = all().map(|figures| n_of(figures).max(1) as f64);
        let (n_low, n_high) = ns.fold((f64::INFINITY, 0.0f64), |(l, h), n| (l.min(n), h.max(n)));
        let values = all().map(|figures| value(figures).max(1e-3));
        let (v_low, v_high) =
            values.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        let mut context = ChartBuilder::on(area)
            .caption(
                title,
                (FONT, TITLE_FONT_SIZE - 6)
                    .into_font()
                    .style(FontStyle::Bold),
            )
            .margin(24)
            .x_label_area_size(70)
            .y_label_area_size(90)
            .build_cartesian_2d(
                (n_low / 1.2..n_high * 1.2)
                    .log_scale()
                    .with_key_points(self.ns()),
                (v_low / 1.5..v_high * 1.5)
                    .log_scale()
                    .with_key_points(one_two_five(v_low / 1.5, v_high * 1.5)),
            )
            .map_err(plot_error)?;
        context
            .configure_mesh()
            .x_desc("N (frames dropped between keys, log scale)")
            .y_desc("joint-position error (cm, log scale)")
            .axis_desc_style((FONT, LABEL_FONT_SIZE))
            .label_style((FONT, TICK_FONT_SIZE + 4))
            .x_label_formatter(&|n| format!("{n:.0}"))
            .y_label_formatter(&|v| format!("{}", (v * 1000.0).round() / 1000.0))
            .x_max_light_lines(0)
            .y_max_light_lines(0)
            .light_line_style(RGBColor(0xEE, 0xEE, 0xEE))
            .bold_line_style(RGBColor(0xD8, 0xD8, 0xD8))
            .draw()
            .map_err(plot_error)?;
        for (first, members) in &self.series {
            let colour = candidate_colour(&first.scheme);
            let points: Vec<(f64, f64)> = members
                .iter()
                .map(|f| (n_of(f).max(1) as f64, value(f).max(1e-3)))
                .collect();
            let style = colour.stroke_width(3);
            context
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .map_err(plot_error)?
                .label(figures_label(first))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 36, y)], style));
            context
                .draw_series(points.iter().map(|&p| Circle::new(p, 6, colour.filled())))
                .map_err(plot_error)?;
        }
        draw_legend(&mut context, SeriesLabelPosition::UpperLeft)
    }

    /// Every N measured, increasing (the x axis' ticks).
    fn ns(&self) -> Vec<f64> {
        let mut ns: Vec<usize> = self
            .series
            .iter()
            .flat_map(|(_, members)| members.iter().map(|f| n_of(f).max(1)))
            .collect();
        ns.sort_unstable();
        ns.dedup();
        ns.into_iter().map(|n| n as f64).collect()
    }
}

/// Ticks at 1, 2 and 5 times the powers of ten between `low` and `high`.
fn one_two_five(low: f64, high: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powi(low.log10().floor() as i32);
    while decade <= high {
        for factor in [1.0, 2.0, 5.0] {
            let tick = decade * factor;
            if (low..=high).contains(&tick) {
                ticks.push(tick);
            }
        }
        decade *= 10.0;
    }
    ticks
}

impl Figure for ErrorGrowth<'_> {
    fn size(&self) -> (u32, u32) {
        GRAPH_SIZE
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_error)?;
        let (left, right) = root.split_horizontally(GRAPH_SIZE.0 / 2);
        let title = |what: &str| format!("{}: {what} joint-position error against N", self.motion);
        self.panel(&left, &title("RMS"), |f| f.joint_position_cm.rms)?;
        self.panel(&right, &title("largest"), |f| f.joint_position_cm.max)
    }
}

/// RMS joint-angle error of the worst bones (rows), one bar per scheme.
pub struct BoneErrors<'a> {
    pub title: String,
    /// The schemes' figures, in registry order.
    group: Vec<&'a ErrorFigures>,
    /// The bones shown, worst first.
    bones: Vec<String>,
}

impl<'a> BoneErrors<'a> {
    /// The chart of one motion at one N: the [`BONES_SHOWN`] bones whose
    /// largest RMS angle error over the schemes is largest.
    pub fn of(title: String, mut group: Vec<&'a ErrorFigures>) -> Option<BoneErrors<'a>> {
        group.sort_by(|a, b| a.scheme.cmp(&b.scheme));
        let mut worst: Vec<(String, f64)> = Vec::new();
        for figures in &group {
            for bone in &figures.bones {
                match worst.iter_mut().find(|(name, _)| *name == bone.bone) {
                    Some((_, value)) => *value = value.max(bone.rms_degrees),
                    None => worst.push((bone.bone.clone(), bone.rms_degrees)),
                }
            }
        }
        worst.sort_by(|x, y| y.1.total_cmp(&x.1));
        worst.truncate(BONES_SHOWN);
        let bones: Vec<String> = worst.into_iter().map(|(name, _)| name).collect();
        (!bones.is_empty()).then_some(BoneErrors {
            title,
            group,
            bones,
        })
    }

    /// The bones shown, worst first.
    pub fn bones(&self) -> &[String] {
        &self.bones
    }

    fn value(&self, figures: &ErrorFigures, bone: &str) -> f64 {
        figures
            .bones
            .iter()
            .find(|candidate| candidate.bone == bone)
            .map_or(0.0, |candidate| candidate.rms_degrees)
    }

    pub fn png(&self) -> Result<Vec<u8>, PlotError> {
        png_of(self)
    }

    pub fn svg(&self) -> Result<String, PlotError> {
        svg_of(self)
    }

    /// The bars as CSV: bone, then each scheme's RMS joint-angle error.
    pub fn csv(&self) -> String {
        let mut header = vec!["bone"];
        header.extend(self.group.iter().map(|f| figures_label(f)));
        let rows = self.bones.iter().map(|bone| {
            let values = self.group.iter().map(|f| self.value(f, bone).to_string());
            std::iter::once(bone.to_string()).chain(values).collect()
        });
        csv_text(&header, rows)
    }
}

impl Figure for BoneErrors<'_> {
    fn size(&self) -> (u32, u32) {
        GRAPH_SIZE
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_error)?;
        let high = self
            .group
            .iter()
            .flat_map(|f| self.bones.iter().map(|bone| self.value(f, bone)))
            .fold(1e-3f64, f64::max);
        let rows = self.bones.len() as f64;
        let mut context = ChartBuilder::on(root)
            .caption(
                &self.title,
                (FONT, TITLE_FONT_SIZE).into_font().style(FontStyle::Bold),
            )
            .margin(24)
            .x_label_area_size(70)
            .y_label_area_size(150)
            .build_cartesian_2d(0.0..high * 1.08, rows..0.0)
            .map_err(plot_error)?;
        let names = self.bones.clone();
        let bone_label = move |y: &f64| {
            let row = y - 0.5;
            if (row - row.round()).abs() < 1e-6 && row >= 0.0 {
                names.get(row.round() as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        context
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(self.bones.len() * 2 + 1)
            .x_desc("RMS joint-angle error over the interpolated frames (degrees)")
            .axis_desc_style((FONT, LABEL_FONT_SIZE))
            .label_style((FONT, TICK_FONT_SIZE + 4))
            .y_label_formatter(&bone_label)
            .light_line_style(RGBColor(0xEE, 0xEE, 0xEE))
            .bold_line_style(RGBColor(0xD8, 0xD8, 0xD8))
            .draw()
            .map_err(plot_error)?;
        let width = 0.8 / self.group.len().max(1) as f64;
        for (slot, figures) in self.group.iter().enumerate() {
            let colour = candidate_colour(&figures.scheme);
            let bars = self.bones.iter().enumerate().map(|(row, bone)| {
                let top = row as f64 + 0.1 + slot as f64 * width;
                Rectangle::new(
                    [(0.0, top), (self.value(figures, bone), top + width)],
                    colour.filled(),
                )
            });
            context
                .draw_series(bars)
                .map_err(plot_error)?
                .label(figures_label(figures))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 8), (x + 28, y + 8)], colour.filled())
                });
        }
        draw_legend(&mut context, SeriesLabelPosition::LowerRight)
    }
}

/// N of figures the error-growth chart holds (uniform schedules only: see
/// [`ErrorGrowth::of`]).
fn n_of(figures: &ErrorFigures) -> usize {
    figures_n(figures).unwrap_or_default()
}

/// The charts' legend: a framed box at `position`.
fn draw_legend<'a, DB, CT>(
    context: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), PlotError>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    context
        .configure_series_labels()
        .position(position)
        .margin(16)
        .label_font((FONT, LABEL_FONT_SIZE))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(0xBB, 0xBB, 0xBB))
        .draw()
        .map_err(plot_error)
}
