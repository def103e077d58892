//! `sasra show`: one episode of a trained agent drawn step by step (the paper's Figure 4).

mod common;

use common::{refs, sasra, sasra_fails, temp_dir, tiny_bench, train_tiny};

#[test]
fn show_draws_each_step_of_an_episode_the_same_way_twice() {
    let dir = temp_dir("show");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 1);
    train_tiny(&dir.join("bench"), "sasra", &dir.join("run"), &[], &[]);
    let show = |episode: &str, out: &str| {
        vec![
            "show".to_owned(),
            "--checkpoint".into(),
            d("run/checkpoint.safetensors"),
            "--split".into(),
            d("bench/val_unseen"),
            "--scenes".into(),
            d("bench/scenes"),
            "--episode".into(),
            episode.into(),
            "--out".into(),
            d(out),
            "--max-steps".into(),
            "5".into(),
            "--overview".into(),
            "4".into(),
        ]
    };

    // An id the split does not hold: the error names the split and says which ids it has.
    let err = sasra_fails(&refs(&show("999999999", "none")));
    assert!(
        err.contains("val_unseen.json.gz") && err.contains("no episode 999999999"),
        "{err}"
    );
    let id: String = err
        .split("the first ids are ")
        .nth(1)
        .unwrap_or_else(|| panic!("{err}"))
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();

    let said = sasra(&refs(&show(&id, "a")));
    assert!(said.contains("episode.gif"), "{said}");
    let out = dir.join("a");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("episode.json")).unwrap()).unwrap();
    let steps = summary["steps"].as_array().unwrap().len();
    assert!((1..=5).contains(&steps), "{summary}");
    for i in 0..steps {
        assert!(out.join(format!("step_{i:03}.png")).is_file(), "step {i}");
    }
    assert!(!out.join(format!("step_{steps:03}.png")).exists());
    for key in ["success", "spl", "ndtw", "distance_to_goal"] {
        assert!(summary["metrics"][key].is_number(), "{summary}");
    }
    assert_eq!(summary["episode_id"].to_string(), id);
    let gif = std::fs::read(out.join("episode.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"), "not a GIF");
    assert!(out.join("overview.png").is_file());

    // The same episode drawn again: the same bytes.
    sasra(&refs(&show(&id, "b")));
    for f in [
        "episode.gif",
        "overview.png",
        "step_000.png",
        "episode.json",
    ] {
        let (a, b) = (out.join(f), dir.join("b").join(f));
        assert!(
            std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
            "{f} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
