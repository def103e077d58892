use crate::args::{DataCommand, PresetArg};
use anyhow::{bail, Context, Result};
use sasra_data::{
    ground_truth_path, read_dataset, read_ground_truth, split_stats, write_dataset,
    write_ground_truth, SplitStats, Summary,
};
use sasra_episodes::{generate_benchmark, Preset};
use std::path::{Path, PathBuf};

pub fn run(cmd: DataCommand) -> Result<()> {
    match cmd {
        DataCommand::Gen { preset, seed, out } => gen(preset, seed, &out),
        DataCommand::Stats { files, json } => stats(&files, json),
        DataCommand::Convert { input, output } => convert(&input, &output),
        DataCommand::Check {
            split,
            scenes,
            json,
        } => check(&split, &scenes, json.as_deref()),
        DataCommand::Shuffle { split, out, seed } => shuffle(&split, &out, seed),
    }
}

fn gen(preset: PresetArg, seed: u64, out: &Path) -> Result<()> {
    let cfg = match preset {
        PresetArg::Tiny => Preset::Tiny,
        PresetArg::Paper => Preset::Paper,
    }
    .config();
    let progress = super::progress::Progress::new("houses");
    let summary = generate_benchmark(&cfg, seed, out, &|_stage, done, total| {
        progress.update(done, total)
    })?;
    progress.finish();
    let files: Vec<PathBuf> = summary
        .splits
        .iter()
        .map(|s| out.join(&s.split).join(format!("{}.json.gz", s.split)))
        .collect();
    stats(&files, false)?;
    say!("scenes: {}", out.join("scenes").display());
    Ok(())
}

fn is_ground_truth(file: &Path) -> bool {
    file.to_string_lossy().ends_with("_gt.json.gz")
}

fn stats(files: &[PathBuf], json: bool) -> Result<()> {
    let mut all = Vec::new();
    for f in files {
        let dataset = read_dataset(f)?;
        let gt = match Some(ground_truth_path(f)).filter(|g| g.exists()) {
            Some(g) => Some(read_ground_truth(&g)?),
            None => None,
        };
        all.push((f, split_stats(&dataset, gt.as_ref())));
    }
    if json {
        for (f, s) in &all {
            let line = serde_json::json!({ "file": f, "stats": s });
            say!("{line}");
        }
    } else {
        say!("{}", table(&all));
    }
    Ok(())
}

fn mean_sd(s: Option<Summary>, digits: usize) -> String {
    s.map_or("-".into(), |s| {
        format!("{:.d$} ± {:.d$}", s.mean, s.std, d = digits)
    })
}

fn range(s: Option<Summary>) -> String {
    range_of(s, 2)
}

fn range_of(s: Option<Summary>, digits: usize) -> String {
    s.map_or("-".into(), |s| {
        format!("{:.d$} .. {:.d$}", s.min, s.max, d = digits)
    })
}

fn rows(s: &SplitStats) -> Vec<(&'static str, String)> {
    let a = s.expert_actions;
    let mix = |n: fn(&sasra_data::ActionStats) -> usize| {
        a.map_or("-".into(), |a| {
            let total = (a.stop + a.forward + a.left + a.right).max(1);
            format!("{} ({:.1}%)", n(&a), 100.0 * n(&a) as f64 / total as f64)
        })
    };
    vec![
        ("episodes", s.episodes.to_string()),
        ("scenes", s.scenes.to_string()),
        ("paths", s.paths.to_string()),
        ("geodesic distance (m)", mean_sd(s.geodesic_distance_m, 2)),
        ("  range", range(s.geodesic_distance_m)),
        ("reference-path points", mean_sd(s.reference_path_points, 1)),
        ("instruction words", mean_sd(s.instruction_words, 1)),
        ("  range", range_of(s.instruction_words, 0)),
        (
            "expert actions / episode",
            mean_sd(a.map(|a| a.per_episode), 1),
        ),
        ("  STOP", mix(|a| a.stop)),
        ("  MOVE_FORWARD", mix(|a| a.forward)),
        ("  TURN_LEFT", mix(|a| a.left)),
        ("  TURN_RIGHT", mix(|a| a.right)),
        (
            "known tokens",
            format!("{:.2}%", 100.0 * s.known_token_fraction),
        ),
        (
            "vocabulary used",
            format!("{:.1}%", 100.0 * s.vocab_used_fraction),
        ),
        ("distinct words", s.distinct_words.to_string()),
    ]
}

/// One column per file, the quantities as rows.
fn table(all: &[(&PathBuf, SplitStats)]) -> String {
    let columns: Vec<Vec<(&str, String)>> = all.iter().map(|(_, s)| rows(s)).collect();
    let header: Vec<String> = (1..).zip(all).map(|(k, (f, _))| short_name(k, f)).collect();
    let label_w = columns[0].iter().map(|r| r.0.len()).max().unwrap_or(0);
    let col_w: Vec<usize> = (0..all.len())
        .map(|c| {
            let cells = columns[c].iter().map(|r| r.1.chars().count());
            cells.chain([header[c].chars().count()]).max().unwrap_or(0)
        })
        .collect();
    let mut out = format!("{:label_w$}", "");
    for (h, w) in header.iter().zip(&col_w) {
        out += &format!("  {h:>w$}");
    }
    for (r, (label, _)) in columns[0].iter().enumerate() {
        out += &format!("\n{label:label_w$}");
        for (column, w) in columns.iter().zip(&col_w) {
            out += &format!("  {:>w$}", column[r].1);
        }
    }
    for (k, (f, _)) in (1..).zip(all) {
        out += &format!("\n[{k}] {}", f.display());
    }
    out
}

