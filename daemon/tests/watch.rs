//! The watching daemon on real files and real events (inotify, and polling), every
//! wait bounded by a deadline.

mod common;
use common::*;
use std::io::Write;
use std::time::Duration;

#[test]
fn create_modify_rename_in_move_rename_out_delete() {
    let t = Tree::new(FAST);
    std::fs::create_dir_all(t.asset("other")).unwrap();
    let d = t.start(&[]);

    // Create.
    let v1 = sphere(2, 1);
    t.write("a.obj", &v1);
    wait_until("a built", || t.built_from("a.obj", &v1));
    wait_until("a up to date", || {
        t.state("a.obj").as_deref() == Some("up_to_date")
    });

    // Modify.
    let v2 = sphere(2, 2);
    t.write("a.obj", &v2);
    wait_until("a rebuilt", || t.built_from("a.obj", &v2));

    // Rename in from outside the root (a new folder too).
    let b = sphere(2, 3);
    std::fs::write(t.path().join("outside/b.obj"), &b).unwrap();
    std::fs::create_dir_all(t.asset("sub")).unwrap();
    std::fs::rename(t.path().join("outside/b.obj"), t.asset("sub/b.obj")).unwrap();
    wait_until("b built", || t.built_from("sub/b.obj", &b));
    // A rename while its job still runs is rebuilt rather than moved: let it finish.
    wait_until("b up to date", || {
        t.state("sub/b.obj").as_deref() == Some("up_to_date")
    });

    // A folder moved inside the root: its outputs move along, nothing is rebuilt, and
    // the manifest names the new place.
    std::fs::rename(t.asset("sub"), t.asset("moved")).unwrap();
    wait_until("b's outputs moved", || {
        t.manifest("moved/b.obj")
            .is_some_and(|m| m["input"]["name"] == "assets/moved/b.obj")
    });
    assert!(!t.out("sub").exists());
    assert!(t.built_from("moved/b.obj", &b));
    wait_until("moved b up to date", || {
        t.state("moved/b.obj").as_deref() == Some("up_to_date")
    });

    // A file renamed inside the root (same stem, other folder): moved as well. (The
    // folder exists from the start: inotify cannot report a move into a folder whose
    // watch is not set up yet, and such a move is rebuilt instead.)
    std::fs::rename(t.asset("moved/b.obj"), t.asset("other/b.obj")).unwrap();
    wait_until("b moved again", || {
        t.manifest("other/b.obj")
            .is_some_and(|m| m["input"]["name"] == "assets/other/b.obj")
    });
    wait_until("old folder gone", || !t.out("moved/b").exists());

    // Rename out.
    std::fs::rename(t.asset("a.obj"), t.path().join("outside/a.obj")).unwrap();
    wait_until("a's outputs removed", || !t.out("a").exists());

    // Delete.
    std::fs::remove_file(t.asset("other/b.obj")).unwrap();
    wait_until("b's outputs removed", || !t.out("other").exists());
    wait_until("status empty", || {
        t.status()["sources"]
            .as_array()
            .is_some_and(|s| s.is_empty())
    });

    assert_eq!(d.builds("a.obj"), 2, "{}", d.log());
    assert_eq!(d.builds("sub/b.obj"), 1);
    assert_eq!(
        d.builds("moved/b.obj") + d.builds("other/b.obj"),
        0,
        "{}",
        d.log()
    );
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn an_editor_save_and_a_burst_of_writes_each_give_one_build() {
    // A long quiet time, so that a loaded machine pausing the writer mid-burst does
    // not split the burst.
    let t = Tree::new(
        "[daemon]\ndebounce_ms = 1000\nsettle_ms = 1000\nworkers = 1\n[lod]\nmetro_samples = 2000\n",
    );
    let v1 = sphere(2, 1);
    t.write("a.obj", &v1);
    t.write("b.obj", &sphere(2, 50));
    let d = t.start(&[]);
    wait_until("initial builds", || {
        d.builds("a.obj") == 1 && d.builds("b.obj") == 1
    });

    // Editor save: write a temporary file beside it, then rename it over.
    let v2 = sphere(2, 2);
    std::fs::write(t.asset(".a.obj.swp"), b"swap").unwrap();
    std::fs::write(t.asset("a.obj.tmp"), &v2).unwrap();
    std::fs::rename(t.asset("a.obj.tmp"), t.asset("a.obj")).unwrap();
    std::fs::remove_file(t.asset(".a.obj.swp")).unwrap();
    wait_until("a rebuilt", || t.built_from("a.obj", &v2));

    // 200 rapid writes to one file: one build, of the last content.
    let versions: Vec<Vec<u8>> = (0..200).map(|i| sphere(2, 100 + i)).collect();
    for v in &versions {
        std::fs::write(t.asset("b.obj"), v).unwrap();
    }
    wait_until("b built from the last write", || {
        t.built_from("b.obj", versions.last().unwrap())
    });
    wait_until("idle", || t.status()["counts"]["up_to_date"] == 2);
    assert_eq!(d.builds("a.obj"), 2, "{}", d.log());
    assert_eq!(d.builds("b.obj"), 2, "{}", d.log());
    assert!(!t.out("a.obj").exists() && !t.out(".a.obj").exists());
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn a_slow_copy_is_built_once_when_complete() {
    // Pauses between chunks longer than the debounce time: only the open file (no
    // close yet) and the settle time keep it from being built half-written.
    let t = Tree::new(
        "[daemon]\ndebounce_ms = 50\nsettle_ms = 1500\nworkers = 1\n[lod]\nmetro_samples = 2000\n",
    );
    let d = t.start(&[]);
    let big = sphere(5, 7); // 20 480 faces, about 0.9 MB
    let mut f = std::fs::File::create(t.asset("big.obj")).unwrap();
    for chunk in big.chunks(big.len() / 12 + 1) {
        f.write_all(chunk).unwrap();
        f.flush().unwrap();
        std::thread::sleep(Duration::from_millis(150));
    }
    drop(f);
    wait_until("big built", || t.built_from("big.obj", &big));
    wait_until("up to date", || {
        t.state("big.obj").as_deref() == Some("up_to_date")
    });
    assert_eq!(d.builds("big.obj"), 1, "{}", d.log());
    assert!(!d.log().contains("failed"), "{}", d.log());
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn five_hundred_files_dropped_at_once_are_all_built_in_bounded_memory() {
    let t = Tree::new(FAST);
    let d = t.start(&[]);
    // Half written in place, half moved in as one folder.
    let stage = t.path().join("outside/drop");
    std::fs::create_dir_all(&stage).unwrap();
    for i in 0..250 {
        std::fs::write(stage.join(format!("m{i}.obj")), sphere(1, i)).unwrap();
    }
    for i in 250..500 {
        t.write(&format!("direct/m{i}.obj"), &sphere(1, i));
    }
    std::fs::rename(&stage, t.asset("drop")).unwrap();
    wait_until("500 up to date", || {
        t.status()["counts"]["up_to_date"] == 500
    });
    for i in [0, 249] {
        assert!(t.built_from(&format!("drop/m{i}.obj"), &sphere(1, i)));
    }
    assert!(t.built_from("direct/m499.obj", &sphere(1, 499)));
    let rss = d.peak_rss_kib();
    assert!(rss < 200 * 1024, "peak RSS {rss} KiB");
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn kill_during_a_build_leaves_no_partial_file_and_the_restart_redoes_it() {
    // Many Metro samples make the build take a while.
    let t = Tree::new(
        "[daemon]\ndebounce_ms = 50\nworkers = 1\n[lod]\nmetro_samples = 3000000\nformat = \"gltf\"\n",
    );
    let big = sphere(5, 1);
    t.write("big.obj", &big);
    // A watcher of the output folder checks every file it can see, all the time.
    let out = t.out("big");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let checker = {
        let (out, stop) = (out.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut looks = 0u64;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                for e in std::fs::read_dir(&out).into_iter().flatten().flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue; // temporaries are hidden until renamed
                    }
                    let Ok(bytes) = std::fs::read(e.path()) else {
                        continue;
                    };
                    if name.ends_with(".json") || name.ends_with(".gltf") {
                        assert!(
                            serde_json::from_slice::<serde_json::Value>(&bytes).is_ok(),
                            "partial {name}"
                        );
                    }
                    looks += 1;
                }
                std::thread::sleep(Duration::from_millis(2));
            }
            looks
        })
    };
    let mut d = t.start(&[]);
    wait_until("building", || {
        t.state("big.obj").as_deref() == Some("building")
    });
    d.child.kill().unwrap(); // SIGKILL
    d.child.wait().unwrap();
    assert!(
        t.manifest("big.obj").is_none(),
        "killed before the manifest"
    );
    let d = t.start(&[]);
    wait_until("rebuilt after the restart", || {
        t.built_from("big.obj", &big)
    });
    wait_until("up to date", || {
        t.state("big.obj").as_deref() == Some("up_to_date")
    });
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    checker.join().unwrap();
    assert_eq!(d.builds("big.obj"), 1);
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn a_second_instance_is_refused_and_names_the_holder() {
    let t = Tree::new(FAST);
    let d = t.start(&[]);
    for args in [&[][..], &["--once"][..], &["--once", "--shard", "0/2"][..]] {
        let o = t.run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains(&format!("locked by densifyd pid {}", d.child.id())) && e.contains("watch"),
            "{e}"
        );
    }
    assert_eq!(d.stop(), Some(0));
    // Released at exit.
    assert!(t.run(&["--once"]).status.success());
}

