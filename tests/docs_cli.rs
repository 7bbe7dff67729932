//! `densify man` and `densify completions`: man pages and shell completions generated
//! from the argument definitions, for every visible command.

use std::process::Command;

fn densify(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(args)
        .output()
        .unwrap()
}

/// The visible commands, as `densify --help` lists them.
fn commands() -> Vec<String> {
    let help = String::from_utf8(densify(&["--help"]).stdout).unwrap();
    let list = help
        .split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap();
    let names: Vec<String> = list
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect();
    assert!(names.len() >= 7, "{names:?}");
    names
}

#[test]
fn man_pages_cover_every_command_and_its_options() {
    let out = densify(&["man"]);
    assert!(out.status.success());
    let root = String::from_utf8(out.stdout).unwrap();
    assert!(root.contains(".TH densify 1"), "{root}");
    for c in commands() {
        // roff escapes every hyphen of the page name.
        assert!(
            root.contains(&format!("densify\\-{}(1)", c.replace('-', "\\-"))),
            "densify.1 lists {c}"
        );
    }
    assert!(
        !root.contains("densify\\-man") && !root.contains("completions"),
        "hidden commands stay hidden"
    );

    let dir = std::env::temp_dir().join(format!("densify-man-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = densify(&["man", "--dir", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for c in commands() {
        let page = std::fs::read_to_string(dir.join(format!("densify-{c}.1"))).unwrap();
        assert!(page.contains(&format!(".TH densify-{c} 1")), "{c}");
        // Each page documents the command's own options, as --help does.
        let help = String::from_utf8(densify(&[&c, "--help"]).stdout).unwrap();
        for flag in help
            .split_whitespace()
            .filter(|w| w.starts_with("--") && w.len() > 2)
        {
            let flag = flag.trim_end_matches(',');
            let roff = flag.replace('-', "\\-");
            assert!(page.contains(&roff), "densify-{c}.1 lacks {flag}");
        }
    }
    assert!(dir.join("densify.1").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn completions_for_each_shell_name_every_command() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = densify(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let script = String::from_utf8(out.stdout).unwrap();
        for c in commands() {
            assert!(script.contains(&c), "{shell} completion lacks {c}");
        }
    }
    let bash = String::from_utf8(densify(&["completions", "bash"]).stdout).unwrap();
    assert!(bash.starts_with("_densify() {"), "{}", &bash[..40]);
    assert!(bash.contains("complete -F _densify"));
    let bad = densify(&["completions", "tcsh"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("invalid value 'tcsh'"));
}
