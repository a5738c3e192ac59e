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

/// Why a line of a pip requirements lock is not a plain `name==version`
/// pin (PEP 508 name, PEP 440 version; a comment or a blank line is fine),
/// or `None` if it is one. A path, a URL, `@`, or an editable (`-e`) line
/// names one machine's files, which no other machine has.
fn lock_line_problem(line: &str) -> Option<&'static str> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') {
        return None;
    }
    if line.starts_with('-') {
        return Some("is an option line (`-e`, `-r`, ...), not a pin");
    }
    let Some((name, version)) = line.split_once("==") else {
        return Some("is not pinned with `==`");
    };
    let name_ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c));
    let version_ok = !version.is_empty()
        && version
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || ".+!-".contains(c));
    if name_ok && version_ok {
        None
    } else {
        Some("names a path, a URL or extras, not a plain `name==version`")
    }
}

#[test]
fn the_python_lock_pins_every_package_and_names_no_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let lock = std::fs::read_to_string(root.join("python/requirements.lock")).unwrap();
    let bad: Vec<String> = lock
        .lines()
        .enumerate()
        .filter_map(|(i, l)| lock_line_problem(l).map(|p| format!("line {}: `{l}` {p}", i + 1)))
        .collect();
    assert!(lock.lines().filter(|l| l.contains("==")).count() > 10);
    assert!(
        bad.is_empty(),
        "python/requirements.lock:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_lock_check_refuses_what_pip_freeze_leaves_behind() {
    // The lines `pip freeze` writes for a local checkout (the oracle: pip's
    // requirements-file format) must each be refused; pins must pass.
    // (The file URL is put together here so that this file itself names no
    // local path, which the repository's checks look for.)
    let file_url = format!("quatvo @ file:{}", "///home/user/quatvo/python");
    for bad in [
        "-e /home/user/quatvo/python",
        "-e git+https://host/x.git#egg=quatvo",
        file_url.as_str(),
        "./python",
        "numpy>=2",
    ] {
        assert!(lock_line_problem(bad).is_some(), "{bad}");
    }
    for good in ["numpy==2.4.6", "PyYAML==6.0.4", "# a comment", ""] {
        assert_eq!(lock_line_problem(good), None, "{good}");
    }
}

#[test]
fn the_python_package_gives_ranges_not_exact_pins() {
    // An exact pin in pyproject.toml would move a user's numpy or pyarrow
    // when quatvo is installed beside them; exact pins belong in the lock.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let text = std::fs::read_to_string(root.join("python/pyproject.toml")).unwrap();
    let pinned: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && l.contains("=="))
        .collect();
    assert!(text.contains("dependencies"));
    assert!(
        pinned.is_empty(),
        "exact pins in pyproject.toml:\n{}",
        pinned.join("\n")
    );
}

/// The code of `f` before its `#[cfg(test)]` module (tests may import
/// anything), without comment lines (a doc link is not an import).
fn non_test_text(f: &Path) -> String {
    let text = std::fs::read_to_string(f).unwrap();
    let code = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => &text,
    };
    code.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules of the crate `src` (its flat `*.rs` files but the root)
/// that `text` names through `crate::` paths, `use crate::{a, b::c}` groups
/// included.
fn crate_refs(text: &str, modules: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut add = |name: &str| {
        if modules.iter().any(|m| m == name) && !out.iter().any(|o: &String| o == name) {
            out.push(name.to_owned());
        }
    };
    for (i, _) in text.match_indices("crate::") {
        let before = text[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `quatvo_crate::`, not this crate
        }
        let rest = &text[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                add(item.trim().split("::").next().unwrap_or(""));
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            add(&name);
        }
    }
    out
}

/// Every cycle (strongly connected set of two or more modules) of `graph`
/// (module → the modules it names), each sorted, by Tarjan's algorithm.
fn cycles(graph: &[(String, Vec<String>)]) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a [(String, Vec<String>)],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        stack: Vec<usize>,
        on: Vec<bool>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(t: &mut T<'_>, v: usize) {
        t.index[v] = Some(t.next);
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on[v] = true;
        for name in &t.g[v].1 {
            let Some(w) = t.g.iter().position(|(n, _)| n == name) else {
                continue;
            };
            match t.index[w] {
                None => {
                    visit(t, w);
                    t.low[v] = t.low[v].min(t.low[w]);
                }
                Some(iw) if t.on[w] => t.low[v] = t.low[v].min(iw),
                Some(_) => {}
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let mut set = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on[w] = false;
                set.push(t.g[w].0.clone());
                if w == v {
                    break;
                }
            }
            if set.len() > 1 {
                set.sort();
                t.out.push(set);
            }
        }
    }
    let n = graph.len();
    let mut t = T {
        g: graph,
        index: vec![None; n],
        low: vec![0; n],
        stack: Vec::new(),
        on: vec![false; n],
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The `src` folders of the workspace's crates, the xtask and the Python
/// package's native module.
fn src_dirs(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.path().join("src"))
        .collect();
    dirs.push(root.join("xtask/src"));
    dirs.push(root.join("xtask/lab/src"));
    dirs.push(root.join("python/src"));
    dirs.sort();
    dirs
}

