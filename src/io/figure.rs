//! PNG picture of a scalar field over the domain, like a DEP paper's field figures: a viridis
//! colour map of cell values with a colour bar, axes in µm, contour lines of a second cell
//! field (equipotentials), particle outlines and arrows (e.g. Maxwell-stress tractions on
//! boundary markers).
//!
//! Contours are marching squares on the cell centres ([`raster::square_segments`]).
//!
//! ```text
//!   +-----------------------------+  +--+
//!   |  field colour map           |  |  | max
//!   |     ( )  outlines, -> arrows|  |  |
//!   |                             |  |  | min
//!   +-----------------------------+  +--+
//!        x (µm)                      label
//! ```
//!
//! [`plot_field`] draws from whole arrays (cell `(i, j)` at `values[i * ny + j]`); a
//! distributed field is resampled by slab ([`raster`]) and drawn with [`draw_map`]
//! ([`super::plot_cell_field`]). Each pixel shows the cell containing its centre, so cells
//! stay crisp at any resolution.

use super::colormap::{viridis, Colormap};
use super::error::OutputError;
use super::raster::{self, MapFrame, Segment};
use crate::geometry::{Pose, Shape};
use crate::physics::Particle;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A closed curve (a particle boundary), metres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outline {
    pub points: Vec<[f64; 2]>,
}

impl Outline {
    /// `n` points of a placed shape, at equal parameter steps.
    pub fn of_shape(shape: &dyn Shape, pose: &Pose, n: usize) -> Self {
        let n = n.max(3);
        Self {
            points: (0..n)
                .map(|k| pose.to_world(shape.point(std::f64::consts::TAU * k as f64 / n as f64)))
                .collect(),
        }
    }

    /// A particle's boundary (256 points).
    pub fn of_particle(p: &Particle) -> Self {
        Self::of_shape(p.body.shape.as_ref(), &p.body.pose, 256)
    }
}

/// An arrow drawn from `at` along `vector` (any unit: arrows are scaled together).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    pub at: [f64; 2],
    pub vector: [f64; 2],
}

/// What to draw; build with [`FieldPlot::cells`] and adjust the public fields.
#[derive(Debug, Clone)]
pub struct FieldPlot<'a> {
    /// Cell values, `values[i * ny + j]` for cell `(i, j)`.
    pub values: &'a [f64],
    pub nx: usize,
    pub ny: usize,
    /// Domain size, metres.
    pub width: f64,
    pub height: f64,
    pub title: &'a str,
    /// Colour-bar label, e.g. "|E| (V/m)".
    pub label: &'a str,
    pub outlines: &'a [Outline],
    pub arrows: &'a [Arrow],
    /// Cell values (as `values`) whose contour lines are drawn, e.g. the potential.
    pub contour: Option<&'a [f64]>,
    /// Contour levels at equal steps strictly between the contour field's extremes.
    pub contour_levels: usize,
    /// Drawn length of the longest arrow, metres (`0`: 6% of the width shown).
    pub arrow_length: f64,
    /// Colour range; `None`: the data's min and max.
    pub range: Option<(f64, f64)>,
    /// Part of the domain to show, `[x0, x1, y0, y1]` metres; `None`: all of it.
    pub view: Option<[f64; 4]>,
    /// Height of the map in pixels (the width follows the domain's aspect ratio).
    pub map_height: u32,
}

impl Default for FieldPlot<'_> {
    /// No data yet: a style to fill in (see [`super::plot_cell_field`]).
    fn default() -> Self {
        Self::cells(&[], 0, 0, 0.0, 0.0)
    }
}

impl<'a> FieldPlot<'a> {
    pub fn cells(values: &'a [f64], nx: usize, ny: usize, width: f64, height: f64) -> Self {
        Self {
            values,
            nx,
            ny,
            width,
            height,
            title: "",
            label: "",
            outlines: &[],
            arrows: &[],
            contour: None,
            contour_levels: 0,
            arrow_length: 0.0,
            range: None,
            view: None,
            map_height: 640,
        }
    }
}

/// Where the map landed in the picture, in pixels: columns `left..right`, rows `top..bottom`
/// (row 0 at the top). Pixel `(px, py)` shows the point
/// `x = (px - left + 1/2) / (right - left) W`, `y = (bottom - py - 1/2) / (bottom - top) H`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotArea {
    pub left: i32,
    pub right: i32,
    pub top: i32,
    pub bottom: i32,
}

