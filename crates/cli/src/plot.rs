//! Line charts for people (the learning curves of `sasra reproduce`): axes with ticks and
//! numbers, one coloured line per series, a legend; text in an 8 x 8 bitmap font.

use crate::picture::Image;
use font8x8::UnicodeFonts;

const WHITE: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];
/// Distinct colours for up to 12 series (then they repeat).
const PALETTE: [[u8; 3]; 12] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
    [0, 0, 128],
    [128, 0, 0],
];

/// One line: its name in the legend and its points (x ascending).
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A chart of `series` against shared axes.
#[derive(Clone, Debug)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Draws `text` with its top-left corner at `(x, y)`, `scale` pixels per font pixel.
pub fn text(img: &mut Image, x: i64, y: i64, text: &str, scale: i64, c: [u8; 3]) {
    for (i, ch) in text.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
            continue;
        };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let px = x + (i as i64 * 8 + col) * scale + dx;
                            let py = y + row as i64 * scale + dy;
                            if px >= 0
                                && py >= 0
                                && px < i64::from(img.width)
                                && py < i64::from(img.height)
                            {
                                img.rgb[(py as u32 * img.width + px as u32) as usize] = c;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// About five round tick values covering `[lo, hi]`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() * step;
    (0..)
        .map(|i| first + f64::from(i) * step)
        .take_while(|v| *v <= hi + step * 1e-9)
        .collect()
}

fn label(v: f64) -> String {
    if v == v.round() && v.abs() < 1e6 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').to_owned()
    }
}

impl LinePlot {
    /// The chart as an image, `width` x `height` pixels.
    pub fn draw(&self, width: u32, height: u32) -> Image {
        let mut img = Image::new(width, height, WHITE);
        let (left, right, top, bottom) = (80.0f32, 230.0f32, 40.0f32, 50.0f32);
        let (pw, ph) = (width as f32 - left - right, height as f32 - top - bottom);
        let all = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in all().filter(|(x, y)| x.is_finite() && y.is_finite()) {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if y0 > 0.0 && y0 < 0.5 * y1 {
            y0 = 0.0;
        }
        if x1 - x0 < 1e-9 {
            x1 = x0 + 1.0;
        }
        if y1 - y0 < 1e-9 {
            y1 = y0 + 0.1;
        }
        let to_px = |x: f64, y: f64| {
            (
                left + ((x - x0) / (x1 - x0)) as f32 * pw,
                top + ph - ((y - y0) / (y1 - y0)) as f32 * ph,
            )
        };
        for t in ticks(y0, y1) {
            let (_, py) = to_px(x0, t);
            img.line((left, py), (left + pw, py), 1.0, GRID);
            let l = label(t);
            text(
                &mut img,
                left as i64 - 8 * l.len() as i64 - 6,
                py as i64 - 4,
                &l,
                1,
                INK,
            );
        }
        for t in ticks(x0, x1) {
            let (px, _) = to_px(t, y0);
            img.line((px, top), (px, top + ph), 1.0, GRID);
            let l = label(t);
            text(
                &mut img,
                px as i64 - 4 * l.len() as i64,
                (top + ph) as i64 + 6,
                &l,
                1,
                INK,
            );
        }
        img.line((left, top), (left, top + ph), 1.0, INK);
        img.line((left, top + ph), (left + pw, top + ph), 1.0, INK);
        text(&mut img, left as i64, 12, &self.title, 2, INK);
        let xl = &self.x_label;
        text(
            &mut img,
            (left + pw / 2.0) as i64 - 4 * xl.len() as i64,
            height as i64 - 20,
            xl,
            1,
            INK,
        );
        text(&mut img, 6, top as i64 - 14, &self.y_label, 1, INK);
        for (i, s) in self.series.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f32, f32)> = s
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|&(x, y)| to_px(x, y))
                .collect();
            for w in pts.windows(2) {
                img.line(w[0], w[1], 2.0, c);
            }
            if pts.len() <= 40 {
                for &(x, y) in &pts {
                    img.disc(x, y, 3.0, c);
                }
            }
            let ly = top + 14.0 * i as f32;
            let lx = left + pw + 16.0;
            img.line((lx, ly + 4.0), (lx + 20.0, ly + 4.0), 3.0, c);
            text(&mut img, (lx + 26.0) as i64, ly as i64, &s.name, 1, INK);
        }
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 1.0),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(ticks(0.0, 400.0), vec![0.0, 100.0, 200.0, 300.0, 400.0]);
        let t = ticks(0.03, 0.47);
        assert!(t.first().unwrap() >= &0.03 && t.last().unwrap() <= &0.47 && t.len() >= 4);
    }

    #[test]
    fn a_plot_draws_its_lines_in_their_colours() {
        let plot = LinePlot {
            title: "t".into(),
            x_label: "epoch".into(),
            y_label: "SPL".into(),
            series: vec![
                Series {
                    name: "a".into(),
                    points: vec![(0.0, 0.0), (1.0, 1.0)],
                },
                Series {
                    name: "b".into(),
                    points: vec![(0.0, 1.0), (1.0, 0.0)],
                },
            ],
        };
        let img = plot.draw(640, 400);
        for c in &PALETTE[..2] {
            let n = img.rgb.iter().filter(|p| *p == c).count();
            assert!(n > 200, "series colour {c:?} drawn on {n} pixels");
        }
        assert!(
            img.rgb.iter().filter(|p| **p == INK).count() > 500,
            "axes and text"
        );
    }
}
