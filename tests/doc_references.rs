//! Every file that the documentation names exists in this repository: the Markdown files
//! (README.md, docs/, fuzz/README.md) and every rustdoc comment (`///`, `//!`) of the sources.
//! A user of the repository has nothing else, so a reference to a file outside it (a design
//! brief, a sibling checkout) or to a file that was renamed is a broken promise.
//!
//! What counts as a reference:
//! - a path that starts with a top-level directory of the repository (`docs/…`, `src/…`,
//!   `crates/…`, `fixtures/…`, …), or with `../`, or an absolute path (which never resolves:
//!   it names a file of one machine), or a Markdown link target;
//! - a bare file name ending in `.md` (`mechanics.md`), which must be some file of the
//!   repository, unless it is one of the files a command writes (listed below).
//!
//! Paths in Markdown are resolved against the file's directory and the repository root;
//! paths in Rust sources against the crate's root and the repository root.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Directories at the top of the repository that a path may start with.
const TOP_DIRS: [&str; 11] = [
    "benches", "crates", "docs", "examples", "fixtures", "fuzz", "src", "tests", "xtask", ".ci",
    ".cargo",
];

/// Directories of any Unix system, which documentation may name (`/proc/cpuinfo`).
const SYSTEM_DIRS: [&str; 6] = ["bin", "dev", "etc", "proc", "tmp", "usr"];

/// Files that commands write (not shipped, so they need not exist): `cargo xtask
/// reproduce-paper` writes its report under `target/`.
const WRITTEN_FILES: [&str; 1] = ["report.md"];

/// Directories never scanned: build output and the fuzzer's own workspace output.
fn skipped(dir: &Path) -> bool {
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name == "target" || name == ".git" || name == "artifacts" || name == "corpus"
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if !skipped(&p) {
                walk(&p, out);
            }
        } else {
            out.push(p);
        }
    }
}

/// Every file of the repository (outside build output), relative to the root.
fn repository_files() -> Vec<PathBuf> {
    let root = root();
    let mut all = Vec::new();
    walk(&root, &mut all);
    all.into_iter()
        .map(|p| p.strip_prefix(&root).unwrap().to_path_buf())
        .collect()
}

/// Characters a path token is made of.
fn path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | '*')
}

/// Candidate path tokens of one line: maximal runs of path characters, trailing dots trimmed.
fn tokens(line: &str) -> Vec<String> {
    line.split(|c: char| !path_char(c))
        .map(|t| t.trim_end_matches('.').trim_start_matches("./"))
        .filter(|t| !t.is_empty())
        .map(str::to_string)
        .collect()
}

/// Markdown link targets `](target)` of one line, without anchors; web links left out.
fn link_targets(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        let target = rest[..end].split('#').next().unwrap_or("").trim();
        // Only targets that look like files: math such as `D_[q,s](z)` is no link.
        let file_like = target.contains('.') || target.contains('/');
        if file_like && !target.contains("://") && !target.starts_with("mailto:") {
            out.push(target.to_string());
        }
        rest = &rest[end..];
    }
    out
}

/// Whether `token` names a file of the repository that must exist.
fn is_reference(token: &str) -> bool {
    if token.starts_with("../") {
        return true;
    }
    if let Some(abs) = token.strip_prefix('/') {
        // An absolute path (`/work/…`) names a file of one machine, never of the repository;
        // the system's own files (`/proc/cpuinfo`, `/usr/bin/time`) are every Unix machine's.
        let parts: Vec<&str> = abs.split('/').filter(|c| !c.is_empty()).collect();
        return parts.len() >= 2 && !SYSTEM_DIRS.contains(&parts[0]);
    }
    if let Some((first, rest)) = token.split_once('/') {
        // A directory with something after it, and a file-like last part or a directory.
        return TOP_DIRS.contains(&first) && !rest.is_empty();
    }
    token.ends_with(".md") && token.len() > 3
}

/// Whether `name` matches `pattern`, in which `*` stands for any run of characters.
fn glob_match(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &name[first.len()..];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    rest.ends_with(last)
}