/// Registers the embedded DejaVu Sans once (plotters draws no text without a font).
pub(crate) fn ensure_font() -> Result<(), String> {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = FONT.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("fonts/DejaVuSans.ttf"),
        )
        .is_ok()
    });
    if *ok {
        Ok(())
    } else {
        Err("the embedded font could not be loaded".into())
    }
}

/// Tick label: the shortest decimal of the value rounded to 6 significant digits
/// ("0.5", "120", "2.5e-7").
pub(crate) fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { v.to_string() };
    }
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (1e-3..1e5).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", trim(m.to_string()))
    }
}

/// What the map shows, resampled: the colour range, the map's pixels (RGB, column-major,
/// [`raster::paint`]) and the contour segments inside the view, level by level.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Layers {
    pub range: (f64, f64),
    pub pixels: Vec<u8>,
    pub contours: Vec<Vec<Segment>>,
}

/// Draws `plot` into the PNG file `path`.
pub fn plot_field(path: &Path, plot: &FieldPlot) -> Result<PlotArea, OutputError> {
    let err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    let frame = frame_of(plot).map_err(err)?;
    if plot.values.len() != plot.nx * plot.ny {
        return Err(err(format!(
            "{} values do not fill {} x {} cells",
            plot.values.len(),
            plot.nx,
            plot.ny
        )));
    }
    let (values, ny) = (plot.values, plot.ny);
    let at = |i: usize, j: usize| values[i * ny + j];
    let range = plot
        .range
        .unwrap_or_else(|| raster::finite_extremes(values.iter().copied()));
    let range = raster::colour_range(range);
    let pixels = raster::paint(&frame, 0..frame.w, at, range);
    let contours = match plot.contour {
        Some(c) if c.len() != values.len() => {
            return Err(err(format!(
                "{} contour values for {} cells",
                c.len(),
                values.len()
            )))
        }
        Some(c) => {
            let lv = levels(c, plot.contour_levels);
            let at = |i: usize, j: usize| c[i * ny + j];
            raster::view_contours(&frame, at, 0..plot.nx.saturating_sub(1), &lv)
        }
        None => Vec::new(),
    };
    let layers = Layers {
        range,
        pixels,
        contours,
    };
    draw_map(path, plot, &frame, &layers)
}

/// The pixel frame of `plot`'s map (its sizes and view checked).
pub fn frame_of(plot: &FieldPlot) -> Result<MapFrame, String> {
    MapFrame::new(
        [plot.nx, plot.ny],
        [plot.width, plot.height],
        plot.view,
        plot.map_height,
    )
}

