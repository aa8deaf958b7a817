//! The core's modules by layer, dependencies one way: a module names only modules of its own or
//! a lower layer. Reads every source file under `src/`, finds each path that leaves its top-level
//! module (`crate::<module>`, `crate::{<module>, ...}`, a `super::` chain that climbs out of it)
//! and fails with the file, line and path of every one that points up. The model layer also
//! must not name the bearing, FE, integration or analysis modules by any path.
//!
//! Test-only code (a module declared under `#[cfg(test)]`, as a file or inline) is not part of
//! the library and may drive higher layers (a bearing test that integrates an orbit); the model
//! rule holds for it too.

use std::fs;
use std::path::{Path, PathBuf};

/// Top-level modules of `src/` and their layers (see `docs/architecture.md`).
const LAYERS: &[(&str, u32)] = &[
    // 0: foundation
    ("error", 0),
    // the crate root's re-exports of the error module
    ("Error", 0),
    ("Result", 0),
    ("linalg", 0),
    ("simd", 0),
    // 1: validated specs (serde, schema)
    ("model", 1),
    // 2: force laws, elements, assembly (`misalignment` is the re-export of `fe::misalignment`)
    ("fe", 2),
    ("bearing", 2),
    ("misalignment", 2),
    // 3: time integration
    ("integrate", 3),
    // 4: analyses and the run options that read their settings
    ("analysis", 4),
    ("options", 4),
    // the reference models (rotors built and brought to their equilibrium)
    ("reference", 4),
];

/// (top-level module of the file, module it may name although higher): none.
const EXCEPTIONS: &[(&str, &str)] = &[];

/// Modules the model files must not name by any path (also not through an alias).
const NOT_IN_MODEL: &[&str] = &["bearing", "fe", "integrate", "analysis"];

