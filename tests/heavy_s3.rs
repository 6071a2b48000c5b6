//! Heavy tier (`make test-heavy`): the remote store against a real S3 server, moto's server
//! mode, which each test starts itself on 127.0.0.1. Ignored by the default `make test`; the
//! server's program comes from `HRC_MOTO_SERVER` (scripts/test-heavy.sh installs it).

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::Dir;

/// A credential value the tests look for in every message: it must never appear.
const SECRET: &str = "hrc-test-secret-never-printed-9f3a";

/// A moto S3 server on a free port of 127.0.0.1, stopped when dropped.
struct Moto {
    child: Child,
    port: u16,
}

impl Moto {
    fn start() -> Moto {
        let program = std::env::var("HRC_MOTO_SERVER").unwrap_or_else(|_| "moto_server".into());
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map(|a| a.port())
            .expect("a free port");
        let child = Command::new(&program)
            .args(["-H", "127.0.0.1", "-p", &port.to_string()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("starting {program} (set HRC_MOTO_SERVER): {e}"));
        let started = Instant::now();
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                started.elapsed() < Duration::from_secs(30),
                "moto did not start"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let moto = Moto { child, port };
        moto.request("PUT", "/hrc", b"");
        moto
    }

    /// One plain HTTP request (moto does not check signatures); returns the status line.
    fn request(&self, method: &str, path: &str, body: &[u8]) -> String {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            self.port,
            body.len()
        );
        s.write_all(head.as_bytes()).unwrap();
        s.write_all(body).unwrap();
        let mut answer = Vec::new();
        s.read_to_end(&mut answer).unwrap();
        let text = String::from_utf8_lossy(&answer);
        text.lines().next().unwrap_or_default().to_string()
    }