/// `[k] <split>`: short enough for a column; the legend under the table gives the paths.
fn short_name(k: usize, f: &Path) -> String {
    let name = f
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!("[{k}] {}", name.trim_end_matches(".json.gz"))
}

pub(crate) fn shuffle(split: &Path, out: &Path, seed: u64) -> Result<()> {
    let split_file = super::eval::split_file(split)?;
    let gt_file = sasra_data::ground_truth_path(&split_file);
    let name = split_file
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_suffix(".json.gz"))
        .with_context(|| format!("{}: not a {{name}}.json.gz", split_file.display()))?
        .to_owned();
    let mut d = read_dataset(&split_file)?;
    let gt = read_ground_truth(&gt_file)?;
    sasra_episodes::shuffle_instructions(&mut d, seed)
        .with_context(|| format!("cannot shuffle {}", split_file.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let (to_split, to_gt) = (
        out.join(format!("{name}.json.gz")),
        out.join(format!("{name}_gt.json.gz")),
    );
    write_dataset(&d, &to_split).with_context(|| format!("cannot write {}", to_split.display()))?;
    write_ground_truth(&gt, &to_gt).with_context(|| format!("cannot write {}", to_gt.display()))?;
    say!(
        "wrote {} ({} episodes, each with the instruction of an episode on another path; seed {seed}) and {}",
        to_split.display(),
        d.episodes.len(),
        to_gt.display()
    );
    Ok(())
}

fn convert(input: &Path, output: &Path) -> Result<()> {
    if is_ground_truth(input) {
        let gt = read_ground_truth(input)?;
        write_ground_truth(&gt, output)
            .with_context(|| format!("cannot write {}", output.display()))?;
        say!(
            "wrote {} ({} episodes of ground truth)",
            output.display(),
            gt.len()
        );
    } else {
        let d = read_dataset(input)?;
        write_dataset(&d, output).with_context(|| format!("cannot write {}", output.display()))?;
        say!("wrote {} ({} episodes)", output.display(), d.episodes.len());
    }
    Ok(())
}

/// `sasra data check`: the split against its scenes, a table of what fails.
fn check(split: &Path, scenes: &Path, json: Option<&Path>) -> Result<()> {
    let file = super::eval::split_file(split)?;
    let env = sasra_env::EnvConfig::default();
    let progress = super::progress::Progress::new("episodes");
    let report = sasra_eval::check_split(&file, scenes, &env, &|d, t| progress.update(d, t))?;
    progress.finish();
    say!(
        "{}: checked {} of {} episodes against {}",
        file.display(),
        report.checked,
        report.episodes,
        scenes.display()
    );
    if !report.missing_scenes.is_empty() {
        let need: usize = report.missing_scenes.values().sum();
        say!(
            "{} scenes missing (needed by {need} episodes):",
            report.missing_scenes.len()
        );
        for (id, n) in &report.missing_scenes {
            say!(
                "  {id} ({n} episodes): no such file under {}",
                scenes.display()
            );
        }
    }
    for (id, why) in &report.unusable_scenes {
        say!("scene {id} cannot be used: {why}");
    }
    say!("{:<45} {:>8}  first episodes", "problem", "episodes");
    let kinds = sasra_eval::PROBLEMS
        .iter()
        .chain(std::iter::once(&sasra_eval::EXPERT_FAILS));
    for kind in kinds {
        let ids: Vec<String> = report
            .per_episode
            .iter()
            .filter(|e| e.problems.iter().any(|p| p == kind))
            .take(5)
            .map(|e| e.episode_id.to_string())
            .collect();
        let n = report.problems.get(*kind).copied().unwrap_or(0);
        say!("{:<45} {:>8}  {}", kind, n, ids.join(" "));
    }
    let mut diffs = report.geodesic_differences_m();
    if !diffs.is_empty() {
        diffs.sort_by(f64::total_cmp);
        say!(
            "geodesic distance, ours against the file's, over {} episodes: median |difference| {:.3} m, 95th percentile {:.3} m, largest {:.3} m",
            diffs.len(),
            diffs[diffs.len() / 2],
            diffs[(diffs.len() * 95 / 100).min(diffs.len() - 1)],
            diffs[diffs.len() - 1]
        );
    }
    let mut nav = report.navmesh_differences_m();
    if !nav.is_empty() {
        nav.sort_by(f64::total_cmp);
        say!(
            "geodesic distance on the shipped navmeshes ({} scenes), against the file's, over {} episodes: median |difference| {:.3} m, largest {:.3} m",
            report.navmeshes.len(),
            nav.len(),
            nav[nav.len() / 2],
            nav[nav.len() - 1]
        );
    }
    if let Some(path) = json {
        let bytes = serde_json::to_vec_pretty(&report)?;
        sasra_scene::write_atomic(path, &bytes)?;
        say!("wrote {}", path.display());
    }
    if !report.passed() {
        bail!("the split does not pass its checks (see the table above)");
    }
    say!("every episode passes");
    Ok(())
}