fn layer(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Module path of a file below `src/` (`bearing/finite/spec.rs` -> [bearing, finite, spec],
/// `model/mod.rs` -> [model], `lib.rs` -> []).
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

fn is_ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The first segments of the paths in a `{a, b::c, d::{e, f}}` group starting at `text[0] == '{'`.
fn group_heads(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut depth = 0;
    let mut expect = true;
    for (i, c) in text.char_indices() {
        match c {
            '{' => {
                depth += 1;
                expect = depth == 1;
            }
            '}' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            ',' if depth == 1 => expect = true,
            c if expect && depth == 1 && is_ident_char(c) => {
                out.push((i, ident_at(&text[i..]).to_string()));
                expect = false;
            }
            _ => {}
        }
    }
    out
}

struct Use {
    at: usize,
    line: usize,
    target: String,
    text: String,
}

/// Module paths declared as test-only files (`#[cfg(test)] mod tests;`) in a file of `own`.
fn test_modules(text: &str, own: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut cfg_test = false;
    for line in text.lines() {
        let line = line.trim();
        if line == "#[cfg(test)]" {
            cfg_test = true;
            continue;
        }
        if cfg_test {
            let words: Vec<&str> = line.split_whitespace().collect();
            if let Some(k) = words.iter().position(|w| *w == "mod") {
                if let Some(name) = words.get(k + 1).and_then(|w| w.strip_suffix(';')) {
                    let mut path = own.to_vec();
                    path.push(name.to_string());
                    out.push(path);
                }
            }
        }
        cfg_test = cfg_test && line.starts_with("#[");
    }
    out
}

/// Byte ranges of the inline test-only modules (`#[cfg(test)] mod tests { ... }`).
fn test_blocks(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut search = 0;
    while let Some(k) = text[search..].find("#[cfg(test)]") {
        let at = search + k;
        search = at + 1;
        let rest = &text[at + "#[cfg(test)]".len()..];
        let head_end = rest.find(['{', ';']).unwrap_or(rest.len());
        let head = &rest[..head_end];
        if !head.split_whitespace().any(|w| w == "mod") || !rest[head_end..].starts_with('{') {
            continue;
        }
        let open = at + "#[cfg(test)]".len() + head_end;
        let mut depth = 0;
        for (i, c) in text[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        out.push((at, open + i));
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Every top-level module a file's paths name outside its own (line, module, path text).
fn outside_paths(text: &str, own: &[String]) -> Vec<Use> {
    let mut out = Vec::new();
    let line_of = |at: usize| text[..at].matches('\n').count() + 1;
    let snippet = |at: usize| {
        let end = text[at..].find(['\n', ';']).map_or(text.len(), |e| at + e);
        text[at..end].trim().to_string()
    };
    // `crate::x` and `crate::{x, y}`
    for (at, _) in text.match_indices("crate::") {
        if at > 0
            && (is_ident_char(text[..at].chars().last().unwrap()) || text[..at].ends_with('$'))
        {
            continue;
        }
        let rest = &text[at + "crate::".len()..];
        let heads = if rest.starts_with('{') {
            group_heads(rest)
                .into_iter()
                .map(|(_, h)| h)
                .collect::<Vec<_>>()
        } else {
            vec![ident_at(rest).to_string()]
        };
        for target in heads {
            if own.first() != Some(&target) {
                out.push(Use {
                    at,
                    line: line_of(at),
                    target,
                    text: snippet(at),
                });
            }
        }
    }
    // `super::` chains, with the inline modules (`mod tests { ... }`) the line sits in
    let mut inline: Vec<i64> = Vec::new(); // brace depth at which each inline module opened
    let mut braces: i64 = 0;
    let mut offset = 0;
    for raw in text.split_inclusive('\n') {
        let line = raw.trim_start();
        let words: Vec<&str> = line.split_whitespace().collect();
        let mod_at = words.iter().position(|w| *w == "mod");
        let opens_mod = mod_at.is_some_and(|k| {
            words[..k].iter().all(|w| w.starts_with("pub")) && words.get(k + 2) == Some(&"{")
        });
        let depth = own.len() + inline.len();
        let mut search = 0;
        while let Some(k) = line[search..].find("super::") {
            let at = search + k;
            search = at + 1;
            if at > 0 && is_ident_char(line[..at].chars().last().unwrap()) {
                continue;
            }
            if line[..at].ends_with("::") {
                continue; // the inner links of a chain are counted from its start
            }
            let mut n = 0;
            let mut rest = &line[at..];
            while let Some(r) = rest.strip_prefix("super::") {
                n += 1;
                rest = r;
            }
            if n >= depth {
                // climbs to the crate root: the next segment is a top-level module
                let target = if n == depth {
                    if rest.starts_with('{') {
                        group_heads(rest).into_iter().map(|(_, h)| h).collect()
                    } else {
                        vec![ident_at(rest).to_string()]
                    }
                } else {
                    vec!["<above the crate root>".to_string()]
                };
                for target in target {
                    if own.first() != Some(&target) {
                        out.push(Use {
                            at: offset,
                            line: line_of(offset),
                            target,
                            text: snippet(offset + (raw.len() - line.len()) + at),
                        });
                    }
                }
            }
        }
        for c in raw.chars() {
            match c {
                '{' => braces += 1,
                '}' => {
                    braces -= 1;
                    while inline.last().is_some_and(|&d| braces <= d) {
                        inline.pop();
                    }
                }
                _ => {}
            }
        }
        if opens_mod {
            inline.push(braces - 1);
        }
        offset += raw.len();
    }
    out
}

/// Paths in a model file that start with a module the model must not name (`bearing::x`,
/// also through `use crate::bearing` or an alias of that name).
fn model_names(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        for m in NOT_IN_MODEL {
            let pat = format!("{m}::");
            for (at, _) in line.match_indices(&pat) {
                let before = &line[..at];
                let prev = before.chars().last();
                if prev.is_some_and(|c| is_ident_char(c) || c == '.' || c == '/') {
                    continue;
                }
                out.push((n + 1, line[at..].trim().to_string()));
            }
        }
    }
    out
}

#[test]
fn dependencies_point_down_the_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    assert!(files.len() > 20, "no sources under {}", src.display());
    let mut test_only: Vec<Vec<String>> = Vec::new();
    for file in &files {
        let own = module_path(file.strip_prefix(&src).unwrap());
        test_only.extend(test_modules(&fs::read_to_string(file).unwrap(), &own));
    }
    let mut bad = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let own = module_path(rel);
        let is_test_file = test_only.iter().any(|t| own.starts_with(t));
        let Some(top) = own.first() else {
            continue; // lib.rs declares the modules
        };
        let Some(own_layer) = layer(top) else {
            bad.push(format!(
                "{}: top-level module `{top}` is not in the layer table",
                rel.display()
            ));
            continue;
        };
        let text = fs::read_to_string(file).unwrap();
        let blocks = test_blocks(&text);
        for u in outside_paths(&text, &own) {
            if is_test_file || blocks.iter().any(|&(a, b)| a <= u.at && u.at <= b) {
                continue;
            }
            let allowed = match layer(&u.target) {
                None => false,
                Some(l) => {
                    l <= own_layer
                        || EXCEPTIONS
                            .iter()
                            .any(|(from, to)| from == top && *to == u.target)
                }
            };
            if !allowed {
                bad.push(format!(
                    "{}:{}: `{}` (layer {own_layer}) names `{}` ({}): {}",
                    rel.display(),
                    u.line,
                    top,
                    u.target,
                    layer(&u.target).map_or("no layer".to_string(), |l| format!("layer {l}")),
                    u.text
                ));
            }
        }
        if top == "model" {
            for (line, path) in model_names(&text) {
                bad.push(format!(
                    "{}:{line}: the model names a higher layer: {path}",
                    rel.display()
                ));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "dependencies against the layers:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_scan_sees_each_kind_of_path() {
    let own = vec!["model".to_string(), "shaft".to_string()];
    let text = "use crate::bearing::Bearing;\nuse crate::{error, fe::beam};\nmod tests {\n    use super::super::super::integrate::X;\n    use super::*;\n}\nfn f() { super::super::analysis::g() }\n";
    let found: Vec<(usize, String)> = outside_paths(text, &own)
        .into_iter()
        .map(|u| (u.line, u.target))
        .collect();
    let want = [
        (1, "bearing"),
        (2, "error"),
        (2, "fe"),
        (4, "integrate"),
        (7, "analysis"),
    ];
    let want: Vec<(usize, String)> = want.iter().map(|(l, m)| (*l, m.to_string())).collect();
    assert_eq!(found, want);
    assert_eq!(
        model_names("let b = bearing::build(s);\nmodel::bearings::X").len(),
        1
    );
    let text =
        "use crate::x;\n#[cfg(test)]\nmod tests {\n    use crate::y;\n}\n#[cfg(test)]\nmod more;\n";
    let blocks = test_blocks(text);
    assert_eq!(blocks.len(), 1);
    let inside: Vec<bool> = outside_paths(text, &own)
        .iter()
        .map(|u| blocks.iter().any(|&(a, b)| a <= u.at && u.at <= b))
        .collect();
    assert_eq!(inside, [false, true]);
    assert_eq!(test_modules(text, &own), [vec!["model", "shaft", "more"]]);
}
