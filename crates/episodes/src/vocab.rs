//! The real VLN-CE R2R instruction vocabulary, embedded so the generator needs no data files.

use sasra_data::Vocab;

/// The 2,504 words of R2R_VLNCE_v1-3's `instruction_vocab`, one a line, in index order.
pub const VOCAB_WORDS: &str = include_str!("vocab_words.txt");

/// The VLN-CE vocabulary (PAD 0, UNK 1) our instructions are tokenised with.
///
/// ```
/// let v = sasra_episodes::vocab();
/// assert_eq!(v.num_vocab, 2504);
/// assert_ne!(v.index_of("bedroom"), 1);
/// ```
pub fn vocab() -> Vocab {
    let words = VOCAB_WORDS.lines().map(String::from).collect();
    // The embedded list starts with <pad>, <unk> and repeats no word (a test checks it).
    Vocab::new(words).expect("the embedded vocabulary is valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn embedded_words_are_the_real_vocabulary() {
        let v = vocab();
        assert_eq!(v.num_vocab, 2504);
        let real = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/R2R_VLNCE_v1-3_preprocessed/val_unseen/val_unseen.json.gz");
        assert!(
            real.is_file(),
            "{} is missing: the real VLN-CE R2R files are expected in ../shared/data beside the repository (CI always has them)",
            real.display()
        );
        let dataset = sasra_data::read_dataset(&real).unwrap();
        assert_eq!(dataset.instruction_vocab.word_list, v.word_list);
    }
}
