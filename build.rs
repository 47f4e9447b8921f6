//! Records the git commit the binary is built from (for run manifests).
fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs");
    // A commit moves the branch's ref file, not the folder above it: watch that file too, so
    // the hash is the commit's (the `-dirty` mark still follows only these files).
    if let Ok(head) = std::fs::read_to_string(".git/HEAD")
        && let Some(branch) = head.trim().strip_prefix("ref: ")
    {
        println!("cargo:rerun-if-changed=.git/{branch}");
        println!("cargo:rerun-if-changed=.git/packed-refs");
    }
    let out = std::process::Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=12"])
        .output();
    if let Ok(o) = out
        && o.status.success()
    {
        let hash = String::from_utf8_lossy(&o.stdout).trim().to_string();
        if !hash.is_empty() {
            println!("cargo:rustc-env=UNJAM_GIT_HASH={hash}");
        }
    }
}