/// Draws the resampled `layers` of the map `frame` with `plot`'s title, label, outlines and
/// arrows (its `values` and `contour` are not read) into the PNG file `path`.
pub fn draw_map(
    path: &Path,
    plot: &FieldPlot,
    frame: &MapFrame,
    layers: &Layers,
) -> Result<PlotArea, OutputError> {
    let err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    if layers.pixels.len() != 3 * frame.w * frame.h {
        return Err(err(format!(
            "{} bytes of pixels for a map of {} x {}",
            layers.pixels.len(),
            frame.w,
            frame.h
        )));
    }
    ensure_font().map_err(err)?;
    let (lo, hi) = layers.range;
    let [vx0, vx1, vy0, vy1] = frame.view;
    let (map_w, map_h) = (frame.w as u32, frame.h as u32);
    let (left, bottom, top, bar) = (100u32, 70u32, 50u32, 150u32);
    let size = (left + map_w + 30 + bar, top + map_h + bottom);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    let e = |x: &dyn std::fmt::Display| err(x.to_string());
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (main, side) = root.split_horizontally(left + map_w + 30);

    // The title is drawn by hand (a caption's height depends on the font), so the plotting
    // area is exactly map_w x map_h and keeps the domain's aspect ratio.
    let title_style =
        TextStyle::from(("sans-serif", 22).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
    root.draw_text(
        plot.title,
        &title_style,
        ((left + map_w / 2) as i32, (top / 2) as i32),
    )
    .map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&main)
        .margin_top(top)
        .margin_left(10)
        .margin_right(30)
        .x_label_area_size(bottom)
        .y_label_area_size(left - 10)
        .build_cartesian_2d(vx0 * 1e6..vx1 * 1e6, vy0 * 1e6..vy1 * 1e6)
        .map_err(|x| e(&x))?;
    // Every pixel of the plotting area, coloured by the cell under its centre.
    let area = chart.plotting_area();
    let (xr, yr) = area.get_pixel_range();
    if (xr.len(), yr.len()) != (frame.w, frame.h) {
        return Err(err(format!(
            "the plotting area is {} x {} pixels, not the map's {} x {}",
            xr.len(),
            yr.len(),
            frame.w,
            frame.h
        )));
    }
    for (k, px) in xr.clone().enumerate() {
        let column = &layers.pixels[3 * k * frame.h..3 * (k + 1) * frame.h];
        for (rgb, py) in column.chunks_exact(3).zip(yr.clone()) {
            main.draw_pixel((px, py), &RGBColor(rgb[0], rgb[1], rgb[2]))
                .map_err(|x| e(&x))?;
        }
    }
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (µm)")
        .y_desc("y (µm)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(|x| e(&x))?;
    let style = RGBColor(255, 255, 255).mix(0.55).stroke_width(1);
    for lines in &layers.contours {
        chart
            .draw_series(lines.iter().map(|[a, b]| {
                PathElement::new(
                    vec![(a[0] * 1e6, a[1] * 1e6), (b[0] * 1e6, b[1] * 1e6)],
                    style,
                )
            }))
            .map_err(|x| e(&x))?;
    }
    for o in plot.outlines {
        let mut pts: Vec<(f64, f64)> = o.points.iter().map(|p| (p[0] * 1e6, p[1] * 1e6)).collect();
        if let Some(&first) = pts.first() {
            pts.push(first);
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts,
                WHITE.stroke_width(2),
            )))
            .map_err(|x| e(&x))?;
    }
    draw_arrows(&mut chart, plot).map_err(|x| e(&x))?;

    // Colour bar, aligned with the map's plotting area, labels on its right.
    let cmap = viridis();
    let mut bar_chart = ChartBuilder::on(&side)
        .margin_top(yr.start.max(0) as u32)
        .margin_bottom(size.1.saturating_sub(yr.end.max(0) as u32))
        .margin_right(5)
        .right_y_label_area_size(bar - 35)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|x| e(&x))?;
    let steps = 256;
    bar_chart
        .draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            let [r, g, bl] = cmap.rgb((a + b) / 2.0);
            Rectangle::new(
                [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                RGBColor(r, g, bl).filled(),
            )
        }))
        .map_err(|x| e(&x))?;
    bar_chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(plot.label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(PlotArea {
        left: xr.start,
        right: xr.end,
        top: yr.start,
        bottom: yr.end,
    })
}

/// `n` levels at equal steps strictly between the finite extremes of `values`.
pub fn levels(values: &[f64], n: usize) -> Vec<f64> {
    raster::levels_between(raster::finite_extremes(values.iter().copied()), n)
}

