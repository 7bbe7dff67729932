//! The partitioned parallel collapse: the same result on any number of threads, the
//! same guarantees as one piece (budget, manifoldness, genus, frozen faces
//! bit-identical), and an error close to the one-piece run's.

mod common;

use common::{cut_uv_seam, grid, radial_normals, sphere, torus};
use densify::mesh::{frozen_faces, Topology};
use densify::metro::{MetroOptions, Reference};
use densify::simplify::{check::check_result, simplify, Partition, Simplifier, SimplifyOptions};
use densify::Mesh;

/// An icosphere of 20 480 faces with bumps of several frequencies.
fn bumpy_sphere() -> Mesh {
    let mut m = sphere(5);
    for p in &mut m.positions {
        let [x, y, z] = *p;
        let r = 1.0 + 0.08 * (7.0 * x).sin() * (5.0 * y).cos() + 0.03 * (19.0 * z).sin();
        *p = [x * r, y * r, z * r];
    }
    m
}

/// Blocks of about 2 048 faces: 8 blocks for the bumpy sphere.
fn small_blocks(target: usize) -> SimplifyOptions {
    SimplifyOptions {
        partition: Partition {
            block_faces: 2048,
            share: 1.5,
        },
        ..SimplifyOptions::default().faces(target)
    }
}

fn one_piece(target: usize) -> SimplifyOptions {
    SimplifyOptions {
        partition: Partition::OFF,
        ..SimplifyOptions::default().faces(target)
    }
}

fn run_on(threads: usize, m: &Mesh, frozen: &[bool], opts: &SimplifyOptions) -> Mesh {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let out = pool.install(|| simplify(m, frozen, opts).unwrap());
    assert_eq!(out.blocks, 8);
    out.mesh
}

#[test]
fn the_result_is_the_same_on_any_number_of_threads() {
    let m = bumpy_sphere();
    let opts = small_blocks(1500);
    let one = run_on(1, &m, &[], &opts);
    for t in [2, 3, 5] {
        let other = run_on(t, &m, &[], &opts);
        assert_eq!(one.faces, other.faces, "{t} threads");
        assert_eq!(one.positions, other.positions, "{t} threads");
    }
}

#[test]
fn blocks_keep_the_budget_the_topology_and_the_frozen_faces() {
    let m = bumpy_sphere();
    let topo = Topology::build(&m).unwrap();
    // Seeds spread over the sphere, so frozen patches lie inside blocks and across
    // their borders.
    let seeds: Vec<u32> = (0..m.positions.len() as u32).step_by(409).collect();
    let frozen = frozen_faces(&topo, &[], &seeds, 2).unwrap();
    assert!(frozen.iter().filter(|&&z| z).count() > 200);
    for target in [4000, 1200] {
        let out = simplify(&m, &frozen, &small_blocks(target)).unwrap();
        // 1200 faces: a goal of 1800, enough for 4 blocks of at least 256 faces.
        assert_eq!(out.blocks, if target == 1200 { 4 } else { 8 });
        check_result(&m, &frozen, &out).unwrap_or_else(|e| panic!("{target}: {e}"));
        assert!(out.target_reached, "{target}: {:?}", out.reason);
        assert!(out.faces_out <= target && out.faces_out + 2 >= target);
        let t = Topology::build(&out.mesh).unwrap();
        assert!(t.is_closed_manifold(), "{target}");
        assert_eq!(t.genus(), Some(0), "{target}");
    }
}

#[test]
fn open_borders_and_handles_survive_the_blocks() {
    // A torus (genus 1) and a bumpy open grid: the block cuts cross the handle and the
    // open border.
    let tor = torus(128, 80, 0.35);
    let out = simplify(
        &tor,
        &[],
        &SimplifyOptions {
            partition: Partition {
                block_faces: 2500,
                share: 1.5,
            },
            ..SimplifyOptions::default().faces(800)
        },
    )
    .unwrap();
    assert!(out.blocks >= 4);
    check_result(&tor, &[], &out).unwrap();
    let t = Topology::build(&out.mesh).unwrap();
    assert_eq!(t.genus(), Some(1));
    let g = grid(100, |x, y| 0.05 * (9.0 * x).sin() * (7.0 * y).cos());
    let out = simplify(&g, &[], &small_blocks(900)).unwrap();
    assert_eq!(out.blocks, 4);
    check_result(&g, &[], &out).unwrap();
    let t = Topology::build(&out.mesh).unwrap();
    assert!(t.is_manifold());
    assert_eq!(t.boundary_loops.len(), 1);
    assert!(out.faces_out <= 900 && out.faces_out >= 898);
}

