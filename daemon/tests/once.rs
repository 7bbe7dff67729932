//! `densifyd --once` and `--once --shard K/N` on real trees, and the config checks.

mod common;
use common::*;
use std::collections::BTreeSet;

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The sources a run's stdout says it built.
fn built(o: &std::process::Output) -> Vec<String> {
    stdout(o)
        .lines()
        .filter_map(|l| l.strip_prefix("built "))
        .map(|l| l.split(" (").next().unwrap().to_string())
        .collect()
}

#[test]
fn once_builds_what_densify_lod_writes_and_a_restart_builds_nothing() {
    let t = Tree::new(FAST);
    let chair = sphere(2, 1);
    t.write("props/chair.obj", &chair);
    t.write("props/lamp.obj", &sphere(2, 2));
    t.write("notes.txt", b"not a mesh");
    t.write("props/.hidden.obj", &sphere(1, 3));
    t.write("props/chair.obj.swp", &sphere(1, 4));
    let o = t.run(&["--once"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut b = built(&o);
    b.sort();
    assert_eq!(b, ["assets/props/chair.obj", "assets/props/lamp.obj"]);

    // The same files as the library function `densify lod` calls, byte for byte.
    let dir = t.out("props/chair");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["chair.glb", "chair.lod.json"]);
    let settings: densify::lod::settings::LodSettings =
        toml::from_str("metro_samples = 2000").unwrap();
    let reference = t.path().join("reference");
    let mut source = densify::lod::settings::SourceMesh::from_bytes(
        &chair,
        std::path::Path::new("assets/props/chair.obj"),
        settings.format,
    )
    .unwrap();
    source.name = "assets/props/chair.obj".into();
    densify::lod::settings::build_folder(&source, &settings, &reference, None, &mut |_| true)
        .unwrap();
    assert_eq!(
        std::fs::read(dir.join("chair.glb")).unwrap(),
        std::fs::read(reference.join("chair.glb")).unwrap()
    );
    let ours = t.manifest("props/chair.obj").unwrap();
    let theirs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(reference.join("chair.lod.json")).unwrap()).unwrap();
    for key in [
        "input",
        "settings",
        "tool",
        "files",
        "face_counts",
        "detector",
    ] {
        assert_eq!(ours[key], theirs[key], "{key}");
    }
    assert_eq!(ours["input"]["name"], "assets/props/chair.obj");

    // A restart with nothing changed: a scan, no build, no file rewritten.
    let mtime = std::fs::metadata(dir.join("chair.glb"))
        .unwrap()
        .modified()
        .unwrap();
    let o = t.run(&["--once"]);
    assert!(o.status.success());
    assert!(built(&o).is_empty(), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("0 built, 2 up to date"),
        "{}",
        stdout(&o)
    );
    assert_eq!(
        std::fs::metadata(dir.join("chair.glb"))
            .unwrap()
            .modified()
            .unwrap(),
        mtime
    );
    let s = t.status();
    assert_eq!(s["counts"]["up_to_date"], 2);

    // Changed settings make every set stale; the old files go.
    t.config(&format!(
        "[[root]]\ninput = \"assets\"\n{}format = \"obj\"\n",
        FAST
    ));
    let o = t.run(&["--once"]);
    assert_eq!(built(&o).len(), 2, "{}", stdout(&o));
    assert!(dir.join("chair_LOD0.obj").is_file() && !dir.join("chair.glb").exists());

    // A deleted source's outputs go at the next reconciliation.
    std::fs::remove_file(t.asset("props/lamp.obj")).unwrap();
    let o = t.run(&["--once"]);
    assert!(
        stdout(&o).contains("removed assets/props/lamp.obj"),
        "{}",
        stdout(&o)
    );
    assert!(!t.out("props/lamp").exists());
    assert!(dir.join("chair.lod.json").is_file());
}

