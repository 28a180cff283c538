//! Every public fallible function documents its errors and shows an example.
//!
//! The foundation issue asks that every `pub fn ... -> Result<` carry a `# Errors` section
//! and an example that runs. Clippy's `missing_errors_doc` (turned on in `src/lib.rs`)
//! checks the first half for the items it can see; this test checks both halves, by
//! reading `src/**/*.rs` as text, so it needs no feature and no dependency.
//!
//! What counts: a `pub fn` (also `pub const fn`, `pub async fn`, `pub unsafe fn`, not
//! `pub(crate)` or `pub(super)`) whose signature, possibly spread over several lines,
//! returns `Result<...>` (any path: `io::Result<`, `std::result::Result<`), outside a
//! `#[cfg(test)]` item or module. Its doc comment (the `///` lines above it, attributes
//! and plain comments between them allowed) must contain a `# Errors` heading and an
//! example: an `# Examples` (or `# Example`) heading or a fenced code block.
//!
//! Run `cargo test --test docs_count -- --nocapture` to see the counts.

use std::fs;
use std::path::{Path, PathBuf};

/// Files whose public fallible functions are not yet required to be documented. An entry
/// ending in `/` covers the directory, one ending in `*` every path with that prefix; any
/// other entry is one file. Empty: every public fallible function is documented.
const ALLOWED: &[&str] = &[];

/// Files inside an [`ALLOWED`] entry that are documented already and must stay so.
const NOT_ALLOWED: &[&str] = &[];

fn allowed(path: &str) -> bool {
    !NOT_ALLOWED.contains(&path)
        && ALLOWED.iter().any(|entry| {
            if let Some(prefix) = entry.strip_suffix('*') {
                path.starts_with(prefix)
            } else if entry.ends_with('/') {
                path.starts_with(entry)
            } else {
                path == *entry
            }
        })
}

/// One public fallible function found in the sources.
#[derive(Debug)]
struct Item {
    path: String,
    line: usize,
    name: String,
    has_errors: bool,
    has_example: bool,
}

impl Item {
    fn documented(&self) -> bool {
        self.has_errors && self.has_example
    }
}

