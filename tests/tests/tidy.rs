//! Tidy check: every `.rs` file in the workspace opens with a `//!` comment.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        let name = name.to_string_lossy();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_rust_file_opens_with_a_module_doc() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut files = Vec::new();
    for sub in ["crates", "xtask", "tests", "benches", "python"] {
        rust_files(&root.join(sub), &mut files);
    }
    assert!(files.len() > 10);
    let bad: Vec<_> = files
        .iter()
        .filter(|f| !std::fs::read_to_string(f).unwrap().starts_with("//!"))
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        bad.is_empty(),
        "files without a leading `//!` doc:\n{}",
        bad.join("\n")
    );
}

/// The longest a function may be, in lines, outside tests.
const MAX_FUNCTION_LINES: usize = 120;

/// Functions allowed to be longer, with the reason.
const LONG_FUNCTIONS: &[(&str, &str)] = &[];

/// `(name, first line, length)` of every `fn` in `text` before its
/// `#[cfg(test)]` module, by brace counting (strings with unbalanced braces
/// would confuse it; none exist in this workspace).
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .iter()
        .position(|l| l.trim() == "#[cfg(test)]")
        .unwrap_or(lines.len());
    let mut out = Vec::new();
    for (i, line) in lines[..end].iter().enumerate() {
        let t = line.trim_start();
        let Some(pos) = t.find("fn ") else { continue };
        let head = &t[..pos];
        let is_fn = head.split_whitespace().all(|w| {
            matches!(
                w,
                "pub" | "pub(crate)" | "const" | "unsafe" | "async" | "extern"
            )
        });
        if !is_fn || t.starts_with("//") {
            continue;
        }
        let name: String = t[pos + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let (mut depth, mut opened) = (0i64, false);
        for (j, l) in lines[i..end].iter().enumerate() {
            if !opened && l.contains(';') && !l.contains('{') {
                break; // a declaration without a body
            }
            for c in l.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if opened && depth == 0 {
                out.push((name.clone(), i + 1, j + 1));
                break;
            }
        }
    }
    out
}

#[test]
fn no_function_is_longer_than_one_screen() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut files = Vec::new();
    for sub in ["crates", "xtask", "python"] {
        rust_files(&root.join(sub), &mut files);
    }
    let mut long = Vec::new();
    for f in files.iter().filter(|f| {
        let s = f.to_string_lossy();
        !s.contains("/tests/") && !s.contains("/benches/")
    }) {
        let text = std::fs::read_to_string(f).unwrap();
        for (name, line, len) in functions(&text) {
            let allowed = LONG_FUNCTIONS.iter().any(|(n, _)| *n == name);
            if len > MAX_FUNCTION_LINES && !allowed {
                long.push(format!("{}:{line} `{name}` has {len} lines", f.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them, or allow-list one with a reason):\n{}",
        long.join("\n")
    );
}

#[test]
fn the_function_finder_measures_a_known_function() {
    // A four-line function and a declaration: the oracle is counting by eye.
    let text = "fn a() {\n    let x = 1;\n    x\n}\ntrait T { fn b(&self); }\n";
    assert_eq!(functions(text), vec![("a".to_owned(), 1, 4)]);
}