    /// Runs `code` in the Python beside the moto server (its venv has boto3) with `s3`, a
    /// client of this server, defined; returns its stdout.
    fn python(&self, code: &str) -> String {
        let program = std::env::var("HRC_MOTO_SERVER").unwrap_or_else(|_| "moto_server".into());
        let python = std::path::Path::new(&program).with_file_name("python");
        let script = format!(
            "import boto3\ns3 = boto3.client('s3', endpoint_url='http://127.0.0.1:{}', region_name='us-east-1', aws_access_key_id='testing', aws_secret_access_key='testing')\n{code}",
            self.port
        );
        let out = Command::new(&python)
            .args(["-c", &script])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// `hrc` in `dir` against this server, with the standard AWS environment.
    fn hrc(&self, dir: &Dir, args: &[&str]) -> Command {
        let mut cmd = dir.hrc();
        cmd.env(
            "AWS_ENDPOINT_URL",
            format!("http://127.0.0.1:{}", self.port),
        )
        .env("AWS_ALLOW_HTTP", "true")
        .env("AWS_REGION", "us-east-1")
        .env("AWS_ACCESS_KEY_ID", "testing")
        .env("AWS_SECRET_ACCESS_KEY", SECRET)
        .env("HRC_REMOTE", "s3://hrc/store")
        .args(args);
        cmd
    }

    fn run(&self, dir: &Dir, args: &[&str]) -> crate::util::Run {
        crate::util::Run(self.hrc(dir, args).output().expect("running hrc"))
    }
}

impl Drop for Moto {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn no_secret(run: &crate::util::Run) {
    assert!(
        !run.stdout().contains(SECRET) && !run.stderr().contains(SECRET),
        "a credential was printed"
    );
}

/// The committed store's versions, copied into a scratch folder.
fn committed_store(dir: &Dir) {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let status = Command::new("cp")
        .arg("-r")
        .arg(&src)
        .arg(dir.join("models"))
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
#[ignore = "heavy tier: needs moto_server (make test-heavy)"]
fn heavy_s3_push_pull_verify_the_committed_store() {
    let moto = Moto::start();
    let dir = Dir::new();
    committed_store(&dir);
    let pushed = moto.run(&dir, &["artifacts", "push"]);
    no_secret(&pushed);
    println!("{}", pushed.ok());
    let pulled = moto.run(&dir, &["--models", "fresh", "artifacts", "pull"]);
    no_secret(&pulled);
    println!("{}", pulled.ok());
    let v = moto
        .run(&dir, &["--models", "fresh", "artifacts", "verify"])
        .ok();
    assert!(v.contains(" 0 problem(s)"), "{v}");
    let list = |models: &str| {
        let d = moto
            .run(&dir, &["--json", "--models", models, "artifacts", "list"])
            .json_data();
        let mut ids: Vec<String> = d
            .as_array()
            .unwrap()
            .iter()
            .map(|v| {
                format!(
                    "{}/{}",
                    v["kind"].as_str().unwrap(),
                    v["id"].as_str().unwrap()
                )
            })
            .collect();
        ids.sort();
        ids
    };
    assert_eq!(list("fresh"), list("models"));
}

#[test]
#[ignore = "heavy tier: needs moto_server (make test-heavy)"]
fn heavy_s3_a_push_killed_midway_leaves_only_complete_versions() {
    let moto = Moto::start();
    let dir = Dir::new();
    committed_store(&dir);
    let total = moto
        .run(&dir, &["--json", "artifacts", "list"])
        .json_data()
        .as_array()
        .unwrap()
        .len();
    let mut interrupted = 0;
    for delay_ms in [30u64, 80, 150, 300, 600] {
        let mut child = moto
            .hrc(&dir, &["--quiet", "artifacts", "push"])
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        // SIGKILL: no chance to clean up.
        let _ = child.kill();
        let _ = child.wait();
        // Whatever the remote lists pulls whole and verifies.
        let fresh = format!("fresh-{delay_ms}");
        let pulled = moto.run(&dir, &["--models", &fresh, "artifacts", "pull"]);
        pulled.ok();
        let listed = moto
            .run(&dir, &["--json", "artifacts", "pull", "--dry-run"])
            .json_data();
        if listed.as_array().unwrap().len() < total {
            interrupted += 1;
        }
        if dir.join(&fresh).exists() {
            let v = moto
                .run(&dir, &["--models", &fresh, "artifacts", "verify"])
                .ok();
            assert!(v.contains(" 0 problem(s)"), "{v}");
        }
    }
    assert!(
        interrupted > 0,
        "no kill landed inside a push: the test tested nothing"
    );
    // A push after the kills completes the remote.
    moto.run(&dir, &["artifacts", "push"]).ok();
    let listed = moto
        .run(&dir, &["--json", "artifacts", "pull", "--dry-run"])
        .json_data();
    let local = moto.run(&dir, &["--json", "artifacts", "list"]).json_data();
    assert_eq!(
        listed.as_array().unwrap().len(),
        local.as_array().unwrap().len()
    );
}

#[test]
#[ignore = "heavy tier: needs moto_server (make test-heavy)"]
fn heavy_s3_a_flipped_byte_is_caught_on_pull_and_nothing_is_written() {
    let moto = Moto::start();
    let dir = Dir::new();
    committed_store(&dir);
    let svtnn = std::fs::read_to_string(dir.join("models/svtnn/latest")).unwrap();
    let svtnn = svtnn.trim();
    moto.run(&dir, &["artifacts", "push", &format!("svtnn/{svtnn}")])
        .ok();
    let manifest: serde_json::Value = serde_json::from_str(&moto.python(&format!(
        "print(s3.get_object(Bucket='hrc', Key='store/svtnn/{svtnn}/manifest.json')['Body'].read().decode())"
    )))
    .unwrap();
    let file = manifest["payload"][0]["path"].as_str().unwrap().to_string();
    // One bit flipped in the middle of the object, written back in place.
    moto.python(&format!(
        "k = 'store/svtnn/{svtnn}/{file}'\nb = bytearray(s3.get_object(Bucket='hrc', Key=k)['Body'].read())\nb[len(b) // 2] ^= 1\ns3.put_object(Bucket='hrc', Key=k, Body=bytes(b))"
    ));
    let run = moto.run(&dir, &["--models", "other", "artifacts", "pull", svtnn]);
    no_secret(&run);
    let e = run.user_error();
    assert!(
        e.contains(&format!("svtnn/{svtnn}/{file}")) && e.contains("sha256"),
        "{e}"
    );
    let listed = moto
        .run(&dir, &["--models", "other", "artifacts", "list"])
        .ok();
    assert!(listed.contains("no artifacts"), "{listed}");
}

#[test]
#[ignore = "heavy tier: needs moto_server (make test-heavy)"]
fn heavy_s3_errors_name_the_remote_and_never_a_credential() {
    let moto = Moto::start();
    let dir = Dir::new();
    committed_store(&dir);
    // A bucket that does not exist.
    let run = moto.run(
        &dir,
        &["--remote", "s3://no-such-bucket/x", "artifacts", "push"],
    );
    no_secret(&run);
    let e = run.user_error();
    assert!(e.contains("s3://no-such-bucket/x"), "{e}");
}