/// Segments, metres, of the contour `level` of cell values `values[i * ny + j]` on cells of
/// size `[cx, cy]` (cell `(i, j)`'s value at its centre), by marching squares
/// ([`raster::square_segments`] over every square).
#[cfg(test)]
fn contour_segments(
    values: &[f64],
    nx: usize,
    ny: usize,
    cell: [f64; 2],
    level: f64,
) -> Vec<Segment> {
    let at = |i: usize, j: usize| values[i * ny + j];
    raster::square_segments(at, 0..nx.saturating_sub(1), ny, cell, level)
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_arrows(
    chart: &mut Chart,
    plot: &FieldPlot,
) -> Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>> {
    let vmax = plot
        .arrows
        .iter()
        .map(|a| a.vector[0].hypot(a.vector[1]))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    if vmax == 0.0 {
        return Ok(());
    }
    let view_width = plot.view.map_or(plot.width, |v| v[1] - v[0]);
    let length = if plot.arrow_length > 0.0 {
        plot.arrow_length
    } else {
        0.06 * view_width
    };
    let scale = length * 1e6 / vmax;
    let colour = RGBColor(230, 30, 40);
    for a in plot.arrows {
        let (x0, y0) = (a.at[0] * 1e6, a.at[1] * 1e6);
        let (dx, dy) = (a.vector[0] * scale, a.vector[1] * scale);
        let len = dx.hypot(dy);
        if !(len.is_finite() && len > 0.0) {
            continue;
        }
        let (x1, y1) = (x0 + dx, y0 + dy);
        // Head: two strokes at ±25° back from the tip, 30% of the length (at most 3% of W).
        let head = (0.3 * len).min(0.03 * view_width * 1e6);
        let (ux, uy) = (dx / len, dy / len);
        let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
        let wing = |sign: f64| {
            let (rx, ry) = (ux * c - sign * uy * s, sign * ux * s + uy * c);
            (x1 - head * rx, y1 - head * ry)
        };
        let style = colour.stroke_width(2);
        chart.draw_series([
            PathElement::new(vec![(x0, y0), (x1, y1)], style),
            PathElement::new(vec![wing(1.0), (x1, y1), wing(-1.0)], style),
        ])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{contour_segments, levels, tick};

    #[test]
    fn contours_of_a_linear_field_are_its_exact_level_lines() {
        // φ = 2x − y on 40 x 30 cells of 1 x 1 (µm-free units): the line φ = c is
        // y = 2x − c, a straight line of slope 2; every segment end must lie on it.
        let (nx, ny, h) = (40, 30, 1.0);
        let phi = |x: f64, y: f64| 2.0 * x - y;
        let values: Vec<f64> = (0..nx)
            .flat_map(|i| (0..ny).map(move |j| phi((i as f64 + 0.5) * h, (j as f64 + 0.5) * h)))
            .collect();
        for c in [3.3, 20.0, 41.7] {
            let segs = contour_segments(&values, nx, ny, [h, h], c);
            assert!(!segs.is_empty(), "level {c}");
            for s in &segs {
                for p in s {
                    assert!((phi(p[0], p[1]) - c).abs() < 1e-12, "{p:?} off φ = {c}");
                }
            }
            // The pieces cover the line inside the centres' box: total length equals the
            // chord of y = 2x − c clipped to [0.5, 39.5] x [0.5, 29.5].
            let total: f64 = segs
                .iter()
                .map(|[a, b]| (b[0] - a[0]).hypot(b[1] - a[1]))
                .sum();
            let ys = |x: f64| (2.0 * x - c).clamp(0.5, 29.5);
            let (x0, x1) = ((ys(0.5) + c) / 2.0, (ys(39.5) + c) / 2.0);
            let (x0, x1) = (x0.max(0.5), x1.min(39.5));
            let chord = (x1 - x0) * 5f64.sqrt();
            assert!(
                (total - chord).abs() < 1e-9,
                "level {c}: {total} against {chord}"
            );
        }
        // A circle: φ = r², each crossing at distance √c from the centre to interpolation
        // accuracy (the error of a linear fit across a cell of a quadratic, ≤ h²/4 / (2r)).
        let c0 = [20.0, 15.0];
        let r2: Vec<f64> = (0..nx)
            .flat_map(|i| {
                (0..ny).map(move |j| {
                    let (x, y) = ((i as f64 + 0.5) - c0[0], (j as f64 + 0.5) - c0[1]);
                    x * x + y * y
                })
            })
            .collect();
        let segs = contour_segments(&r2, nx, ny, [h, h], 100.0);
        for p in segs.iter().flatten() {
            let r = (p[0] - c0[0]).hypot(p[1] - c0[1]);
            assert!((r - 10.0).abs() <= 0.25 / 20.0 + 1e-12, "r = {r}");
        }
        assert_eq!(levels(&[0.0, 1.0, 4.0], 3), vec![1.0, 2.0, 3.0]);
        assert!(levels(&[2.0; 5], 3).is_empty());
    }

    #[test]
    fn tick_labels_are_short_and_exact_enough() {
        let cases = [
            (0.0, "0"),
            (0.5, "0.5"),
            (1.0, "1"),
            (90.0, "90"),
            (0.30000000000000004, "0.3"),
            (-0.25, "-0.25"),
            (12345.0, "12345"),
            (2.5e-7, "2.5e-7"),
            (1.5e6, "1.5e6"),
        ];
        for (v, want) in cases {
            assert_eq!(tick(v), want, "tick({v})");
        }
    }
}
