//! Perceptually uniform colour map (viridis) for field pictures.
//!
//! Viridis (van der Walt & Smith, matplotlib 2.0 default) has monotonically increasing
//! lightness and stays readable in grey scale and for colour-blind readers. It is evaluated by
//! a degree-6 polynomial fit per channel (max. deviation ≈ 0.01 from the published table),
//! which keeps the code free of a 256-entry table.

/// A map from `[0, 1]` to RGB.
pub trait Colormap {
    fn rgb(&self, t: f64) -> [u8; 3];
}

/// The viridis colour map.
#[derive(Debug, Clone, Copy, Default)]
pub struct Viridis;

/// The viridis colour map.
pub fn viridis() -> Viridis {
    Viridis
}

/// Polynomial coefficients c0..c6 per channel (r, g, b).
const COEFFS: [[f64; 7]; 3] = [
    [
        0.277_727_327_223_417_7,
        0.105_093_043_108_577_4,
        -0.330_861_828_725_556_3,
        -4.634_230_498_983_486,
        6.228_269_936_347_081,
        4.776_384_997_670_288,
        -5.435_455_855_934_631,
    ],
    [
        0.005_407_344_544_966_578,
        1.404_613_529_898_575,
        0.214_847_559_468_213,
        -5.799_100_973_351_585,
        14.179_933_366_805_09,
        -13.745_145_377_746_01,
        4.645_852_612_178_535,
    ],
    [
        0.334_099_805_335_306_1,
        1.384_590_162_594_685,
        0.095_095_163_028_236_59,
        -19.332_440_956_279_87,
        56.690_552_600_681_05,
        -65.353_032_633_372_34,
        26.312_435_249_583_2,
    ],
];

impl Colormap for Viridis {
    fn rgb(&self, t: f64) -> [u8; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        COEFFS.map(|c| {
            let v = c.iter().rev().fold(0.0, |acc, &ck| acc * t + ck);
            (v.clamp(0.0, 1.0) * 255.0).round() as u8
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative luminance (Rec. 709 weights on sRGB values; monotone in lightness).
    fn luma(c: [u8; 3]) -> f64 {
        0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
    }

    #[test]
    fn viridis_endpoints_match_the_published_map_and_lightness_increases() {
        // Published first and last entries of matplotlib's viridis.
        let ends = [
            (0.0, [0.267004, 0.004874, 0.329415]),
            (1.0, [0.993248, 0.906157, 0.143936]),
        ];
        for (t, want) in ends {
            let got = viridis().rgb(t);
            for (g, w) in got.iter().zip(want) {
                assert!((*g as f64 / 255.0 - w).abs() < 0.015, "t = {t}: {got:?}");
            }
        }
        let mut last = -1.0;
        for k in 0..=100 {
            let l = luma(viridis().rgb(k as f64 / 100.0));
            assert!(
                l > last,
                "lightness not increasing at t = {}",
                k as f64 / 100.0
            );
            last = l;
        }
    }
}