#[test]
fn sighup_with_a_broken_config_keeps_the_old_one() {
    let t = Tree::new(FAST);
    let d = t.start(&[]);
    let good = std::fs::read_to_string(t.config_path()).unwrap();
    t.config(&format!("{good}not_a_setting = 1\n"));
    d.signal("HUP");
    wait_until("the refusal logged", || {
        d.log().contains("keeping the old config")
    });
    assert!(d.log().contains("not_a_setting"), "{}", d.log());
    // Still running with the old config: a new file is built as glb.
    let a = sphere(2, 1);
    t.write("a.obj", &a);
    wait_until("a built", || t.built_from("a.obj", &a));
    assert!(t.out("a/a.glb").is_file());
    // A good new config is taken: everything is rebuilt with it.
    t.config(&format!("{good}format = \"obj\"\n"));
    d.signal("HUP");
    wait_until("a rebuilt as OBJ", || {
        t.out("a/a_LOD0.obj").is_file()
            && t.manifest("a.obj")
                .is_some_and(|m| m["settings"]["format"] == "obj")
    });
    wait_until("old glb removed", || !t.out("a/a.glb").exists());
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn polling_mode_sees_changes_without_native_events() {
    let t = Tree::new(FAST);
    let d = t.start(&["--poll", "100"]);
    assert!(d.log().contains("polling every 100 ms"), "{}", d.log());
    let a = sphere(2, 1);
    t.write("x/a.obj", &a);
    wait_until("a built", || t.built_from("x/a.obj", &a));
    let a2 = sphere(2, 2);
    t.write("x/a.obj", &a2);
    wait_until("a rebuilt", || t.built_from("x/a.obj", &a2));
    std::fs::remove_file(t.asset("x/a.obj")).unwrap();
    wait_until("a removed", || !t.out("x/a").exists());
    assert_eq!(d.builds("x/a.obj"), 2, "{}", d.log());
    assert_eq!(d.stop(), Some(0));
}

#[test]
fn sigterm_during_a_build_abandons_it_and_exits_0() {
    let t = Tree::new("[daemon]\ndebounce_ms = 50\nworkers = 1\n[lod]\nmetro_samples = 3000000\n");
    t.write("big.obj", &sphere(5, 2));
    let d = t.start(&[]);
    wait_until("building", || {
        t.state("big.obj").as_deref() == Some("building")
    });
    assert_eq!(d.stop(), Some(0));
    assert!(t.manifest("big.obj").is_none());
    let left: Vec<String> = std::fs::read_dir(t.out("big"))
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
    let s = t.status();
    assert_eq!(s["sources"][0]["state"], "queued");
    assert_eq!(s["sources"][0]["reason"], "abandoned at shutdown");
}
