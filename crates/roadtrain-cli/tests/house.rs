//! The house rules of docs/architecture.md, checked on the sources: no file in `crates/*/src`
//! over 1 000 lines, no function there over 150 lines (from `fn` to its closing brace, as the
//! Rust parser `syn` sees it), and README within 250 lines.

use std::path::{Path, PathBuf};

use syn::visit::Visit;

const MAX_FILE_LINES: usize = 1000;
const MAX_FUNCTION_LINES: usize = 150;
const MAX_README_LINES: usize = 250;

/// Every `.rs` file below `dir`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The sources of every crate of the workspace (`crates/*/src`).
fn workspace_sources() -> Vec<PathBuf> {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&crates).unwrap() {
        let src = entry.unwrap().path().join("src");
        if src.is_dir() {
            sources(&src, &mut files);
        }
    }
    files.sort();
    files
}

/// Functions longer than the limit, as `file:line name (N lines)`.
struct LongFunctions<'a> {
    file: &'a Path,
    found: Vec<String>,
}

impl LongFunctions<'_> {
    fn check(&mut self, name: &syn::Ident, from: proc_macro2::Span, to: proc_macro2::Span) {
        let (a, b) = (from.start().line, to.end().line);
        let lines = b + 1 - a;
        if lines > MAX_FUNCTION_LINES {
            self.found.push(format!(
                "{}:{a} {name} ({lines} lines)",
                self.file.display()
            ));
        }
    }
}

impl<'ast> Visit<'ast> for LongFunctions<'_> {
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        let close = f.block.brace_token.span.close();
        self.check(&f.sig.ident, f.sig.fn_token.span, close);
        syn::visit::visit_item_fn(self, f);
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        let close = f.block.brace_token.span.close();
        self.check(&f.sig.ident, f.sig.fn_token.span, close);
        syn::visit::visit_impl_item_fn(self, f);
    }
}

#[test]
fn no_source_file_is_over_1000_lines_and_no_function_over_150() {
    let files = workspace_sources();
    assert!(files.len() > 100, "found only {} sources", files.len());
    let mut long_files = Vec::new();
    let mut long_functions = Vec::new();
    let mut functions = 0;
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES {
            long_files.push(format!("{} ({lines} lines)", file.display()));
        }
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let mut v = LongFunctions {
            file,
            found: Vec::new(),
        };
        v.visit_file(&ast);
        functions += text.matches("fn ").count();
        long_functions.extend(v.found);
    }
    assert!(functions > 1000, "found only {functions} functions");
    assert!(
        long_files.is_empty(),
        "files over {MAX_FILE_LINES} lines: {long_files:?}"
    );
    assert!(
        long_functions.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines: {long_functions:?}"
    );
}

#[test]
fn the_function_length_check_sees_a_long_function() {
    // The check itself: a 151-line function is caught, a 150-line one is not.
    let body = |n: usize| "    let _x = 1;\n".repeat(n - 2);
    for (n, caught) in [(150, false), (151, true)] {
        let text = format!("fn long() {{\n{}}}\n", body(n));
        let ast = syn::parse_file(&text).unwrap();
        let mut v = LongFunctions {
            file: Path::new("probe.rs"),
            found: Vec::new(),
        };
        v.visit_file(&ast);
        assert_eq!(!v.found.is_empty(), caught, "{n} lines: {:?}", v.found);
    }
}

#[test]
fn the_readme_is_within_250_lines() {
    let readme = include_str!("../../../README.md");
    let lines = readme.lines().count();
    assert!(lines <= MAX_README_LINES, "README has {lines} lines");
}