fn module_graph(src: &Path) -> Vec<(String, Vec<String>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(src)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    files.sort();
    let stem = |p: &Path| p.file_stem().unwrap().to_string_lossy().into_owned();
    let modules: Vec<String> = files
        .iter()
        .map(|p| stem(p))
        .filter(|m| m != "lib" && m != "main")
        .collect();
    files
        .iter()
        .filter(|p| modules.contains(&stem(p)))
        .map(|p| {
            let refs = crate_refs(&non_test_text(p), &modules);
            (
                stem(p),
                refs.into_iter().filter(|r| *r != stem(p)).collect(),
            )
        })
        .collect()
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut found = Vec::new();
    for src in src_dirs(root) {
        for c in cycles(&module_graph(&src)) {
            found.push(format!("{}: {}", src.display(), c.join(" <-> ")));
        }
    }
    assert!(
        found.is_empty(),
        "modules that import each other (move the shared part to one owner):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_cycle_finder_finds_a_known_cycle_and_no_false_one() {
    // Graphs drawn by hand: a → b → c → a is one cycle, d → a is not in it,
    // and e ↔ f is a second.
    let g = |v: &[(&str, &[&str])]| -> Vec<(String, Vec<String>)> {
        v.iter()
            .map(|(n, e)| ((*n).to_owned(), e.iter().map(|x| (*x).to_owned()).collect()))
            .collect()
    };
    let found = cycles(&g(&[
        ("a", &["b"]),
        ("b", &["c"]),
        ("c", &["a"]),
        ("d", &["a"]),
        ("e", &["f"]),
        ("f", &["e"]),
    ]));
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found.contains(&vec!["a".into(), "b".into(), "c".into()]));
    assert!(cycles(&g(&[("a", &["b"]), ("b", &[]), ("c", &["a", "b"])])).is_empty());
    let mods = vec!["config".to_owned(), "plot".to_owned(), "output".to_owned()];
    let refs = crate_refs(
        "use crate::config::X;\nuse crate::{plot::draw, output};\nquatvo_crate::plot",
        &mods,
    );
    assert_eq!(refs, vec!["config", "plot", "output"]);
}

/// The codemap's bullets: (folder, text), from `- `folder`: ...` to the
/// next bullet.
fn codemap_bullets(architecture: &str) -> Vec<(String, String)> {
    let map = architecture
        .split("## Codemap")
        .nth(1)
        .expect("ARCHITECTURE.md has a `## Codemap` section");
    let map = map.split("\n## ").next().unwrap_or(map);
    let mut out: Vec<(String, String)> = Vec::new();
    for line in map.lines() {
        if let Some(rest) = line.strip_prefix("- `")
            && let Some((dir, text)) = rest.split_once('`')
        {
            out.push((dir.to_owned(), text.to_owned()));
        } else if let Some(last) = out.last_mut() {
            last.1.push('\n');
            last.1.push_str(line);
        }
    }
    out
}

#[test]
fn the_codemap_names_every_source_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let arch = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).unwrap();
    let bullets = codemap_bullets(&arch);
    let mut dirs = src_dirs(root);
    dirs.push(root.join("python/quatvo"));
    let mut missing = Vec::new();
    for dir in dirs {
        let rel = format!("{}/", dir.strip_prefix(root).unwrap().display());
        let text = bullets
            .iter()
            .filter(|(d, _)| *d == rel)
            .map(|(_, t)| t.as_str())
            .collect::<String>();
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let source = name.ends_with(".rs") || name.ends_with(".py");
            if source && !text.contains(&format!("`{name}`")) {
                missing.push(format!("{rel}{name}"));
            }
        }
    }
    missing.sort();
    assert!(
        missing.is_empty(),
        "files the codemap of docs/ARCHITECTURE.md does not name (a bullet `- `folder/`: `file.rs` (...)`):\n{}",
        missing.join("\n")
    );
}

/// Each package's enabled features in one of cargo's resolutions, as
/// `cargo tree -f "{p} {f}"` prints them (`name version`, then features).
fn resolved_features(args: &[&str]) -> std::collections::BTreeMap<String, Vec<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["tree", "--offline", "--prefix", "none", "-f", "{p} {f}"])
        .args(args)
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let parts: Vec<&str> = line.split_whitespace().collect();
        if parts.len() < 2 {
            continue;
        }
        let feats = parts[2..]
            .iter()
            .filter(|p| !p.starts_with('('))
            .flat_map(|p| p.split(','))
            .map(str::to_owned);
        let e = map.entry(format!("{} {}", parts[0], parts[1])).or_default();
        e.extend(feats);
        e.sort();
        e.dedup();
    }
    map
}

#[test]
fn the_wheel_asks_for_the_features_the_test_build_unifies() {
    // `cargo xtask test` builds the tests (`--workspace`, dev-dependencies
    // on), then the wheel (`-p quatvo-python` alone) with the same profile.
    // Only where cargo's resolver gives every shared crate the same
    // features does the wheel reuse the tests' artifacts; a new
    // dev-dependency feature must be asked for in python/Cargo.toml too.
    let tests = resolved_features(&[
        "--workspace",
        "--exclude",
        "quatvo-benches",
        "-e",
        "normal,build,dev",
    ]);
    let wheel = resolved_features(&["-p", "quatvo-python", "-e", "normal,build"]);
    assert!(wheel.keys().any(|k| k.starts_with("parquet ")), "{wheel:?}");
    let differ: Vec<String> = wheel
        .iter()
        .filter(|(k, f)| tests.get(*k) != Some(*f))
        .map(|(k, f)| format!("{k}: wheel {f:?}, tests {:?}", tests.get(k)))
        .collect();
    assert!(
        differ.is_empty(),
        "crates the wheel build would compile again:\n{}",
        differ.join("\n")
    );
}
