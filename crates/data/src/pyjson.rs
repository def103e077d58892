//! JSON written the way Python's `json.dumps` writes it (default arguments), which is how the
//! real VLN-CE files were made: `", "` and `": "` separators, floats in `repr` form, non-ASCII
//! escaped as `\uXXXX`. Matching it makes our rewrite of a real file the same bytes.

use std::io::{self, Write};

use serde_json::ser::Formatter;

/// A `serde_json` formatter that mimics `json.dumps(obj)`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PythonFormatter;

impl Formatter for PythonFormatter {
    fn begin_array_value<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn write_f64<W: ?Sized + Write>(&mut self, w: &mut W, value: f64) -> io::Result<()> {
        w.write_all(python_repr(value).as_bytes())
    }

    fn write_f32<W: ?Sized + Write>(&mut self, w: &mut W, value: f32) -> io::Result<()> {
        self.write_f64(w, f64::from(value))
    }

    fn write_string_fragment<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        fragment: &str,
    ) -> io::Result<()> {
        for (i, c) in fragment.char_indices() {
            if c.is_ascii() && c != '\x7f' {
                w.write_all(&fragment.as_bytes()[i..i + 1])?;
            } else {
                for unit in c.encode_utf16(&mut [0; 2]) {
                    write!(w, "\\u{unit:04x}")?;
                }
            }
        }
        Ok(())
    }
}

/// Python's `repr(float)`: the fewest digits that round trip, positional for exponents in
/// `-4..16`, else `1e-05` style; always a `.0` on whole numbers. Where two strings of that length
/// round trip, Python takes the one nearer the exact value, ties to even (`1.8739700317382812`,
/// exactly ...28125); Rust's shortest form may take the other, so the digits are re-rounded.
pub(crate) fn python_repr(value: f64) -> String {
    if !value.is_finite() {
        return non_finite(value).to_owned();
    }
    let shortest = format!("{value:e}");
    let digits = shortest
        .split('e')
        .next()
        .map_or(1, |m| m.bytes().filter(u8::is_ascii_digit).count());
    let nearest = format!("{:.*e}", digits - 1, value.abs());
    let (mantissa, exponent) = nearest.split_once('e').unwrap_or((&nearest, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let sign = if value.is_sign_negative() { "-" } else { "" };
    if (-4..16).contains(&exponent) {
        format!("{sign}{}", positional(&mantissa.replace('.', ""), exponent))
    } else {
        let exponent_sign = if exponent < 0 { '-' } else { '+' };
        format!(
            "{sign}{mantissa}e{exponent_sign}{:02}",
            exponent.unsigned_abs()
        )
    }
}

/// `digits` (d.ddd with the point removed) times 10^`exponent`, written out with a point.
fn positional(digits: &str, exponent: i32) -> String {
    if exponent < 0 {
        let zeros = "0".repeat(exponent.unsigned_abs() as usize - 1);
        return format!("0.{zeros}{digits}");
    }
    let whole = exponent as usize + 1;
    if digits.len() <= whole {
        format!("{digits}{}.0", "0".repeat(whole - digits.len()))
    } else {
        format!("{}.{}", &digits[..whole], &digits[whole..])
    }
}

/// What `json.dumps` writes for non-finite floats (not JSON; validation keeps them out).
fn non_finite(value: f64) -> &'static str {
    if value.is_nan() {
        "NaN"
    } else if value > 0.0 {
        "Infinity"
    } else {
        "-Infinity"
    }
}

#[cfg(test)]
mod tests {
    use super::{python_repr, PythonFormatter};
    use serde::Serialize;

    /// The expected text is Python 3's `json.dumps` of the same object.
    #[test]
    fn dumps_matches_python() {
        let value =
            serde_json::json!({"a": ["caf\u{e9}\u{7f}\u{1F600}\n\u{1}\"\\/", 1, 2.5e-9], "b": {}});
        let mut out = Vec::new();
        value
            .serialize(&mut serde_json::Serializer::with_formatter(
                &mut out,
                PythonFormatter,
            ))
            .unwrap();
        let python = r#"{"a": ["caf\u00e9\u007f\ud83d\ude00\n\u0001\"\\/", 1, 2.5e-09], "b": {}}"#;
        assert_eq!(String::from_utf8(out).unwrap(), python);
    }

    /// Expected strings are Python 3's `repr` of the same floats.
    #[test]
    fn repr_matches_python() {
        let cases = [
            (3.0, "3.0"),
            (-0.0, "-0.0"),
            (0.1, "0.1"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (6.123233995736766e-17, "6.123233995736766e-17"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.5e300, "1.5e+300"),
            (15.068599700927734, "15.068599700927734"),
            (0.49999999999999983, "0.49999999999999983"),
            (1.8739700317382812, "1.8739700317382812"),
            (-4.4848198890686035, "-4.4848198890686035"),
            (-1.5e-7, "-1.5e-07"),
            (123.0, "123.0"),
            (0.0, "0.0"),
        ];
        for (value, python) in cases {
            assert_eq!(python_repr(value), python, "{value:e}");
        }
    }

    /// Whatever the bits, the text parses back (by `std`, which is exact) to the same float.
    #[test]
    fn repr_round_trips() {
        let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..100_000 {
            bits = bits
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let value = f64::from_bits(bits);
            if value.is_finite() {
                let text = python_repr(value);
                assert_eq!(text.parse::<f64>().unwrap().to_bits(), bits, "{text}");
            }
        }
    }
}
