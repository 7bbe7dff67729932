/* densify from C: load a mesh, detect interest points with the neural gas, freeze the
 * n-ring faces around them, simplify to a chain of face budgets keeping the frozen
 * faces, measure each level's Metro error and write the levels.
 *
 *   lod_chain MESH OUT_DIR [NODES [RINGS]]
 *
 * NODES is the neural gas size (default 100), RINGS the frozen ring depth (default 1).
 *
 * Writes OUT_DIR/lod0.obj (the input) and OUT_DIR/lod1.obj ... with 50 %, 25 %,
 * 12.5 % and 6.25 % of the input faces. Then builds the library's LOD set (face
 * counts predicted, nested frozen rings, Metro per level) and writes it as one glTF
 * file with an MSFT_lod chain, OUT_DIR/lods.glb. Exit status 0 on success, 1 on any error
 * (the library's message is printed). Every handle is freed on every path. */
#include <densify.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *what, densify_status st) {
    fprintf(stderr, "lod_chain: %s failed: %s: %s\n", what, densify_status_name(st),
            densify_last_error_message());
    return 1;
}

/* Progress callback: prints every quarter; never cancels. */
static bool on_progress(void *user_data, double fraction) {
    int *quarter = (int *)user_data;
    while (fraction >= 0.25 * (*quarter + 1) && *quarter < 4) {
        (*quarter)++;
        printf("    %d%%\n", *quarter * 25);
    }
    return true;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s MESH OUT_DIR [NODES [RINGS]]\n", argv[0]);
        return 2;
    }
    const char *in = argv[1], *dir = argv[2];
    int rc = 1;
    densify_mesh *mesh = NULL;
    densify_detection *det = NULL;
    densify_frozen *frozen = NULL;
    densify_status st;
    char path[4096];

    if ((st = densify_mesh_load(in, &mesh)) != DENSIFY_OK) return fail("load", st);
    densify_mesh_info info;
    info.size = sizeof info;
    if ((st = densify_mesh_get_info(mesh, &info)) != DENSIFY_OK) {
        fail("info", st);
        goto done;
    }
    printf("%s: %zu vertices, %zu faces, genus %lld, diagonal %.4f\n", in, info.vertex_count,
           info.face_count, (long long)info.genus, info.bbox_diagonal);

    densify_detect_options dopt = densify_detect_options_default();
    dopt.seed = 1;
    dopt.nodes = argc > 3 ? (size_t)strtoul(argv[3], NULL, 10) : 100;
    unsigned rings = argc > 4 ? (unsigned)strtoul(argv[4], NULL, 10) : 1;
    if ((st = densify_detect(mesh, &dopt, &det)) != DENSIFY_OK) {
        fail("detect", st);
        goto done;
    }
    if ((st = densify_frozen_from_detection(mesh, det, rings, &frozen)) != DENSIFY_OK) {
        fail("frozen set", st);
        goto done;
    }
    printf("neural gas: %zu interest points, %zu frozen faces (%u-ring)\n",
           densify_detection_count(det), densify_frozen_count(frozen), rings);

    snprintf(path, sizeof path, "%s/lod0.obj", dir);
    if ((st = densify_mesh_save(mesh, path)) != DENSIFY_OK) {
        fail("save", st);
        goto done;
    }
    size_t target = info.face_count;
    for (int level = 1; level <= 4; level++) {
        target /= 2;
        densify_simplify_options sopt = densify_simplify_options_default();
        int quarter = 0;
        sopt.target_faces = target;
        sopt.progress = on_progress;
        sopt.progress_user_data = &quarter;
        densify_simplified *s = NULL;
        printf("level %d: target %zu faces\n", level, target);
        if ((st = densify_simplify(mesh, frozen, &sopt, &s)) != DENSIFY_OK) {
            fail("simplify", st);
            goto done;
        }
        densify_simplify_stats stats;
        stats.size = sizeof stats;
        densify_metro_result err;
        err.size = sizeof err;
        const densify_mesh *lod = densify_simplified_mesh(s);
        snprintf(path, sizeof path, "%s/lod%d.obj", dir, level);
        if ((st = densify_simplified_stats(s, &stats)) != DENSIFY_OK ||
            (st = densify_metro(mesh, lod, NULL, &err)) != DENSIFY_OK ||
            (st = densify_mesh_save(lod, path)) != DENSIFY_OK) {
            fail("level", st);
            densify_simplified_free(s);
            goto done;
        }
        const char *why = densify_simplified_reason(s);
        if (why) printf("  budget not reached: %s\n", why);
        printf("  %zu faces (%zu frozen), Hausdorff %.3g%% of the diagonal -> %s\n",
               stats.faces_out, stats.frozen_faces, 100.0 * err.hausdorff / err.bbox_diagonal, path);
        densify_simplified_free(s);
    }

    /* The LOD builder does all of the above in one pass, with predicted face counts. */
    densify_lod_options lopt = densify_lod_options_default();
    lopt.seed = 1;
    lopt.nodes = dopt.nodes;
    densify_lod_set *set = NULL;
    if ((st = densify_lod_build(mesh, &lopt, &set)) != DENSIFY_OK) {
        fail("LOD build", st);
        goto done;
    }
    printf("LOD set: %zu levels\n", densify_lod_set_level_count(set));
    for (size_t i = 0; i < densify_lod_set_level_count(set); i++) {
        densify_lod_level lv;
        lv.size = sizeof lv;
        if ((st = densify_lod_set_level(set, i, &lv)) != DENSIFY_OK) {
            fail("LOD level", st);
            densify_lod_set_free(set);
            goto done;
        }
        printf("  LOD%zu: %zu faces (target %zu, ring %u, %zu frozen), Hausdorff %.3g%%, coverage %.3f\n", i,
               lv.faces, lv.target_faces, lv.ring, lv.frozen_faces, 100.0 * lv.hausdorff / lv.bbox_diagonal,
               lv.screen_coverage);
    }
    snprintf(path, sizeof path, "%s/lods.glb", dir);
    st = densify_lod_set_save_gltf(set, path);
    densify_lod_set_free(set);
    if (st != DENSIFY_OK) {
        fail("LOD save", st);
        goto done;
    }
    printf("wrote %s\n", path);
    rc = 0;
done:
    densify_frozen_free(frozen);
    densify_detection_free(det);
    densify_mesh_free(mesh);
    return rc;
}
