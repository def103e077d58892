//! The PLY header: the encoding, and each element's count and properties.

/// How the body after `end_header` is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Property {
    pub name: String,
    pub kind: Kind,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Element {
    pub name: String,
    pub count: usize,
    pub properties: Vec<Property>,
}

impl Element {
    /// The first scalar property with one of these names, and its type.
    pub fn scalar(&self, names: &[&str]) -> Option<(usize, Scalar)> {
        self.properties
            .iter()
            .enumerate()
            .find_map(|(i, p)| match p.kind {
                Kind::Scalar(ty) if names.contains(&p.name.as_str()) => Some((i, ty)),
                _ => None,
            })
    }

    /// The first list property with one of these names.
    pub fn list(&self, names: &[&str]) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| matches!(p.kind, Kind::List { .. }) && names.contains(&p.name.as_str()))
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// Where the body starts, in bytes from the start of the file.
    pub body: usize,
}

/// Parses the header; an error carries its 1-based line.
pub(super) fn parse(bytes: &[u8]) -> Result<Header, (usize, String)> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut start = 0;
    let mut line_no = 0;
    loop {
        line_no += 1;
        let Some(len) = bytes[start..].iter().position(|b| *b == b'\n') else {
            return Err((line_no, "the header has no end_header line".into()));
        };
        let line = std::str::from_utf8(&bytes[start..start + len])
            .map_err(|_| (line_no, "the header is not ASCII text".to_string()))?
            .trim_end_matches('\r');
        start += len + 1;
        if line_no == 1 {
            if line != "ply" {
                return Err((1, "not a PLY file (the first line is not \"ply\")".into()));
            }
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => {
                let encoding = encoding.ok_or((line_no, "the header has no format line".into()))?;
                return Ok(Header {
                    encoding,
                    elements,
                    body: start,
                });
            }
            ["format", name, _version] => {
                encoding = Some(parse_encoding(name).map_err(|m| (line_no, m))?);
            }
            ["element", name, count] => {
                elements.push(element(name, count).map_err(|m| (line_no, m))?)
            }
            ["property", rest @ ..] => {
                let element = elements
                    .last_mut()
                    .ok_or((line_no, "property before any element".into()))?;
                element
                    .properties
                    .push(property(rest).map_err(|m| (line_no, m))?);
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => return Err((line_no, format!("unexpected header line {line:?}"))),
        }
    }
}

fn parse_encoding(name: &str) -> Result<Encoding, String> {
    match name {
        "ascii" => Ok(Encoding::Ascii),
        "binary_little_endian" => Ok(Encoding::Binary { big_endian: false }),
        "binary_big_endian" => Ok(Encoding::Binary { big_endian: true }),
        _ => Err(format!(
            "unknown format {name:?}; expected ascii, binary_little_endian or binary_big_endian"
        )),
    }
}

fn element(name: &str, count: &str) -> Result<Element, String> {
    let count = count
        .parse()
        .map_err(|_| format!("element {name} has count {count:?}, not a whole number"))?;
    Ok(Element {
        name: name.to_string(),
        count,
        properties: Vec::new(),
    })
}

fn property(words: &[&str]) -> Result<Property, String> {
    let ty =
        |name: &str| Scalar::parse(name).ok_or_else(|| format!("unknown property type {name:?}"));
    let (kind, name) = match words {
        ["list", count, item, name] => (
            Kind::List {
                count: ty(count)?,
                item: ty(item)?,
            },
            name,
        ),
        [scalar, name] => (Kind::Scalar(ty(scalar)?), name),
        _ => {
            return Err(format!(
                "expected \"property TYPE NAME\" or \"property list COUNT_TYPE ITEM_TYPE NAME\", \
                 found \"property {}\"",
                words.join(" ")
            ))
        }
    };
    Ok(Property {
        name: name.to_string(),
        kind,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_elements_and_properties() {
        let text = b"ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 2\r\n\
            property float32 x\r\nelement face 1\r\nproperty list uint8 int vertex_indices\r\n\
            end_header\r\nrest";
        let h = parse(text).unwrap();
        assert_eq!(h.encoding, Encoding::Ascii);
        assert_eq!(&text[h.body..], b"rest");
        assert_eq!(h.elements[0].scalar(&["x"]), Some((0, Scalar::F32)));
        assert_eq!(h.elements[1].list(&["vertex_indices"]), Some(0));
        assert_eq!(h.elements[1].count, 1);
    }

    #[test]
    fn header_errors_carry_their_line() {
        let err = |text: &[u8]| parse(text).unwrap_err();
        assert_eq!(err(b"PLY\n").0, 1);
        assert_eq!(err(b"ply\nformat ascii 1.0\nproperty float x\n").0, 3);
        assert_eq!(err(b"ply\nformat ascii 1.0\nelement vertex -1\n").0, 3);
        assert_eq!(
            err(b"ply\nformat ascii 1.0\nelement v 1\nproperty flt x\n").0,
            4
        );
        assert_eq!(err(b"ply\nformat ascii 1.0\n").0, 3);
        assert_eq!(err(b"ply\nend_header\n").0, 2);
    }
}