#[test]
fn the_error_stays_close_to_the_one_piece_run() {
    let m = bumpy_sphere();
    let reference = Reference::new(&m).unwrap();
    let metro = MetroOptions {
        samples: Some(100_000),
        ..MetroOptions::default()
    };
    // Half the faces (a first LOD level) too: the blocks then go most of the way, the
    // global pass being left a seventh of the removals' share, not half of them.
    for target in [10_240, 4000, 1500, 400] {
        let err = |opts: &SimplifyOptions| {
            let out = simplify(&m, &[], opts).unwrap();
            let r = reference.compare(&out.mesh, &metro).unwrap();
            (out.blocks, r.relative.forward.mean)
        };
        let (b, parted) = err(&small_blocks(target));
        let (one, whole) = err(&one_piece(target));
        // 400 faces: a goal of 600, enough for 2 blocks of at least 256 faces.
        assert_eq!((b, one), (if target == 400 { 2 } else { 8 }, 1));
        assert!(
            parted <= 1.05 * whole,
            "{target} faces: {parted:e} in blocks, {whole:e} in one piece"
        );
    }
}

#[test]
fn small_meshes_run_in_one_piece_attributes_in_blocks() {
    // 20 480 faces with blocks of 16 384: below twice the block size.
    let m = bumpy_sphere();
    let big_blocks = SimplifyOptions {
        partition: Partition {
            block_faces: 16_384,
            share: 1.5,
        },
        ..SimplifyOptions::default().faces(2000)
    };
    let a = simplify(&m, &[], &big_blocks).unwrap();
    let b = simplify(&m, &[], &one_piece(2000)).unwrap();
    assert_eq!((a.blocks, b.blocks), (1, 1));
    assert_eq!(a.mesh.positions, b.mesh.positions);
    assert_eq!(a.mesh.faces, b.mesh.faces);
    // Normals and UVs without seams go with their vertices into the blocks: the
    // result keeps its attributes finite and unit, frozen faces bit-identical.
    let mut with_attrs = m.clone();
    with_attrs.normals = Some(radial_normals(&m));
    with_attrs.uvs = Some(m.positions.iter().map(|p| [p[0], p[1]]).collect());
    let topo = Topology::build(&m).unwrap();
    let frozen = frozen_faces(&topo, &[], &[5, 900, 4000], 2).unwrap();
    let out = simplify(&with_attrs, &frozen, &small_blocks(2000)).unwrap();
    assert_eq!(out.blocks, 8);
    check_result(&with_attrs, &frozen, &out).unwrap();
    for n in out.mesh.normals.as_ref().unwrap() {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-4, "{n:?}");
    }
}

/// Every face's UVs on one side of the seam `cut_uv_seam` cuts (left: u below 1).
fn faces_keep_to_one_side(out: &Mesh) -> Result<(), String> {
    let uv = out.uvs.as_ref().unwrap();
    for (i, f) in out.faces.iter().enumerate() {
        let left = f.iter().filter(|&&v| uv[v as usize][0] < 1.0).count();
        if left != 0 && left != 3 {
            return Err(format!("face {i} has corners on both sides of the seam"));
        }
    }
    Ok(())
}

#[test]
fn seams_go_into_the_blocks_and_hold() {
    // A UV seam down the middle of a bumpy grid, which the block cuts cross.
    let mut seamed = grid(100, |x, y| 0.05 * (9.0 * x).sin() * (7.0 * y).cos());
    let uvs = seamed.positions.iter().map(|p| [p[0], p[1]]).collect();
    let copies = cut_uv_seam(&mut seamed, 100, uvs);
    let seam: Vec<u32> = copies.iter().filter(|&&c| c != u32::MAX).copied().collect();
    let topo = Topology::build(&seamed).unwrap();
    // Frozen patches on the seam and off it.
    let frozen = frozen_faces(&topo, &[], &[50, 3050, 7000, seam[20]], 2).unwrap();
    for target in [6000, 2000] {
        let out = simplify(&seamed, &frozen, &small_blocks(target)).unwrap();
        assert_eq!(out.blocks, 8, "{target}");
        check_result(&seamed, &frozen, &out).unwrap_or_else(|e| panic!("{target}: {e}"));
        faces_keep_to_one_side(&out.mesh).unwrap_or_else(|e| panic!("{target}: {e}"));
        assert!(out.faces_out <= target && out.faces_out + 2 >= target);
        // The seam is still cut: some vertices keep two render copies.
        let welded = out.mesh.welded_faces();
        let roots: std::collections::HashSet<u32> = welded.iter().flatten().copied().collect();
        assert!(out.mesh.positions.len() > roots.len(), "{target}");
        // Close to the one-piece run, which keeps the seam too. (Blocks of this size
        // cost the same grid without the seam 3–6 % of error.)
        let whole = simplify(&seamed, &frozen, &one_piece(target)).unwrap();
        faces_keep_to_one_side(&whole.mesh).unwrap();
        let reference = Reference::new(&seamed).unwrap();
        let metro = MetroOptions {
            samples: Some(100_000),
            ..MetroOptions::default()
        };
        let e = |m: &Mesh| reference.compare(m, &metro).unwrap().relative.forward.mean;
        let (parted, one) = (e(&out.mesh), e(&whole.mesh));
        assert!(
            parted <= 1.08 * one,
            "{target}: {parted:e} in blocks, {one:e} in one piece"
        );
    }
    // An LOD chain over the seam: blocks on two levels, the renumbered state's
    // corners copies of their vertices throughout.
    let mut chain = Simplifier::new(&seamed, &frozen, &small_blocks(6000)).unwrap();
    for (target, blocks) in [(6000, 8), (2500, 4)] {
        chain.run_to(target, &mut |_| true).unwrap();
        chain
            .check_state()
            .unwrap_or_else(|e| panic!("{target}: {e}"));
        let out = chain.snapshot();
        assert_eq!(out.blocks, blocks, "{target}");
        check_result(&seamed, &frozen, &out).unwrap_or_else(|e| panic!("{target}: {e}"));
        faces_keep_to_one_side(&out.mesh).unwrap_or_else(|e| panic!("{target}: {e}"));
    }
    // The same result on any number of threads, seams and all.
    let opts = small_blocks(1500);
    let one = run_on(1, &seamed, &[], &opts);
    for t in [2, 3] {
        let other = run_on(t, &seamed, &[], &opts);
        assert_eq!(one.faces, other.faces, "{t} threads");
        assert_eq!(one.positions, other.positions, "{t} threads");
        assert_eq!(one.uvs, other.uvs, "{t} threads");
    }
}

