use super::*;
use crate::{sample_paths, vocab, Preset};
use glam::Vec3;
use sasra_nav::{NavConfig, NavGrid};
use sasra_scene::gen::{generate, GenConfig};
use turn::{heading_change_deg, Turn};

#[test]
fn left_is_positive() {
    let forward = Vec3::NEG_Z;
    assert!((heading_change_deg(forward, Vec3::NEG_X) - 90.0).abs() < 1e-4);
    assert!((heading_change_deg(forward, Vec3::X) + 90.0).abs() < 1e-4);
    assert_eq!(Turn::from_deg(170.0), Some(Turn::Around));
    assert_eq!(Turn::from_deg(-50.0), Some(Turn::SlightRight));
    assert_eq!(Turn::from_deg(130.0), Some(Turn::SharpLeft));
    assert_eq!(Turn::from_deg(10.0), None);
}

/// A turn is said with its angle only when it is near that angle.
#[test]
fn angles_are_said_only_when_near() {
    assert!(Turn::Left
        .phrases(92.0)
        .contains(&"turn 90 degrees to the left"));
    assert!(!Turn::Left.phrases(70.0).iter().any(|p| p.contains("90")));
    assert!(!Turn::Around
        .phrases(155.0)
        .iter()
        .any(|p| p.contains("180")));
}

fn houses_and_paths(
    seeds: std::ops::Range<u64>,
    per_house: usize,
) -> Vec<(House, Vec<PathSample>)> {
    let cfg = Preset::Tiny.config();
    let gen = GenConfig {
        min_rooms: 5,
        ..GenConfig::default()
    };
    seeds
        .map(|seed| {
            let house = generate(seed, &gen);
            let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
            let mut rng = Rng::new(seed);
            let paths = sample_paths(&house, &grid, &cfg, per_house, &mut rng).unwrap();
            (house, paths)
        })
        .collect()
}

/// Many instructions over several houses: every word is in the R2R vocabulary.
#[test]
fn every_word_is_in_the_vocabulary() {
    let vocab = vocab();
    let mut checked = 0;
    for (seed, (house, paths)) in (0..).zip(houses_and_paths(0..4, 8)) {
        let mut rng = Rng::new(seed);
        for path in &paths {
            for text in describe_n(&house, path, 12, &mut rng) {
                let tokens = vocab.tokenize_and_index(&text);
                assert!(!tokens.contains(&sasra_data::UNK_INDEX), "{text}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 4 * 8 * 12);
}

/// Every entry of every table, rare ones included: each word is in the R2R vocabulary.
#[test]
fn every_phrase_word_is_in_the_vocabulary() {
    let vocab = vocab();
    let mut phrases: Vec<&str> = phrases::ALL
        .iter()
        .flat_map(|t| t.iter().copied())
        .collect();
    phrases.extend(turn::ALL.iter().flat_map(|t| t.iter().copied()));
    phrases.extend(look::ALL_COLOURS.iter().flat_map(|t| t.iter().copied()));
    for names in look::ALL_NAMES {
        phrases.extend(names.iter().flat_map(|n| [n.one, n.many]));
    }
    phrases.extend(
        phrases::ROOMS
            .iter()
            .flat_map(|r| phrases::room_names(*r).iter().copied()),
    );
    for p in phrases {
        for w in sasra_data::tokenize(p) {
            assert_ne!(vocab.index_of(&w), sasra_data::UNK_INDEX, "{w:?} in {p:?}");
        }
    }
}

/// One path gets different instructions, and their lengths differ: the detail level is drawn
/// per instruction.
#[test]
fn instructions_of_one_path_vary_in_wording_and_length() {
    let (house, paths) = houses_and_paths(3..4, 4).remove(0);
    let mut rng = Rng::new(9);
    for path in &paths {
        let texts = describe_n(&house, path, 12, &mut rng);
        let distinct: std::collections::BTreeSet<&String> = texts.iter().collect();
        assert!(distinct.len() >= 10, "{texts:#?}");
        let lengths: Vec<usize> = texts.iter().map(|t| t.split_whitespace().count()).collect();
        let (lo, hi) = (lengths.iter().min().unwrap(), lengths.iter().max().unwrap());
        assert!(hi - lo >= 5, "{lengths:?}");
    }
}

/// The words the composer writes between table entries ("with the", "after them", "is"), read
/// from the string literals of its source, are in the R2R vocabulary too.
#[test]
fn every_word_the_composer_writes_itself_is_in_the_vocabulary() {
    let vocab = vocab();
    let sources = [
        include_str!("compose/mod.rs"),
        include_str!("compose/legs.rs"),
        include_str!("compose/doors.rs"),
        include_str!("compose/stop.rs"),
        include_str!("compose/words.rs"),
    ];
    let mut checked = 0;
    for line in sources.iter().flat_map(|s| s.lines()) {
        if line.trim_start().starts_with("//") {
            continue;
        }
        // Every other piece between quotes is inside a literal.
        for literal in line.split('"').skip(1).step_by(2) {
            let mut text = String::new();
            let mut depth = 0;
            for c in literal.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ if depth == 0 => text.push(c),
                    _ => {}
                }
            }
            for w in sasra_data::tokenize(&text) {
                assert_ne!(
                    vocab.index_of(&w),
                    sasra_data::UNK_INDEX,
                    "{w:?} in {literal:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} words");
}
