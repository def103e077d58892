//! `instruction_vocab` and habitat's tokeniser (`habitat/datasets/utils.py`, `VocabDict`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize, Serializer};

use crate::error::{DataError, Location};

/// The padding word, index 0.
pub const PAD_TOKEN: &str = "<pad>";
/// The unknown word, index 1.
pub const UNK_TOKEN: &str = "<unk>";
/// Index of [`PAD_TOKEN`].
pub const PAD_INDEX: u32 = 0;
/// Index of [`UNK_TOKEN`].
pub const UNK_INDEX: u32 = 1;
/// The length VLN-CE pads `instruction_tokens` to.
pub const INSTRUCTION_TOKENS_LEN: usize = 200;

/// habitat's `VocabDict` as it is serialised: the word list and three views of it that habitat
/// stores too (`stoi` is `word2idx_dict`, `itos` is `word_list`). All are kept so a file round
/// trips unchanged; [`Vocab::check`] proves they agree, so either may be read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vocab {
    /// The words; a word's index is its position.
    pub word_list: Vec<String>,
    /// Word to index.
    #[serde(serialize_with = "in_index_order")]
    pub word2idx_dict: BTreeMap<String, u32>,
    /// Word to index again (habitat's alias of `word2idx_dict`).
    #[serde(serialize_with = "in_index_order")]
    pub stoi: BTreeMap<String, u32>,
    /// Index to word again (habitat's alias of `word_list`).
    pub itos: Vec<String>,
    /// `word_list.len()`.
    pub num_vocab: usize,
    /// Index of `<unk>`: 1.
    #[serde(rename = "UNK_INDEX")]
    pub unk_index: u32,
    /// Index of `<pad>`: 0.
    #[serde(rename = "PAD_INDEX")]
    pub pad_index: u32,
}

/// Python writes a dict in insertion order, which for these maps is index order; so do we, to
/// give the same bytes.
fn in_index_order<S: Serializer>(map: &BTreeMap<String, u32>, s: S) -> Result<S::Ok, S::Error> {
    let mut entries: Vec<(&String, &u32)> = map.iter().collect();
    entries.sort_by_key(|&(word, index)| (*index, word));
    s.collect_map(entries)
}

impl Vocab {
    /// Builds the vocabulary from its words, as habitat's `VocabDict._build` does.
    ///
    /// # Errors
    /// If the words do not start with `<pad>`, `<unk>` or repeat a word.
    pub fn new(word_list: Vec<String>) -> Result<Self, DataError> {
        let word2idx_dict: BTreeMap<String, u32> = word_list
            .iter()
            .zip(0..)
            .map(|(w, i)| (w.clone(), i))
            .collect();
        let vocab = Self {
            stoi: word2idx_dict.clone(),
            itos: word_list.clone(),
            num_vocab: word_list.len(),
            word_list,
            word2idx_dict,
            unk_index: UNK_INDEX,
            pad_index: PAD_INDEX,
        };
        vocab.check()?;
        Ok(vocab)
    }

    /// The index of `word`, or UNK, as `VocabDict.word2idx` gives it.
    pub fn index_of(&self, word: &str) -> u32 {
        self.word2idx_dict
            .get(word)
            .copied()
            .unwrap_or(self.unk_index)
    }

    /// The word at `index`, if there is one.
    pub fn word(&self, index: u32) -> Option<&str> {
        self.word_list.get(index as usize).map(String::as_str)
    }

    /// `VocabDict.tokenize_and_index`: the indices of `text`'s words, unpadded.
    pub fn tokenize_and_index(&self, text: &str) -> Vec<u32> {
        tokenize(text).iter().map(|w| self.index_of(w)).collect()
    }

    /// `instruction_tokens` as the real files hold them: the indices padded with PAD to 200.
    ///
    /// ```
    /// let vocab = sasra_data::Vocab::new(
    ///     ["<pad>", "<unk>", "go", "."].map(String::from).to_vec(),
    /// ).unwrap();
    /// let tokens = vocab.tokenize("Go home.");
    /// assert_eq!(tokens[..4], [2, 1, 3, 0]);
    /// assert_eq!(tokens.len(), 200);
    /// ```
    pub fn tokenize(&self, text: &str) -> Vec<u32> {
        pad_to(
            self.tokenize_and_index(text),
            INSTRUCTION_TOKENS_LEN,
            self.pad_index,
        )
    }

    /// Checks that the stored views agree and that PAD is 0 and UNK is 1.
    ///
    /// # Errors
    /// [`DataError::Invalid`] naming the first field that disagrees.
    pub fn check(&self) -> Result<(), DataError> {
        let bad =
            |field: &str, problem: String| Err(DataError::invalid(Location::Vocab, field, problem));
        let n = self.word_list.len();
        if self.num_vocab != n {
            return bad(
                "num_vocab",
                format!("is {}, expected word_list's length {n}", self.num_vocab),
            );
        }
        if self.itos != self.word_list {
            return bad(
                "itos",
                "differs from word_list; expected the same list".into(),
            );
        }
        for (word, index) in self.word_list.iter().zip(0u32..) {
            if self.word2idx_dict.get(word) != Some(&index) {
                return bad(
                    "word2idx_dict",
                    format!(
                        "maps {word:?} to {:?}, expected {index} (its place in word_list)",
                        self.word2idx_dict.get(word)
                    ),
                );
            }
        }
        if self.word2idx_dict.len() != n {
            return bad(
                "word2idx_dict",
                format!(
                    "has {} entries, expected {n}, one per distinct word",
                    self.word2idx_dict.len()
                ),
            );
        }
        if self.stoi != self.word2idx_dict {
            return bad(
                "stoi",
                "differs from word2idx_dict; expected the same map".into(),
            );
        }
        self.check_special()
    }

