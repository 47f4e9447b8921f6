//! Records the git commit the binary is built from (for run manifests).
fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs");
    // A commit moves the branch's ref file, not the folder above it: watch that file too, so
    // the hash is the commit's (the `-dirty` mark still follows only these files).
    if let Ok(head) = std::fs::read_to_string(".git/HEAD")
        && let Some(branch) = head.trim().strip_prefix("ref: ")
    {
        // Only files that exist: cargo reruns a build script at every build for a missing one.
        for file in [format!(".git/{branch}"), ".git/packed-refs".to_string()] {
            if std::path::Path::new(&file).exists() {
                println!("cargo:rerun-if-changed={file}");
            }
        }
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
