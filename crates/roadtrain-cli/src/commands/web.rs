//! `roadtrain web`.
//!
//! Serves the built web page (`web/dist`, built by `npm --prefix web run build`;
//! docs/web.md) on this machine's loopback address, for those who would rather not open the
//! folder from disk. A plain static server: GET and HEAD of the site's own files, nothing
//! else; the page itself sends nothing anywhere.

use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};

// The arguments of `roadtrain web`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// The port to listen on, on 127.0.0.1 (0: any free one, printed).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// The built site [default: web/dist here, else the checkout's this binary was built
    /// from].
    #[arg(long)]
    pub site: Option<PathBuf>,
}

/// The built site: `--site`, else `web/dist` in the current directory, else in the checkout
/// this binary was built from.
fn site(given: Option<PathBuf>) -> Result<PathBuf> {
    let candidates = match given {
        Some(p) => vec![p],
        None => vec![
            PathBuf::from("web/dist"),
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web/dist"),
        ],
    };
    for c in &candidates {
        if c.join("index.html").is_file() {
            return c
                .canonicalize()
                .with_context(|| format!("cannot read `{}`", c.display()));
        }
    }
    bail!(
        "no built site at {}: build it with `npm --prefix web install && npm --prefix web run build` (docs/web.md)",
        candidates
            .iter()
            .map(|c| format!("`{}`", c.display()))
            .collect::<Vec<_>>()
            .join(" or ")
    )
}

/// Runs `roadtrain web` until interrupted.
pub fn run(a: Args) -> Result<ExitCode> {
    let root = site(a.site)?;
    let listener = TcpListener::bind(("127.0.0.1", a.port))
        .with_context(|| format!("cannot listen on 127.0.0.1:{}", a.port))?;
    let port = listener.local_addr()?.port();
    println!(
        "serving {} at http://127.0.0.1:{port}/ (Ctrl-C to stop)",
        root.display()
    );
    std::io::stdout().flush()?;
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let root = root.clone();
        std::thread::spawn(move || {
            if let Err(e) = serve(stream, &root) {
                eprintln!("roadtrain web: {e:#}");
            }
        });
    }
    Ok(ExitCode::SUCCESS)
}

/// The file a request's path names inside `root`, if it names one: no `..`, no absolute
/// part, `/` is `index.html`; the query is ignored.
fn file_for(root: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next().unwrap_or("");
    let path = percent_decode(path)?;
    let mut file = root.to_path_buf();
    for c in Path::new(path.trim_start_matches('/')).components() {
        match c {
            Component::Normal(part) => file.push(part),
            Component::CurDir => {}
            _ => return None,
        }
    }
    if file.is_dir() {
        file.push("index.html");
    }
    // A link inside the site that points out of it is refused too.
    let real = file.canonicalize().ok()?;
    (real.starts_with(root) && real.is_file()).then_some(real)
}

/// `%XX` escapes decoded, if they are valid and the result is UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' {
            let hex = s.get(k + 1..k + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The media type of a file of the site, by its extension.
fn media_type(file: &Path) -> &'static str {
    match file.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" | "geojson" => "application/json",
        "wasm" => "application/wasm",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        _ => "application/octet-stream",
    }
}

/// Answers one request on `stream`.
fn serve(mut stream: TcpStream, root: &Path) -> Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut line = String::new();
    reader.read_line(&mut line)?;
    // The headers, up to the blank line (none is needed).
    let mut header = String::new();
    while reader.read_line(&mut header)? > 2 {
        header.clear();
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let (status, body, kind) = match method {
        "GET" | "HEAD" => match file_for(root, target) {
            Some(f) => ("200 OK", std::fs::read(&f)?, media_type(&f)),
            None => ("404 Not Found", b"not found\n".to_vec(), "text/plain"),
        },
        _ => (
            "405 Method Not Allowed",
            b"only GET and HEAD\n".to_vec(),
            "text/plain",
        ),
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if method != "HEAD" {
        stream.write_all(&body)?;
    }
    Ok(())
}
