//! The documents against the program, so that they cannot drift from it: every relative link
//! in the README, ARCHITECTURE.md, results/README.md and docs/ resolves (a `path#anchor` into
//! a markdown file names one of its headings), and every `sasra` command in a ```sh block of
//! the getting-started guide uses only flags its `--help` lists. Only `--help` runs, so this
//! takes seconds.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The documents whose links are checked, as paths relative to the root.
fn documents() -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "results/README.md"]
        .iter()
        .map(PathBuf::from)
        .collect();
    let mut guides: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ is readable")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .map(|p| Path::new("docs").join(p.file_name().expect("a file name")))
        .collect();
    guides.sort();
    docs.extend(guides);
    docs
}

fn read(relative: &Path) -> String {
    let path = root().join(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// Whether a line opens or closes a fenced code block (up to 3 spaces of indent, or any inside
/// a list item, as our documents indent them).
fn is_fence(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("```") || t.starts_with("~~~")
}

/// The text with fenced code blocks and inline code spans blanked (newlines kept, so byte
/// offsets still give line numbers): a `[x](y)` or a `# x` in code is neither link nor heading.
fn prose(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut fenced = false;
    for line in text.split_inclusive('\n') {
        if is_fence(line) {
            fenced = !fenced;
            out.extend(line.chars().map(|c| if c == '\n' { c } else { ' ' }));
        } else if fenced {
            out.extend(line.chars().map(|c| if c == '\n' { c } else { ' ' }));
        } else {
            out.push_str(line);
        }
    }
    blank_code_spans(&out)
}

/// Inline code spans (a run of n backticks to the next run of exactly n, within a paragraph)
/// replaced by spaces; an unclosed run is left as text.
fn blank_code_spans(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = chars.clone();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '`' {
            i += 1;
            continue;
        }
        let n = run_length(&chars, i);
        match closing_run(&chars, i + n, n) {
            Some(end) => {
                for c in &mut out[i..end + n] {
                    if *c != '\n' {
                        *c = ' ';
                    }
                }
                i = end + n;
            }
            None => i += n,
        }
    }
    out.into_iter().collect()
}

fn run_length(chars: &[char], start: usize) -> usize {
    chars[start..].iter().take_while(|&&c| c == '`').count()
}

/// Where the run of exactly `n` backticks that closes a span opened before `from` starts;
/// none if a blank line (the paragraph's end) comes first.
fn closing_run(chars: &[char], from: usize, n: usize) -> Option<usize> {
    let mut j = from;
    while j < chars.len() {
        if chars[j] == '\n' && chars.get(j + 1) == Some(&'\n') {
            return None;
        }
        if chars[j] == '`' {
            let m = run_length(chars, j);
            if m == n {
                return Some(j);
            }
            j += m;
        } else {
            j += 1;
        }
    }
    None
}

/// Every link target `[text](target)` (images too) in the prose, with its line (from 1).
fn links(prose: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = prose[from..].find("](") {
        let start = from + at + 2;
        let end = prose[start..].find(')').map_or(prose.len(), |e| start + e);
        let target = prose[start..end].trim().trim_start_matches('<');
        let target = target.split_whitespace().next().unwrap_or("");
        let line = prose[..start].matches('\n').count() + 1;
        found.push((line, target.trim_end_matches('>').to_string()));
        from = end;
    }
    found
}

/// GitHub's anchor for a heading: lower case, spaces to '-', every other character that is
/// not a letter, a digit, '-' or '_' dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a markdown file's ATX headings, a repeated one with GitHub's `-1`, `-2`.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    for line in prose(text).lines() {
        let Some(heading) = heading_text(line) else {
            continue;
        };
        let base = slug(heading);
        let n = seen.entry(base.clone()).or_insert(0);
        out.insert(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

/// The text of an ATX heading line (`## Text ##`), if it is one.
fn heading_text(line: &str) -> Option<&str> {
    let t = line.trim_start_matches(' ');
    if line.len() - t.len() > 3 {
        return None;
    }
    let level = t.chars().take_while(|&c| c == '#').count();
    if !(1..=6).contains(&level) {
        return None;
    }
    let rest = &t[level..];
    if !(rest.is_empty() || rest.starts_with(' ')) {
        return None;
    }
    Some(rest.trim().trim_end_matches('#').trim_end())
}

/// `%20` and the like decoded, as a browser reads a link.
fn percent_decoded(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(b)) => {
                out.push(b);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// What is wrong with one link of `doc`, if anything.
fn broken(doc: &Path, target: &str) -> Option<String> {
    let external = ["http:", "https:", "mailto:"];
    if target.is_empty()
        || target.starts_with('#')
        || external.iter().any(|x| target.starts_with(x))
    {
        return None;
    }
    let (path, anchor) = target.split_once('#').unwrap_or((target, ""));
    let relative = doc
        .parent()
        .unwrap_or(Path::new(""))
        .join(percent_decoded(path));
    let file = root().join(&relative);
    if !file.exists() {
        return Some(format!("{} does not exist", relative.display()));
    }
    let is_markdown = file.extension().is_some_and(|x| x == "md");
    if anchor.is_empty() || !is_markdown {
        return None;
    }
    let text = std::fs::read_to_string(&file).ok()?;
    let known = anchors(&text);
    (!known.contains(anchor)).then(|| format!("{} has no heading #{anchor}", relative.display()))
}

#[test]
fn every_relative_link_resolves() {
    let mut problems = Vec::new();
    let mut checked = 0;
    for doc in documents() {
        for (line, target) in links(&prose(&read(&doc))) {
            checked += 1;
            if let Some(why) = broken(&doc, &target) {
                problems.push(format!("{}:{line}: link ({target}): {why}", doc.display()));
            }
        }
    }
    assert!(
        checked > 20,
        "only {checked} links found: is the parser broken?"
    );
    assert!(
        problems.is_empty(),
        "broken links:\n{}",
        problems.join("\n")
    );
}

/// The `sasra ...` commands of the ```sh blocks of a markdown text, each with the line it
/// starts on: continuation lines joined, a trailing `# comment` and anything after a shell
/// operator (`&&`, `||`, `|`, `;`, `>`) dropped.
fn sh_commands(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let (mut in_sh, mut pending): (bool, Option<(usize, String)>) = (false, None);
    for (i, line) in text.lines().enumerate() {
        if is_fence(line) {
            in_sh = !in_sh && line.trim_start().trim_start_matches('`').trim() == "sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let (start, mut joined) = pending.take().unwrap_or((i + 1, String::new()));
        let piece = line.trim();
        match piece.strip_suffix('\\') {
            Some(head) => {
                joined.push_str(head);
                joined.push(' ');
                pending = Some((start, joined));
            }
            None => {
                joined.push_str(piece);
                if let Some(command) = sasra_command(&joined) {
                    found.push((start, command));
                }
            }
        }
    }
    found
}

/// The words of a shell line up to its first comment or operator, if it runs `sasra`.
fn sasra_command(line: &str) -> Option<String> {
    let stops = ["#", "&&", "||", "|", ";", ">", "2>", ">>"];
    let words: Vec<&str> = line
        .split_whitespace()
        .take_while(|w| !stops.iter().any(|s| w.starts_with(s)))
        .collect();
    (words.first() == Some(&"sasra")).then(|| words.join(" "))
}

/// The help text of the deepest subcommand that `words` (the command's words before its first
/// flag) names: trailing positional words are dropped until `--help` succeeds.
fn help_of(words: &[&str], cache: &mut BTreeMap<String, Option<String>>) -> Option<String> {
    (0..=words.len()).rev().find_map(|k| {
        let key = words[..k].join(" ");
        cache
            .entry(key)
            .or_insert_with(|| run_help(&words[..k]))
            .clone()
    })
}

fn run_help(words: &[&str]) -> Option<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(words)
        .arg("--help")
        .output()
        .expect("the sasra binary runs");
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Whether `help` names `flag` as a whole flag (`--seed` is not `--seeds`).
fn mentions(help: &str, flag: &str) -> bool {
    help.match_indices(flag).any(|(at, _)| {
        let next = help[at + flag.len()..].chars().next();
        !next.is_some_and(|c| c.is_alphanumeric() || c == '-' || c == '_')
    })
}

#[test]
fn the_getting_started_commands_parse_with_the_current_cli() {
    let guide = Path::new("docs/getting-started.md");
    let commands = sh_commands(&read(guide));
    assert!(
        commands.len() >= 10,
        "only {} sasra commands found in {}: is the parser broken?",
        commands.len(),
        guide.display()
    );
    let mut cache = BTreeMap::new();
    let mut problems = Vec::new();
    for (line, command) in &commands {
        let tokens: Vec<&str> = command.split_whitespace().skip(1).collect();
        let words: Vec<&str> = tokens
            .iter()
            .take_while(|t| !t.starts_with('-'))
            .copied()
            .collect();
        let Some(help) = help_of(&words, &mut cache) else {
            problems.push(format!(
                "{}:{line}: `{command}`: no --help",
                guide.display()
            ));
            continue;
        };
        for flag in tokens.iter().filter(|t| t.starts_with("--") && t.len() > 2) {
            let flag = flag.split('=').next().unwrap_or(flag);
            if !mentions(&help, flag) {
                let names = words.join(" ");
                problems.push(format!(
                    "{}:{line}: flag {flag} is not in `sasra {names} --help`",
                    guide.display()
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "commands that drifted:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_parsers_read_what_github_renders() {
    // Slugs as GitHub makes them, worked out by hand from its rule.
    assert_eq!(
        slug("The medium scale (started 2026-12-22; partial)"),
        "the-medium-scale-started-2026-12-22-partial"
    );
    assert_eq!(
        slug("Where we differ from VLN-CE's training"),
        "where-we-differ-from-vln-ces-training"
    );
    assert_eq!(slug("`sasra` on 1,500 episodes"), "sasra-on-1500-episodes");
    let text = "# A\n\n```sh\n# not a heading [x](nowhere.md)\n```\n\n## A\nsee `[y](code.md)` and [z](docs/z.md#b)\n";
    assert_eq!(
        anchors(text),
        ["a", "a-1"].iter().map(|s| s.to_string()).collect()
    );
    assert_eq!(links(&prose(text)), vec![(8, "docs/z.md#b".to_string())]);
    let sh = "```sh\nsasra eval --agent forward \\\n    --out x   # a comment\nls | sasra\nsasra map h --out m.png && sasra x --y\n```\nsasra outside --z\n";
    assert_eq!(
        sh_commands(sh),
        vec![
            (2, "sasra eval --agent forward --out x".to_string()),
            (5, "sasra map h --out m.png".to_string()),
        ]
    );
    assert!(mentions("  --seed <SEED>\n", "--seed"));
    assert!(!mentions("  --seeds <SEEDS>\n", "--seed"));
}
