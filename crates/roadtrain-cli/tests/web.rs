//! `roadtrain web`: serves the site's files and nothing else, on loopback.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Command, Stdio};

/// One request's raw answer.
fn request(port: u16, line: &str) -> String {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(s, "{line}\r\nHost: localhost\r\n\r\n").unwrap();
    let mut answer = String::new();
    s.read_to_string(&mut answer).unwrap();
    answer
}

#[test]
fn the_server_serves_the_sites_files_and_refuses_everything_else() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-serve");
    let _ = std::fs::remove_dir_all(&base);
    let site = base.join("dist");
    std::fs::create_dir_all(site.join("pkg")).unwrap();
    std::fs::write(site.join("index.html"), "<!doctype html><p>the page</p>").unwrap();
    std::fs::write(site.join("app.js"), "console.log(1);").unwrap();
    std::fs::write(site.join("pkg/a b.json"), "{}").unwrap();
    std::fs::write(base.join("secret.txt"), "not for the web").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["web", "--port", "0", "--site"])
        .arg(&site)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let port: u16 = first
        .split("http://127.0.0.1:")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no address in {first:?}"));
    let index = request(port, "GET / HTTP/1.1");
    assert!(index.starts_with("HTTP/1.1 200 OK"), "{index}");
    assert!(index.contains("Content-Type: text/html"), "{index}");
    assert!(index.ends_with("<!doctype html><p>the page</p>"), "{index}");
    let js = request(port, "GET /app.js?v=1 HTTP/1.1");
    assert!(
        js.contains("Content-Type: text/javascript") && js.ends_with("console.log(1);"),
        "{js}"
    );
    let spaced = request(port, "GET /pkg/a%20b.json HTTP/1.1");
    assert!(
        spaced.starts_with("HTTP/1.1 200") && spaced.ends_with("{}"),
        "{spaced}"
    );
    for outside in [
        "/../secret.txt",
        "/%2e%2e/secret.txt",
        "/pkg/../../secret.txt",
        "/nothing.js",
        "/%zz",
    ] {
        let a = request(port, &format!("GET {outside} HTTP/1.1"));
        assert!(a.starts_with("HTTP/1.1 404"), "{outside}: {a}");
        assert!(!a.contains("not for the web"), "{outside}: {a}");
    }
    let head = request(port, "HEAD /app.js HTTP/1.1");
    assert!(
        head.starts_with("HTTP/1.1 200")
            && head.contains("Content-Length: 15")
            && !head.contains("console"),
        "{head}"
    );
    let post = request(port, "POST / HTTP/1.1");
    assert!(post.starts_with("HTTP/1.1 405"), "{post}");
    child.kill().unwrap();
    child.wait().unwrap();
}

#[test]
fn without_a_built_site_it_says_how_to_build_one() {
    let empty = Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-no-site");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["web", "--site"])
        .arg(&empty)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no built site") && err.contains("npm --prefix web run build"),
        "{err}"
    );
}