    fn check_special(&self) -> Result<(), DataError> {
        for (field, index, expected, token) in [
            ("PAD_INDEX", self.pad_index, PAD_INDEX, PAD_TOKEN),
            ("UNK_INDEX", self.unk_index, UNK_INDEX, UNK_TOKEN),
        ] {
            if index != expected || self.word(index) != Some(token) {
                let problem = format!(
                    "is {index} (word {:?}), expected {expected} naming {token:?}",
                    self.word(index)
                );
                return Err(DataError::invalid(Location::Vocab, field, problem));
            }
        }
        Ok(())
    }
}

/// Pads `tokens` with `pad` to `len`, or cuts it to `len`: VLN-CE's encoders take a fixed width.
pub fn pad_to(mut tokens: Vec<u32>, len: usize, pad: u32) -> Vec<u32> {
    tokens.resize(len, pad);
    tokens
}

/// habitat's `tokenize` with its `tokenize_and_index` defaults: lower-case, put a space before
/// `'s`, delete `,` and `?`, then split on runs of characters that are neither word characters
/// nor `-` (regex `([^\w-]+)`), keeping each run as a token once stripped of whitespace. So `.`
/// and `'` become tokens, while whitespace-only runs vanish.
///
/// ```
/// assert_eq!(sasra_data::tokenize("Turn left, go past the man's T-shirt."),
///            ["turn", "left", "go", "past", "the", "man", "'", "s", "t-shirt", "."]);
/// ```
pub fn tokenize(text: &str) -> Vec<String> {
    let cleaned = text
        .to_lowercase()
        .replace("'s", " 's")
        .replace([',', '?'], "");
    let mut tokens = Vec::new();
    let mut rest = cleaned.as_str();
    while let Some(first) = rest.chars().next() {
        let is_word = is_word_char(first);
        let end = rest
            .find(|c| is_word_char(c) != is_word)
            .unwrap_or(rest.len());
        let piece = rest[..end].trim_matches(is_python_space);
        if !piece.is_empty() {
            tokens.push(piece.to_owned());
        }
        rest = &rest[end..];
    }
    tokens
}

/// Python's `[\w-]` on `str`: alphanumerics, `_` and `-`.
fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_' || c == '-'
}

/// Python's `str.isspace`, which `strip()` uses; it counts the ASCII separators 0x1c..=0x1f,
/// which Rust's `char::is_whitespace` does not.
fn is_python_space(c: char) -> bool {
    c.is_whitespace() || ('\x1c'..='\x1f').contains(&c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected tokens are the output of habitat's `tokenize` (Python 3, `keep=["'s"]`,
    /// `remove=[",", "?"]`) on the same strings.
    #[test]
    fn tokenize_matches_habitat() {
        let cases: [(&str, &[&str]); 6] = [
            (
                "Walk down the stairs, turn right.",
                &["walk", "down", "the", "stairs", "turn", "right", "."],
            ),
            (
                "Go (past the sofa).",
                &["go", "(", "past", "the", "sofa", ")."],
            ),
            (
                "Stop at the man's desk?",
                &["stop", "at", "the", "man", "'", "s", "desk"],
            ),
            ("x  --  y", &["x", "--", "y"]),
            (
                "Café 2nd_floor\x1c. end",
                &["café", "2nd_floor", ".", "end"],
            ),
            (
                "It's 10 ft. \"Wait\"!",
                &["it", "'", "s", "10", "ft", ". \"", "wait", "\"!"],
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(tokenize(text), expected, "{text:?}");
        }
    }

    fn small() -> Vocab {
        Vocab::new(["<pad>", "<unk>", "go", "."].map(String::from).to_vec()).unwrap()
    }

    #[test]
    fn unknown_words_are_unk_and_padding_is_pad() {
        let tokens = small().tokenize("Go, go home.");
        assert_eq!(tokens[..5], [2, 2, UNK_INDEX, 3, PAD_INDEX]);
        assert_eq!(tokens.len(), INSTRUCTION_TOKENS_LEN);
    }

    #[test]
    fn pad_to_cuts_long_lists() {
        assert_eq!(pad_to(vec![5, 6, 7], 2, 0), [5, 6]);
        assert_eq!(pad_to(vec![5], 3, 0), [5, 0, 0]);
    }

    #[test]
    fn new_refuses_words_without_pad_and_unk_first() {
        let err = Vocab::new(["<unk>", "<pad>"].map(String::from).to_vec()).unwrap_err();
        assert!(err.to_string().contains("PAD_INDEX"), "{err}");
    }

    #[test]
    fn check_names_the_inconsistent_field() {
        let mut vocab = small();
        vocab.stoi.insert("go".into(), 3);
        let err = vocab.check().unwrap_err().to_string();
        assert!(
            err.contains("instruction_vocab") && err.contains("`stoi`"),
            "{err}"
        );
        let mut vocab = small();
        vocab.word_list.push("go".into());
        vocab.itos.push("go".into());
        vocab.num_vocab = 5;
        let err = vocab.check().unwrap_err().to_string();
        assert!(err.contains("word2idx_dict"), "{err}");
    }
}
