//! The shape of the library's public surface and files (issue 12), checked on the source
//! text of `crates/*/src` so that it cannot silently regress:
//!
//! - no public function takes more than five parameters (`self` not counted) and none takes
//!   a bare `bool` (an enum names what the flag means: `StepBound`, `ConstantTerm`, ...);
//! - no `#[allow(clippy::too_many_arguments)]` in library code;
//! - no source file above 600 lines, generated rule tables excepted (one file, one idea).
//!
//! The scanner is deliberately simple (it reads `pub fn` headers up to the matching
//! parenthesis, nesting counted), so each rule is tested on a sample it must flag.

use std::path::{Path, PathBuf};

/// Files longer than this hold more than one idea (issue 12 says "about 600").
const MAX_LINES: usize = 600;
/// Generated tables, which are data rather than ideas.
const GENERATED: &[&str] = &["triangle_tables.rs"];
/// Test-support crates, whose oracles may stay long where one file is one oracle (issue 12).
const TEST_SUPPORT: &[&str] = &["testkit"];

fn sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates");
    let mut out = Vec::new();
    let mut stack: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("crates/")
        .map(|e| e.expect("entry").path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            !TEST_SUPPORT.contains(&name)
        })
        .map(|p| p.join("src"))
        .filter(|p| p.is_dir())
        .collect();
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("a source folder") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Each public function's name and parameter list (the text between its parentheses).
fn public_fns(src: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = src;
    while let Some(at) = rest.find("pub fn ") {
        let after = &rest[at + "pub fn ".len()..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // The parameter list starts at the first '(' after the (possibly generic) name.
        let Some(open) = after.find('(') else { break };
        let mut depth = 0usize;
        let mut end = open;
        for (i, c) in after[open..].char_indices() {
            match c {
                '(' => depth += 1,
                ')' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push((name, after[open + 1..end].to_string()));
        rest = &after[end..];
    }
    out
}

/// Top-level parameters of a list (commas inside <>, (), [] do not split).
fn parameters(list: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut depth, mut cur) = (0i32, String::new());
    for c in list.chars() {
        match c {
            '<' | '(' | '[' => depth += 1,
            '>' | ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    out.into_iter()
        .map(|p| p.trim().to_string())
        .filter(|p| !p.is_empty() && !p.ends_with("self") && !p.starts_with("self:"))
        .collect()
}

/// What is wrong with the public functions of one source text.
fn violations(src: &str) -> Vec<String> {
    let mut bad = Vec::new();
    for (name, list) in public_fns(src) {
        let ps = parameters(&list);
        if ps.len() > 5 {
            bad.push(format!("fn {name} takes {} parameters", ps.len()));
        }
        for p in &ps {
            if p.rsplit(':').next().is_some_and(|t| t.trim() == "bool") {
                bad.push(format!("fn {name} takes a bare bool ({p})"));
            }
        }
    }
    if src.contains("too_many_arguments") {
        bad.push("allows clippy::too_many_arguments".into());
    }
    bad
}

#[test]
fn the_scanner_flags_what_it_must() {
    let sample = "pub fn ok(a: f64, b: Vec<(f64, f64)>) -> f64 { 0.0 }\n\
                  pub fn long<T>(a: u8, b: u8, c: u8, d: u8, e: u8, f: u8) {}\n\
                  pub fn flag(&self, checked: bool) {}\n\
                  pub fn fine(&mut self, map: HashMap<u8, bool>) {}\n";
    let v = violations(sample);
    assert_eq!(v.len(), 2, "{v:?}");
    assert!(v[0].contains("long takes 6"), "{v:?}");
    assert!(v[1].contains("flag takes a bare bool"), "{v:?}");
    assert_eq!(violations("#[allow(clippy::too_many_arguments)]").len(), 1);
}

#[test]
fn public_functions_take_at_most_five_named_parameters() {
    let mut bad = Vec::new();
    for f in sources() {
        let src = std::fs::read_to_string(&f).expect("a readable source");
        for v in violations(&src) {
            bad.push(format!("{}: {v}", f.display()));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn no_source_file_holds_several_ideas() {
    let mut long = Vec::new();
    for f in sources() {
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if GENERATED.contains(&name) {
            continue;
        }
        let lines = std::fs::read_to_string(&f)
            .expect("a readable source")
            .lines()
            .count();
        if lines > MAX_LINES {
            long.push(format!("{}: {lines} lines", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "split by idea (issue 12):\n{}",
        long.join("\n")
    );
}