#[test]
fn every_public_fallible_function_has_errors_and_an_example() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let items = scan(root);

    let total = items.len();
    let documented = items.iter().filter(|item| item.documented()).count();
    let (allowed_items, required): (Vec<&Item>, Vec<&Item>) =
        items.iter().partition(|item| allowed(&item.path));
    let missing: Vec<&&Item> = required.iter().filter(|item| !item.documented()).collect();
    let allowed_missing: Vec<&&Item> = allowed_items
        .iter()
        .filter(|item| !item.documented())
        .collect();

    println!(
        "public fallible functions: {total}, documented (# Errors and an example): {documented}"
    );
    println!(
        "outside the allow-list: {}, documented: {}",
        required.len(),
        required.len() - missing.len()
    );
    println!(
        "in allow-listed files: {}, not yet documented: {}",
        allowed_items.len(),
        allowed_missing.len()
    );
    // `DOCS_COUNT_ALL=1` lists every function found, documented or not.
    if std::env::var_os("DOCS_COUNT_ALL").is_some() {
        for item in &items {
            println!("  found: {}", describe(item));
        }
    }
    for item in &allowed_missing {
        println!("  allowed for now: {}", describe(item));
    }

    // The scanner itself: a tree this size has many; zero means the walk or the
    // signature matcher broke, not that the crate has none.
    assert!(
        total > 50,
        "found only {total} public fallible functions: is the scanner broken?"
    );

    assert!(
        missing.is_empty(),
        "{} public fallible function(s) without `# Errors` and an example:\n{}",
        missing.len(),
        missing
            .iter()
            .map(|item| format!("  {}", describe(item)))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// The scanner on a made-up file: what it must count, what it must skip, and a missing
/// section it must see. (The real tree passing proves little if the scanner sees nothing.)
#[test]
fn the_scanner_counts_and_skips_what_it_should() {
    let source = r#"
/// Documented.
///
/// # Errors
///
/// Never.
///
/// # Examples
///
/// ```
/// assert!(true);
/// ```
pub fn documented() -> Result<(), String> { Ok(()) }

/// No errors section, on a signature over several lines with an array argument.
///
/// ```
/// ```
#[inline]
// A plain comment between the doc and the item.
pub fn spread(
    a: [f64; 3],
    b: &str,
) -> std::io::Result<[f64; 3]> {
    let c = '{';
    Ok(a)
}

/// # Errors
/// No example.
pub const fn no_example() -> Result<u8, ()> { Ok(1) }

pub(crate) fn crate_only() -> Result<(), ()> { Ok(()) }
pub fn infallible() -> Option<Result<(), ()>> { None }
pub fn takes_a_closure(f: impl Fn() -> Result<(), ()>) -> u8 { 0 }

#[cfg(test)]
mod tests {
    pub fn in_tests() -> Result<(), ()> { Ok(()) }
}

#[cfg(test)]
mod more_tests;

/// Still seen after the skipped module: no docs at all.
pub fn after() -> Result<(), ()> { let s = "}"; Ok(()) }
"#;
    let scan = scan_file("made_up.rs", source);
    let found: Vec<(&str, bool, bool)> = scan
        .items
        .iter()
        .map(|item| (item.name.as_str(), item.has_errors, item.has_example))
        .collect();
    assert_eq!(
        found,
        [
            ("documented", true, true),
            ("spread", false, true),
            ("no_example", true, false),
            ("after", false, false),
        ]
    );
    assert_eq!(scan.test_modules, ["more_tests"]);
}

fn describe(item: &Item) -> String {
    let mut lacks = Vec::new();
    if !item.has_errors {
        lacks.push("`# Errors`");
    }
    if !item.has_example {
        lacks.push("an example");
    }
    let state = if lacks.is_empty() {
        "documented".to_string()
    } else {
        format!("lacks {}", lacks.join(" and "))
    };
    format!("{}:{} `{}` {state}", item.path, item.line, item.name)
}

/// Every public fallible function under `root/src`, in path order.
fn scan(root: &Path) -> Vec<Item> {
    let mut files = Vec::new();
    collect_rs(&root.join("src"), &mut files);
    files.sort();

    // Files that are `#[cfg(test)] mod name;` of another file: skipped whole.
    let mut test_files = Vec::new();
    let mut parsed = Vec::new();
    for file in &files {
        let source = fs::read_to_string(file).expect("read a source file");
        let rel = file
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let found = scan_file(&rel, &source);
        for child in &found.test_modules {
            test_files.extend(child_module_paths(file, child));
        }
        parsed.push((file.clone(), found.items));
    }

    parsed
        .into_iter()
        .filter(|(file, _)| !test_files.contains(file))
        .flat_map(|(_, items)| items)
        .collect()
}

fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("read a source directory") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            collect_rs(&path, out);
        } else if path.extension().is_some_and(|ext| ext == "rs") {
            out.push(path);
        }
    }
}

/// Where an out-of-line child module `name` of `file` may live.
fn child_module_paths(file: &Path, name: &str) -> Vec<PathBuf> {
    let dir = file.parent().unwrap();
    let stem = file.file_stem().unwrap().to_string_lossy();
    let base = if stem == "mod" || stem == "lib" || stem == "main" {
        dir.to_path_buf()
    } else {
        dir.join(&*stem)
    };
    vec![
        base.join(format!("{name}.rs")),
        base.join(name).join("mod.rs"),
    ]
}

struct FileScan {
    items: Vec<Item>,
    /// `#[cfg(test)] mod name;` declarations.
    test_modules: Vec<String>,
}

