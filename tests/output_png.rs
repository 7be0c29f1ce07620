//! PNG pictures: the colour map shows each cell's value where the cell is (y up), outlines and
//! arrows land at their positions, and the line plot is a readable PNG.

use depsim::io::{
    plot_field, plot_lines, viridis, Arrow, Colormap, FieldPlot, LinePlot, Outline, Series,
};

#[test]
fn field_picture_puts_values_outlines_and_arrows_where_they_belong() {
    let dir = std::env::temp_dir().join(format!("depsim_output_png_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (nx, ny, w, h) = (30usize, 15usize, 150e-6, 75e-6);
    // f = x/W + 2 y/H at cell centres: distinguishes the axes and their directions.
    let f = |i: usize, j: usize| (i as f64 + 0.5) / nx as f64 + 2.0 * (j as f64 + 0.5) / ny as f64;
    let values: Vec<f64> = (0..nx)
        .flat_map(|i| (0..ny).map(move |j| f(i, j)))
        .collect();
    let (cx, cy, r) = (50e-6, 40e-6, 15e-6);
    let outline = Outline {
        points: (0..200)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 200.0;
                [cx + r * t.cos(), cy + r * t.sin()]
            })
            .collect(),
    };
    let arrow = Arrow {
        at: [110e-6, 20e-6],
        vector: [0.0, 1.0],
    };
    let mut plot = FieldPlot::cells(&values, nx, ny, w, h);
    plot.title = "test";
    plot.label = "f";
    plot.outlines = std::slice::from_ref(&outline);
    plot.arrows = std::slice::from_ref(&arrow);
    plot.arrow_length = 30e-6;
    let path = dir.join("field.png");
    let area = plot_field(&path, &plot).unwrap();
    let img = image::open(&path).unwrap().to_rgb8();
    let (pw, ph) = (
        (area.right - area.left) as f64,
        (area.bottom - area.top) as f64,
    );
    // Map aspect follows the domain (2:1) to within a pixel.
    assert!(
        (pw / ph - 2.0).abs() < 2.0 / ph,
        "map is {pw} x {ph} pixels"
    );
    let to_pixel = |x: f64, y: f64| {
        (
            (area.left as f64 + x / w * pw).floor() as u32,
            (area.bottom as f64 - y / h * ph).floor() as u32,
        )
    };
    let (lo, hi) = (f(0, 0), f(nx - 1, ny - 1));
    for (i, j) in [(0, 0), (29, 0), (0, 14), (29, 14), (20, 3), (3, 10)] {
        let centre = (
            (i as f64 + 0.5) * w / nx as f64,
            (j as f64 + 0.5) * h / ny as f64,
        );
        let (px, py) = to_pixel(centre.0, centre.1);
        let got = img.get_pixel(px, py).0;
        let want = viridis().rgb((f(i, j) - lo) / (hi - lo));
        assert_eq!(got, want, "cell ({i}, {j}) at pixel ({px}, {py})");
    }
    let near = |x: f64, y: f64, colour: &dyn Fn([u8; 3]) -> bool| {
        let (px, py) = to_pixel(x, y);
        (px - 2..=px + 2).any(|a| (py - 2..=py + 2).any(|b| colour(img.get_pixel(a, b).0)))
    };
    let white = |c: [u8; 3]| c == [255, 255, 255];
    let red = |c: [u8; 3]| c[0] > 200 && c[1] < 80 && c[2] < 80;
    for k in 0..8 {
        let t = std::f64::consts::TAU * k as f64 / 8.0;
        assert!(
            near(cx + r * t.cos(), cy + r * t.sin(), &white),
            "outline missing at t = {t}"
        );
    }
    assert!(!near(cx, cy, &white), "outline drawn at the centre");
    // The arrow points up (+y) from its foot, 30 µm long.
    assert!(near(110e-6, 35e-6, &red) && near(110e-6, 49e-6, &red));
    assert!(!near(110e-6, 10e-6, &red) && !near(110e-6, 56e-6, &red));

    let pts: Vec<(f64, f64)> = (0..50)
        .map(|k| (k as f64 * 0.1, (k as f64 * 0.1).sin()))
        .collect();
    let series = [Series {
        label: "sin",
        points: &pts,
    }];
    let lines = LinePlot::new("line", "t (s)", "angle from the field (deg)", &series);
    let lpath = dir.join("lines.png");
    plot_lines(&lpath, &lines).unwrap();
    let limg = image::open(&lpath).unwrap().to_rgb8();
    assert_eq!(limg.dimensions(), (800, 600));
    let coloured = limg.pixels().filter(|p| p.0 == [0, 114, 178]).count();
    assert!(
        coloured > 500,
        "the series line is missing ({coloured} pixels)"
    );
    // The rotated y description is drawn whole: ink near the left edge, none on it.
    let ink = |x: u32| {
        (0..600)
            .filter(|&y| limg.get_pixel(x, y).0[0] < 128)
            .count()
    };
    assert_eq!(ink(0) + ink(1), 0, "y label clipped at the left edge");
    assert!((2..45).map(ink).sum::<usize>() > 100, "y label missing");
    let _ = std::fs::remove_dir_all(&dir);
}