#[test]
fn a_bad_file_fails_alone_and_keeps_the_previous_outputs() {
    let t = Tree::new(FAST);
    t.write("a.obj", &sphere(2, 1));
    t.write("b.obj", &sphere(2, 2));
    t.write("c.obj", &sphere(2, 3));
    assert!(t.run(&["--once"]).status.success());
    let before = std::fs::read(t.out("c/c.glb")).unwrap();
    let manifest_before = std::fs::read(t.out("c/c.lod.json")).unwrap();

    // c is broken, d is garbage from the start, e is new and fine.
    t.write("c.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 9\n");
    t.write(
        "d.ply",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999\n",
    );
    t.write("e.obj", &sphere(2, 5));
    let o = t.run(&["--once"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert_eq!(built(&o), ["assets/e.obj"]);
    assert!(stderr(&o).contains("assets/c.obj"), "{}", stderr(&o));
    assert_eq!(std::fs::read(t.out("c/c.glb")).unwrap(), before);
    assert_eq!(
        std::fs::read(t.out("c/c.lod.json")).unwrap(),
        manifest_before
    );
    assert!(!t.out("d").join("d.lod.json").exists());
    let s = t.status();
    let failed: Vec<(String, String)> = s["sources"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["state"] == "failed")
        .map(|x| {
            (
                x["path"].as_str().unwrap().to_string(),
                x["reason"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(failed.len(), 2, "{s}");
    assert_eq!(failed[0].0, "assets/c.obj");
    assert!(failed[0].1.contains("vertex"), "{}", failed[0].1);
    assert_eq!(failed[1].0, "assets/d.ply");
    assert_eq!(s["counts"]["up_to_date"], 3);
    assert_eq!(s["counts"]["failed"], 2);
    let text = t.run(&["status"]);
    assert!(
        stdout(&text).contains("failed      assets/c.obj ("),
        "{}",
        stdout(&text)
    );
    assert!(stdout(&text).contains("5 source(s): 3 up to date, 0 queued, 0 building, 2 failed"));
}

#[test]
fn limits_refuse_big_inputs_with_a_reason() {
    let t = Tree::new("[daemon]\nworkers = 1\nmax_faces = 100\nmax_input_bytes = 20000\n[lod]\nmetro_samples = 2000\n");
    t.write("small.obj", &sphere(1, 0)); // 80 faces
    t.write("many.obj", &sphere(2, 0)); // 320 faces, 12 kB
    t.write("big.obj", &sphere(3, 0)); // 1280 faces, 50 kB
    let o = t.run(&["--once"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(built(&o), ["assets/small.obj"]);
    let e = stderr(&o);
    assert!(
        e.contains("assets/many.obj: 320 faces, over the limit of 100"),
        "{e}"
    );
    assert!(
        e.contains("assets/big.obj:") && e.contains("max_input_bytes"),
        "{e}"
    );
}

#[test]
fn a_symlink_out_of_the_root_is_ignored() {
    let t = Tree::new(FAST);
    std::fs::write(t.path().join("outside/secret.obj"), sphere(1, 0)).unwrap();
    std::os::unix::fs::symlink(t.path().join("outside/secret.obj"), t.asset("link.obj")).unwrap();
    std::os::unix::fs::symlink(t.path().join("outside"), t.asset("linkdir")).unwrap();
    t.write("real.obj", &sphere(1, 1));
    std::os::unix::fs::symlink(t.asset("real.obj"), t.asset("inside.obj")).unwrap();
    let o = t.run(&["--once"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut b = built(&o);
    b.sort();
    assert_eq!(b, ["assets/inside.obj", "assets/real.obj"]);
    assert!(
        stderr(&o).contains("outside the watch root"),
        "{}",
        stderr(&o)
    );
    assert!(!t.out("link").exists() && !t.out("linkdir").exists());
}

#[test]
fn shards_together_build_every_source_exactly_once() {
    let t = Tree::new(FAST);
    let mut all = BTreeSet::new();
    for i in 0..30 {
        let rel = format!("set{}/m{i}.obj", i % 4);
        t.write(&rel, &sphere(1, i));
        all.insert(format!("assets/{rel}"));
    }
    // Three shards side by side, shard 1 twice (a retried or duplicated worker).
    let spawn = |k: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_densifyd"))
            .args(["--once", "--shard", k, "--config"])
            .arg(t.config_path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let children: Vec<_> = ["0/3", "1/3", "2/3", "1/3"]
        .iter()
        .map(|k| spawn(k))
        .collect();
    let outs: Vec<_> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let mut seen = Vec::new();
    let mut per_shard = Vec::new();
    for o in &outs {
        assert!(o.status.success(), "{}", stderr(o));
        let b = built(o);
        per_shard.push(b.len());
        seen.extend(b);
    }
    seen.sort();
    let want: Vec<String> = all.iter().cloned().collect();
    assert_eq!(seen, want, "every source built exactly once");
    assert!(per_shard[..3].iter().all(|&n| n > 0), "{per_shard:?}");
    for rel in &all {
        assert!(t.manifest(rel.strip_prefix("assets/").unwrap()).is_some());
    }
    // Again: all up to date.
    for k in ["0/3", "1/3", "2/3"] {
        let o = t.run(&["--once", "--shard", k]);
        assert!(built(&o).is_empty());
    }
    // `status` merges the shards' files.
    assert_eq!(t.status()["counts"]["up_to_date"], 30);
    // Bad shard arguments are usage errors.
    for bad in ["3/3", "1", "a/b", "0/0"] {
        assert_eq!(
            t.run(&["--once", "--shard", bad]).status.code(),
            Some(2),
            "{bad}"
        );
    }
    assert_eq!(t.run(&["--shard", "0/2"]).status.code(), Some(2));
}

#[test]
fn a_config_with_an_unknown_key_is_a_clear_error() {
    let t = Tree::new("[lod]\nlevls = 3\n");
    for args in [&["--once"][..], &["status"][..], &[][..]] {
        let o = t.run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("unknown field `levls`") && e.contains("densify.toml"),
            "{e}"
        );
    }
    assert!(!t.out("").exists(), "nothing written");
    t.config("[[root]]\ninput = \"assets\"\noutput = \"assets/lods\"\n");
    let e = stderr(&t.run(&["--once"]));
    assert!(e.contains("inside the watched input"), "{e}");
    let e = stderr(&t.run(&["--config-typo"]));
    assert!(e.contains("--config-typo"), "{e}");
}

#[test]
fn two_sources_with_one_stem_do_not_overwrite_each_other() {
    let t = Tree::new(FAST);
    t.write("chair.obj", &sphere(1, 1));
    t.write("chair.ply", b"");
    std::fs::write(
        t.asset("chair.ply"),
        densify::mesh::io::to_bytes(
            &densify::mesh::shapes::icosphere(1, 2.0),
            densify::mesh::io::Format::Ply,
        )
        .unwrap(),
    )
    .unwrap();
    let o = t.run(&["--once"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(built(&o), ["assets/chair.obj"]);
    assert!(
        stderr(&o).contains("holds the set of assets/chair.obj"),
        "{}",
        stderr(&o)
    );
    // Stable: the next run keeps the first owner.
    let o = t.run(&["--once"]);
    assert!(built(&o).is_empty());
    assert_eq!(
        t.manifest("chair.obj").unwrap()["input"]["name"],
        "assets/chair.obj"
    );
}

#[test]
fn on_delete_keep_leaves_the_outputs_of_deleted_sources() {
    let t = Tree::new("[daemon]\nworkers = 1\n[lod]\nmetro_samples = 2000\n");
    t.config("[[root]]\ninput = \"assets\"\non_delete = \"keep\"\n[daemon]\nworkers = 1\n[lod]\nmetro_samples = 2000\n");
    t.write("a.obj", &sphere(1, 1));
    assert!(t.run(&["--once"]).status.success());
    std::fs::remove_file(t.asset("a.obj")).unwrap();
    let o = t.run(&["--once"]);
    assert!(o.status.success());
    assert!(!stdout(&o).contains("removed assets/"), "{}", stdout(&o));
    assert!(t.out("a/a.glb").is_file() && t.out("a/a.lod.json").is_file());
}