#[test]
fn an_incremental_run_cuts_blocks_again_where_they_apply() {
    // An LOD chain: the first target runs 8 blocks; the second, from 6000 faces,
    // 4 blocks again (the state renumbered, the queue built anew); the third, from
    // 3000 faces (below twice the block size), continues in one piece. The state stays
    // consistent throughout, and every level's error stays close to a one-piece
    // chain's.
    let m = bumpy_sphere();
    let reference = Reference::new(&m).unwrap();
    let metro = MetroOptions {
        samples: Some(100_000),
        ..MetroOptions::default()
    };
    let mut s = Simplifier::new(&m, &[], &small_blocks(6000)).unwrap();
    let mut whole = Simplifier::new(&m, &[], &one_piece(6000)).unwrap();
    for (target, blocks) in [(6000, 8), (3000, 4), (1000, 4)] {
        s.run_to(target, &mut |_| true).unwrap();
        s.check_state().unwrap();
        let out = s.snapshot();
        assert_eq!(out.blocks, blocks, "{target}");
        assert!(out.faces_out <= target && out.faces_out + 2 >= target);
        check_result(&m, &[], &out).unwrap();
        whole.run_to(target, &mut |_| true).unwrap();
        let one = whole.snapshot();
        let e = |o: &densify::simplify::Simplified| {
            reference
                .compare(&o.mesh, &metro)
                .unwrap()
                .relative
                .forward
                .mean
        };
        let (parted, single) = (e(&out), e(&one));
        assert!(
            parted <= 1.05 * single,
            "{target} faces: {parted:e} in blocks, {single:e} in one piece"
        );
    }
}

#[test]
fn a_share_below_one_is_refused() {
    let m = bumpy_sphere();
    for share in [0.5, f64::NAN, f64::INFINITY] {
        let opts = SimplifyOptions {
            partition: Partition {
                block_faces: 2048,
                share,
            },
            ..SimplifyOptions::default().faces(100)
        };
        let e = simplify(&m, &[], &opts).unwrap_err().to_string();
        assert!(e.contains("partition share"), "{e}");
    }
}

#[test]
fn unfreezing_after_the_blocks_releases_the_faces_it_names() {
    // The LOD chain: frozen patches, a first level through the blocks, then part of
    // the frozen set released (input face ids) and a coarser level, through blocks
    // again.
    let m = bumpy_sphere();
    let topo = Topology::build(&m).unwrap();
    let frozen = frozen_faces(&topo, &[], &[10, 3000, 7000, 9000], 2).unwrap();
    let mut s = Simplifier::new(&m, &frozen, &small_blocks(5000)).unwrap();
    s.run_to(5000, &mut |_| true).unwrap();
    let first = s.snapshot();
    assert_eq!(first.blocks, 8);
    check_result(&m, &frozen, &first).unwrap();
    let all: Vec<u32> = (0..m.faces.len() as u32)
        .filter(|&f| frozen[f as usize])
        .collect();
    let (release, keep) = all.split_at(all.len() / 2);
    s.unfreeze(release).unwrap();
    assert_eq!(s.frozen_face_count(), keep.len());
    s.run_to(1500, &mut |_| true).unwrap();
    s.check_state().unwrap();
    let mut still = vec![false; m.faces.len()];
    for &f in keep {
        still[f as usize] = true;
    }
    let second = s.snapshot();
    // The second level cut blocks again (2, from 5000 faces), over the faces still
    // frozen.
    assert_eq!(second.blocks, 2);
    check_result(&m, &still, &second).unwrap();
    assert!(second.faces_out <= 1500 && second.faces_out + 2 >= 1500);
    assert!(s.unfreeze(&[m.faces.len() as u32]).is_err());
}
