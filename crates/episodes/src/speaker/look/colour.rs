//! Colour names for the colours of a house's solids.

/// How a person names this colour, with synonyms; `None` where it sits near the edge between
/// two names (a nudge of a few levels in any channel would change it), so the name said is
/// never a coin toss.
pub(in crate::speaker) fn colour_name(rgb: [u8; 3]) -> Option<&'static [&'static str]> {
    const NUDGE: i16 = 5;
    let name = classify(rgb)?;
    for corner in 0..8u8 {
        let nudged: [u8; 3] = std::array::from_fn(|c| {
            let d = if corner >> c & 1 == 1 { NUDGE } else { -NUDGE };
            (i16::from(rgb[c]) + d).clamp(0, 255) as u8
        });
        if classify(nudged) != Some(name) {
            return None;
        }
    }
    Some(name)
}

const WHITE: &[&str] = &["white"];
pub(super) const LIGHT_GREY: &[&str] = &["light grey", "light gray"];
const GREY: &[&str] = &["grey", "gray"];
const DARK_GREY: &[&str] = &["dark grey", "dark gray", "charcoal"];
const BLACK: &[&str] = &["black"];
const BROWN: &[&str] = &["brown"];
const LIGHT_BROWN: &[&str] = &["light brown"];
const REDDISH_BROWN: &[&str] = &["reddish brown", "brown"];
const DARK_BROWN: &[&str] = &["dark brown", "dark-brown"];
const BEIGE: &[&str] = &["beige", "tan", "cream", "cream-colored"];
const ORANGE: &[&str] = &["orange"];
const YELLOW: &[&str] = &["yellow"];
const MUSTARD: &[&str] = &["mustard", "mustard yellow", "dark yellow"];
/// Light grey metal: appliances are.
pub(super) const SILVER: &[&str] = &["silver", "light grey", "light gray"];
const RED: &[&str] = &["red"];
const DARK_RED: &[&str] = &["dark red", "maroon", "burgundy"];
const PINK: &[&str] = &["pink"];
const GREEN: &[&str] = &["green"];
const GREYISH_GREEN: &[&str] = &["greyish green", "greenish", "greenish grey"];
const DARK_GREEN: &[&str] = &["dark green"];
const BLUE: &[&str] = &["blue"];
const DARK_BLUE: &[&str] = &["dark blue", "navy", "navy blue"];
const LIGHT_BLUE: &[&str] = &["light blue"];
const PURPLE: &[&str] = &["purple"];

/// Every colour table, for the vocabulary test.
#[cfg(test)]
pub(in crate::speaker) const ALL_COLOURS: &[&[&str]] = &[
    WHITE,
    LIGHT_GREY,
    GREY,
    DARK_GREY,
    BLACK,
    BROWN,
    LIGHT_BROWN,
    REDDISH_BROWN,
    GREYISH_GREEN,
    DARK_BROWN,
    BEIGE,
    ORANGE,
    YELLOW,
    MUSTARD,
    SILVER,
    RED,
    DARK_RED,
    PINK,
    GREEN,
    DARK_GREEN,
    BLUE,
    DARK_BLUE,
    LIGHT_BLUE,
    PURPLE,
];

/// The colour's name by hue, saturation and value; `None` for the muddy ones in between.
fn classify(rgb: [u8; 3]) -> Option<&'static [&'static str]> {
    let [r, g, b] = rgb.map(|c| f32::from(c) / 255.0);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let (v, s) = (max, if max > 0.0 { (max - min) / max } else { 0.0 });
    if v < 0.22 {
        return Some(BLACK);
    }
    if s < 0.14 || (s < 0.2 && v < 0.5) {
        return Some(match v {
            _ if v >= 0.86 => WHITE,
            _ if v >= 0.62 => LIGHT_GREY,
            _ if v >= 0.35 => GREY,
            _ => DARK_GREY,
        });
    }
    let h = hue_deg(r, g, b, max, min);
    match h {
        _ if (4.0..22.0).contains(&h) && (0.45..0.75).contains(&v) && s >= 0.4 => {
            Some(REDDISH_BROWN)
        }
        _ if (12.0..40.0).contains(&h) => Some(match (v, s) {
            _ if v < 0.45 => DARK_BROWN,
            _ if v < 0.62 => BROWN,
            _ if v < 0.75 => LIGHT_BROWN,
            _ if s < 0.45 => BEIGE,
            _ => ORANGE,
        }),
        _ if (40.0..70.0).contains(&h) => match (v, s) {
            _ if s < 0.45 => None,
            _ if v >= 0.85 => Some(YELLOW),
            _ if v >= 0.6 => Some(MUSTARD),
            _ => None,
        },
        _ if (70.0..165.0).contains(&h) => Some(match (v, s) {
            _ if v < 0.45 => DARK_GREEN,
            _ if s < 0.3 => GREYISH_GREEN,
            _ => GREEN,
        }),
        _ if (165.0..255.0).contains(&h) => Some(match (v, s) {
            _ if v < 0.45 => DARK_BLUE,
            _ if s < 0.3 && v > 0.7 => LIGHT_BLUE,
            _ => BLUE,
        }),
        _ if (255.0..300.0).contains(&h) => Some(PURPLE),
        _ if (300.0..340.0).contains(&h) => Some(PINK),
        _ if v < 0.3 => None,
        _ if v < 0.5 => (s >= 0.5).then_some(DARK_RED),
        _ if s < 0.35 => Some(PINK),
        _ => Some(RED),
    }
}

fn hue_deg(r: f32, g: f32, b: f32, max: f32, min: f32) -> f32 {
    let c = (max - min).max(f32::EPSILON);
    let h = if max == r {
        ((g - b) / c).rem_euclid(6.0)
    } else if max == g {
        (b - r) / c + 2.0
    } else {
        (r - g) / c + 4.0
    };
    h * 60.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Colours the generator's palettes hold, named by eye.
    #[test]
    fn palette_colours_get_their_names() {
        assert_eq!(colour_name([236, 233, 226]), Some(WHITE));
        assert_eq!(colour_name([242, 242, 238]), Some(WHITE));
        assert_eq!(colour_name([40, 40, 42]), Some(BLACK));
        assert_eq!(colour_name([128, 128, 132]), Some(GREY));
        assert_eq!(colour_name([176, 132, 88]), Some(LIGHT_BROWN));
        assert_eq!(colour_name([140, 90, 40]), Some(BROWN));
        assert_eq!(colour_name([150, 75, 50]), Some(REDDISH_BROWN));
        assert_eq!(colour_name([90, 62, 40]), Some(DARK_BROWN));
        assert_eq!(colour_name([52, 64, 98]), Some(DARK_BLUE));
        assert_eq!(colour_name([200, 60, 50]), Some(RED));
        assert_eq!(colour_name([40, 90, 160]), Some(BLUE));
        assert_eq!(colour_name([64, 120, 60]), Some(GREEN));
        assert_eq!(colour_name([120, 70, 140]), Some(PURPLE));
        assert_eq!(colour_name([240, 200, 40]), Some(YELLOW));
        assert_eq!(colour_name([200, 170, 50]), Some(MUSTARD));
    }

    /// A colour on the edge between two names gets neither.
    #[test]
    fn colours_on_an_edge_are_not_named() {
        // Value 0.86 is where light grey becomes white.
        assert_eq!(colour_name([219, 219, 219]), None);
        // Hue 40 degrees is where orange becomes yellow.
        assert_eq!(classify([230, 172, 40]), Some(YELLOW));
        assert_eq!(colour_name([230, 172, 40]), None);
    }
}
