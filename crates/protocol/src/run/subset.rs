//! The training and validation episodes: seeded subsets of a split, written as VLN-CE files.

use super::*;

/// The training episodes: all of the split, or a seeded subset of `n` in file order.
pub(super) fn pick_train(
    file: &Path,
    n: Option<usize>,
    seed: u64,
) -> Result<Vec<EpisodeSpec>, ProtocolError> {
    let dataset = read_dataset(file)?;
    if dataset.episodes.is_empty() {
        return Err(ProtocolError::Benchmark {
            path: file.to_path_buf(),
            problem: "no episodes to train on".into(),
        });
    }
    let len = dataset.episodes.len();
    let idx = match n {
        Some(n) => seeded_subset(len, n, seed, 0x7a41_0000),
        None => (0..len).collect(),
    };
    idx.into_iter()
        .map(|i| episode_spec(&dataset.episodes[i]).map_err(ProtocolError::from))
        .collect()
}

/// `n` of the indices `0..len` (all when `n >= len`), drawn by a seeded shuffle (`label` keeps
/// the draws of different uses apart), in ascending order.
pub(super) fn seeded_subset(len: usize, n: usize, seed: u64, label: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..len).collect();
    Rng::derive(seed, label).shuffle(&mut idx);
    idx.truncate(n.min(len));
    idx.sort_unstable();
    idx
}

/// The validation subset of a run: `n` episodes of val_seen as [`write_split_subset`] draws
/// them, in `<dir>/val_seen/`.
pub(super) fn write_val_subset(
    file: &Path,
    dir: &Path,
    n: usize,
    seed: u64,
) -> Result<PathBuf, ProtocolError> {
    let out = dir.join("val_seen").join("val_seen.json.gz");
    write_split_subset(file, &out, n, seed, 0x7a15_0000)?;
    Ok(out)
}

/// Writes `n` episodes of the split `file` (all when it has no more) and their ground truth
/// to `out` (and `out`'s `_gt` beside it): a seeded draw (`label` keeps different uses apart),
/// in the split's order. Same inputs, same bytes.
///
/// # Errors
/// An unreadable split or ground truth, or a file that cannot be written, named.
pub fn write_split_subset(
    file: &Path,
    out: &Path,
    n: usize,
    seed: u64,
    label: u64,
) -> Result<(), ProtocolError> {
    let mut dataset = read_dataset(file)?;
    let gt = read_ground_truth(&sasra_data::ground_truth_path(file))?;
    let idx = seeded_subset(dataset.episodes.len(), n, seed, label);
    let episodes = std::mem::take(&mut dataset.episodes);
    dataset.episodes = idx.iter().map(|&i| episodes[i].clone()).collect();
    let ids: std::collections::BTreeSet<u64> =
        dataset.episodes.iter().map(|e| e.episode_id).collect();
    let gt: sasra_data::GroundTruthMap = gt.into_iter().filter(|(k, _)| ids.contains(k)).collect();
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    write_dataset(&dataset, out)?;
    write_ground_truth(&gt, &sasra_data::ground_truth_path(out))?;
    Ok(())
}
