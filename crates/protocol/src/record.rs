//! One trajectory as the feature store keeps it: the backbones' outputs in fp16, the map
//! tokens bit-packed (they are multi-hot), the actions, the instruction and where the
//! trajectory came from, closed by a checksum so a damaged record is an error, not garbage.
//!
//! Layout (little-endian): magic `SSTR`, version u8, episode_id u64, round u32, beta f32,
//! steps u32, instruction tokens u32, rgb channels u32, depth channels u32, map values per step
//! u32; then the instruction (u32 each), prev actions (u8 each), expert actions (u8 each),
//! progress targets (f32 each, since version 2), RGB features (f16 each), depth features (f16
//! each), map bits (LSB first, padded to a byte); then FNV-1a 64 of everything before it.
//!
//! Version 1 had no progress targets; a build reads only its own version (a store says which
//! version its records are in, and [`crate::FeatureStore::open`] refuses another).

use half::f16;
use sasra_model::{fnv1a, EpisodeData, FrameFeatures};

const MAGIC: &[u8; 4] = b"SSTR";
/// The record format this build writes and reads.
pub const VERSION: u8 = 2;

/// A trajectory: an episode walked by the expert (round 0) or by the DAgger mix of round
/// `round` (the expert's action executed with probability `beta`), with every step's inputs
/// and the expert's labels.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    pub episode_id: u64,
    /// 0 = teacher forcing; n >= 1 = DAgger round n.
    pub round: u32,
    /// The probability that a step executed the expert's action (1 for teacher forcing).
    pub beta: f32,
    pub data: EpisodeData,
}

/// Why a record could not be written or read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error("{0}")]
    Encode(String),
    #[error("damaged record: {0}")]
    Damaged(String),
    #[error(
        "a record of format version {found}; this build reads version {VERSION} (version 2 added \
         the per-step progress targets): collect again into a new run directory"
    )]
    Version { found: u8 },
}

/// The record's bytes.
///
/// # Errors
/// A feature that does not fit in fp16 (not finite after rounding) or a map value that is
/// not 0 or 1.
pub fn encode(t: &Trajectory) -> Result<Vec<u8>, RecordError> {
    let d = &t.data;
    let steps = d.steps();
    let f = &d.features;
    let map_per_step = d.maps.len().checked_div(steps).unwrap_or(0);
    if map_per_step * steps != d.maps.len() {
        return Err(RecordError::Encode(format!(
            "{} map values do not split into {steps} steps",
            d.maps.len()
        )));
    }
    let mut out = Vec::with_capacity(
        64 + 4 * d.instruction.len()
            + 6 * steps
            + 2 * (f.rgb.len() + f.depth.len())
            + d.maps.len() / 8,
    );
    out.extend_from_slice(MAGIC);
    out.push(VERSION);
    out.extend_from_slice(&t.episode_id.to_le_bytes());
    out.extend_from_slice(&t.round.to_le_bytes());
    out.extend_from_slice(&t.beta.to_le_bytes());
    for n in [
        steps,
        d.instruction.len(),
        f.rgb_channels,
        f.depth_channels,
        map_per_step,
    ] {
        out.extend_from_slice(&u32::try_from(n).map_err(|_| too_large(n))?.to_le_bytes());
    }
    for &tok in &d.instruction {
        out.extend_from_slice(&tok.to_le_bytes());
    }
    out.extend_from_slice(&d.prev_actions);
    out.extend_from_slice(&d.expert_actions);
    if d.progress.len() != steps {
        return Err(RecordError::Encode(format!(
            "episode {}: {} progress targets for {steps} steps",
            t.episode_id,
            d.progress.len()
        )));
    }
    for &p in &d.progress {
        out.extend_from_slice(&p.to_le_bytes());
    }
    for (name, values) in [("rgb", &f.rgb), ("depth", &f.depth)] {
        for &v in values.iter() {
            let h = f16::from_f32(v);
            if !h.is_finite() {
                return Err(RecordError::Encode(format!(
                    "episode {}: {name} feature {v} does not fit in fp16",
                    t.episode_id
                )));
            }
            out.extend_from_slice(&h.to_bits().to_le_bytes());
        }
    }
    for chunk in d.maps.chunks(8) {
        let mut byte = 0u8;
        for (i, &v) in chunk.iter().enumerate() {
            if v == 1.0 {
                byte |= 1 << i;
            } else if v != 0.0 {
                return Err(RecordError::Encode(format!(
                    "episode {}: map value {v} is not 0 or 1 (the store bit-packs multi-hot maps)",
                    t.episode_id
                )));
            }
        }
        out.push(byte);
    }
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    Ok(out)
}

