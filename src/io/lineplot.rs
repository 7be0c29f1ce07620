//! PNG line plots: time series (pair angle against time) and trajectories (x against y).
//!
//! Each series is a polyline in data units with a legend entry; axes cover all points with a
//! 5% margin. `equal_aspect` keeps one data unit the same length on both axes (for
//! trajectories, so circles stay circles).

use super::error::OutputError;
use super::figure::{ensure_font, tick};
use plotters::prelude::*;
use std::path::Path;

/// One labelled polyline.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
}

#[derive(Debug, Clone)]
pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series<'a>],
    /// Same scale on both axes (trajectories).
    pub equal_aspect: bool,
    /// Fixed axis ranges; `None`: fitted to the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub pixels: (u32, u32),
}

impl<'a> LinePlot<'a> {
    pub fn new(
        title: &'a str,
        x_label: &'a str,
        y_label: &'a str,
        series: &'a [Series<'a>],
    ) -> Self {
        Self {
            title,
            x_label,
            y_label,
            series,
            equal_aspect: false,
            x_range: None,
            y_range: None,
            pixels: (800, 600),
        }
    }
}

/// Colour-blind-friendly qualitative palette (Okabe & Ito 2008).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];

fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-300)
    };
    Some((lo - pad, hi + pad))
}

/// A tick at zero computed by stepping from the axis start carries round-off ("2.2e-16"):
/// values below 1e-9 of the axis span are labelled 0.
fn axis_tick(v: f64, range: (f64, f64)) -> String {
    if v.abs() <= 1e-9 * (range.1 - range.0).abs() {
        "0".into()
    } else {
        tick(v)
    }
}

/// Pixels left of the y label area (see [`plot_lines`]).
const LEFT_MARGIN: u32 = 12;

/// Draws `plot` into the PNG file `path`.
pub fn plot_lines(path: &Path, plot: &LinePlot) -> Result<(), OutputError> {
    let err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    ensure_font().map_err(err)?;
    let all = || plot.series.iter().flat_map(|s| s.points.iter());
    let xr = plot.x_range.or_else(|| span(all().map(|p| p.0)));
    let yr = plot.y_range.or_else(|| span(all().map(|p| p.1)));
    let (Some(mut xr), Some(mut yr)) = (xr, yr) else {
        return Err(err("no finite points to plot".into()));
    };
    let (w, h) = plot.pixels;
    let (left, right, top, bottom) = (90.0, 30.0, 50.0, 60.0);
    if plot.equal_aspect {
        // Widen the narrower range so both axes have the same units per pixel.
        let (pw, ph) = (w as f64 - left - right, h as f64 - top - bottom);
        let (sx, sy) = ((xr.1 - xr.0) / pw, (yr.1 - yr.0) / ph);
        let s = sx.max(sy);
        let grow = |r: (f64, f64), n: f64| {
            let c = 0.5 * (r.0 + r.1);
            (c - 0.5 * s * n, c + 0.5 * s * n)
        };
        xr = grow(xr, pw);
        yr = grow(yr, ph);
    }
    let e = |x: &dyn std::fmt::Display| err(x.to_string());
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(plot.title, ("sans-serif", 22))
        .margin_right(right as u32)
        .margin_top(10)
        // The rotated y description is drawn at the label area's outer edge: without a
        // margin its glyphs' tops fall outside the image.
        .margin_left(LEFT_MARGIN)
        .x_label_area_size(bottom as u32)
        .y_label_area_size(left as u32 - LEFT_MARGIN)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| axis_tick(*v, xr))
        .y_label_formatter(&|v| axis_tick(*v, yr))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, s) in plot.series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                s.points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite()),
                colour.stroke_width(2),
            ))
            .map_err(|x| e(&x))?
            .label(s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    if plot.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