/// Whether `token`, found in `file`, names something that exists.
fn resolves(token: &str, file: &Path, files: &BTreeSet<PathBuf>) -> bool {
    let root = root();
    if token.starts_with('/') {
        return false;
    }
    if token.contains('*') {
        // A pattern names the files it matches: at least one must exist.
        return files
            .iter()
            .any(|f| f.to_str().is_some_and(|f| glob_match(token, f)));
    }
    let base = file.parent().unwrap_or(Path::new(""));
    // The crate a source file belongs to: the nearest ancestor with a Cargo.toml.
    let mut crate_root = base.to_path_buf();
    while !root.join(&crate_root).join("Cargo.toml").exists() {
        if !crate_root.pop() {
            break;
        }
    }
    for dir in [base, crate_root.as_path(), Path::new("")] {
        if root.join(dir).join(token).exists() {
            return true;
        }
    }
    if !token.contains('/') {
        // A bare Markdown name: some file of the repository, or one that a command writes.
        return WRITTEN_FILES.contains(&token)
            || files
                .iter()
                .any(|f| f.file_name().and_then(|n| n.to_str()) == Some(token));
    }
    false
}

/// The documentation lines of `file`: all of a Markdown file, the rustdoc comments of Rust.
fn doc_lines(file: &Path) -> Option<Vec<(usize, String)>> {
    let ext = file.extension().and_then(|e| e.to_str())?;
    let text = std::fs::read_to_string(root().join(file)).ok()?;
    let lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.to_string()));
    match ext {
        "md" => Some(lines.collect()),
        "rs" => Some(
            lines
                .filter(|(_, l)| {
                    let t = l.trim_start();
                    t.starts_with("///") || t.starts_with("//!")
                })
                .collect(),
        ),
        _ => None,
    }
}

/// Every broken reference of the repository's documentation, and how many were checked.
fn broken_references() -> (Vec<String>, usize) {
    let all = repository_files();
    let files: BTreeSet<PathBuf> = all.iter().cloned().collect();
    let (mut broken, mut checked) = (Vec::new(), 0);
    for file in &all {
        let Some(lines) = doc_lines(file) else {
            continue;
        };
        let markdown = file.extension().is_some_and(|e| e == "md");
        for (n, line) in lines {
            let mut refs: Vec<String> = tokens(&line)
                .into_iter()
                .filter(|t| is_reference(t))
                .collect();
            if markdown {
                refs.extend(link_targets(&line));
            }
            refs.sort();
            refs.dedup();
            for r in refs {
                checked += 1;
                if !resolves(&r, file, &files) {
                    broken.push(format!("{}:{n}: {r}", file.display()));
                }
            }
        }
    }
    (broken, checked)
}

#[test]
fn documentation_names_only_files_of_the_repository() {
    let (broken, checked) = broken_references();
    // The docs do cite files (docs/mechanics.md from the code, fixtures from the guides):
    // a scan that finds none is not looking.
    assert!(checked >= 50, "only {checked} references found");
    assert!(
        broken.is_empty(),
        "{} of {checked} references name no file of the repository:\n  {}",
        broken.len(),
        broken.join("\n  ")
    );
}

#[test]
fn the_scan_sees_a_missing_file() {
    let files: BTreeSet<PathBuf> = repository_files().into_iter().collect();
    let here = Path::new("tests/doc_references.rs");
    for missing in [
        "design.md",
        "docs/nowhere.md",
        "../shared/paper.txt",
        "/work/brief/notes.md",
        "crates/grasp-geom/tests/nothing_*.rs",
    ] {
        assert!(is_reference(missing), "{missing}");
        assert!(!resolves(missing, here, &files), "{missing}");
    }
    for present in [
        "docs/mechanics.md",
        "mechanics.md",
        "fixtures/fig4.json",
        "README.md",
        "crates/grasp-fem-linear/tests/fem_*.rs",
    ] {
        assert!(is_reference(present), "{present}");
        assert!(resolves(present, here, &files), "{present}");
    }
    // Not references: output names, words with a slash that is no repository path.
    for word in ["report.json", "N/m", "s_q/L", "/proc/cpuinfo", "/dev/null"] {
        assert!(!is_reference(word), "{word}");
    }
    assert_eq!(
        link_targets("see [the model](mechanics.md#models) and [web](https://x.org)"),
        vec!["mechanics.md".to_string()]
    );
    assert!(link_targets("D_[q,s](z)").is_empty());
}