fn too_large(n: usize) -> RecordError {
    RecordError::Encode(format!("{n} does not fit in 32 bits"))
}

/// Reads a record written by [`encode`].
///
/// # Errors
/// [`RecordError::Damaged`] when the checksum, the magic, the version or a length is wrong.
pub fn decode(bytes: &[u8], rgb_grid: usize, depth_grid: usize) -> Result<Trajectory, RecordError> {
    let damaged = |what: &str| RecordError::Damaged(what.to_owned());
    if bytes.len() < 8 + 5 {
        return Err(damaged("shorter than a header"));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let want = u64::from_le_bytes(sum.try_into().map_err(|_| damaged("checksum"))?);
    if fnv1a(body) != want {
        return Err(damaged("checksum mismatch"));
    }
    let mut r = Reader { bytes: body, at: 0 };
    if r.take(4)? != MAGIC {
        return Err(damaged("not a trajectory record (magic)"));
    }
    let version = r.take(1)?[0];
    if version != VERSION {
        return Err(RecordError::Version { found: version });
    }
    let episode_id = r.u64()?;
    let round = r.u32()?;
    let beta = f32::from_le_bytes(r.take(4)?.try_into().map_err(|_| damaged("beta"))?);
    let steps = r.u32()? as usize;
    let n_instr = r.u32()? as usize;
    let rgb_channels = r.u32()? as usize;
    let depth_channels = r.u32()? as usize;
    let map_per_step = r.u32()? as usize;
    let instruction = (0..n_instr)
        .map(|_| r.u32())
        .collect::<Result<Vec<_>, _>>()?;
    let prev_actions = r.take(steps)?.to_vec();
    let expert_actions = r.take(steps)?.to_vec();
    let progress = r
        .take(
            steps
                .checked_mul(4)
                .ok_or_else(|| damaged("steps overflow"))?,
        )?
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let rgb_len = steps * rgb_channels * rgb_grid * rgb_grid;
    let depth_len = steps * depth_channels * depth_grid * depth_grid;
    let rgb = r.halves(rgb_len)?;
    let depth = r.halves(depth_len)?;
    let map_len = steps * map_per_step;
    let bits = r.take(map_len.div_ceil(8))?;
    let maps = (0..map_len)
        .map(|i| f32::from((bits[i / 8] >> (i % 8)) & 1))
        .collect();
    if r.at != body.len() {
        return Err(damaged("trailing bytes"));
    }
    Ok(Trajectory {
        episode_id,
        round,
        beta,
        data: EpisodeData {
            instruction,
            features: FrameFeatures {
                frames: steps,
                rgb_channels,
                depth_channels,
                rgb,
                depth,
            },
            maps,
            prev_actions,
            expert_actions,
            progress,
        },
    })
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], RecordError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| RecordError::Damaged("shorter than its lengths say".into()))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, RecordError> {
        Ok(u32::from_le_bytes(
            self.take(4)?
                .try_into()
                .map_err(|_| RecordError::Damaged("u32".into()))?,
        ))
    }

    fn u64(&mut self) -> Result<u64, RecordError> {
        Ok(u64::from_le_bytes(
            self.take(8)?
                .try_into()
                .map_err(|_| RecordError::Damaged("u64".into()))?,
        ))
    }

    fn halves(&mut self, n: usize) -> Result<Vec<f32>, RecordError> {
        let raw = self.take(
            n.checked_mul(2)
                .ok_or_else(|| RecordError::Damaged("feature length overflows".into()))?,
        )?;
        Ok(raw
            .chunks_exact(2)
            .map(|b| f16::from_bits(u16::from_le_bytes([b[0], b[1]])).to_f32())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Trajectory {
        let steps = 3;
        Trajectory {
            episode_id: 42,
            round: 2,
            beta: 0.5625,
            data: EpisodeData {
                instruction: vec![5, 9, 2503, 0, 0],
                features: FrameFeatures {
                    frames: steps,
                    rgb_channels: 2,
                    depth_channels: 1,
                    rgb: (0..steps * 2 * 49).map(|i| i as f32 * 0.25).collect(),
                    depth: (0..steps * 16).map(|i| 1.0 / (1.0 + i as f32)).collect(),
                },
                maps: (0..steps * 11).map(|i| f32::from(i % 3 == 0)).collect(),
                prev_actions: vec![0, 2, 3],
                expert_actions: vec![2, 3, 0],
                progress: vec![0.0, 0.125, -0.3],
            },
        }
    }

    #[test]
    fn round_trips_with_fp16_features_and_exact_maps() {
        let t = sample();
        let bytes = encode(&t).unwrap();
        let back = decode(&bytes, 7, 4).unwrap();
        assert_eq!(back.episode_id, 42);
        assert_eq!(back.round, 2);
        assert_eq!(back.beta, 0.5625);
        assert_eq!(back.data.instruction, t.data.instruction);
        assert_eq!(back.data.maps, t.data.maps);
        assert_eq!(back.data.prev_actions, t.data.prev_actions);
        assert_eq!(back.data.expert_actions, t.data.expert_actions);
        assert_eq!(back.data.progress, t.data.progress);
        for (a, b) in back.data.features.depth.iter().zip(&t.data.features.depth) {
            assert!((a - b).abs() <= b.abs() * 1e-3, "{a} vs {b}");
        }
        // Multiples of 0.25 below 2048 are exact in fp16.
        assert_eq!(back.data.features.rgb, t.data.features.rgb);
        // Bit-packed: 33 map values in 5 bytes.
        let header = 4 + 1 + 8 + 4 + 4 + 5 * 4;
        let body = 5 * 4 + 2 * 3 + 4 * 3 + 2 * (3 * 98 + 3 * 16) + 5;
        assert_eq!(bytes.len(), header + body + 8);
    }

    #[test]
    fn any_flipped_byte_is_reported_as_damage() {
        let bytes = encode(&sample()).unwrap();
        for i in [0, 5, 30, bytes.len() / 2, bytes.len() - 1] {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            assert!(
                matches!(decode(&b, 7, 4), Err(RecordError::Damaged(_))),
                "byte {i}"
            );
        }
        assert!(decode(&bytes[..bytes.len() - 3], 7, 4).is_err());
    }

    #[test]
    fn a_record_of_another_version_is_refused_naming_both_versions() {
        let mut bytes = encode(&sample()).unwrap();
        bytes[4] = 1;
        let body = bytes.len() - 8;
        let sum = fnv1a(&bytes[..body]);
        bytes[body..].copy_from_slice(&sum.to_le_bytes());
        let err = decode(&bytes, 7, 4).unwrap_err();
        assert_eq!(err, RecordError::Version { found: 1 });
        let text = err.to_string();
        assert!(
            text.contains("version 1") && text.contains("version 2"),
            "{text}"
        );
    }

    #[test]
    fn refuses_maps_that_are_not_multi_hot_and_features_beyond_fp16() {
        let mut t = sample();
        t.data.maps[4] = 0.5;
        assert!(encode(&t).unwrap_err().to_string().contains("not 0 or 1"));
        let mut t = sample();
        t.data.features.rgb[0] = 1e6;
        assert!(encode(&t).unwrap_err().to_string().contains("fp16"));
    }
}
