//! What an installed binary offers besides its analysis: `--version` naming the commit it was
//! built from, shell completions and man pages generated from the argument definitions.

use std::process::Command;

use crate::common::{code, run};

#[test]
fn version_names_the_commit() {
    let output = run(&["--version"]);
    assert_eq!(code(&output), 0);
    let text = String::from_utf8(output.stdout).unwrap();
    let expected_start = format!("ssl-skills {} (", env!("CARGO_PKG_VERSION"));
    assert!(text.starts_with(&expected_start), "{text}");
    assert!(text.trim_end().ends_with(')'), "{text}");
    // Built in a git checkout: the commit is HEAD's (build.rs reruns when HEAD moves).
    let head = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    match head {
        Ok(head) if head.status.success() => {
            let head = String::from_utf8(head.stdout).unwrap();
            assert!(
                text.contains(&format!("({})", head.trim())),
                "{text} vs {head}"
            );
        }
        _ => assert!(text.contains("(unknown commit)"), "{text}"),
    }
}

#[test]
fn completions_for_each_shell() {
    for (shell, marker) in [
        // clap_complete names the bash function after the binary, `-` spelt `__`.
        ("bash", "_ssl__skills()"),
        ("zsh", "#compdef ssl-skills"),
        ("fish", "complete -c ssl-skills"),
    ] {
        let output = run(&["completions", shell]);
        assert_eq!(code(&output), 0, "{shell}");
        let text = String::from_utf8(output.stdout).unwrap();
        assert!(text.contains(marker), "{shell}: {text}");
        // Subcommands and their options are completed.
        assert!(
            text.contains("report") && text.contains("--dataset"),
            "{shell}"
        );
    }
    let bad = run(&["completions", "cmd.exe"]);
    assert_eq!(code(&bad), 2);
}

#[test]
fn man_pages() {
    let output = run(&["man"]);
    assert_eq!(code(&output), 0);
    let text = String::from_utf8(output.stdout).unwrap();
    // roff escapes the hyphen of the name.
    assert!(
        text.contains(".TH ssl\\-skills 1") || text.contains(".TH ssl-skills 1"),
        "{text}"
    );
    assert!(text.contains("report"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let pages = dir.path().join("man1");
    let output = run(&["man", "--dir", pages.to_str().unwrap()]);
    assert_eq!(
        code(&output),
        0,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for page in ["ssl-skills.1", "ssl-skills-report.1", "ssl-skills-label.1"] {
        let text = std::fs::read_to_string(pages.join(page)).unwrap();
        assert!(text.contains(".TH"), "{page}");
    }
    let label = std::fs::read_to_string(pages.join("ssl-skills-label.1")).unwrap();
    assert!(label.contains("dataset"), "{label}");
}