fn scan_file(rel: &str, source: &str) -> FileScan {
    let original: Vec<&str> = source.lines().collect();
    let masked_source = mask(source);
    let masked: Vec<&str> = masked_source.lines().collect();
    assert_eq!(
        original.len(),
        masked.len(),
        "masking keeps the lines of {rel}"
    );

    let mut items = Vec::new();
    let mut test_modules = Vec::new();

    let mut depth: i64 = 0;
    // While inside a `#[cfg(test)]` module or item: the depth to return to.
    let mut skip_until: Option<i64> = None;
    let mut skip_opened = false;
    // The doc comment and attributes gathered above the next item.
    let mut doc: Vec<&str> = Vec::new();
    let mut cfg_test = false;
    // Bracket depth of a multi-line attribute being read.
    let mut attribute_depth: i64 = 0;

    let mut index = 0;
    while index < original.len() {
        let text = original[index].trim();
        let code = masked[index].trim();

        if skip_until.is_none() {
            if attribute_depth > 0 {
                attribute_depth += bracket_balance(code);
                cfg_test |= is_cfg_test(code);
            } else if let Some(line) = text.strip_prefix("///") {
                doc.push(line);
            } else if code.starts_with("#[") {
                attribute_depth = bracket_balance(code);
                cfg_test |= is_cfg_test(code);
            } else if code.is_empty() && !text.is_empty() {
                // A plain comment (masked away): it does not end the doc comment.
            } else if code.is_empty() {
                doc.clear();
                cfg_test = false;
            } else {
                // The start of an item (or any other code line).
                if cfg_test {
                    if let Some(name) = out_of_line_module(code) {
                        test_modules.push(name);
                    } else if item_opens_block(&masked, index) {
                        skip_until = Some(depth);
                    }
                } else if let Some(rest) = public_fn(code) {
                    let signature = signature(&masked, index);
                    if returns_result(&signature) {
                        let name = rest.split(['(', '<', ' ']).next().unwrap_or("").to_string();
                        items.push(Item {
                            path: rel.to_string(),
                            line: index + 1,
                            name,
                            has_errors: doc.iter().any(|line| heading(line) == Some("Errors")),
                            has_example: doc.iter().any(|line| {
                                matches!(heading(line), Some("Examples" | "Example"))
                                    || line.trim_start().starts_with("```")
                            }),
                        });
                    }
                }
                doc.clear();
                cfg_test = false;
            }
        }

        for c in masked[index].chars() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => continue,
            }
            if let Some(target) = skip_until {
                // The skipped item's block opens (perhaps on a later line than the item's
                // first) and ends when the depth comes back.
                if depth > target {
                    skip_opened = true;
                } else if skip_opened {
                    skip_until = None;
                    skip_opened = false;
                }
            }
        }
        index += 1;
    }

    FileScan {
        items,
        test_modules,
    }
}

/// `# Heading` in a doc line, with its text.
fn heading(doc_line: &str) -> Option<&str> {
    let line = doc_line.trim();
    let rest = line.strip_prefix('#')?;
    let rest = rest.trim_start_matches('#');
    (rest.starts_with(' ')).then(|| rest.trim())
}

fn is_cfg_test(code: &str) -> bool {
    let Some(start) = code.find("cfg(") else {
        return false;
    };
    let cfg = &code[start..];
    // `cfg(test)`, `cfg(all(test, ...))`; not `cfg(not(test))`.
    cfg.split(|c: char| !c.is_alphanumeric() && c != '_')
        .any(|word| word == "test")
        && !cfg.contains("not(test")
        && !code.contains("cfg_attr")
}

/// `mod name;` (any visibility): the name.
fn out_of_line_module(code: &str) -> Option<String> {
    let words: Vec<&str> = code.trim_end_matches(';').split_whitespace().collect();
    let position = words.iter().position(|word| *word == "mod")?;
    if !code.trim_end().ends_with(';') {
        return None;
    }
    words.get(position + 1).map(|name| name.to_string())
}

/// Whether the item starting at `index` has a `{ ... }` block (before any `;`).
fn item_opens_block(masked: &[&str], index: usize) -> bool {
    for line in &masked[index..] {
        for c in line.chars() {
            match c {
                '{' => return true,
                ';' => return false,
                _ => {}
            }
        }
    }
    false
}

/// The rest of the line after `pub fn` (or `pub const fn`, ...), if the line declares a
/// crate-public function.
fn public_fn(code: &str) -> Option<&str> {
    let mut rest = code.strip_prefix("pub ")?;
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("fn ") {
            return Some(after.trim_start());
        }
        let qualifier = ["const ", "async ", "unsafe ", "extern \"C\" ", "safe "]
            .iter()
            .find(|q| rest.starts_with(**q))?;
        rest = &rest[qualifier.len()..];
    }
}

/// The signature of the function starting at `index`: up to its body's `{` or its final `;`,
/// over as many lines as it takes.
fn signature(masked: &[&str], index: usize) -> String {
    let mut signature = String::new();
    // `;` inside brackets or parentheses is an array type's (`[f64; 3]`), not the end.
    let mut nesting: i64 = 0;
    for line in &masked[index..] {
        for c in line.chars() {
            match c {
                '(' | '[' => nesting += 1,
                ')' | ']' => nesting -= 1,
                '{' => return signature,
                ';' if nesting == 0 => return signature,
                _ => {}
            }
            signature.push(c);
        }
        signature.push(' ');
    }
    signature
}

