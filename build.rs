//! Embeds the git revision as `HRC_GIT_REV`, so every artifact manifest can name the code that made it.

use std::path::Path;
use std::process::Command;

fn main() {
    let rev = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=HRC_GIT_REV={rev}");
    // Re-run when HEAD moves: either HEAD itself or the branch file it points to.
    let head = Path::new(".git/HEAD");
    if head.exists() {
        println!("cargo:rerun-if-changed=.git/HEAD");
        if let Ok(text) = std::fs::read_to_string(head) {
            if let Some(branch) = text.strip_prefix("ref: ") {
                println!("cargo:rerun-if-changed=.git/{}", branch.trim());
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