/// Whether a signature's return type is a `Result<...>` (any path to it).
fn returns_result(signature: &str) -> bool {
    // The return arrow at parenthesis depth 0 (not one inside `impl Fn(..) -> T` arguments).
    let mut paren: i64 = 0;
    let chars: Vec<char> = signature.chars().collect();
    let mut arrow = None;
    for (i, c) in chars.iter().enumerate() {
        match c {
            '(' => paren += 1,
            ')' => paren -= 1,
            '-' if paren == 0 && chars.get(i + 1) == Some(&'>') => {
                arrow = Some(i + 2);
                break;
            }
            _ => {}
        }
    }
    let Some(start) = arrow else { return false };
    let returned: String = chars[start..].iter().collect();
    let returned = returned.split(" where ").next().unwrap_or("");
    let compact: String = returned.chars().filter(|c| !c.is_whitespace()).collect();
    let head = compact.split('<').next().unwrap_or("");
    head == "Result" || head.ends_with("::Result")
}

fn bracket_balance(code: &str) -> i64 {
    code.chars()
        .map(|c| match c {
            '[' => 1,
            ']' => -1,
            _ => 0,
        })
        .sum()
}

/// The source with comments and the insides of string and character literals replaced by
/// spaces (newlines kept), so braces, brackets and keywords can be counted on it.
fn mask(source: &str) -> String {
    let chars: Vec<char> = source.chars().collect();
    let mut out = String::with_capacity(source.len());
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        let previous_is_ident = i > 0 && ident(chars[i - 1]);
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut nesting = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    nesting += 1;
                    out.push_str("  ");
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    nesting -= 1;
                    out.push_str("  ");
                    i += 2;
                    if nesting == 0 {
                        break;
                    }
                } else {
                    out.push(blank(chars[i]));
                    i += 1;
                }
            }
        } else if (c == 'r' || (c == 'b' && next == Some('r')))
            && !previous_is_ident
            && raw_string_hashes(&chars, if c == 'r' { i + 1 } else { i + 2 }).is_some()
        {
            let open = if c == 'r' { i + 1 } else { i + 2 };
            let hashes = raw_string_hashes(&chars, open).unwrap();
            // Keep the prefix and the opening quote, blank the contents.
            while i <= open + hashes {
                out.push(chars[i]);
                i += 1;
            }
            while i < chars.len() {
                if chars[i] == '"' && (1..=hashes).all(|k| chars.get(i + k) == Some(&'#')) {
                    for _ in 0..=hashes {
                        out.push(chars[i]);
                        i += 1;
                    }
                    break;
                }
                out.push(blank(chars[i]));
                i += 1;
            }
        } else if c == '"' {
            out.push('"');
            i += 1;
            while i < chars.len() {
                match chars[i] {
                    '\\' => {
                        out.push(' ');
                        i += 1;
                        if i < chars.len() {
                            out.push(blank(chars[i]));
                            i += 1;
                        }
                    }
                    '"' => {
                        out.push('"');
                        i += 1;
                        break;
                    }
                    other => {
                        out.push(blank(other));
                        i += 1;
                    }
                }
            }
        } else if c == '\'' && next == Some('\\') {
            // An escaped character literal: up to the closing quote.
            out.push('\'');
            i += 1;
            while i < chars.len() && chars[i] != '\'' {
                out.push(' ');
                i += 1;
            }
            if i < chars.len() {
                out.push('\'');
                i += 1;
            }
        } else if c == '\'' && chars.get(i + 2) == Some(&'\'') {
            // A one-character literal (`'{'`); otherwise the quote starts a lifetime.
            out.push_str("' '");
            i += 3;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// At `open` (just after `r`): the number of `#`s before a `"`, if a raw string starts.
fn raw_string_hashes(chars: &[char], open: usize) -> Option<usize> {
    let mut hashes = 0;
    while chars.get(open + hashes) == Some(&'#') {
        hashes += 1;
    }
    (chars.get(open + hashes) == Some(&'"')).then_some(hashes)
}
